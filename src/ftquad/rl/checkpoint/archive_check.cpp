#include "ftquad/rl/checkpoint/archive_check.h"

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <set>
#include <string_view>

#include "ftquad/common/error.h"

namespace ftquad::rl {

namespace {

constexpr uint32_t kEndSignature = 0x06054b50, kEntrySignature = 0x02014b50, kLocalSignature = 0x04034b50,
                   kZip64EndSignature = 0x06064b50, kZip64LocatorSignature = 0x07064b50;

struct Bytes {
  const std::string& data;
  const std::string& path;
  uint64_t u64(size_t at) const { return u32(at) | static_cast<uint64_t>(u32(at + 4)) << 32; }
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

// Whether every element that `t`'s sizes and strides address lies inside its storage; sizes
// and strides come from the file's pickle, so their products are checked for overflow.
bool inside_storage(const torch::Tensor& t) {
  if (t.numel() == 0) return true;
  if (!t.has_storage()) return false;
  int64_t first = t.storage_offset(), last = first;
  for (int64_t d = 0; d < t.dim(); ++d) {
    int64_t span = 0;
    if (__builtin_mul_overflow(t.size(d) - 1, t.stride(d), &span)) return false;
    if (__builtin_add_overflow(span < 0 ? first : last, span, span < 0 ? &first : &last)) return false;
  }
  int64_t end_bytes = 0;
  if (__builtin_mul_overflow(last + 1, static_cast<int64_t>(t.element_size()), &end_bytes)) return false;
  return first >= 0 && static_cast<uint64_t>(end_bytes) <= t.storage().nbytes();
}

}  // namespace

void check_tensors(const c10::IValue& loaded, std::vector<uint64_t> record_bytes, const std::string& path) {
  std::vector<uint64_t> storage_bytes;
  std::set<const c10::StorageImpl*> seen;  // a storage that tensors share has one record
  loaded.visit([&](const c10::IValue& v) {
    if (!v.isTensor()) return false;  // walk into its parts
    const torch::Tensor& t = v.toTensor();
    if (!inside_storage(t))
      throw InputError("'" + path + "' is damaged: a tensor of shape " + c10::str(t.sizes()) +
                       " reaches past its storage");
    if (t.has_storage() && seen.insert(t.storage().unsafeGetStorageImpl()).second)
      storage_bytes.push_back(t.storage().nbytes());
    return false;
  });
  std::sort(storage_bytes.begin(), storage_bytes.end());
  std::sort(record_bytes.begin(), record_bytes.end());
  if (storage_bytes != record_bytes)
    throw InputError("'" + path + "' is damaged: its " + std::to_string(storage_bytes.size()) +
                     " tensor storages do not have the sizes of its " + std::to_string(record_bytes.size()) +
                     " tensor records (a record cut short, emptied or lost)");
}

void check_tensors(torch::serialize::InputArchive& archive, std::vector<uint64_t> record_bytes,
                   const std::string& path) {
  std::vector<c10::IValue> parts;
  for (const std::string& key : archive.keys()) archive.try_read(key, parts.emplace_back());
  check_tensors(c10::ivalue::Tuple::create(std::move(parts)), std::move(record_bytes), path);
}

std::vector<uint64_t> check_archive(const std::string& path) {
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
  // LibTorch writes zip64's end record and its locator before the classic one, and its
  // reader (miniz) then takes the entries and the directory from zip64's record alone: the
  // classic record must agree with it, or say "see zip64" (0xffff, 0xffffffff).
  uint64_t entries = b.u16(end + 10), directory = b.u32(end + 16);
  if (end >= 20 && b.u32(end - 20) == kZip64LocatorSignature) {
    const uint64_t zip64 = b.u64(end - 12);
    if (zip64 > data.size() || b.u32(zip64) != kZip64EndSignature)
      b.fail("has a damaged zip64 end record (not where its locator says)");
    const uint64_t entries64 = b.u64(zip64 + 32), directory64 = b.u64(zip64 + 48);
    if ((entries != 0xffff && entries != entries64) || (directory != 0xffffffff && directory != directory64))
      b.fail("has a damaged zip end record (its zip64 record disagrees)");
    entries = entries64;
    directory = directory64;
  } else if (entries == 0xffff || directory == 0xffffffff) {
    b.fail("has a damaged zip end record (it points to a zip64 record that is not there)");
  }
  if (directory > data.size()) b.fail("has a damaged zip end record (its directory lies past the file's end)");
  std::vector<uint64_t> tensor_records;
  size_t at = directory;
  for (uint64_t k = 0; k < entries; ++k) {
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
    if (method == 0 && size != unpacked) b.fail("is damaged: the stored zip entry '" + name + "' has two sizes");
    const std::string inflated = method == 8 ? inflate_entry(packed, unpacked, b, name) : std::string();
    const std::string_view bytes = method == 8 ? std::string_view(inflated) : packed;
    const uLong actual = crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(bytes.data()), bytes.size());
    if (actual != crc) b.fail("is damaged: the zip entry '" + name + "' fails its CRC-32");
    if (name.compare(name.find('/') + 1, 5, "data/") == 0) tensor_records.push_back(unpacked);
    at += 46 + name_length + b.u16(at + 30) + b.u16(at + 32);
  }
  return tensor_records;
}

}  // namespace ftquad::rl
