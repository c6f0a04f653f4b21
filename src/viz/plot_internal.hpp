#pragma once
// What the figure, overlay and sketch-window files of sddt::viz share (OpenCV types; internal):
// the font, sub-pixel drawing, the figures' colours, Image <-> cv::Mat and pixel paths.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "sddt/plot.hpp"

namespace sddt::plot_internal {

inline int kFontFace() { return cv::FONT_HERSHEY_SIMPLEX; }
constexpr int kShift = 4;  // sub-pixel bits of cv drawing calls
constexpr double kSub = 1 << kShift;

// The legend of every figure (include/sddt/plot.hpp).
inline const cv::Scalar kBlue(200, 90, 20);   // base cycle
inline const cv::Scalar kGreen(40, 160, 40);  // target sketch
inline const cv::Scalar kRed(30, 30, 220);    // learned cycle
inline const cv::Scalar kBlack(0, 0, 0);
inline const cv::Scalar kGrey(160, 160, 160);

cv::Mat ToMat(const Image& image);
// Grey and BGRA become BGR, other depths 8 bits.
Image FromMat(const cv::Mat& mat);

// An anti-aliased path through pixel positions, broken at non-finite or far-away points.
void DrawPixelPath(cv::Mat& image, const Eigen::Matrix2Xd& pixels, bool closed,
                   const cv::Scalar& colour, int thickness);

}  // namespace sddt::plot_internal
