#pragma once
// Checks a LibTorch archive (a zip of stored entries, and of deflated ones for its code)
// against the zip format's own CRC-32s before LibTorch parses it: LibTorch's reader does
// not check them, and a damaged entry of TorchScript code can crash its parser
// (docs/reliability.md). A file crafted with valid CRCs still reaches that parser, so this
// guards against damage, not against an attacker.
#include <string>

namespace ftquad::rl {

// InputError naming `path` and the first entry whose bytes do not match, or the part of
// the zip structure that is broken. Archives in zip64 form (over 4 GB) are left unchecked.
void check_archive(const std::string& path);

}  // namespace ftquad::rl
