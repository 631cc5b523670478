#include "ftquad/deploy/wire/unitree_a1.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace ftquad::deploy::a1 {
namespace {

// A fixed-point field: the value and its scale on the wire.
template <typename F>
struct Fixed {
  F& value;
  float scale;
};

// Walks bytes forward, writing (Writer) or reading (Reader) one field after another.
class Writer {
 public:
  explicit Writer(uint8_t* data) : p_(data) {}
  template <typename T>
  void operator()(const T& v) {
    std::memcpy(p_, &v, sizeof(T));  // the A1 and ftquad's targets are little-endian
    p_ += sizeof(T);
  }
  template <typename T, size_t N>
  void operator()(const std::array<T, N>& a) {
    for (const T& v : a) (*this)(v);
  }
  void operator()(const Fixed<const float>& f) { (*this)(to_fixed(f.value, f.scale)); }
  size_t written(const uint8_t* start) const { return static_cast<size_t>(p_ - start); }

 private:
  uint8_t* p_;
};

class Reader {
 public:
  explicit Reader(const uint8_t* data) : p_(data) {}
  template <typename T>
  void operator()(T& v) {
    std::memcpy(&v, p_, sizeof(T));
    p_ += sizeof(T);
  }
  template <typename T, size_t N>
  void operator()(std::array<T, N>& a) {
    for (T& v : a) (*this)(v);
  }
  void operator()(const Fixed<float>& f) {
    int16_t raw;
    (*this)(raw);
    f.value = static_cast<float>(raw) / f.scale;
  }

 private:
  const uint8_t* p_;
};

// Each struct's wire layout, once, for both directions (H: [const] Header, and so on).
template <typename H, typename F>
void header_fields(H& h, F& f) {
  f(h.level_flag), f(h.comm_version), f(h.robot_id), f(h.sn), f(h.bandwidth);
}
template <typename C, typename F>  // [const] LowCmd
void command_fields(C& c, F& f) {
  header_fields(c.header, f);
  for (auto& m : c.motor) {
    using V = std::remove_reference_t<decltype((m.tau))>;
    f(m.mode), f(m.q), f(m.dq), f(Fixed<V>{m.tau, 256}), f(Fixed<V>{m.kp, 32}), f(Fixed<V>{m.kd, 16}), f(m.reserve);
  }
  f(c.led), f(c.wireless_remote), f(c.reserve);
}
template <typename S, typename F>  // [const] LowState
void state_fields(S& s, F& f) {
  header_fields(s.header, f);
  f(s.imu.quaternion), f(s.imu.gyroscope), f(s.imu.accelerometer), f(s.imu.rpy), f(s.imu.temperature);
  for (auto& m : s.motor) {
    using V = std::remove_reference_t<decltype((m.tau_est))>;
    f(m.mode), f(m.q), f(m.dq), f(m.ddq), f(Fixed<V>{m.tau_est, 256}), f(m.q_raw), f(m.dq_raw), f(m.ddq_raw),
        f(m.temperature), f(m.reserve);
  }
  f(s.foot_force), f(s.foot_force_est), f(s.tick), f(s.wireless_remote), f(s.reserve);
}

template <size_t N, typename T, typename Walk>
std::array<uint8_t, N> encode_with(const T& value, Walk walk) {
  std::array<uint8_t, N> bytes{};
  Writer w(bytes.data());
  walk(value, w);
  const uint32_t sum = crc(bytes.data(), N);
  std::memcpy(bytes.data() + N - 4, &sum, 4);
  return bytes;
}

WireError check(const uint8_t* data, size_t size, size_t expected) {
  if (size != expected) return WireError::kSize;
  uint32_t stored;
  std::memcpy(&stored, data + size - 4, 4);
  if (stored != crc(data, size)) return WireError::kCrc;
  if (data[0] != kLowLevel) return WireError::kLevel;
  return WireError::kNone;
}

template <typename A>
bool finite(const A& values) {
  for (float v : values)
    if (!std::isfinite(v)) return false;
  return true;
}

float stick(float v) { return std::isfinite(v) ? std::clamp(v, -1.0f, 1.0f) : 0.0f; }

}  // namespace

int16_t to_fixed(float value, float scale) {
  const float scaled = std::trunc(value * scale);
  if (!std::isfinite(scaled))
    return std::isnan(scaled) ? 0
           : scaled > 0       ? std::numeric_limits<int16_t>::max()
                              : std::numeric_limits<int16_t>::min();
  if (scaled >= std::numeric_limits<int16_t>::max()) return std::numeric_limits<int16_t>::max();
  if (scaled <= std::numeric_limits<int16_t>::min()) return std::numeric_limits<int16_t>::min();
  return static_cast<int16_t>(scaled);
}

std::array<uint8_t, kCommandSize> encode(const LowCmd& c) {
  return encode_with<kCommandSize>(c, [](const LowCmd& v, Writer& w) { command_fields(v, w); });
}

std::array<uint8_t, kStateSize> encode(const LowState& s) {
  return encode_with<kStateSize>(s, [](const LowState& v, Writer& w) { state_fields(v, w); });
}

const char* wire_error_name(WireError e) {
  switch (e) {
    case WireError::kNone:
      return "none";
    case WireError::kSize:
      return "size";
    case WireError::kCrc:
      return "crc";
    case WireError::kLevel:
      return "level_flag";
    case WireError::kNotFinite:
      return "not_finite";
  }
  return "?";
}

WireError decode(const uint8_t* data, size_t size, LowCmd& out) {
  if (const WireError e = check(data, size, kCommandSize); e != WireError::kNone) return e;
  Reader r(data);
  command_fields(out, r);
  return WireError::kNone;
}

WireError decode(const uint8_t* data, size_t size, LowState& out) {
  if (const WireError e = check(data, size, kStateSize); e != WireError::kNone) return e;
  LowState s;
  Reader r(data);
  state_fields(s, r);
  if (!finite(s.imu.quaternion) || !finite(s.imu.gyroscope) || !finite(s.imu.accelerometer))
    return WireError::kNotFinite;
  for (int m = 0; m < 12; ++m)
    if (!std::isfinite(s.motor[m].q) || !std::isfinite(s.motor[m].dq)) return WireError::kNotFinite;
  out = s;
  return WireError::kNone;
}

uint32_t crc(const uint8_t* packet, size_t size) {
  uint32_t sum = 0xffffffffu;
  for (size_t w = 0; w + 1 < size / 4; ++w) {
    uint32_t word;
    std::memcpy(&word, packet + 4 * w, 4);
    for (int bit = 31; bit >= 0; --bit) {
      const bool top = sum & 0x80000000u;
      sum <<= 1;
      if (top != static_cast<bool>((word >> bit) & 1u)) sum ^= 0x04c11db7u;
    }
  }
  return sum;
}

Remote parse_remote(const std::array<uint8_t, 40>& bytes) {
  Remote r;
  std::memcpy(&r.buttons, bytes.data() + 2, 2);
  float* sticks[] = {&r.lx, &r.rx, &r.ry, &r.l2, &r.ly};
  for (int k = 0; k < 5; ++k) {
    std::memcpy(sticks[k], bytes.data() + 4 + 4 * k, 4);
    *sticks[k] = stick(*sticks[k]);
  }
  return r;
}

std::array<uint8_t, 40> remote_bytes(const Remote& r) {
  std::array<uint8_t, 40> bytes{};
  std::memcpy(bytes.data() + 2, &r.buttons, 2);
  const float sticks[] = {r.lx, r.rx, r.ry, r.l2, r.ly};
  std::memcpy(bytes.data() + 4, sticks, sizeof(sticks));
  return bytes;
}

}  // namespace ftquad::deploy::a1
