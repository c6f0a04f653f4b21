// The axes of the figures (axes.hpp): a panel mapping plot coordinates to pixels, nice ticks with
// numeric labels, clipped anti-aliased drawing and a legend placed where it hides the least.
#include "axes.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "plot_internal.hpp"

namespace sddt::plot_internal {

// Axes: one panel of a figure, mapping plot coordinates (h right, v up) to pixels.

namespace {
const cv::Scalar kText(40, 40, 40);
const cv::Scalar kFrame(90, 90, 90);
const cv::Scalar kGrid(235, 235, 235);
const int kFont = kFontFace();

double NiceStep(double range, double target) {
  const double raw = range / std::max(1.0, target);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / magnitude;
  const double nice = f < 1.5 ? 1.0 : f < 3.0 ? 2.0 : f < 7.0 ? 5.0 : 10.0;
  return nice * magnitude;
}

std::string TickLabel(double value, double step) {
  const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  if (std::abs(value) < 0.5 * step) value = 0.0;  // no "-0"
  char text[64];
  if (std::abs(value) >= 1e6 || (value != 0.0 && decimals > 6)) {
    std::snprintf(text, sizeof text, "%.3g", value);
  } else {
    std::snprintf(text, sizeof text, "%.*f", decimals, value);
  }
  return text;
}
}  // namespace

Axes::Axes(cv::Mat& image, const cv::Rect& cell, const std::string& title,
           const Eigen::Matrix<double, 2, 3>& view, const Bounds& bounds,
           const std::string& h_label, const std::string& v_label)
    : image_(image), cell_(cell) {
  panel_.title = title;
  panel_.view = view;
  font_ = std::clamp(std::min(cell.width, cell.height) / 1150.0, 0.38, 0.75);
  thick_ = font_ < 0.55 ? 1 : 2;
  line_ = std::max(2, static_cast<int>(std::lround(std::min(cell.width, cell.height) / 350.0)));
  const int th = TextHeight();
  const int left = 5 * th + 12, bottom = 3 * th + 10, top = 2 * th + 10, right = th + 8;
  plot_ = cv::Rect(cell.x + left, cell.y + top, std::max(20, cell.width - left - right),
                   std::max(20, cell.height - top - bottom));
  panel_.rect = Eigen::Vector4i(plot_.x, plot_.y, plot_.width, plot_.height);

  Eigen::Vector2d lo = bounds.lo, hi = bounds.hi;
  if (!bounds.Valid()) lo = Eigen::Vector2d(-1, -1), hi = Eigen::Vector2d(1, 1);
  Eigen::Vector2d size = (hi - lo).cwiseMax(1e-9 * std::max(1.0, (hi - lo).maxCoeff()));
  if (size.maxCoeff() <= 0) size.setConstant(1.0);
  const Eigen::Vector2d centre = 0.5 * (lo + hi);
  size *= 1.08;  // a margin so curves do not touch the frame
  panel_.pixels_per_unit = std::min(plot_.width / size.x(), plot_.height / size.y());
  const Eigen::Vector2d pixel_centre(plot_.x + 0.5 * plot_.width, plot_.y + 0.5 * plot_.height);
  panel_.origin = pixel_centre - panel_.pixels_per_unit * Eigen::Vector2d(centre.x(), -centre.y());

  // White background, grid, ticks and labels, title.
  cv::rectangle(image_, cell, cv::Scalar(255, 255, 255), cv::FILLED);
  DrawAxes(h_label, v_label);
  if (!title.empty()) {
    int base = 0;
    const cv::Size ts = cv::getTextSize(title, kFont, 1.1 * font_, thick_, &base);
    cv::putText(image_, title, cv::Point(plot_.x + (plot_.width - ts.width) / 2, cell.y + th + 6),
                kFont, 1.1 * font_, kText, thick_, cv::LINE_AA);
  }
}

int Axes::TextHeight() const {
  int base = 0;
  return cv::getTextSize("0", kFont, font_, thick_, &base).height + 4;
}

Eigen::Vector2d Axes::PlotToPixel(const Eigen::Vector2d& hv) const {
  return panel_.origin + panel_.pixels_per_unit * Eigen::Vector2d(hv.x(), -hv.y());
}

Eigen::Vector2d Axes::PixelToPlot(const Eigen::Vector2d& px) const {
  const Eigen::Vector2d d = (px - panel_.origin) / panel_.pixels_per_unit;
  return Eigen::Vector2d(d.x(), -d.y());
}

void Axes::DrawAxes(const std::string& h_label, const std::string& v_label) {
  const int th = TextHeight();
  const Eigen::Vector2d lo = PixelToPlot(Eigen::Vector2d(plot_.x, plot_.y + plot_.height));
  const Eigen::Vector2d hi = PixelToPlot(Eigen::Vector2d(plot_.x + plot_.width, plot_.y));
  const double per_tick = 80.0 * font_ / 0.5;
  const double step_h = NiceStep(hi.x() - lo.x(), std::clamp(plot_.width / per_tick, 3.0, 8.0));
  const double step_v = NiceStep(hi.y() - lo.y(), std::clamp(plot_.height / per_tick, 3.0, 8.0));
  const int tick = std::max(4, th / 3);
  int base = 0;
  for (double h = std::ceil(lo.x() / step_h) * step_h; h <= hi.x() + 1e-9 * step_h; h += step_h) {
    const int x = static_cast<int>(std::lround(PlotToPixel(Eigen::Vector2d(h, 0)).x()));
    cv::line(image_, {x, plot_.y}, {x, plot_.y + plot_.height}, kGrid, 1);
    cv::line(image_, {x, plot_.y + plot_.height}, {x, plot_.y + plot_.height + tick}, kFrame, 1);
    const std::string label = TickLabel(h, step_h);
    const cv::Size ts = cv::getTextSize(label, kFont, font_, 1, &base);
    cv::putText(image_, label, {x - ts.width / 2, plot_.y + plot_.height + tick + th + 2}, kFont,
                font_, kText, 1, cv::LINE_AA);
  }
  for (double v = std::ceil(lo.y() / step_v) * step_v; v <= hi.y() + 1e-9 * step_v; v += step_v) {
    const int y = static_cast<int>(std::lround(PlotToPixel(Eigen::Vector2d(0, v)).y()));
    cv::line(image_, {plot_.x, y}, {plot_.x + plot_.width, y}, kGrid, 1);
    cv::line(image_, {plot_.x - tick, y}, {plot_.x, y}, kFrame, 1);
    const std::string label = TickLabel(v, step_v);
    const cv::Size ts = cv::getTextSize(label, kFont, font_, 1, &base);
    cv::putText(image_, label, {plot_.x - tick - 4 - ts.width, y + ts.height / 2}, kFont, font_,
                kText, 1, cv::LINE_AA);
  }
  cv::rectangle(image_, plot_, kFrame, 1);
  if (!h_label.empty()) {
    const cv::Size ts = cv::getTextSize(h_label, kFont, font_, thick_, &base);
    cv::putText(
        image_, h_label,
        {plot_.x + (plot_.width - ts.width) / 2, plot_.y + plot_.height + tick + 2 * th + 8}, kFont,
        font_, kText, thick_, cv::LINE_AA);
  }
  if (!v_label.empty()) {
    cv::putText(image_, v_label, {cell_.x + 4, plot_.y + plot_.height / 2}, kFont, font_, kText,
                thick_, cv::LINE_AA);
  }
}

cv::Point Axes::ToCv(const Eigen::Vector2d& px) const {
  return cv::Point(static_cast<int>(std::lround((px.x() - plot_.x) * kSub)),
                   static_cast<int>(std::lround((px.y() - plot_.y) * kSub)));
}

bool Axes::Drawable(const Eigen::Vector2d& px) const {
  const double far = 4.0 * std::max(plot_.width, plot_.height);
  return px.allFinite() && std::abs(px.x() - plot_.x) < far && std::abs(px.y() - plot_.y) < far;
}

void Axes::Curve(const Eigen::Matrix2Xd& hv, bool closed, const cv::Scalar& colour, int thickness) {
  // Pixels relative to the plot area, drawn into it: DrawPixelPath's "far" is then Drawable's.
  const Eigen::Vector2d corner(plot_.x, plot_.y);
  Eigen::Matrix2Xd px(2, hv.cols());
  for (int k = 0; k < hv.cols(); ++k) px.col(k) = PlotToPixel(hv.col(k)) - corner;
  cv::Mat roi = image_(plot_);
  DrawPixelPath(roi, px, closed, colour, thickness);
}

void Axes::Segment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const cv::Scalar& colour,
                   int thickness) {
  const Eigen::Vector2d pa = PlotToPixel(a), pb = PlotToPixel(b);
  if (!Drawable(pa) || !Drawable(pb)) return;
  cv::Mat roi = image_(plot_);
  cv::line(roi, ToCv(pa), ToCv(pb), colour, thickness, cv::LINE_AA, kShift);
}

void Axes::Arrow(const Eigen::Vector2d& from_px, const Eigen::Vector2d& to_px,
                 const cv::Scalar& colour, int thickness) {
  if (!Drawable(from_px) || !Drawable(to_px)) return;
  cv::Mat roi = image_(plot_);
  cv::arrowedLine(roi, ToCv(from_px), ToCv(to_px), colour, thickness, cv::LINE_AA, kShift, 0.35);
}

void Axes::Marker(const Eigen::Vector2d& hv, const cv::Scalar& colour, int radius, bool filled) {
  const Eigen::Vector2d px = PlotToPixel(hv);
  if (!Drawable(px)) return;
  cv::Mat roi = image_(plot_);
  cv::circle(roi, ToCv(px), static_cast<int>(radius * kSub), colour, filled ? cv::FILLED : 2,
             cv::LINE_AA, kShift);
}

void Axes::Note(const std::string& text, int line) {
  const int th = TextHeight();
  const cv::Point at(plot_.x + 8, plot_.y + plot_.height - 8 - line * (th + 4));
  int base = 0;
  const cv::Size ts = cv::getTextSize(text, kFont, font_, 1, &base);
  cv::Mat roi =
      image_(cv::Rect(at.x - 3, at.y - ts.height - 3, ts.width + 6, ts.height + base + 5) & plot_);
  roi.setTo(cv::Scalar(255, 255, 255));
  cv::putText(image_, text, at, kFont, font_, kText, 1, cv::LINE_AA);
  notes_.emplace_back(at.x - 3, at.y - ts.height - 3, ts.width + 6, ts.height + base + 5);
}

void Axes::Legend(const std::vector<LegendEntry>& entries, const Eigen::Matrix2Xd& keep_clear) {
  if (entries.empty()) return;
  const int th = TextHeight();
  const int row = th + 8, swatch = 3 * th;
  int base = 0, text_width = 0;
  for (const auto& e : entries)
    text_width = std::max(text_width, cv::getTextSize(e.label, kFont, font_, 1, &base).width);
  const cv::Size box(swatch + text_width + 24, static_cast<int>(entries.size()) * row + 10);
  // The corner where the legend hides the fewest drawn pixels.
  const int pad = 6;
  const std::vector<cv::Point> corners = {
      {plot_.x + plot_.width - box.width - pad, plot_.y + pad},
      {plot_.x + pad, plot_.y + pad},
      {plot_.x + plot_.width - box.width - pad, plot_.y + plot_.height - box.height - pad},
      {plot_.x + pad, plot_.y + plot_.height - box.height - pad}};
  cv::Rect best;
  int best_count = -1;
  for (const auto& c : corners) {
    const cv::Rect r = cv::Rect(c, box) & plot_;
    if (r.area() <= 0) continue;
    cv::Mat grey;
    cv::cvtColor(image_(r), grey, cv::COLOR_BGR2GRAY);
    int count = cv::countNonZero(grey < 200);
    for (const cv::Rect& note : notes_)  // never over a note
      if ((note & r).area() > 0) count += r.area();
    for (int k = 0; k < keep_clear.cols(); ++k) {  // e.g. the Hausdorff witnesses
      const Eigen::Vector2d px = PlotToPixel(keep_clear.col(k));
      const cv::Rect grown(r.x - 16, r.y - 16, r.width + 32, r.height + 32);  // marker radius
      if (px.allFinite() &&
          grown.contains(cv::Point(static_cast<int>(px.x()), static_cast<int>(px.y()))))
        count += r.area();
    }
    if (best_count < 0 || count < best_count) best_count = count, best = r;
  }
  if (best_count < 0) return;
  panel_.legend = Eigen::Vector4i(best.x, best.y, best.width, best.height);
  cv::Mat roi = image_(best);
  cv::Mat white(roi.size(), roi.type(), cv::Scalar(255, 255, 255));
  cv::addWeighted(roi, 0.15, white, 0.85, 0.0, roi);
  cv::rectangle(image_, best, cv::Scalar(180, 180, 180), 1);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const int y = best.y + 5 + static_cast<int>(i) * row + row / 2;
    const cv::Point a(best.x + 8, y), b(best.x + 8 + swatch, y);
    const auto& e = entries[i];
    if (e.marker) {
      cv::circle(image_, (a + b) / 2, std::max(3, th / 3), e.colour, e.filled ? cv::FILLED : 2,
                 cv::LINE_AA);
    } else {
      cv::line(image_, a, b, e.colour, e.thickness, cv::LINE_AA);
    }
    cv::putText(image_, e.label, {b.x + 8, y + th / 2 - 2}, kFont, font_, kText, 1, cv::LINE_AA);
  }
}

void Bounds::Add(const Eigen::Vector2d& p) {
  if (!p.allFinite()) return;
  if (!Valid()) {
    lo = hi = p;
  } else {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
}

void Bounds::Add(const Eigen::Matrix2Xd& points) {
  for (int k = 0; k < points.cols(); ++k) Add(Eigen::Vector2d(points.col(k)));
}

}  // namespace sddt::plot_internal
