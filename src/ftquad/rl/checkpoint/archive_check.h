#pragma once
// Checks of a LibTorch archive (a zip of stored entries, and of deflated ones for its code)
// that LibTorch's reader does not make, each a damaged file that crashed it in fuzzing
// (docs/reliability.md). Before LibTorch parses the file: every entry against the zip
// format's own CRC-32 (damaged TorchScript code can crash its parser). After: the tensors'
// storages against the tensor records' sizes (LibTorch sizes a storage from the pickle, not
// from its record, so a record cut short or emptied, its CRC made to fit, loads as a tensor
// whose first read leaves its memory). A file crafted to pass both still reaches LibTorch,
// so these guard against damage, not against an attacker.
#include <torch/torch.h>

#include <cstdint>
#include <string>
#include <vector>

namespace ftquad::rl {

// InputError naming `path` and the first entry whose bytes do not match, or the part of the
// zip structure that is broken, zip64's end record (which LibTorch writes) included.
// Returns the sizes of the tensor records (the entries under data/), for check_tensors.
std::vector<uint64_t> check_archive(const std::string& path);

// InputError naming `path` unless the storages of the tensors in `loaded` (a module, list,
// dict or tuple, walked whole) have the sizes of its tensor records, one each, and every
// tensor lies inside its storage. The second form walks every key of an archive.
void check_tensors(const c10::IValue& loaded, std::vector<uint64_t> record_bytes, const std::string& path);
void check_tensors(torch::serialize::InputArchive& archive, std::vector<uint64_t> record_bytes,
                   const std::string& path);

}  // namespace ftquad::rl
