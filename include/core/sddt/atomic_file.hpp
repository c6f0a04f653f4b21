#pragma once
// Writes an output file through a temporary file in the same directory renamed into place, so a
// reader never sees a half-written file and a failed write leaves the old file untouched.
#include <string>

namespace sddt {

// Throws sddt::InputError naming the path when the file cannot be written or renamed.
void WriteFileAtomically(const std::string& path, const std::string& contents);

}  // namespace sddt
