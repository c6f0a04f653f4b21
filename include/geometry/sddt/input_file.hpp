#pragma once
// The one reader of input files (sketches, scenes, camera files, images): every reader of
// sddt::geometry and the command line's input plumbing get their bytes here, so the size limits
// and the messages for paths that are not files are the same everywhere.
//
// Limits (documented in the README's "bad input" table):
//   sketch and scene files  256 MiB   (a 2-million-point CSV at full precision is ~80 MiB)
//   camera files             16 MiB   (a calibration file is a few hundred bytes)
//   image files             256 MiB, and at most kMaxImagePixels pixels once decoded
//   tables (bench CSVs)     256 MiB
// A regular file over its limit is refused before it is read; a pipe, FIFO or character device
// (/dev/stdin, a shell's <(...)) is read up to the limit and refused past it, so `/dev/zero`
// ends with an error instead of filling the memory. A directory is refused as such.
#include <cstdint>
#include <string>

namespace sddt {

// kTable: the CSV tables of the bench harness (dataset manifests, results), 256 MiB.
enum class InputFileKind { kSketch, kScene, kCamera, kImage, kTable };

// Largest file of each kind, in bytes.
std::uint64_t MaxInputFileBytes(InputFileKind kind);
// Largest decoded image, width x height (16384 x 16384).
inline constexpr std::uint64_t kMaxImagePixels = std::uint64_t{1} << 28;

// The bytes of `path`. Throws sddt::InputError naming the path and, for a size, the limit: no such
// file, a directory, cannot be opened (with the system's reason), a read error, over the limit.
std::string ReadInputFile(const std::string& path, InputFileKind kind);

}  // namespace sddt
