#include "ftquad/deploy/wire/ftquad_protocol.h"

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
PacketError check_frame(const uint8_t* data, size_t size, size_t expected, uint32_t magic, const PacketAuth& auth,
                        Reader& r, uint32_t& seq) {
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

// Each packet type's frame and body: its size, its magic, its fields in wire order (one
// list, walked by encode, decode and the finiteness check; the robot interface pairs the
// same fields with its own structs) and the modes it may carry.
template <typename Packet>
struct Wire;
template <>
struct Wire<StatePacket> {
  static constexpr size_t kSize = kStateSize;
  static constexpr uint32_t kMagic = kStateMagic;
  template <typename P, typename F>  // P: [const] StatePacket
  static void body(P& p, F&& f) {
    f(p.tick), f(p.mode), f(p.q), f(p.qdot), f(p.quat), f(p.gyro), f(p.accel), f(p.foot_force), f(p.contacts),
        f(p.position), f(p.velocity), f(p.command_seq), f(p.rejected_commands);
  }
  static bool mode_known(uint8_t m) { return m <= static_cast<uint8_t>(RobotMode::kDamping); }
};
template <>
struct Wire<CommandPacket> {
  static constexpr size_t kSize = kCommandSize;
  static constexpr uint32_t kMagic = kCommandMagic;
  template <typename P, typename F>  // P: [const] CommandPacket
  static void body(P& p, F&& f) {
    f(p.mode), f(p.q), f(p.qdot), f(p.kp), f(p.kd), f(p.tau);
  }
  static bool mode_known(uint8_t m) {  // a controller asks for PD or damping, nothing else
    return m == static_cast<uint8_t>(RobotMode::kPd) || m == static_cast<uint8_t>(RobotMode::kDamping);
  }
};

template <>
struct Wire<VelocityPacket> {
  static constexpr size_t kSize = kVelocitySize;
  static constexpr uint32_t kMagic = kVelocityMagic;
  template <typename P, typename F>  // P: [const] VelocityPacket
  static void body(P& p, F&& f) {
    f(p.mode), f(p.vx), f(p.vy), f(p.yaw_rate);
  }
  static bool mode_known(uint8_t m) { return m <= static_cast<uint8_t>(VelocityMode::kWalk); }
};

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
    case PacketError::kNone:
      return "none";
    case PacketError::kSize:
      return "wrong size";
    case PacketError::kMac:
      return "bad MAC";
    case PacketError::kMagic:
      return "wrong magic";
    case PacketError::kVersion:
      return "wrong version";
    case PacketError::kChecksum:
      return "bad checksum";
    case PacketError::kNotFinite:
      return "non-finite value";
    case PacketError::kMode:
      return "unknown mode";
  }
  return "?";
}

uint32_t crc32(const uint8_t* data, size_t size) { return static_cast<uint32_t>(crc32_z(0, data, size)); }

namespace {

template <typename Packet>
std::vector<uint8_t> encode_packet(const Packet& p, const PacketAuth& auth) {
  Writer w(Wire<Packet>::kSize);
  put_header(w, Wire<Packet>::kMagic, p.seq);
  Wire<Packet>::body(p, [&](const auto& field) { w.put(field); });
  return w.finish(auth);
}

template <typename Packet>
PacketError decode_packet(const uint8_t* data, size_t size, Packet& out, const PacketAuth& auth) {
  Reader r(data);
  Packet p;
  if (const PacketError e = check_frame(data, size, Wire<Packet>::kSize, Wire<Packet>::kMagic, auth, r, p.seq);
      e != PacketError::kNone)
    return e;
  bool all_finite = true;
  Wire<Packet>::body(p, [&](auto& field) { r.get(field), all_finite = all_finite && finite(field); });
  if (!Wire<Packet>::mode_known(p.mode)) return PacketError::kMode;
  if (!all_finite) return PacketError::kNotFinite;
  out = p;
  return PacketError::kNone;
}

}  // namespace

std::vector<uint8_t> encode(const StatePacket& p, const PacketAuth& auth) { return encode_packet(p, auth); }
std::vector<uint8_t> encode(const CommandPacket& p, const PacketAuth& auth) { return encode_packet(p, auth); }
std::vector<uint8_t> encode(const VelocityPacket& p, const PacketAuth& auth) { return encode_packet(p, auth); }
PacketError decode(const uint8_t* data, size_t size, StatePacket& out, const PacketAuth& auth) {
  return decode_packet(data, size, out, auth);
}
PacketError decode(const uint8_t* data, size_t size, CommandPacket& out, const PacketAuth& auth) {
  return decode_packet(data, size, out, auth);
}
PacketError decode(const uint8_t* data, size_t size, VelocityPacket& out, const PacketAuth& auth) {
  return decode_packet(data, size, out, auth);
}

}  // namespace ftquad::deploy
