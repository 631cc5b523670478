#pragma once
// An optional shared key for the robot protocol: each packet then ends in a 32-byte
// HMAC-SHA-256 tag (libsodium) over every byte before it, so that a host on the robot's
// network without the key can neither command the robot nor feed the controller a state.
// It does not hide the packets (no encryption), and a replay is caught by the sequence and
// tick checks only within one run of the robot.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace ftquad::deploy {

class PacketAuth {
 public:
  static constexpr size_t kTagSize = 32;
  static constexpr size_t kMinKeySize = 16;

  PacketAuth() = default;  // no key: packets carry no tag
  // The key file's bytes; InputError when it is missing or shorter than kMinKeySize.
  static PacketAuth from_file(const std::string& path);
  explicit PacketAuth(std::vector<uint8_t> key);

  bool keyed() const { return !key_.empty(); }
  size_t tag_size() const { return keyed() ? kTagSize : 0; }
  void append_tag(std::vector<uint8_t>& packet) const;  // nothing without a key
  // Whether the last tag_size() bytes of `data` are the tag of the bytes before them.
  bool verify(const uint8_t* data, size_t size) const;

 private:
  void tag(const uint8_t* data, size_t size, uint8_t* out) const;
  std::vector<uint8_t> key_;
};

}  // namespace ftquad::deploy
