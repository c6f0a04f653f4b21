// The figures on the surface plane (figures.hpp): cycles, vector field, transport by F and
// concentric circles pushed through F.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "figures.hpp"
#include "plot_internal.hpp"
#include "sddt/constants.hpp"
#include "sddt/sketch.hpp"

namespace sddt::plot_internal {
namespace {

// Viridis-like colour of t in [0, 1] (OpenCV's colour map).
cv::Scalar SpeedColour(double t) {
  static const cv::Mat lut = [] {
    cv::Mat ramp(1, 256, CV_8UC1), coloured;
    for (int i = 0; i < 256; ++i) ramp.at<unsigned char>(i) = static_cast<unsigned char>(i);
    cv::applyColorMap(ramp, coloured, cv::COLORMAP_VIRIDIS);
    return coloured;
  }();
  const int i = std::clamp(static_cast<int>(std::lround(t * 230)), 0, 230);  // skip the yellow end
  const cv::Vec3b c = lut.at<cv::Vec3b>(0, i);
  return cv::Scalar(c[0], c[1], c[2]);
}

}  // namespace

void DrawCycles(const Scene2& s, cv::Mat& image, const cv::Rect& cell, std::vector<PlotPanel>* out,
                const std::string& title, bool with_legend) {
  Bounds bounds = s.CycleBounds();
  bounds.Add(s.base_cycle);
  std::string heading = title;
  if (!with_legend && s.evaluation) {
    char text[64];
    std::snprintf(text, sizeof text, "  H %.2f%%", 100.0 * s.evaluation->hausdorff_normalised);
    heading += text;
  }
  Axes ax(image, cell, heading, SurfaceView(), bounds, "a", "b");
  const int w = ax.line();
  std::vector<LegendEntry> legend = {{"base cycle", kBlue, w}};
  ax.Curve(s.base_cycle, true, kBlue, w);
  if (s.sketch.cols() > 0) {
    // Wider than the learned cycle drawn on top, so a close fit shows as a green outline.
    ax.Curve(s.sketch, true, kGreen, w + 3);
    legend.push_back({"target sketch", kGreen, w + 3});
  }
  ax.Curve(s.learned, true, kRed, w);
  legend.push_back({"learned cycle", kRed, w});
  Eigen::Matrix2Xd keep_clear(2, 0);
  if (s.evaluation) {
    const CycleEvaluation& e = *s.evaluation;
    ax.Segment(e.witness_sketch, e.witness_cycle, kBlack, std::max(1, w - 1));
    ax.Marker(e.witness_sketch, kBlack, w + 3, false);
    ax.Marker(e.witness_cycle, kBlack, w + 3, false);
    // The value sits in the legend, next to its witnesses' marker (one box to keep clear).
    char text[160];
    std::snprintf(text, sizeof text, "Hausdorff %.4g (%.2f%% of bbox)", e.hausdorff,
                  100.0 * e.hausdorff_normalised);
    legend.push_back({"witnesses", kBlack, w, true, false});
    legend.back().label = text;
    keep_clear.resize(2, 2);
    keep_clear << e.witness_sketch, e.witness_cycle;
  }
  if (with_legend) ax.Legend(legend, keep_clear);
  out->push_back(ax.panel());
}

void DrawField(const Scene2& s, const PlotOptions& o, cv::Mat& image, const cv::Rect& cell,
               std::vector<PlotPanel>* out) {
  Bounds bounds = s.CycleBounds();
  const Eigen::Vector2d centre = 0.5 * (bounds.lo + bounds.hi);
  const Eigen::Vector2d half = 0.5 * (bounds.hi - bounds.lo) * 1.35;
  bounds.lo = centre - half;
  bounds.hi = centre + half;
  Axes ax(image, cell, "Vector field on the surface", SurfaceView(), bounds, "a", "b");
  // Arrows over the whole visible plot area (wider than the data when the panel's aspect differs).
  const Eigen::Vector4i& r = ax.panel().rect;
  const Eigen::Vector2d lo_px(r[0], r[1] + r[3]), hi_px(r[0] + r[2], r[1]);
  const Eigen::Vector2d visible = ax.PixelToPlot(hi_px) - ax.PixelToPlot(lo_px);
  const double spacing = 2.0 * half.maxCoeff() / o.field_arrows;
  const int nx = std::max(2, static_cast<int>(std::floor(visible.x() / spacing)));
  const int ny = std::max(2, static_cast<int>(std::floor(visible.y() / spacing)));
  Eigen::Matrix3Xd p(3, nx * ny);
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      p.col(i * ny + j) = Eigen::Vector3d(centre.x() + (i - 0.5 * (nx - 1)) * spacing, 0.0,
                                          centre.y() + (j - 0.5 * (ny - 1)) * spacing);
  const Eigen::Matrix3Xd v = s.policy.Velocity(p);
  std::vector<double> log_speed;
  for (int k = 0; k < v.cols(); ++k) {
    const double speed = std::hypot(v(0, k), v(2, k));
    if (std::isfinite(speed) && speed > 0) log_speed.push_back(std::log(speed));
  }
  double lo = 0, hi = 1;
  if (!log_speed.empty()) {
    std::sort(log_speed.begin(), log_speed.end());
    lo = log_speed[log_speed.size() / 20];
    hi = log_speed[log_speed.size() - 1 - log_speed.size() / 20];
    if (hi - lo < 1e-9) hi = lo + 1;
  }
  const double length = 0.75 * spacing * ax.panel().pixels_per_unit;  // pixels
  for (int k = 0; k < p.cols(); ++k) {
    const Eigen::Vector2d d(v(0, k), -v(2, k));  // pixel rows grow downwards
    const double speed = d.norm();
    if (!std::isfinite(speed) || speed <= 0) continue;
    const Eigen::Vector2d at = ax.PlotToPixel(Eigen::Vector2d(p(0, k), p(2, k)));
    const Eigen::Vector2d step = 0.5 * length * d / speed;
    ax.Arrow(at - step, at + step, SpeedColour((std::log(speed) - lo) / (hi - lo)), 1);
  }
  const int w = ax.line();
  ax.Curve(s.learned, true, kBlack, w + 1);
  ax.Legend({{"limit cycle", kBlack, w + 1},
             {"slow flow", SpeedColour(0.0), w},
             {"fast flow", SpeedColour(1.0), w}});
  out->push_back(ax.panel());
}

void DrawTransport(const Scene2& s, const PlotOptions& o, cv::Mat& image, const cv::Rect& cell,
                   std::vector<PlotPanel>* out) {
  Bounds bounds = s.CycleBounds();
  bounds.Add(s.base_cycle);
  Axes ax(image, cell, "Transport of the base cycle by F", SurfaceView(), bounds, "a", "b");
  const int w = ax.line();
  const Eigen::Matrix2Xd y = s.base.SampleCycle(o.transport_lines);
  const Eigen::Matrix2Xd from = FromNormalised(s.model.normalisation, y);
  const Eigen::Matrix2Xd to = FromNormalised(s.model.normalisation, s.policy.inn().Forward(y));
  if (s.sketch.cols() > 0) ax.Curve(s.sketch, true, kGreen, 1);
  ax.Curve(s.base_cycle, true, kBlue, w);
  ax.Curve(s.learned, true, kRed, w);
  for (int k = 0; k < y.cols(); ++k) {
    ax.Segment(from.col(k), to.col(k), kGrey, 1);
    ax.Marker(from.col(k), kBlue, w + 1, true);
    ax.Marker(to.col(k), kRed, w + 1, true);
  }
  std::vector<LegendEntry> legend = {
      {"base cycle y", kBlue, w}, {"learned cycle F(y)", kRed, w}, {"y -> F(y)", kGrey, 1}};
  if (s.sketch.cols() > 0) legend.push_back({"target sketch", kGreen, 1});
  ax.Legend(legend);
  out->push_back(ax.panel());
}

void DrawCircles(const Scene2& s, const PlotOptions& o, cv::Mat& image, const cv::Rect& cell,
                 std::vector<PlotPanel>* out) {
  const BaseSystemParams& b = s.model.base;
  std::vector<Eigen::Matrix2Xd> images;
  Bounds bounds = s.CycleBounds();
  for (double r : o.circle_radii) {
    Eigen::Matrix2Xd c(2, o.cycle_samples);
    for (int k = 0; k < c.cols(); ++k) {
      const double phi = 2.0 * kPi * k / c.cols();
      c.col(k) = b.centre + r * b.radius * Eigen::Vector2d(std::cos(phi), std::sin(phi));
    }
    images.push_back(FromNormalised(s.model.normalisation, s.policy.inn().Forward(c)));
    bounds.Add(images.back());
  }
  Axes ax(image, cell, "Concentric circles pushed through F", SurfaceView(), bounds, "a", "b");
  const int w = ax.line();
  std::vector<LegendEntry> legend;
  if (s.sketch.cols() > 0) {
    ax.Curve(s.sketch, true, kGreen, w + 2);
    legend.push_back({"target sketch", kGreen, w + 2});
  }
  const double r_max = *std::max_element(o.circle_radii.begin(), o.circle_radii.end());
  for (std::size_t i = 0; i < images.size(); ++i) {
    const double r = o.circle_radii[i];
    if (std::abs(r - 1.0) < 1e-12) continue;
    const double t = r / r_max;  // light (small radius) to dark purple
    const cv::Scalar c(200 - 60 * t, 170 - 140 * t, 200 - 90 * t);
    ax.Curve(images[i], true, c, 1);
  }
  ax.Curve(s.learned, true, kRed, w);
  legend.push_back({"F(circle r = R): learned cycle", kRed, w});
  char text[96];
  std::snprintf(text, sizeof text, "F(circles r = %g..%g R)",
                *std::min_element(o.circle_radii.begin(), o.circle_radii.end()), r_max);
  legend.push_back({text, cv::Scalar(140, 30, 110), 1});
  ax.Legend(legend);
  out->push_back(ax.panel());
}

}  // namespace sddt::plot_internal
