#pragma once
#include <string>

namespace ftquad {

// Writes `content` to `path` through a temporary file and a rename, so a reader never sees
// a partial file and a failed run leaves nothing behind. Throws InputError when it cannot.
void write_file_atomic(const std::string& path, const std::string& content);

}  // namespace ftquad
