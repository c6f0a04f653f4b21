#pragma once
// The one image-file reader, shared by silhouette extraction (here) and sddt::viz (figure
// backgrounds, camera images). It speaks OpenCV, so it is not installed: public headers speak
// Eigen only. Its include dir is given to the rooms of this tree by sddt_geometry_internal.
#include <string>

#include <opencv2/core.hpp>

namespace sddt::geometry_internal {

// Which channels the caller gets back.
enum class ImageChannels {
  kAsStored,  // as in the file: grey, grey + alpha, BGR or BGRA (cv::IMREAD_UNCHANGED)
  kBgr,       // three channels in OpenCV's order, alpha dropped (cv::IMREAD_COLOR)
};

// Reads the file with ReadInputFile (at most 256 MiB) and decodes PNG, JPG, BMP, TIFF, ... with
// cv::imdecode (OpenCV's log silenced meanwhile), the first frame of a GIF with FFmpeg through
// cv::VideoCapture; 8 bits per channel. Throws sddt::InputError naming the file when it does not
// exist, is not a file, is not an image (with the formats expected), is corrupt, or has more than
// kMaxImagePixels pixels (checked from the header of PNG, JPEG and GIF before decoding).
cv::Mat ReadImageFile(const std::string& path, ImageChannels channels);

}  // namespace sddt::geometry_internal
