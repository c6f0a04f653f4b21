// Image files through OpenCV: see internal/image_read.hpp.
#include "image_read.hpp"

#include <unistd.h>

#include <cctype>
#include <cstdint>
#include <cstdio>
#include <string>

#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>  // the IMREAD_* flags only: the codecs run in the module

#include "codecs.hpp"
#include "sddt/error.hpp"
#include "sddt/input_file.hpp"

namespace sddt::geometry_internal {
namespace {

// OpenCV's own log lines ("[ WARN:0@0.01] global loadsave.cpp ...") for an undecodable file are
// noise next to the one error we throw: silence them while decoding, then restore the caller's
// level.
class QuietOpenCv {
 public:
  QuietOpenCv() : saved_(cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT)) {}
  ~QuietOpenCv() { cv::utils::logging::setLogLevel(saved_); }
  QuietOpenCv(const QuietOpenCv&) = delete;
  QuietOpenCv& operator=(const QuietOpenCv&) = delete;

 private:
  cv::utils::logging::LogLevel saved_;
};

// The codec libraries OpenCV calls print their complaints straight to stderr ("libpng error: ...",
// libjpeg's "Corrupt JPEG data: ...", FFmpeg's "[gif @ 0x...] ..."), with no OpenCV setting to
// stop them: while decoding, file descriptor 2 goes to an unnamed temporary file, and what was
// written there becomes part of the one error we report. (Output of other threads to stderr
// during a decode lands there too.)
class CaptureStderr {
 public:
  CaptureStderr() {
    std::fflush(stderr);
    file_ = std::tmpfile();
    if (file_ == nullptr) return;  // no capture: the messages pass through
    saved_ = ::dup(2);
    if (saved_ < 0 || ::dup2(::fileno(file_), 2) < 0) Restore();
  }
  ~CaptureStderr() {
    Restore();
    if (file_ != nullptr) std::fclose(file_);
  }
  CaptureStderr(const CaptureStderr&) = delete;
  CaptureStderr& operator=(const CaptureStderr&) = delete;

  // Restores stderr and returns the first line written meanwhile (without a trailing newline).
  std::string Finish() {
    const bool captured = saved_ >= 0;
    Restore();
    if (!captured || file_ == nullptr) return "";
    std::rewind(file_);
    char line[300] = {};
    if (std::fgets(line, sizeof line, file_) == nullptr) return "";
    std::string text = line;
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
    return text;
  }

 private:
  void Restore() {
    if (saved_ < 0) return;
    std::fflush(stderr);
    ::dup2(saved_, 2);
    ::close(saved_);
    saved_ = -1;
  }
  std::FILE* file_ = nullptr;
  int saved_ = -1;
};

std::uint32_t Big16(const std::string& b, std::size_t at) {
  return (static_cast<std::uint32_t>(static_cast<unsigned char>(b[at])) << 8) |
         static_cast<unsigned char>(b[at + 1]);
}
std::uint32_t Big32(const std::string& b, std::size_t at) {
  return (Big16(b, at) << 16) | Big16(b, at + 2);
}
std::uint32_t Little16(const std::string& b, std::size_t at) {
  return (static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + 1])) << 8) |
         static_cast<unsigned char>(b[at]);
}

struct Header {
  std::string format;        // "PNG", "JPEG", ... or "" when not recognised
  std::uint64_t pixels = 0;  // width x height from the header; 0 when not read
  bool truncated = false;    // JPEG: no end-of-image marker after the scan data
};

// The format from the file's signature and, for the formats whose header says it cheaply, the
// pixel count, so that a small file claiming a huge image is refused before it is decoded.
Header ReadHeader(const std::string& b) {
  Header h;
  auto starts = [&](const char* magic, std::size_t n) { return b.compare(0, n, magic, n) == 0; };
  if (starts("\x89PNG\r\n\x1a\n", 8)) {
    h.format = "PNG";
    if (b.size() >= 24) h.pixels = std::uint64_t{Big32(b, 16)} * Big32(b, 20);
  } else if (starts("\xff\xd8", 2)) {
    h.format = "JPEG";
    // Walk the marker segments through the frame header (SOF0..SOF15 but DHT, JPG, DAC) to the
    // start of scan. OpenCV's decoder fills a truncated file's missing part with grey without a
    // word, so a file whose scan data has no end-of-image marker after it is refused.
    for (std::size_t at = 2; at + 4 <= b.size();) {
      if (static_cast<unsigned char>(b[at]) != 0xff) break;
      const unsigned marker = static_cast<unsigned char>(b[at + 1]);
      if (marker == 0xff) {  // fill byte
        ++at;
        continue;
      }
      if (marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc &&
          at + 9 <= b.size()) {
        h.pixels = std::uint64_t{Big16(b, at + 5)} * Big16(b, at + 7);
      }
      if (marker == 0xda) {  // start of scan
        const std::size_t end = b.rfind("\xff\xd9");
        h.truncated = end == std::string::npos || end < at;
        break;
      }
      at += 2 + Big16(b, at + 2);
    }
  } else if (starts("GIF87a", 6) || starts("GIF89a", 6)) {
    h.format = "GIF";
    if (b.size() >= 10) h.pixels = std::uint64_t{Little16(b, 6)} * Little16(b, 8);
  } else if (starts("BM", 2)) {
    h.format = "BMP";
  } else if (starts("II*\0", 4) || starts("MM\0*", 4)) {
    h.format = "TIFF";
  } else if (b.size() >= 12 && starts("RIFF", 4) && b.compare(8, 4, "WEBP") == 0) {
    h.format = "WebP";
  } else if (b.size() >= 3 && b[0] == 'P' && b[1] >= '1' && b[1] <= '7' &&
             std::isspace(static_cast<unsigned char>(b[2]))) {
    h.format = "PNM";
  }
  return h;
}

// The first bytes of an unrecognised file, printable, for the message.
std::string Opening(const std::string& b) {
  std::string shown;
  for (std::size_t i = 0; i < b.size() && i < 16; ++i) {
    const auto c = static_cast<unsigned char>(b[i]);
    if (c == '\n') {
      shown += "\\n";
    } else if (std::isprint(c)) {
      shown += static_cast<char>(c);
    } else {
      shown += '.';
    }
  }
  return shown;
}

std::string PixelText(std::uint64_t pixels) {
  return std::to_string(pixels / 1000000) + " megapixels";
}

}  // namespace

cv::Mat ReadImageFile(const std::string& path, ImageChannels channels) {
  const std::string bytes = ReadInputFile(path, InputFileKind::kImage);
  if (bytes.empty()) throw InputError(path + ": empty file: expected an image");
  const Header header = ReadHeader(bytes);
  if (header.pixels > kMaxImagePixels) {
    throw InputError(path + ": the " + header.format + " image has " + PixelText(header.pixels) +
                     ", more than the " + PixelText(kMaxImagePixels) + " an image may have");
  }
  if (header.truncated) {
    throw InputError(path +
                     ": cannot read the image: the JPEG data is truncated (no end-of-image "
                     "marker)");
  }
  const int flags = channels == ImageChannels::kBgr ? cv::IMREAD_COLOR : cv::IMREAD_UNCHANGED;
  cv::Mat image;
  std::string codec_message;
  const CodecTable& codecs = Codecs();
  std::string decode_error;
  bool decoded = false;
  {
    const QuietOpenCv quiet;
    CaptureStderr capture_stderr;
    // Decoded from the bytes already read (one bounded read; no second open by OpenCV).
    decoded = codecs.decode(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(),
                            flags, &image, &decode_error);
    if (decoded && image.empty() && header.format == "GIF") {
      // OpenCV 4.6's imgcodecs has no GIF decoder; FFmpeg's reads the first frame.
      decoded = codecs.first_gif_frame(path.c_str(), &image, &decode_error);
    }
    codec_message = capture_stderr.Finish();
  }
  if (!decoded) {
    throw InputError(path + ": cannot decode the " +
                     (header.format.empty() ? std::string("image") : header.format + " image") +
                     ": " + decode_error);
  }
  if (image.empty()) {
    if (header.format.empty()) {
      throw InputError(path +
                       ": cannot read the image: not a format OpenCV reads (expected PNG, "
                       "JPEG, BMP, GIF, TIFF, WebP, PNM; the file starts with \"" +
                       Opening(bytes) + "\")");
    }
    throw InputError(path + ": cannot read the image: the " + header.format +
                     " data is corrupt or truncated" +
                     (codec_message.empty() ? std::string() : " (" + codec_message + ")"));
  }
  // libjpeg decodes a truncated file with a warning and grey for the missing part: a shape found
  // there would be an artefact. (Its other warnings, e.g. extraneous bytes, leave the image whole.)
  if (codec_message.find("remature end") != std::string::npos) {
    throw InputError(path + ": cannot read the image: the " + header.format +
                     " data is truncated (" + codec_message + ")");
  }
  if (static_cast<std::uint64_t>(image.total()) > kMaxImagePixels) {
    throw InputError(path + ": the image has " + PixelText(image.total()) + ", more than the " +
                     PixelText(kMaxImagePixels) + " an image may have");
  }
  // 8 bits per channel from here on.
  if (image.depth() == CV_16U) {
    image.convertTo(image, CV_8U, 1.0 / 257.0);
  } else if (image.depth() == CV_32F || image.depth() == CV_64F) {
    image.convertTo(image, CV_8U, 255.0);
  } else if (image.depth() != CV_8U) {
    image.convertTo(image, CV_8U);
  }
  return image;
}

}  // namespace sddt::geometry_internal
