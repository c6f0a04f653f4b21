#pragma once
// Silhouette extraction: the outer boundary of the largest shape in an image, as a sketch in pixel
// units (x = column, y = height - 1 - row, so the outline is not mirrored), counter-clockwise.
//
// Mask (what is "shape"):
//  - alpha: when the image has an alpha channel that is not constant (or with use_alpha), shape =
//    alpha > threshold (default 127); invert flips it.
//  - otherwise luminance (grey): shape = grey <= threshold, i.e. a dark shape on light ground;
//    threshold defaults to Otsu's; invert gives a light shape on dark ground (grey > threshold).
// Then morphological closing (close_radius, fills gaps and cracks) and opening (open_radius,
// removes specks and one-pixel spurs), both with an elliptic element of diameter 2 r + 1, in that
// order. cv::findContours (RETR_CCOMP) gives the outer boundaries and their holes; the largest
// outer boundary by area is the outline, its holes are ignored and counted.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace sddt {

struct SilhouetteOptions {
  std::optional<int> threshold;  // 0..255; none: Otsu (luminance) or 127 (alpha)
  bool use_alpha = false;        // require and use the alpha channel (auto when it varies)
  bool invert = false;           // light shape on dark ground (or transparent shape)
  double smooth_sigma = 0.0;     // Gaussian smoothing along the outline, in pixels (0: none)
  int close_radius = 0;          // pixels
  int open_radius = 0;           // pixels
  // A second shape with more than this fraction of the largest one's area makes the image
  // ambiguous; accept_largest takes the largest anyway.
  double comparable_fraction = 0.5;
  bool accept_largest = false;
  bool IsValid(std::string* why) const;
};

struct Outline {
  Eigen::Matrix2Xd points;          // ccw, pixel units, y up
  double area = 0;                  // enclosed by the outline, pixels^2
  int holes = 0;                    // holes inside the chosen shape (ignored)
  std::vector<double> shape_areas;  // every outer boundary's area, largest first
  std::string mask_source;          // "alpha" or "luminance"
  int threshold = 0;                // the threshold used
  int width = 0, height = 0;        // of the image
};

// Reads the image (PNG, JPG, BMP, ... with cv::imdecode; the first frame of a GIF with FFmpeg
// through cv::VideoCapture; at most 256 MiB and kMaxImagePixels, sddt/input_file.hpp) and
// extracts the outline. Throws InputError naming the file, in one message with the decoder's
// complaint (nothing else reaches stderr), when it cannot be read or decoded, holds no shape, the
// shape fills the whole image (a hint suggests invert), or several comparable shapes are found
// (their areas are listed).
Outline ExtractSilhouette(const std::string& image_path, const SilhouetteOptions& options = {});

// An 8-bit image in memory, rows top to bottom, the channels of a pixel interleaved: 1 (grey),
// 2 (grey, alpha), 3 (R, G, B) or 4 (R, G, B, A), the layout of a numpy uint8 array from imageio,
// PIL or matplotlib (note: RGB, where OpenCV's own decoders give BGR).
struct ImageBuffer {
  const std::uint8_t* data = nullptr;
  int width = 0, height = 0, channels = 1;
  std::ptrdiff_t row_stride = 0;  // bytes from one row to the next; 0: width * channels
  std::string name = "image";     // names the image in messages
};

// The same extraction on pixels in memory (read, never written). Throws InputError naming
// image.name for a size or channel count out of range, or for the reasons above.
Outline ExtractSilhouette(const ImageBuffer& image, const SilhouetteOptions& options = {});

// The outline as a sketch CSV ("x,y" then one row per point).
std::string OutlineToCsv(const Outline& outline);

}  // namespace sddt
