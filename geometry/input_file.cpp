// The bounded reader of every input file: see include/sddt/input_file.hpp.
#include "sddt/input_file.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>

#include "sddt/error.hpp"

namespace sddt {
namespace {

const char* Noun(InputFileKind kind) {
  switch (kind) {
    case InputFileKind::kSketch:
      return "sketch file";
    case InputFileKind::kScene:
      return "scene file";
    case InputFileKind::kCamera:
      return "camera file";
    case InputFileKind::kImage:
      return "image file";
    case InputFileKind::kTable:
      return "table file";
  }
  return "file";
}

std::string Mib(std::uint64_t bytes) { return std::to_string(bytes >> 20) + " MiB"; }

// What a non-regular path is, for the message.
const char* NodeType(mode_t mode) {
  if (S_ISFIFO(mode)) return "a FIFO (pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

}  // namespace

std::uint64_t MaxInputFileBytes(InputFileKind kind) {
  return kind == InputFileKind::kCamera ? std::uint64_t{16} << 20 : std::uint64_t{256} << 20;
}

std::string ReadInputFile(const std::string& path, InputFileKind kind) {
  const std::uint64_t limit = MaxInputFileBytes(kind);
  const std::string noun = Noun(kind);
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) {
    if (errno == ENOENT || errno == ENOTDIR) {
      throw InputError(path + ": cannot open: no such " + noun);
    }
    throw InputError(path + ": cannot open the " + noun + ": " + std::strerror(errno));
  }
  const std::string a_noun = (kind == InputFileKind::kImage ? "an " : "a ") + noun;
  if (S_ISDIR(info.st_mode)) throw InputError(path + ": is a directory, not " + a_noun);
  const bool regular = S_ISREG(info.st_mode);
  if (S_ISSOCK(info.st_mode)) {
    throw InputError(path + ": is " + NodeType(info.st_mode) + ", not " + a_noun);
  }
  if (regular && static_cast<std::uint64_t>(info.st_size) > limit) {
    throw InputError(path + ": the file has " + Mib(static_cast<std::uint64_t>(info.st_size)) +
                     ", more than the " + Mib(limit) + " " + a_noun + " may have");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the " + noun + ": " + std::strerror(errno));
  // Read in chunks up to one byte past the limit: a pipe or device has no size to check first,
  // and a regular file may grow while it is read.
  std::string bytes;
  if (regular) bytes.reserve(static_cast<std::size_t>(info.st_size));
  constexpr std::size_t kChunk = std::size_t{1} << 16;
  char buffer[kChunk];
  while (in) {
    in.read(buffer, static_cast<std::streamsize>(kChunk));
    bytes.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (bytes.size() > limit) {
      throw InputError(path + ": more than " + Mib(limit) + " read" +
                       (regular ? std::string() : std::string(" from ") + NodeType(info.st_mode)) +
                       ", the limit for " + a_noun);
    }
  }
  if (in.bad()) throw InputError(path + ": read error in the " + noun);
  return bytes;
}

}  // namespace sddt
