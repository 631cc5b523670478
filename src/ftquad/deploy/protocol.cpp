#include "ftquad/deploy/protocol.h"

#include <cmath>
#include <cstring>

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

template <size_t N>
bool finite(const std::array<float, N>& v) {
  for (float x : v)
    if (!std::isfinite(x)) return false;
  return true;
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

uint32_t crc32(const uint8_t* data, size_t size) {
  static const auto table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < size; ++i) c = table[(c ^ data[i]) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::vector<uint8_t> encode(const StatePacket& p, const PacketAuth& auth) {
  Writer w(kStateSize);
  put_header(w, kStateMagic, p.seq);
  w.put(p.tick);
  w.put(p.mode);
  w.put(p.q);
  w.put(p.qdot);
  w.put(p.quat);
  w.put(p.gyro);
  w.put(p.accel);
  w.put(p.foot_force);
  w.put(p.contacts);
  w.put(p.position);
  w.put(p.velocity);
  w.put(p.command_seq);
  w.put(p.rejected_commands);
  return w.finish(auth);
}

std::vector<uint8_t> encode(const CommandPacket& p, const PacketAuth& auth) {
  Writer w(kCommandSize);
  put_header(w, kCommandMagic, p.seq);
  w.put(p.mode);
  w.put(p.q);
  w.put(p.qdot);
  w.put(p.kp);
  w.put(p.kd);
  w.put(p.tau);
  return w.finish(auth);
}

PacketError decode(const uint8_t* data, size_t size, StatePacket& out, const PacketAuth& auth) {
  Reader r(data);
  StatePacket p;
  if (const PacketError e = check_frame(data, size, kStateSize, kStateMagic, auth, r, p.seq); e != PacketError::kNone) return e;
  r.get(p.tick);
  r.get(p.mode);
  r.get(p.q);
  r.get(p.qdot);
  r.get(p.quat);
  r.get(p.gyro);
  r.get(p.accel);
  r.get(p.foot_force);
  r.get(p.contacts);
  r.get(p.position);
  r.get(p.velocity);
  r.get(p.command_seq);
  r.get(p.rejected_commands);
  if (p.mode > static_cast<uint8_t>(RobotMode::kDamping)) return PacketError::kMode;
  if (!finite(p.q) || !finite(p.qdot) || !finite(p.quat) || !finite(p.gyro) || !finite(p.accel) || !finite(p.foot_force) ||
      !finite(p.position) || !finite(p.velocity))
    return PacketError::kNotFinite;
  out = p;
  return PacketError::kNone;
}

PacketError decode(const uint8_t* data, size_t size, CommandPacket& out, const PacketAuth& auth) {
  Reader r(data);
  CommandPacket p;
  if (const PacketError e = check_frame(data, size, kCommandSize, kCommandMagic, auth, r, p.seq); e != PacketError::kNone) return e;
  r.get(p.mode);
  r.get(p.q);
  r.get(p.qdot);
  r.get(p.kp);
  r.get(p.kd);
  r.get(p.tau);
  if (p.mode != static_cast<uint8_t>(RobotMode::kPd) && p.mode != static_cast<uint8_t>(RobotMode::kDamping))
    return PacketError::kMode;
  if (!finite(p.q) || !finite(p.qdot) || !finite(p.kp) || !finite(p.kd) || !finite(p.tau)) return PacketError::kNotFinite;
  out = p;
  return PacketError::kNone;
}

}  // namespace ftquad::deploy
