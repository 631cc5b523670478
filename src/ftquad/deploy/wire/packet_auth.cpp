#include "ftquad/deploy/wire/packet_auth.h"

#include <sodium.h>

#include "ftquad/common/error.h"
#include "ftquad/common/io.h"

namespace ftquad::deploy {

PacketAuth PacketAuth::from_file(const std::string& path) {
  const std::string bytes = read_file(path);
  if (bytes.size() < kMinKeySize)
    throw InputError("--key-file '" + path + "' holds " + std::to_string(bytes.size()) +
                     " bytes; a key needs at least " + std::to_string(kMinKeySize) +
                     " (e.g. head -c 32 /dev/urandom > robot.key)");
  return PacketAuth(std::vector<uint8_t>(bytes.begin(), bytes.end()));
}

PacketAuth::PacketAuth(std::vector<uint8_t> key) : key_(std::move(key)) {
  if (sodium_init() < 0) throw std::runtime_error("libsodium failed to initialise");
}

void PacketAuth::tag(const uint8_t* data, size_t size, uint8_t* out) const {
  crypto_auth_hmacsha256_state state;
  crypto_auth_hmacsha256_init(&state, key_.data(), key_.size());
  crypto_auth_hmacsha256_update(&state, data, size);
  crypto_auth_hmacsha256_final(&state, out);
}

void PacketAuth::append_tag(std::vector<uint8_t>& packet) const {
  if (!keyed()) return;
  uint8_t t[kTagSize];
  tag(packet.data(), packet.size(), t);
  packet.insert(packet.end(), t, t + kTagSize);
}

bool PacketAuth::verify(const uint8_t* data, size_t size) const {
  if (!keyed()) return true;
  if (size < kTagSize) return false;
  uint8_t t[kTagSize];
  tag(data, size - kTagSize, t);
  return crypto_verify_32(t, data + size - kTagSize) == 0;  // constant time
}

}  // namespace ftquad::deploy
