// Image <-> cv::Mat, reading (through sddt::geometry's one image reader) and writing image files.
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "codecs.hpp"
#include "image_read.hpp"
#include "plot_internal.hpp"
#include "sddt/atomic_file.hpp"
#include "sddt/error.hpp"
#include "sddt/plot.hpp"

namespace sddt {

Eigen::Vector3i Image::Rgb(int x, int y) const {
  x = std::clamp(x, 0, std::max(0, width - 1));
  y = std::clamp(y, 0, std::max(0, height - 1));
  const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
  return Eigen::Vector3i(bgr[i + 2], bgr[i + 1], bgr[i]);
}

namespace plot_internal {

cv::Mat ToMat(const Image& image) {
  cv::Mat mat(image.height, image.width, CV_8UC3);
  std::copy(image.bgr.begin(), image.bgr.end(), mat.data);
  return mat;
}

Image FromMat(const cv::Mat& mat) {
  cv::Mat bgr;
  if (mat.channels() == 1) {
    cv::cvtColor(mat, bgr, cv::COLOR_GRAY2BGR);
  } else if (mat.channels() == 4) {
    cv::cvtColor(mat, bgr, cv::COLOR_BGRA2BGR);
  } else {
    bgr = mat;
  }
  if (bgr.depth() != CV_8U) bgr.convertTo(bgr, CV_8U);
  if (!bgr.isContinuous()) bgr = bgr.clone();
  Image image;
  image.width = bgr.cols;
  image.height = bgr.rows;
  image.bgr.assign(bgr.data, bgr.data + static_cast<std::size_t>(bgr.cols) * bgr.rows * 3);
  return image;
}

}  // namespace plot_internal

Image ReadImage(const std::string& path) {
  return plot_internal::FromMat(
      geometry_internal::ReadImageFile(path, geometry_internal::ImageChannels::kBgr));
}

void WriteImage(const Image& image, const std::string& path) {
  if (image.Empty()) throw InputError(path + ": refusing to write an empty image");
  // The file name's extension only ("out.d/figure" has none): PNG when there is none.
  std::string ext = std::filesystem::path(path).extension().string();
  if (ext.empty()) ext = ".png";
  std::vector<unsigned char> bytes;
  const cv::Mat mat = plot_internal::ToMat(image);
  bool encoded = false;
  std::string error;
  if (!geometry_internal::Codecs().encode(ext.c_str(), &mat, &bytes, &encoded, &error))
    throw InputError(path + ": cannot encode the image as '" + ext + "' (" + error + ")");
  if (!encoded) throw InputError(path + ": OpenCV cannot encode an image as '" + ext + "'");
  WriteFileAtomically(path, std::string(bytes.begin(), bytes.end()));
}

}  // namespace sddt
