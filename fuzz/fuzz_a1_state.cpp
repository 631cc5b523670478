// The Unitree A1 state decoder, as the controller meets a datagram from the robot's port. The
// first byte picks how the rest is used: as received, or with the level flag and the CRC
// made valid, so that the body is reached too. A state that decodes encodes back to the same
// bytes, and its remote reads as finite sticks within [-1, 1].
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "ftquad/deploy/wire/unitree_a1.h"

using namespace ftquad::deploy;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  std::vector<uint8_t> bytes(data + 1, data + size);
  if ((data[0] & 1) && bytes.size() >= 8) {
    bytes[0] = a1::kLowLevel;
    const uint32_t sum = a1::crc(bytes.data(), bytes.size());
    std::memcpy(bytes.data() + bytes.size() - 4, &sum, 4);
  }
  a1::LowState s;
  if (a1::decode(bytes.data(), bytes.size(), s) != a1::WireError::kNone) return 0;
  const auto again = a1::encode(s);
  if (std::memcmp(again.data(), bytes.data(), again.size()) != 0) std::abort();
  const a1::Remote r = a1::parse_remote(s.wireless_remote);
  for (float v : {r.lx, r.rx, r.ry, r.l2, r.ly})
    if (!(std::abs(v) <= 1)) std::abort();
  return 0;
}
