#include "ftquad/rl/checkpoint/archive_check.h"

#include <zlib.h>

#include <cstdint>
#include <fstream>
#include <iterator>
#include <string_view>

#include "ftquad/common/error.h"

namespace ftquad::rl {

namespace {

constexpr uint32_t kEndSignature = 0x06054b50, kEntrySignature = 0x02014b50, kLocalSignature = 0x04034b50;

struct Bytes {
  const std::string& data;
  const std::string& path;
  uint32_t u32(size_t at) const { return u16(at) | static_cast<uint32_t>(u16(at + 2)) << 16; }
  uint16_t u16(size_t at) const {
    if (at + 2 > data.size()) fail("is not a whole zip archive (a record runs past its end)");
    return static_cast<uint16_t>(static_cast<uint8_t>(data[at]) | static_cast<uint8_t>(data[at + 1]) << 8);
  }
  [[noreturn]] void fail(const std::string& what) const { throw InputError("'" + path + "' " + what); }
};

// A deflated entry's bytes (raw deflate, as zip holds it), which must come to `unpacked` bytes.
std::string inflate_entry(std::string_view packed, uint32_t unpacked, const Bytes& b, const std::string& name) {
  if (unpacked / 1032 > packed.size())  // deflate packs at most about 1032:1
    b.fail("is damaged: the zip entry '" + name + "' claims more bytes than it can inflate to");
  std::string out(unpacked, '\0');
  z_stream z{};
  if (inflateInit2(&z, -MAX_WBITS) != Z_OK) b.fail("could not be checked (zlib failed to start)");
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(packed.data()));
  z.avail_in = static_cast<uInt>(packed.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int rc = inflate(&z, Z_FINISH);
  const bool whole = rc == Z_STREAM_END && z.total_out == unpacked;
  inflateEnd(&z);
  if (!whole)
    b.fail("is damaged: the zip entry '" + name + "' does not inflate to its " + std::to_string(unpacked) + " bytes");
  return out;
}

}  // namespace

void check_archive(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string data(std::istreambuf_iterator<char>(in), {});
  const Bytes b{data, path};
  // The end record is the last 22 bytes, or up to 64 KB earlier when it has a comment.
  size_t end = std::string::npos;
  if (data.size() >= 22) {
    for (size_t at = data.size() - 22; end == std::string::npos; --at) {
      if (b.u32(at) == kEndSignature) end = at;
      if (at == 0 || data.size() - at > 22 + 0xffff) break;
    }
  }
  if (end == std::string::npos) b.fail("is not a zip archive (no end record): truncated or not a LibTorch archive");
  const uint16_t entries = b.u16(end + 10);
  const uint32_t directory = b.u32(end + 16);
  if (entries == 0xffff || directory == 0xffffffff) return;  // zip64
  size_t at = directory;
  for (uint16_t k = 0; k < entries; ++k) {
    if (b.u32(at) != kEntrySignature) b.fail("has a damaged zip directory (entry " + std::to_string(k) + ")");
    const uint16_t method = b.u16(at + 10);
    const uint32_t crc = b.u32(at + 16), size = b.u32(at + 20), unpacked = b.u32(at + 24);
    const uint16_t name_length = b.u16(at + 28);
    const size_t local = b.u32(at + 42);
    if (at + 46 + name_length > data.size()) b.fail("has a damaged zip directory (entry " + std::to_string(k) + ")");
    const std::string name = data.substr(at + 46, name_length);
    if (b.u32(local) != kLocalSignature)
      b.fail("is damaged: the zip entry '" + name + "' is not where its directory says");
    const size_t start = local + 30 + b.u16(local + 26) + b.u16(local + 28);
    if (start + size > data.size()) b.fail("is truncated inside the zip entry '" + name + "'");
    const std::string_view packed(data.data() + start, size);
    if (method != 0 && method != 8)  // stored, or deflated as LibTorch writes its code
      b.fail("is damaged: the zip entry '" + name + "' has an unknown method " + std::to_string(method));
    const std::string inflated = method == 8 ? inflate_entry(packed, unpacked, b, name) : std::string();
    const std::string_view bytes = method == 8 ? std::string_view(inflated) : packed;
    const uLong actual = crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(bytes.data()), bytes.size());
    if (actual != crc) b.fail("is damaged: the zip entry '" + name + "' fails its CRC-32");
    at += 46 + name_length + b.u16(at + 30) + b.u16(at + 32);
  }
}

}  // namespace ftquad::rl
