#include "ftquad/rl/runner/metrics.h"

#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <vector>

#include "ftquad/common/error.h"
#include "ftquad/common/io.h"

namespace ftquad::rl {

namespace fs = std::filesystem;

uint32_t crc32c(const char* data, size_t n) {
  static const std::vector<uint32_t> table = [] {
    std::vector<uint32_t> t(256);
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = c & 1 ? (c >> 1) ^ 0x82F63B78u : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) crc = table[(crc ^ static_cast<uint8_t>(data[i])) & 0xFF] ^ (crc >> 8);
  return crc ^ 0xFFFFFFFFu;
}

namespace {

uint32_t masked_crc(const char* data, size_t n) {
  const uint32_t c = crc32c(data, n);
  return ((c >> 15) | (c << 17)) + 0xA282EAD8u;
}

void varint(std::string& out, uint64_t v) {
  while (v >= 0x80) {
    out += static_cast<char>((v & 0x7F) | 0x80);
    v >>= 7;
  }
  out += static_cast<char>(v);
}

template <typename T>
void raw(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));  // little-endian, as protobuf's fixed fields are
  out.append(b, sizeof(T));
}

void bytes_field(std::string& out, int field, const std::string& value) {
  varint(out, static_cast<uint64_t>(field) << 3 | 2);
  varint(out, value.size());
  out += value;
}

// Event { double wall_time = 1; int64 step = 2; oneof { string file_version = 3; Summary summary = 5; } }
std::string event(double wall_time, int64_t step) {
  std::string e;
  varint(e, 1 << 3 | 1);
  raw(e, wall_time);
  varint(e, 2 << 3 | 0);
  varint(e, static_cast<uint64_t>(step));
  return e;
}

double now_s() { return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count(); }

}  // namespace

TensorBoardWriter::TensorBoardWriter(const std::string& dir) {
  char host[256] = "localhost";
  gethostname(host, sizeof(host) - 1);
  std::ostringstream name;
  name << "events.out.tfevents." << static_cast<int64_t>(now_s()) << "." << host << "." << getpid();
  path_ = (fs::path(dir) / name.str()).string();
  out_.open(path_, std::ios::binary | std::ios::app);
  if (!out_) throw InputError("cannot write '" + path_ + "'");
  std::string e = event(now_s(), 0);
  bytes_field(e, 3, "brain.Event:2");
  record(e);
}

void TensorBoardWriter::scalar(const std::string& tag, double value, int64_t step, double wall_time) {
  std::string v;  // Summary.Value { string tag = 1; float simple_value = 2; }
  bytes_field(v, 1, tag);
  varint(v, 2 << 3 | 5);
  raw(v, static_cast<float>(value));
  std::string summary;  // Summary { repeated Value value = 1; }
  bytes_field(summary, 1, v);
  std::string e = event(wall_time, step);
  bytes_field(e, 5, summary);
  record(e);
}

void TensorBoardWriter::record(const std::string& payload) {
  std::string header;
  raw(header, static_cast<uint64_t>(payload.size()));
  out_.write(header.data(), 8);
  const uint32_t header_crc = masked_crc(header.data(), 8);
  out_.write(reinterpret_cast<const char*>(&header_crc), 4);
  out_.write(payload.data(), static_cast<std::streamsize>(payload.size()));
  const uint32_t payload_crc = masked_crc(payload.data(), payload.size());
  out_.write(reinterpret_cast<const char*>(&payload_crc), 4);
}

MetricsLog::MetricsLog(const std::string& run_dir, int64_t keep_through) : tb_(run_dir) {
  const auto path = (fs::path(run_dir) / "metrics.jsonl").string();
  if (keep_through >= 0 && fs::exists(path)) {
    std::ifstream in(path);
    std::string line, kept;
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      const auto j = nlohmann::json::parse(line, nullptr, false);
      if (!j.is_discarded() && j.value("iteration", int64_t{-1}) <= keep_through) kept += line + "\n";
    }
    write_file_atomic(path, kept);
  }
  jsonl_.open(path, keep_through >= 0 ? std::ios::app : std::ios::trunc);
  if (!jsonl_) throw InputError("cannot write '" + path + "'");
}

void MetricsLog::write(const nlohmann::json& line) {
  jsonl_ << line.dump() << "\n";
  jsonl_.flush();
  const int64_t step = line.value("frames", int64_t{0});
  const double wall = now_s();
  for (const auto& [key, value] : line.items()) {
    if (value.is_number()) tb_.scalar(key, value.get<double>(), step, wall);
    else if (value.is_object())
      for (const auto& [sub, v] : value.items())
        if (v.is_number()) tb_.scalar(key + "/" + sub, v.get<double>(), step, wall);
  }
  tb_.flush();
}

}  // namespace ftquad::rl
