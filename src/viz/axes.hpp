#pragma once
// The hand-made axes toolkit of the figures: one framed panel with ticks, labels, equal aspect and
// a legend, drawn with OpenCV (internal to sddt::viz).
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sddt/plot.hpp"

namespace sddt::plot_internal {

// Axis-aligned bounds of plot coordinates; invalid until a finite point is added.
struct Bounds {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1), hi = Eigen::Vector2d::Constant(-1);
  bool Valid() const { return (hi.array() >= lo.array()).all(); }
  void Add(const Eigen::Vector2d& p);
  void Add(const Eigen::Matrix2Xd& points);
};

struct LegendEntry {
  std::string label;
  cv::Scalar colour;
  int thickness = 2;
  bool marker = false, filled = false;
};

// One panel: a cell of the image with a framed plot area, ticks and labels, equal aspect. Plot
// coordinates (h, v) = view * p_S; drawing is clipped to the plot area.
class Axes {
 public:
  Axes(cv::Mat& image, const cv::Rect& cell, const std::string& title,
       const Eigen::Matrix<double, 2, 3>& view, const Bounds& bounds, const std::string& h_label,
       const std::string& v_label);

  const PlotPanel& panel() const { return panel_; }
  int line() const { return line_; }  // default curve thickness for this panel size
  Eigen::Vector2d PlotToPixel(const Eigen::Vector2d& hv) const;
  Eigen::Vector2d PixelToPlot(const Eigen::Vector2d& px) const;

  void Curve(const Eigen::Matrix2Xd& hv, bool closed, const cv::Scalar& colour, int thickness);
  void Segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const cv::Scalar& colour,
               int thickness);
  void Arrow(const Eigen::Vector2d& from_px, const Eigen::Vector2d& to_px, const cv::Scalar& colour,
             int thickness);
  void Marker(const Eigen::Vector2d& hv, const cv::Scalar& colour, int radius, bool filled);
  // A line of text at the bottom-left of the plot area (line 0 lowest).
  void Note(const std::string& text, int line);
  // In the corner of the plot area hiding the fewest drawn pixels and none of `keep_clear`
  // (plot coordinates).
  void Legend(const std::vector<LegendEntry>& entries,
              const Eigen::Matrix2Xd& keep_clear = Eigen::Matrix2Xd(2, 0));

 private:
  int TextHeight() const;
  void DrawAxes(const std::string& h_label, const std::string& v_label);
  cv::Point ToCv(const Eigen::Vector2d& px) const;
  bool Drawable(const Eigen::Vector2d& px) const;

  cv::Mat& image_;
  cv::Rect cell_, plot_;
  PlotPanel panel_;
  std::vector<cv::Rect> notes_;  // text lines the legend must not cover
  double font_ = 0.5;
  int thick_ = 1, line_ = 2;
};

}  // namespace sddt::plot_internal
