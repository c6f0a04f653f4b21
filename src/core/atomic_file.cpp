#include "sddt/atomic_file.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "sddt/error.hpp"

namespace sddt {

void WriteFileAtomically(const std::string& path, const std::string& contents) {
  if (path.empty()) throw InputError("output file: empty path");
  // Same directory as the target so rename stays on one file system (atomic on POSIX); mkstemp
  // creates the temporary exclusively under an unpredictable name.
  std::string temporary = path + ".tmpXXXXXX";
  const int fd = ::mkstemp(temporary.data());
  if (fd < 0) {
    throw InputError(path + ": cannot create a temporary file beside it: " + std::strerror(errno));
  }
  ::fchmod(fd, 0644);  // mkstemp creates 0600; outputs are ordinary files
  const char* data = contents.data();
  std::size_t left = contents.size();
  bool ok = true;
  while (ok && left > 0) {
    const ssize_t written = ::write(fd, data, left);
    if (written < 0 && errno == EINTR) continue;
    ok = written > 0;
    if (ok) {
      data += written;
      left -= static_cast<std::size_t>(written);
    }
  }
  const std::string write_error = ok ? "" : std::strerror(errno);
  ok = (::close(fd) == 0) && ok;
  if (!ok) {
    ::unlink(temporary.c_str());
    throw InputError(path + ": write failed" + (write_error.empty() ? "" : ": " + write_error));
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    ::unlink(temporary.c_str());
    throw InputError(path + ": cannot rename '" + temporary + "' into place: " + reason);
  }
}

}  // namespace sddt
