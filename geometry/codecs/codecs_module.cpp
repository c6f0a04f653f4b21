// libsddt_codecs.so: OpenCV's imgcodecs and videoio behind the table of internal/codecs.hpp, so
// that only the processes that read or write an image load them (see there).
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "codecs.hpp"

namespace {

bool Decode(const unsigned char* bytes, std::size_t size, int flags, cv::Mat* image,
            std::string* error) {
  try {
    const cv::Mat buffer(1, static_cast<int>(size), CV_8U, const_cast<unsigned char*>(bytes));
    *image = cv::imdecode(buffer, flags);
    return true;
  } catch (const cv::Exception& e) {
    *error = e.err;
    return false;
  }
}

bool FirstGifFrame(const char* path, cv::Mat* image, std::string* error) {
  try {
    // FFmpeg, not GStreamer, which would treat any path as a pipeline.
    cv::VideoCapture capture(path, cv::CAP_FFMPEG);
    if (capture.isOpened()) capture.read(*image);
    return true;
  } catch (const cv::Exception& e) {
    *error = e.err;
    return false;
  }
}

bool Encode(const char* ext, const cv::Mat* image, std::vector<unsigned char>* bytes, bool* encoded,
            std::string* error) {
  try {
    *encoded = cv::imencode(ext, *image, *bytes);
    return true;
  } catch (const cv::Exception& e) {
    *error = e.what();
    return false;
  }
}

}  // namespace

extern "C" __attribute__((visibility("default"))) const sddt::geometry_internal::CodecTable*
sddt_codecs_table_v1() {
  static const sddt::geometry_internal::CodecTable table{
      sddt::geometry_internal::kCodecAbiVersion, sizeof(sddt::geometry_internal::CodecTable),
      &Decode, &FirstGifFrame, &Encode};
  return &table;
}
