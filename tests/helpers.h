#pragma once
// Shared test helpers: specs from the project's configs with --set style overrides.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ftquad/env/vec_env.h"

namespace ftquad::test {

inline std::string source_path(const std::string& relative) { return std::string(FTQUAD_SOURCE_DIR) + "/" + relative; }

inline Config config_with(const std::vector<std::string>& sets, const std::string& file = "") {
  Config cfg = file.empty() ? Config() : Config::load(source_path(file));
  for (const auto& s : sets) cfg.set(s);
  return cfg;
}

inline EnvSpec spec_with(const std::vector<std::string>& sets, const std::string& file = "") {
  return EnvSpec::from_config(config_with(sets, file));
}

// A scratch folder removed at the end of the test.
struct ScratchDir {
  std::filesystem::path path;
  ScratchDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "ftquad_test_XXXXXX").string();
    path = mkdtemp(tmpl.data());
  }
  ~ScratchDir() { std::filesystem::remove_all(path); }
  std::string write(const std::string& name, const std::string& content) const {
    const auto p = path / name;
    std::ofstream(p) << content;
    return p.string();
  }
};

struct CliRun {
  int code;
  std::string output;  // stdout and stderr together
};

// Runs a shell command line (its stdout and stderr together).
inline CliRun ftquad_command(const std::string& command) {
  ScratchDir dir;
  const std::string log = (dir.path / "log").string();
  const int status = std::system((command + " > " + log + " 2>&1").c_str());
  std::ifstream in(log);
  return {WEXITSTATUS(status), std::string(std::istreambuf_iterator<char>(in), {})};
}

// The build folder's venv python where it can import `module` (a test package of
// scripts/setup.sh's), else empty: the tests that need it skip.
inline std::string venv_python_with(const std::string& module) {
  const std::string python = std::string(FTQUAD_BUILD_DIR) + "/venv/bin/python";
  if (ftquad_command(python + " -c 'import " + module + "'").code != 0) return "";
  return python;
}

#ifdef FTQUAD_BINARY  // the test programs whose cases run the CLI (not the core's and deploy's)
// Runs the real `ftquad` binary with `args`.
inline CliRun ftquad(const std::string& args) { return ftquad_command(std::string(FTQUAD_BINARY) + " " + args); }
#endif

// The lines of a JSON-lines file (a run's metrics.jsonl, a reproduction's curves), parsed.
inline std::vector<nlohmann::json> json_lines(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::vector<nlohmann::json> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(nlohmann::json::parse(line));
  return lines;
}

// Joint angles of env `i`, in the robot's joint order.
inline std::array<double, kNumJoints> joint_angles(const VecEnv& env, int i) {
  std::array<double, kNumJoints> q{};
  for (int j = 0; j < kNumJoints; ++j) q[j] = env.data(i)->qpos[env.scene().robot().qpos[j]];
  return q;
}

}  // namespace ftquad::test
