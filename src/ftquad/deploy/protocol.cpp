#include "ftquad/deploy/protocol.h"

#include <zlib.h>

#include <cmath>
#include <cstring>
#include <type_traits>

namespace ftquad::deploy {
namespace {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the wire format is little-endian, as is this host's memory");

class Writer {
 public:
  explicit Writer(size_t size) { bytes_.reserve(size); }
  template <typename T>
  void put(const T& v) {
    const auto* p = reinterpret_cast<const uint8_t*>(&v);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  template <typename T, size_t N>
  void put(const std::array<T, N>& v) {
    for (const T& x : v) put(x);
  }
  std::vector<uint8_t> finish(const PacketAuth& auth) {
    put(crc32(bytes_.data(), bytes_.size()));
    auth.append_tag(bytes_);
    return std::move(bytes_);
  }

 private:
  std::vector<uint8_t> bytes_;
};

class Reader {
 public:
  explicit Reader(const uint8_t* data) : p_(data) {}
  template <typename T>
  void get(T& v) {
    std::memcpy(&v, p_, sizeof(T));
    p_ += sizeof(T);
  }
  template <typename T, size_t N>
  void get(std::array<T, N>& v) {
    for (T& x : v) get(x);
  }

 private:
  const uint8_t* p_;
};

void put_header(Writer& w, uint32_t magic, uint32_t seq) {
  w.put(magic);
  w.put(kProtocolVersion);
  w.put(seq);
}

// Size, tag, magic, version and checksum (`expected`: the size without a tag); on success
// the reader stands after the header.
PacketError check_frame(const uint8_t* data, size_t size, size_t expected, uint32_t magic, const PacketAuth& auth, Reader& r,
                        uint32_t& seq) {
  if (size != expected + auth.tag_size()) return PacketError::kSize;
  if (!auth.verify(data, size)) return PacketError::kMac;
  uint32_t m = 0, crc = 0;
  uint16_t version = 0;
  r.get(m);
  if (m != magic) return PacketError::kMagic;
  r.get(version);
  if (version != kProtocolVersion) return PacketError::kVersion;
  std::memcpy(&crc, data + expected - kChecksumSize, kChecksumSize);
  if (crc != crc32(data, expected - kChecksumSize)) return PacketError::kChecksum;
  r.get(seq);
  return PacketError::kNone;
}

// Each packet's body in wire order: encode, decode and the finiteness check walk this one
// list (the robot interface pairs the same fields with its own structs).
template <typename Packet, typename F>  // Packet: [const] StatePacket
void state_body(Packet& p, F&& f) {
  f(p.tick), f(p.mode), f(p.q), f(p.qdot), f(p.quat), f(p.gyro), f(p.accel), f(p.foot_force), f(p.contacts),
      f(p.position), f(p.velocity), f(p.command_seq), f(p.rejected_commands);
}
template <typename Packet, typename F>  // Packet: [const] CommandPacket
void command_body(Packet& p, F&& f) {
  f(p.mode), f(p.q), f(p.qdot), f(p.kp), f(p.kd), f(p.tau);
}

template <typename T>  // a number or an array of numbers
bool finite(const T& v) {
  if constexpr (std::is_floating_point_v<T>) {
    return std::isfinite(v);
  } else if constexpr (std::is_integral_v<T>) {
    return true;
  } else {
    for (const auto& x : v)
      if (!finite(x)) return false;
    return true;
  }
}

}  // namespace

const char* packet_error_name(PacketError e) {
  switch (e) {
    case PacketError::kNone: return "none";
    case PacketError::kSize: return "wrong size";
    case PacketError::kMac: return "bad MAC";
    case PacketError::kMagic: return "wrong magic";
    case PacketError::kVersion: return "wrong version";
    case PacketError::kChecksum: return "bad checksum";
    case PacketError::kNotFinite: return "non-finite value";
    case PacketError::kMode: return "unknown mode";
  }
  return "?";
}

uint32_t crc32(const uint8_t* data, size_t size) { return static_cast<uint32_t>(crc32_z(0, data, size)); }

std::vector<uint8_t> encode(const StatePacket& p, const PacketAuth& auth) {
  Writer w(kStateSize);
  put_header(w, kStateMagic, p.seq);
  state_body(p, [&](const auto& field) { w.put(field); });
  return w.finish(auth);
}

std::vector<uint8_t> encode(const CommandPacket& p, const PacketAuth& auth) {
  Writer w(kCommandSize);
  put_header(w, kCommandMagic, p.seq);
  command_body(p, [&](const auto& field) { w.put(field); });
  return w.finish(auth);
}

PacketError decode(const uint8_t* data, size_t size, StatePacket& out, const PacketAuth& auth) {
  Reader r(data);
  StatePacket p;
  if (const PacketError e = check_frame(data, size, kStateSize, kStateMagic, auth, r, p.seq); e != PacketError::kNone) return e;
  bool all_finite = true;
  state_body(p, [&](auto& field) { r.get(field), all_finite = all_finite && finite(field); });
  if (p.mode > static_cast<uint8_t>(RobotMode::kDamping)) return PacketError::kMode;
  if (!all_finite) return PacketError::kNotFinite;
  out = p;
  return PacketError::kNone;
}

PacketError decode(const uint8_t* data, size_t size, CommandPacket& out, const PacketAuth& auth) {
  Reader r(data);
  CommandPacket p;
  if (const PacketError e = check_frame(data, size, kCommandSize, kCommandMagic, auth, r, p.seq); e != PacketError::kNone) return e;
  bool all_finite = true;
  command_body(p, [&](auto& field) { r.get(field), all_finite = all_finite && finite(field); });
  if (p.mode != static_cast<uint8_t>(RobotMode::kPd) && p.mode != static_cast<uint8_t>(RobotMode::kDamping))
    return PacketError::kMode;
  if (!all_finite) return PacketError::kNotFinite;
  out = p;
  return PacketError::kNone;
}

}  // namespace ftquad::deploy
