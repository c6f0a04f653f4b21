#pragma once
// The one way sddt writes an output file, so a reader never sees a half-written file and a failed
// or interrupted write leaves the old file untouched.
#include <string>

namespace sddt {

// Writes `contents` to `path`:
//  - a new name or a regular file: through a temporary file in the same directory, created
//    exclusively (O_CREAT | O_EXCL | O_NOFOLLOW, so a link planted there is never followed) under
//    an unpredictable name, flushed to disk and renamed over `path`. A symbolic link at `path` is
//    replaced by the new file and its target left alone (what `sed -i` does); an existing file
//    keeps its permission bits, a new one gets 0666 minus the umask.
//  - "-", /dev/stdout, /dev/stderr, /dev/fd/N, /proc/self/fd/N: written directly to that open
//    descriptor, at its current position (so `>> log` appends).
//  - a FIFO or a character device (or a link to one, when the link is the user's or root's):
//    opened and written directly; the node stays what it is.
// Throws sddt::InputError naming the path for a directory, a block device, a socket, or when the
// file cannot be created, written or renamed (the temporary file is removed first).
void WriteFileAtomically(const std::string& path, const std::string& contents);

// True when writing `path` writes this process's standard output: "-", /dev/stdout, /dev/fd/1, or
// a name of the file or pipe that descriptor 1 is open on.
bool IsStandardOutput(const std::string& path);

// For programs (the library never installs it itself): SIGINT, SIGTERM and SIGHUP (unless ignored)
// first remove the temporary files of the writes in progress, then end the process by the signal
// as before. Up to 64 concurrent writes are covered.
void RemoveTemporariesOnSignals();

}  // namespace sddt
