// Image files through OpenCV: see internal/image_read.hpp.
#include "image_read.hpp"

#include <filesystem>
#include <system_error>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "sddt/error.hpp"

namespace sddt::geometry_internal {

cv::Mat ReadImageFile(const std::string& path, ImageChannels channels) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error))
    throw InputError(path + ": no such image file");
  cv::Mat image;
  try {
    image =
        cv::imread(path, channels == ImageChannels::kBgr ? cv::IMREAD_COLOR : cv::IMREAD_UNCHANGED);
    if (image.empty()) {
      // OpenCV 4.6's imread has no GIF decoder; its video reader (FFmpeg) has one.
      cv::VideoCapture capture(path);
      if (capture.isOpened()) capture.read(image);
    }
  } catch (const cv::Exception& e) {
    throw InputError(path + ": cannot decode the image: " + e.err);
  }
  if (image.empty()) {
    throw InputError(path + ": cannot read the image (expected PNG, JPG, BMP, GIF, TIFF, ...)");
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
