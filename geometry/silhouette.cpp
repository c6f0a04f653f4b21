// Silhouette extraction with OpenCV: mask (alpha or luminance threshold), morphology,
// cv::findContours, the largest outer boundary, y flipped, ccw. See include/sddt/silhouette.hpp.
#include "sddt/silhouette.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "image_read.hpp"
#include "sddt/input_file.hpp"
#include "sddt/error.hpp"
#include "sddt/sketch.hpp"

namespace sddt {
namespace {

cv::Mat Element(int radius) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
}

std::string Areas(const std::vector<double>& areas) {
  std::ostringstream out;
  const std::size_t shown = std::min<std::size_t>(areas.size(), 10);
  for (std::size_t i = 0; i < shown; ++i) out << (i ? ", " : "") << areas[i];
  if (areas.size() > shown) out << ", ... (" << areas.size() << " shapes)";
  return out.str();
}

}  // namespace

bool SilhouetteOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why != nullptr) *why = message;
    return false;
  };
  if (threshold && (*threshold < 0 || *threshold > 255)) return fail("threshold must be in 0..255");
  if (!(smooth_sigma >= 0) || !std::isfinite(smooth_sigma))
    return fail("smooth sigma must be >= 0");
  if (close_radius < 0 || close_radius > 1000) return fail("close radius must be in 0..1000 px");
  if (open_radius < 0 || open_radius > 1000) return fail("open radius must be in 0..1000 px");
  if (!(comparable_fraction > 0 && comparable_fraction <= 1)) {
    return fail("comparable_fraction must be in (0, 1]");
  }
  return true;
}

namespace {

// The outline of a decoded image: grey, grey + alpha, or colour (BGR(A) as OpenCV decodes files,
// RGB(A) as numpy arrays hold them). `image_path` names the image in messages.
Outline OutlineOfImage(const cv::Mat& image, bool rgb, const std::string& image_path,
                       const SilhouetteOptions& options) {
  Outline outline;
  outline.width = image.cols;
  outline.height = image.rows;

  // The channel that decides what is shape.
  cv::Mat values;
  bool alpha = false;
  const int channels = image.channels();
  if (channels == 4 || channels == 2) {
    cv::extractChannel(image, values, channels - 1);
    double low = 0, high = 0;
    cv::minMaxLoc(values, &low, &high);
    alpha = options.use_alpha || low < high;
  } else if (options.use_alpha) {
    throw InputError(image_path + ": --alpha: the image has no alpha channel");
  }
  if (!alpha) {
    if (channels == 1) {
      values = image;
    } else if (channels == 2) {
      cv::extractChannel(image, values, 0);
    } else {
      const int code = rgb ? (channels == 4 ? cv::COLOR_RGBA2GRAY : cv::COLOR_RGB2GRAY)
                           : (channels == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
      cv::cvtColor(image, values, code);
    }
  }
  outline.mask_source = alpha ? "alpha" : "luminance";
  double low = 0, high = 0;
  cv::minMaxLoc(values, &low, &high);
  if (low == high && !options.threshold) {
    throw InputError(image_path + ": no shape found: the image is uniform (" + outline.mask_source +
                     " " + std::to_string(static_cast<int>(low)) + ")");
  }
  int threshold = 127;
  if (options.threshold) {
    threshold = *options.threshold;
  } else if (!alpha) {
    cv::Mat unused;
    threshold = static_cast<int>(
        cv::threshold(values, unused, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU));
  }
  outline.threshold = threshold;
  // Shape is 255. Luminance: dark shape (<= T) unless inverted; alpha: opaque (> T) unless
  // inverted.
  cv::Mat mask;
  const bool shape_above = alpha != options.invert;
  cv::threshold(values, mask, threshold, 255,
                shape_above ? cv::THRESH_BINARY : cv::THRESH_BINARY_INV);
  if (options.close_radius > 0)
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, Element(options.close_radius));
  if (options.open_radius > 0)
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, Element(options.open_radius));

  // A background frame so shapes touching the border still get closed boundaries.
  cv::Mat padded;
  cv::copyMakeBorder(mask, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  std::vector<std::vector<cv::Point>> contours;
  std::vector<cv::Vec4i> hierarchy;
  cv::findContours(padded, contours, hierarchy, cv::RETR_CCOMP, cv::CHAIN_APPROX_NONE,
                   cv::Point(-1, -1));

  const std::string how = outline.mask_source + " " + (shape_above ? "> " : "<= ") +
                          std::to_string(threshold) + (options.threshold || alpha ? "" : " (Otsu)");
  int best = -1;
  std::vector<double> areas;
  for (int i = 0; i < static_cast<int>(contours.size()); ++i) {
    if (hierarchy[i][3] != -1) continue;  // a hole
    const double area = cv::contourArea(contours[i]);
    areas.push_back(area);
    if (best < 0 || area > cv::contourArea(contours[best])) best = i;
  }
  std::sort(areas.rbegin(), areas.rend());
  outline.shape_areas = areas;
  if (best < 0) {
    throw InputError(image_path + ": no shape found (shape is " + how +
                     "); try --invert, --threshold or --alpha");
  }
  if (!(areas[0] > 0)) {
    throw InputError(image_path + ": no shape with an area found (only lines or dots; shape is " +
                     how + ")");
  }
  const cv::Rect box = cv::boundingRect(contours[best]);
  if (box.x == 0 && box.y == 0 && box.width == image.cols && box.height == image.rows &&
      areas[0] > 0.9 * (image.cols - 1.0) * (image.rows - 1.0)) {
    throw InputError(image_path + ": the shape fills the whole image (shape is " + how +
                     "): is it a light shape on dark ground? Try --invert or --threshold");
  }
  if (areas.size() > 1 && areas[1] > options.comparable_fraction * areas[0] &&
      !options.accept_largest) {
    throw InputError(image_path + ": " + std::to_string(areas.size()) +
                     " shapes of comparable size (areas " + Areas(areas) +
                     " px^2); crop or clean the image, or pass --largest to take the largest");
  }
  for (int child = hierarchy[best][2]; child >= 0; child = hierarchy[child][0]) ++outline.holes;

  const std::vector<cv::Point>& contour = contours[best];
  if (contour.size() < 3)
    throw InputError(image_path + ": the shape's outline has fewer than 3 points");
  Eigen::Matrix2Xd points(2, static_cast<Eigen::Index>(contour.size()));
  for (std::size_t i = 0; i < contour.size(); ++i) {
    // Flip y so that the sketch, plotted with y up, looks like the image.
    points.col(static_cast<Eigen::Index>(i)) << contour[i].x, image.rows - 1.0 - contour[i].y;
  }
  if (SignedArea(points) < 0) points = points.rowwise().reverse().eval();
  if (options.smooth_sigma > 0) points = GaussianSmoothClosed(points, options.smooth_sigma);
  outline.points = points;
  outline.area = std::abs(SignedArea(points));
  return outline;
}

}  // namespace

Outline ExtractSilhouette(const std::string& image_path, const SilhouetteOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("extract options: " + why);
  const cv::Mat image =
      geometry_internal::ReadImageFile(image_path, geometry_internal::ImageChannels::kAsStored);
  return OutlineOfImage(image, /*rgb=*/false, image_path, options);
}

Outline ExtractSilhouette(const ImageBuffer& image, const SilhouetteOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("extract options: " + why);
  const std::string& name = image.name;
  if (image.data == nullptr) throw InputError(name + ": no pixel data");
  if (image.width < 1 || image.height < 1) {
    throw InputError(name + ": the image is " + std::to_string(image.width) + " x " +
                     std::to_string(image.height) + " pixels; expected at least 1 x 1");
  }
  if (image.channels < 1 || image.channels > 4) {
    throw InputError(name + ": " + std::to_string(image.channels) +
                     " channels; expected 1 (grey), 2 (grey, alpha), 3 (RGB) or 4 (RGBA)");
  }
  if (static_cast<std::uint64_t>(image.width) * static_cast<std::uint64_t>(image.height) >
      kMaxImagePixels) {
    throw InputError(name + ": " + std::to_string(image.width) + " x " +
                     std::to_string(image.height) + " pixels is over the limit of " +
                     std::to_string(kMaxImagePixels) + " pixels");
  }
  const std::ptrdiff_t row_bytes = static_cast<std::ptrdiff_t>(image.width) * image.channels;
  const std::ptrdiff_t stride = image.row_stride == 0 ? row_bytes : image.row_stride;
  if (stride < row_bytes) {
    throw InputError(name + ": a row stride of " + std::to_string(stride) +
                     " bytes is shorter than a row (" + std::to_string(row_bytes) + " bytes)");
  }
  // A header over the caller's bytes: OpenCV reads them, nothing is copied or written.
  const cv::Mat view(image.height, image.width, CV_8UC(image.channels),
                     const_cast<std::uint8_t*>(image.data), static_cast<std::size_t>(stride));
  return OutlineOfImage(view, /*rgb=*/true, name, options);
}

std::string OutlineToCsv(const Outline& outline) {
  std::string out = "x,y\n";
  char line[96];
  for (Eigen::Index i = 0; i < outline.points.cols(); ++i) {
    std::snprintf(line, sizeof line, "%.17g,%.17g\n", outline.points(0, i), outline.points(1, i));
    out += line;
  }
  return out;
}

}  // namespace sddt
