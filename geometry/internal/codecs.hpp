#pragma once
// OpenCV's image codecs (imgcodecs, and videoio for the first frame of a GIF), loaded on first
// use from a module of their own (libsddt_codecs.so, beside libsddt_geometry). Linked directly,
// their ~200 libraries (FFmpeg, GDAL, GStreamer, ...) cost every sddt process about 0.2 s of
// dynamic linking before main (`sddt --version`: 0.25 s with them, 0.05 s without), though only
// the commands that read or write an image use them.
// Internal: it speaks OpenCV, like image_read.hpp.
#include <cstddef>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace sddt::geometry_internal {

// The module's functions. Each catches OpenCV's exceptions: false with *error set when OpenCV
// threw; otherwise true, with an empty image (or false from encode) when the codec refused.
struct CodecTable {
  // The layout this table was built with: the loader refuses a module whose differ (another
  // sddt's libsddt_codecs.so found through LD_LIBRARY_PATH, say), since std::string and cv::Mat
  // cross the boundary.
  int abi_version;
  std::size_t table_size;
  // cv::imdecode of `size` bytes with cv::IMREAD_* `flags`.
  bool (*decode)(const unsigned char* bytes, std::size_t size, int flags, cv::Mat* image,
                 std::string* error);
  // The first frame of the GIF at `path` through FFmpeg (OpenCV 4.6's imgcodecs has no GIF).
  bool (*first_gif_frame)(const char* path, cv::Mat* image, std::string* error);
  // cv::imencode with the file extension `ext` (".png", ".jpg", ...); *encoded tells whether
  // OpenCV could.
  bool (*encode)(const char* ext, const cv::Mat* image, std::vector<unsigned char>* bytes,
                 bool* encoded, std::string* error);
};

constexpr int kCodecAbiVersion = 1;

// The module's table, loaded once (thread-safe). Throws sddt::Error naming the paths tried and
// the loader's message when the module is missing or unusable.
const CodecTable& Codecs();

}  // namespace sddt::geometry_internal

// The one symbol the module exports; its version is in the name.
extern "C" const sddt::geometry_internal::CodecTable* sddt_codecs_table_v1();
