#pragma once
#include <string>

namespace ftquad {

// Writes `content` to `path` through a temporary file and a rename, so a reader never sees
// a partial file and a failed run leaves nothing behind. Throws InputError when it cannot.
void write_file_atomic(const std::string& path, const std::string& content);

// The whole file; throws InputError naming it when it cannot be read.
std::string read_file(const std::string& path);

}  // namespace ftquad
