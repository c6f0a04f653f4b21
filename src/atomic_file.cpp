#include "atomic_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "sddt/error.hpp"

namespace sddt {

void WriteFileAtomically(const std::string& path, const std::string& contents) {
  if (path.empty()) throw InputError("output file: empty path");
  // Same directory as the target so std::rename stays on one file system (atomic on POSIX).
  const std::string temporary = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw InputError(path + ": cannot open '" + temporary +
                       "' for writing: " + std::strerror(errno));
    }
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) {
      std::remove(temporary.c_str());
      throw InputError(path + ": write failed");
    }
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(temporary.c_str());
    throw InputError(path + ": cannot rename '" + temporary + "' into place: " + reason);
  }
}

}  // namespace sddt
