// The robot protocol's decoders, both packet types, with and without a key. The first byte
// picks how the rest is used: as received, or with its magic, version, checksum and tag made
// valid, so that the body's checks are reached too. A packet that decodes encodes back to
// the same bytes.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "ftquad/deploy/wire/ftquad_protocol.h"

namespace {

using namespace ftquad::deploy;

template <class Packet>
void check(std::vector<uint8_t> bytes, bool fix_framing, const PacketAuth& auth, uint32_t magic) {
  if (fix_framing && bytes.size() >= kHeaderSize + kChecksumSize + auth.tag_size()) {
    std::memcpy(bytes.data(), &magic, 4);
    std::memcpy(bytes.data() + 4, &kProtocolVersion, 2);
    const size_t crc_at = bytes.size() - auth.tag_size() - kChecksumSize;
    const uint32_t crc = crc32(bytes.data(), crc_at);
    std::memcpy(bytes.data() + crc_at, &crc, 4);
    bytes.resize(bytes.size() - auth.tag_size());
    auth.append_tag(bytes);
  }
  Packet p;
  if (decode(bytes.data(), bytes.size(), p, auth) == PacketError::kNone && encode(p, auth) != bytes) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const PacketAuth keyed(std::vector<uint8_t>(32, 7));
  const bool fix = data[0] & 1;
  const PacketAuth& auth = (data[0] & 2) ? keyed : PacketAuth();
  const std::vector<uint8_t> bytes(data + 1, data + size);
  check<StatePacket>(bytes, fix, auth, kStateMagic);
  check<CommandPacket>(bytes, fix, auth, kCommandMagic);
  return 0;
}
