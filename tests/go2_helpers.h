#pragma once
// What the Go2's tests share: DDS on loopback alone, in a domain of the test's own, and the
// vendor's SDK (tests/deploy/go2_sdk_peer.py in build/venv) as the robot's or controller's peer.
#include <unistd.h>

#include <string>

#include "ftquad/deploy/wire/unitree_go2_dds.h"
#include "helpers.h"

namespace ftquad::test {

// A DDS domain of the test's own: `test` is each test's number, and the process id keeps two
// runs of the suite at once apart.
inline int go2_domain(int test) { return 1 + (test * 37 + static_cast<int>(getpid())) % 230; }

// The loopback-only Cyclone DDS configuration as a file, and the URI that names it.
inline std::string loopback_config_uri(const ScratchDir& dir) {
  return "file://" + dir.write("cyclonedds.xml", deploy::go2::loopback_config());
}

// The venv's python with Unitree's SDK 2, or empty where it is not installed.
inline std::string sdk_python() { return venv_python_with("unitree_sdk2py.utils.crc"); }

inline std::string sdk_peer() { return source_path("tests/deploy/go2_sdk_peer.py"); }

}  // namespace ftquad::test
