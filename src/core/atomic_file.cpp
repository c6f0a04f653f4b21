#include "sddt/atomic_file.hpp"

#include <fcntl.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <random>

#include "sddt/error.hpp"

namespace sddt {
namespace {

// The temporaries of the writes in progress, for the signal handler: a fixed array (no allocation,
// no lock) whose slots are claimed with an atomic state, so the handler stays async-signal-safe
// and never reads a path that is being written.
constexpr int kSlots = 64;
constexpr std::size_t kSlotPath = 4096;
enum SlotState : int { kFree = 0, kFilling = 1, kLive = 2, kRemoving = 3 };
std::atomic<int> slot_state[kSlots];
char slot_path[kSlots][kSlotPath];
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs lock-free atomics");

// Returns the slot holding `path`, or -1 (all slots taken or the path too long: the write goes on,
// only without clean-up on a signal).
int Register(const std::string& path) {
  if (path.size() >= kSlotPath) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = kFree;
    if (slot_state[i].compare_exchange_strong(expected, kFilling)) {
      std::memcpy(slot_path[i], path.c_str(), path.size() + 1);
      slot_state[i].store(kLive);
      return i;
    }
  }
  return -1;
}

void Unregister(int slot) {
  if (slot < 0) return;
  int expected = kLive;
  // Fails only while the handler is removing it, and then the process is ending anyway.
  slot_state[slot].compare_exchange_strong(expected, kFree);
}

extern "C" void RemoveTemporariesAndReraise(int signal_number) {
  const int saved_errno = errno;
  for (int i = 0; i < kSlots; ++i) {
    int expected = kLive;
    if (slot_state[i].compare_exchange_strong(expected, kRemoving)) ::unlink(slot_path[i]);
  }
  errno = saved_errno;
  // SA_RESETHAND restored the default action; the signal is blocked in its own handler, so it is
  // delivered (and ends the process) as the handler returns.
  ::raise(signal_number);
}

std::string Errno() { return std::strerror(errno); }

// 16 hex digits from the kernel's generator (std::random_device when getrandom is unavailable).
std::string RandomSuffix() {
  unsigned long long bits = 0;
  if (::getrandom(&bits, sizeof bits, 0) != static_cast<ssize_t>(sizeof bits)) {
    std::random_device device;
    bits = (static_cast<unsigned long long>(device()) << 32) ^ device();
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", bits);
  return text;
}

// Writes all of `contents` to `fd`, retrying on EINTR and short writes; false with errno set.
bool WriteAll(int fd, const std::string& contents) {
  const char* data = contents.data();
  std::size_t left = contents.size();
  while (left > 0) {
    const ssize_t written = ::write(fd, data, left);
    if (written < 0 && errno == EINTR) continue;
    if (written <= 0) {
      if (written == 0) errno = EIO;
      return false;
    }
    data += written;
    left -= static_cast<std::size_t>(written);
  }
  return true;
}

// The descriptor that "-" and the /dev/std* and /dev/fd/N names stand for, or -1.
int DescriptorName(const std::string& path) {
  if (path == "-" || path == "/dev/stdout") return STDOUT_FILENO;
  if (path == "/dev/stderr") return STDERR_FILENO;
  for (const char* prefix : {"/dev/fd/", "/proc/self/fd/"}) {
    const std::size_t n = std::strlen(prefix);
    if (path.size() > n && path.size() <= n + 6 && path.compare(0, n, prefix) == 0 &&
        path.find_first_not_of("0123456789", n) == std::string::npos) {
      return std::stoi(path.substr(n));
    }
  }
  return -1;
}

void WriteDescriptor(int fd, const std::string& path, const std::string& contents) {
  if (fd == STDOUT_FILENO) std::fflush(stdout);  // what was printed before comes first
  if (!WriteAll(fd, contents)) throw InputError(path + ": write failed: " + Errno());
}

// A FIFO or a character device, written in place.
void WriteNode(const std::string& path, bool through_link, const std::string& contents) {
  const int fd = ::open(path.c_str(),
                        O_WRONLY | O_NOCTTY | O_CLOEXEC | (through_link ? 0 : O_NOFOLLOW));
  if (fd < 0) throw InputError(path + ": cannot open for writing: " + Errno());
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !(S_ISFIFO(st.st_mode) || S_ISCHR(st.st_mode))) {
    ::close(fd);  // replaced by something else since it was looked at
    throw InputError(path + ": changed while being opened; not written");
  }
  const bool ok = WriteAll(fd, contents);
  const std::string reason = ok ? "" : Errno();
  if (::close(fd) != 0 && ok) throw InputError(path + ": write failed: " + Errno());
  if (!ok) throw InputError(path + ": write failed: " + reason);
}

const char* KindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file, FIFO or character device";
}

void WriteThroughTemporary(const std::string& path, const std::string& contents,
                           const struct stat* existing) {
  const std::size_t slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  if (base.size() > 200) base.resize(200);  // room for the suffix within NAME_MAX
  // Exclusive creation never follows a link (O_EXCL fails on any existing name, O_NOFOLLOW says so
  // twice); the kernel applies the umask to 0666.
  std::string temporary;
  int fd = -1, slot = -1;
  for (int attempt = 0; attempt < 16 && fd < 0; ++attempt) {
    temporary = dir + base + ".tmp-" + RandomSuffix();
    slot = Register(temporary);
    fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd < 0) {
      const int error = errno;
      Unregister(slot);
      errno = error;
      if (error != EEXIST) break;
    }
  }
  if (fd < 0) {
    throw InputError(path + ": cannot create a temporary file in '" + (dir.empty() ? "." : dir) +
                     "': " + Errno());
  }
  if (existing != nullptr) ::fchmod(fd, existing->st_mode & 07777);
  bool ok = WriteAll(fd, contents);
  std::string reason = ok ? "" : Errno();
  // On disk before the rename: after a crash the name holds the old file or the new, not a hole.
  if (ok && ::fsync(fd) != 0) {
    ok = false;
    reason = Errno();
  }
  if (::close(fd) != 0 && ok) {
    ok = false;
    reason = Errno();
  }
  if (!ok) {
    ::unlink(temporary.c_str());
    Unregister(slot);
    throw InputError(path + ": write failed: " + reason);
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    reason = Errno();
    ::unlink(temporary.c_str());
    Unregister(slot);
    throw InputError(path + ": cannot rename '" + temporary + "' into place: " + reason);
  }
  Unregister(slot);
}

}  // namespace

void WriteFileAtomically(const std::string& path, const std::string& contents) {
  if (path.empty()) throw InputError("output file: empty path");
  if (const int fd = DescriptorName(path); fd >= 0) return WriteDescriptor(fd, path, contents);
  struct stat link {};
  if (::lstat(path.c_str(), &link) != 0) {
    if (errno != ENOENT) throw InputError(path + ": cannot write: " + Errno());
    return WriteThroughTemporary(path, contents, nullptr);
  }
  if (S_ISREG(link.st_mode)) return WriteThroughTemporary(path, contents, &link);
  if (S_ISFIFO(link.st_mode) || S_ISCHR(link.st_mode)) return WriteNode(path, false, contents);
  if (S_ISLNK(link.st_mode)) {
    struct stat target {};
    const bool special = ::stat(path.c_str(), &target) == 0 &&
                         (S_ISFIFO(target.st_mode) || S_ISCHR(target.st_mode));
    if (!special) return WriteThroughTemporary(path, contents, nullptr);  // the link is replaced
    // Followed only when the link is the user's own or root's (the rule the kernel's
    // protected_symlinks applies in shared directories), so a link planted by someone else is not.
    if (link.st_uid != ::geteuid() && link.st_uid != 0) {
      throw InputError(path + ": is a link owned by another user to a FIFO or device; not "
                              "written through it");
    }
    return WriteNode(path, true, contents);
  }
  throw InputError(path + ": cannot write an output here: it is " + KindOf(link.st_mode));
}

bool IsStandardOutput(const std::string& path) {
  if (DescriptorName(path) == STDOUT_FILENO) return true;
  if (path.empty() || DescriptorName(path) >= 0) return false;
  struct stat out {}, named {};
  return ::fstat(STDOUT_FILENO, &out) == 0 && ::stat(path.c_str(), &named) == 0 &&
         out.st_dev == named.st_dev && out.st_ino == named.st_ino;
}

void RemoveTemporariesOnSignals() {
  for (const int signal_number : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction current {};
    if (::sigaction(signal_number, nullptr, &current) != 0) continue;
    if (current.sa_handler == SIG_IGN) continue;  // e.g. SIGHUP under nohup stays ignored
    struct sigaction action {};
    action.sa_handler = RemoveTemporariesAndReraise;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND;
    ::sigaction(signal_number, &action, nullptr);
  }
}

}  // namespace sddt
