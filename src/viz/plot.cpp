// Figures of a model rendered with OpenCV: axes with ticks and numeric labels, a legend, equal
// aspect, anti-aliased lines on white. See include/sddt/plot.hpp for the colours and layout.
#include "sddt/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sddt/atomic_file.hpp"
#include "plot_internal.hpp"
#include "sddt/base_system.hpp"
#include "sddt/camera.hpp"
#include "sddt/constants.hpp"
#include "sddt/error.hpp"
#include "sddt/policy.hpp"
#include "sddt/rollout.hpp"
#include "sddt/sketch.hpp"

namespace sddt {

// ---------------------------------------------------------------------------------------------
// Image helpers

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

// ---------------------------------------------------------------------------------------------
// Axes: one panel of a figure, mapping plot coordinates (h right, v up) to pixels.

namespace {
constexpr int kShift = 4;  // sub-pixel bits of cv drawing calls
constexpr double kSub = 1 << kShift;
const cv::Scalar kText(40, 40, 40);
const cv::Scalar kFrame(90, 90, 90);
const cv::Scalar kGrid(235, 235, 235);
const int kFont = cv::FONT_HERSHEY_SIMPLEX;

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
  cv::Mat roi = image_(plot_);
  std::vector<cv::Point> run;
  auto flush = [&](bool close_run) {
    if (run.size() >= 2) {
      const std::vector<std::vector<cv::Point>> runs{run};
      cv::polylines(roi, runs, close_run, colour, thickness, cv::LINE_AA, kShift);
    }
    run.clear();
  };
  bool broken = false;
  for (int k = 0; k < hv.cols(); ++k) {
    const Eigen::Vector2d px = PlotToPixel(hv.col(k));
    if (!Drawable(px)) {
      broken = true;
      flush(false);
      continue;
    }
    run.push_back(ToCv(px));
  }
  flush(closed && !broken);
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

}  // namespace plot_internal

// ---------------------------------------------------------------------------------------------
// Options and names

const char* ToString(PlotKind kind) {
  switch (kind) {
    case PlotKind::kCycles:
      return "cycles";
    case PlotKind::kField:
      return "field";
    case PlotKind::kTransport:
      return "transport";
    case PlotKind::kCircles:
      return "circles";
    case PlotKind::kTrajectories:
      return "trajectories";
    case PlotKind::kAll:
      return "all";
  }
  return "?";
}

PlotKind PlotKindFromString(const std::string& name) {
  for (PlotKind k : {PlotKind::kCycles, PlotKind::kField, PlotKind::kTransport, PlotKind::kCircles,
                     PlotKind::kTrajectories, PlotKind::kAll})
    if (name == ToString(k)) return k;
  throw InputError("unknown plot kind '" + name +
                   "' (expected cycles, field, transport, circles, trajectories or all)");
}

bool PlotOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (width < 200 || height < 200 || width > 20000 || height > 20000)
    return fail("width and height must be in [200, 20000] pixels");
  if (cycle_samples < 16) return fail("cycle_samples must be >= 16");
  if (field_arrows < 2 || field_arrows > 500) return fail("field_arrows must be in [2, 500]");
  if (transport_lines < 1) return fail("transport_lines must be >= 1");
  for (double r : circle_radii)
    if (!(r > 0) || !std::isfinite(r)) return fail("circle radii must be positive and finite");
  if (trajectory_starts < 1) return fail("trajectory_starts must be >= 1");
  if (!(trajectory_periods > 0) || !std::isfinite(trajectory_periods))
    return fail("trajectory_periods must be positive");
  return true;
}

bool OverlayOptions::IsValid(std::string* why) const {
  if (cycle_samples < 16) {
    if (why) *why = "cycle_samples must be >= 16";
    return false;
  }
  if (!(rollout_periods >= 0) || !std::isfinite(rollout_periods)) {
    if (why) *why = "rollout_periods must be >= 0";
    return false;
  }
  return true;
}

Image ReadImage(const std::string& path) {
  const cv::Mat mat = cv::imread(path, cv::IMREAD_COLOR);
  if (mat.empty())
    throw InputError(path + ": cannot read the image (missing file or not an image)");
  return plot_internal::FromMat(mat);
}

void WriteImage(const Image& image, const std::string& path) {
  if (image.Empty()) throw InputError(path + ": refusing to write an empty image");
  const std::size_t dot = path.find_last_of('.');
  const std::string ext = dot == std::string::npos ? ".png" : path.substr(dot);
  std::vector<unsigned char> bytes;
  try {
    if (!cv::imencode(ext, plot_internal::ToMat(image), bytes))
      throw InputError(path + ": OpenCV cannot encode an image as '" + ext + "'");
  } catch (const cv::Exception& e) {
    throw InputError(path + ": cannot encode the image as '" + ext + "' (" + e.what() + ")");
  }
  WriteFileAtomically(path, std::string(bytes.begin(), bytes.end()));
}

// ---------------------------------------------------------------------------------------------
// The figures

namespace {

using plot_internal::Axes;
using plot_internal::Bounds;
using plot_internal::LegendEntry;
using View = Eigen::Matrix<double, 2, 3>;

const cv::Scalar kBlue(200, 90, 20);   // base cycle
const cv::Scalar kGreen(40, 160, 40);  // target sketch
const cv::Scalar kRed(30, 30, 220);    // learned cycle
const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kGrey(160, 160, 160);

View SurfaceView() { return (View() << 1, 0, 0, 0, 0, 1).finished(); }

// Everything the panels share, computed once.
struct Scene2 {
  const Model& model;
  Policy policy;
  BaseSystem base;
  Eigen::Matrix2Xd sketch, learned, base_cycle;  // sketch units
  std::optional<CycleEvaluation> evaluation;

  Scene2(const Model& m, const Eigen::Matrix2Xd& s, int samples)
      : model(m), policy(m), base(m.base), sketch(s) {
    learned = policy.LimitCycle(samples);
    base_cycle = FromNormalised(m.normalisation, base.SampleCycle(samples));
    if (sketch.cols() >= 3) evaluation = EvaluateCycle(model, sketch);
  }
  Bounds CycleBounds() const {
    Bounds b;
    b.Add(learned);
    b.Add(sketch);
    return b;
  }
};

// Without a legend (small tiles), the Hausdorff distance goes into the title.
void DrawCycles(const Scene2& s, cv::Mat& image, const cv::Rect& cell,
                std::vector<PlotPanel>* out, const std::string& title = "Cycles on the surface",
                bool with_legend = true) {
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

const std::vector<cv::Scalar>& Palette() {
  static const std::vector<cv::Scalar> p = {{180, 105, 255}, {0, 140, 255},  {180, 130, 0},
                                            {40, 90, 140},   {150, 50, 150}, {0, 170, 170},
                                            {120, 120, 120}, {220, 170, 40}};
  return p;
}

void DrawTrajectories(const Scene2& s, const PlotOptions& o, cv::Mat& image, const cv::Rect& cell,
                      std::vector<PlotPanel>* out) {
  // Seeded starts in normalised coordinates: inside and outside the cycle, off the surface.
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const BaseSystemParams& b = s.model.base;
  RolloutOptions ro;
  ro.duration = o.trajectory_periods * s.policy.Period();
  ro.dt = s.policy.Period() / 150.0;
  std::vector<Trajectory> rollouts;
  for (int i = 0; i < o.trajectory_starts; ++i) {
    const double phi = 2.0 * kPi * (i + 0.5 * unit(rng)) / o.trajectory_starts;
    const double r = (i % 2 == 0 ? 1.4 + 0.5 * unit(rng) : 0.15 + 0.45 * unit(rng)) * b.radius;
    const double y = (unit(rng) < 0.5 ? -1 : 1) * (0.3 + 0.6 * unit(rng)) * b.radius;
    const Eigen::Vector3d u(b.centre.x() + r * std::cos(phi), y, b.centre.y() + r * std::sin(phi));
    try {
      rollouts.push_back(Rollout(s.policy, s.policy.NormalisedToSurface(u), ro).front());
    } catch (const Error&) {
      // A start the network maps somewhere it diverges from is left out, not fatal.
    }
  }
  Eigen::Matrix3Xd cycle3(3, s.learned.cols());
  cycle3.row(0) = s.learned.row(0);
  cycle3.row(1).setZero();
  cycle3.row(2) = s.learned.row(1);

  const double az = 35 * kPi / 180, el = 25 * kPi / 180;
  struct ViewSpec {
    std::string title, h, v;
    View view;
  };
  const std::vector<ViewSpec> views = {
      {"Front (surface plane)", "a", "b", SurfaceView()},
      {"Top", "a", "y", (View() << 1, 0, 0, 0, 1, 0).finished()},
      {"Side", "y", "b", (View() << 0, 1, 0, 0, 0, 1).finished()},
      {"Oblique", "", "",
       (View() << std::cos(az), -std::sin(az), 0, std::sin(el) * std::sin(az),
        std::sin(el) * std::cos(az), std::cos(el))
           .finished()}};
  const int half_w = cell.width / 2, half_h = cell.height / 2;
  for (std::size_t vi = 0; vi < views.size(); ++vi) {
    const ViewSpec& spec = views[vi];
    const cv::Rect sub(cell.x + static_cast<int>(vi % 2) * half_w,
                       cell.y + static_cast<int>(vi / 2) * half_h, half_w, half_h);
    Bounds bounds;
    bounds.Add(Eigen::Matrix2Xd(spec.view * cycle3));
    for (const auto& t : rollouts) bounds.Add(Eigen::Matrix2Xd(spec.view * t.x));
    Axes ax(image, sub, spec.title, spec.view, bounds, spec.h, spec.v);
    const int w = ax.line();
    for (std::size_t i = 0; i < rollouts.size(); ++i) {
      const cv::Scalar& c = Palette()[i % Palette().size()];
      ax.Curve(spec.view * rollouts[i].x, false, c, 1);
      ax.Marker(spec.view * rollouts[i].x.col(0), c, w + 2, true);
    }
    ax.Curve(spec.view * cycle3, true, kRed, w);
    if (spec.h.empty()) {
      // Axis directions of the oblique view, drawn as a small triad.
      const Eigen::Vector4i& r = ax.panel().rect;  // x, y, width, height
      const Eigen::Vector2d o_px(r[0] + 45, r[1] + r[3] - 45);
      const char* names[] = {"a", "y", "b"};
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector2d d(spec.view(0, k), -spec.view(1, k));
        ax.Arrow(o_px, o_px + 30 * d, cv::Scalar(40, 40, 40), 1);
        cv::putText(image, names[k],
                    cv::Point(static_cast<int>(o_px.x() + 40 * d.x()) - 4,
                              static_cast<int>(o_px.y() + 40 * d.y()) + 4),
                    plot_internal::kFontFace(), 0.4, cv::Scalar(40, 40, 40), 1, cv::LINE_AA);
      }
    }
    if (vi == 0)
      ax.Legend({{"limit cycle (y = 0)", kRed, w},
                 {"rollouts", Palette()[0], 1},
                 {"starts", Palette()[1], 1, true, true}});
    out->push_back(ax.panel());
  }
}

void DrawInfo(const Scene2& s, const PlotOptions& o, cv::Mat& image, const cv::Rect& cell) {
  cv::rectangle(image, cell, cv::Scalar(255, 255, 255), cv::FILLED);
  std::vector<std::string> lines;
  lines.push_back("Model");
  lines.push_back("  INN: " + s.model.architecture.Describe());
  char buf[256];
  const BaseSystemParams& b = s.model.base;
  std::snprintf(buf, sizeof buf, "  base: R = %.3g, mu = %.3g, alpha = %.3g, period %.4g", b.radius,
                b.mu, b.alpha, s.policy.Period());
  lines.push_back(buf);
  std::snprintf(buf, sizeof buf, "  normalisation: centre (%.4g, %.4g), scale %.4g",
                s.model.normalisation.centre.x(), s.model.normalisation.centre.y(),
                s.model.normalisation.scale);
  lines.push_back(buf);
  if (s.evaluation) {
    const CycleEvaluation& e = *s.evaluation;
    lines.push_back("Fit to the sketch");
    std::snprintf(buf, sizeof buf, "  sketch: %d points", static_cast<int>(s.sketch.cols()));
    lines.push_back(buf);
    std::snprintf(buf, sizeof buf, "  Hausdorff %.4g = %.2f%% of the bbox diagonal", e.hausdorff,
                  100 * e.hausdorff_normalised);
    lines.push_back(buf);
    std::snprintf(buf, sizeof buf, "  sketch->cycle %.4g, cycle->sketch %.4g", e.sketch_to_cycle,
                  e.cycle_to_sketch);
    lines.push_back(buf);
  }
  if (!s.model.provenance_json.empty()) {
    const nlohmann::json p = nlohmann::json::parse(s.model.provenance_json, nullptr, false);
    if (p.is_object()) {
      lines.push_back("Provenance");
      if (p.contains("sketch") && p["sketch"].is_string())
        lines.push_back("  sketch file: " + p["sketch"].get<std::string>());
      if (p.contains("summary") && p["summary"].is_object()) {
        const auto& sm = p["summary"];
        if (sm.contains("solver") && sm["solver"].is_string())
          lines.push_back("  solver: " + sm["solver"].get<std::string>());
        if (sm.contains("total_time_in_seconds") && sm["total_time_in_seconds"].is_number()) {
          std::snprintf(buf, sizeof buf, "  fit time: %.1f s",
                        sm["total_time_in_seconds"].get<double>());
          lines.push_back(buf);
        }
        if (sm.contains("termination") && sm["termination"].is_string())
          lines.push_back("  termination: " + sm["termination"].get<std::string>());
      }
    }
  }
  lines.push_back("Colours");
  lines.push_back("  blue: base cycle, green: sketch, red: learned cycle");
  (void)o;
  const double font = std::clamp(cell.width / 1000.0, 0.4, 0.7);
  int base = 0;
  const int th = cv::getTextSize("Ag", plot_internal::kFontFace(), font, 1, &base).height + 10;
  int y = cell.y + 2 * th;
  const int max_width = cell.width - 40;
  for (const auto& line : lines) {
    const bool header = line.rfind("  ", 0) != 0;
    // Word-wrap to the cell; continuation lines are indented further.
    std::istringstream words(line);
    std::string word, current = header ? "" : " ";
    auto emit = [&](const std::string& text) {
      cv::putText(image, text, {cell.x + 20, y}, plot_internal::kFontFace(), font,
                  cv::Scalar(40, 40, 40), header ? 2 : 1, cv::LINE_AA);
      y += header ? th + 4 : th;
    };
    while (words >> word) {
      const std::string candidate = current + (current.empty() || current == " " ? "" : " ") + word;
      const int width =
          cv::getTextSize(" " + candidate, plot_internal::kFontFace(), font, 1, &base).width;
      if (width > max_width && current.size() > 1) {
        emit(" " + current);
        current = "     " + word;
      } else {
        current = candidate;
      }
    }
    emit(" " + current);
  }
}

}  // namespace

Eigen::Vector2d PlotPanel::ToPixel(const Eigen::Vector3d& p_S) const {
  const Eigen::Vector2d hv = view * p_S;
  return origin + pixels_per_unit * Eigen::Vector2d(hv.x(), -hv.y());
}

Plot RenderPlot(const Model& model, const Eigen::Matrix2Xd& sketch, const PlotOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("plot options: " + why);
  if (!sketch.allFinite()) throw InputError("plot: the sketch has non-finite points");
  const Scene2 s(model, sketch, options.cycle_samples);
  cv::Mat image(options.height, options.width, CV_8UC3, cv::Scalar(255, 255, 255));
  Plot plot;
  const cv::Rect whole(0, 0, options.width, options.height);
  switch (options.kind) {
    case PlotKind::kCycles:
      // A single cycles figure takes the title in place of the generic one (e.g. a shape name).
      DrawCycles(s, image, whole, &plot.panels,
                 options.title.empty() ? "Cycles on the surface" : options.title, options.legend);
      break;
    case PlotKind::kField:
      DrawField(s, options, image, whole, &plot.panels);
      break;
    case PlotKind::kTransport:
      DrawTransport(s, options, image, whole, &plot.panels);
      break;
    case PlotKind::kCircles:
      DrawCircles(s, options, image, whole, &plot.panels);
      break;
    case PlotKind::kTrajectories:
      DrawTrajectories(s, options, image, whole, &plot.panels);
      break;
    case PlotKind::kAll: {
      int top = 0;
      if (!options.title.empty()) {
        const double font = std::clamp(options.width / 1800.0, 0.5, 1.2);
        int base = 0;
        const cv::Size ts =
            cv::getTextSize(options.title, plot_internal::kFontFace(), font, 2, &base);
        top = ts.height + 24;
        cv::putText(image, options.title, {(options.width - ts.width) / 2, ts.height + 12},
                    plot_internal::kFontFace(), font, cv::Scalar(40, 40, 40), 2, cv::LINE_AA);
      }
      const int cw = options.width / 3, ch = (options.height - top) / 2;
      auto cell = [&](int i) { return cv::Rect((i % 3) * cw, top + (i / 3) * ch, cw, ch); };
      DrawCycles(s, image, cell(0), &plot.panels);
      DrawField(s, options, image, cell(1), &plot.panels);
      DrawTransport(s, options, image, cell(2), &plot.panels);
      DrawCircles(s, options, image, cell(3), &plot.panels);
      DrawTrajectories(s, options, image, cell(4), &plot.panels);
      DrawInfo(s, options, image, cell(5));
      for (int i = 1; i < 3; ++i)  // thin separators between the cells
        cv::line(image, {i * cw, top}, {i * cw, options.height}, cv::Scalar(210, 210, 210), 1);
      cv::line(image, {0, top + ch}, {options.width, top + ch}, cv::Scalar(210, 210, 210), 1);
      break;
    }
  }
  plot.image = plot_internal::FromMat(image);
  return plot;
}

// ---------------------------------------------------------------------------------------------
// Overlay through the scene camera

namespace plot_internal {

Eigen::Matrix2Xd ProjectVisible(const PinholeCamera& camera, const Eigen::Matrix3Xd& p_W,
                                std::vector<bool>* visible) {
  const Eigen::Isometry3d X_CW = camera.X_WC.inverse();
  visible->assign(p_W.cols(), false);
  std::vector<int> keep;
  for (int k = 0; k < p_W.cols(); ++k) {
    const Eigen::Vector3d p_C = X_CW * p_W.col(k);
    if (p_W.col(k).allFinite() && p_C.z() > 1e-9) keep.push_back(k);
  }
  Eigen::Matrix3Xd front(3, keep.size());
  for (std::size_t i = 0; i < keep.size(); ++i) front.col(i) = p_W.col(keep[i]);
  Eigen::Matrix2Xd pixels = Eigen::Matrix2Xd::Constant(2, p_W.cols(), NAN);
  if (keep.empty()) return pixels;
  const Eigen::Matrix2Xd projected = ProjectToImage(camera, front);
  for (std::size_t i = 0; i < keep.size(); ++i) {
    pixels.col(keep[i]) = projected.col(i);
    (*visible)[keep[i]] = true;
  }
  return pixels;
}

void DrawPixelPath(cv::Mat& image, const Eigen::Matrix2Xd& pixels, bool closed,
                   const cv::Scalar& colour, int thickness) {
  const double far = 4.0 * std::max(image.cols, image.rows);
  std::vector<cv::Point> run;
  bool broken = false;
  auto flush = [&](bool close_run) {
    if (run.size() >= 2) {
      const std::vector<std::vector<cv::Point>> runs{run};
      cv::polylines(image, runs, close_run, colour, thickness, cv::LINE_AA, kShift);
    }
    run.clear();
  };
  for (int k = 0; k < pixels.cols(); ++k) {
    const Eigen::Vector2d p = pixels.col(k);
    if (!p.allFinite() || std::abs(p.x()) > far || std::abs(p.y()) > far) {
      broken = true;
      flush(false);
      continue;
    }
    run.emplace_back(static_cast<int>(std::lround(p.x() * kSub)),
                     static_cast<int>(std::lround(p.y() * kSub)));
  }
  flush(closed && !broken);
}

Eigen::Matrix3Xd SurfaceToWorld(const Eigen::Isometry3d& X_WS, const Eigen::Matrix2Xd& ab) {
  Eigen::Matrix3Xd p_S(3, ab.cols());
  p_S.row(0) = ab.row(0);
  p_S.row(1).setZero();
  p_S.row(2) = ab.row(1);
  return X_WS * p_S;
}

void DrawOverlayLegend(cv::Mat& image,
                       const std::vector<std::pair<std::string, cv::Scalar>>& rows) {
  const double font = std::clamp(image.cols / 1600.0, 0.4, 0.8);
  int base = 0;
  const int th = cv::getTextSize("Ag", kFontFace(), font, 1, &base).height + 8;
  int width = 0;
  for (const auto& r : rows)
    width = std::max(width, cv::getTextSize(r.first, kFontFace(), font, 1, &base).width);
  const cv::Rect box(8, 8, width + 3 * th + 20, static_cast<int>(rows.size()) * th + 10);
  const cv::Rect r = box & cv::Rect(0, 0, image.cols, image.rows);
  cv::Mat roi = image(r);
  cv::Mat white(roi.size(), roi.type(), cv::Scalar(255, 255, 255));
  cv::addWeighted(roi, 0.25, white, 0.75, 0.0, roi);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const int y = box.y + 5 + static_cast<int>(i) * th + th / 2;
    cv::line(image, {box.x + 8, y}, {box.x + 8 + 2 * th, y}, rows[i].second, 3, cv::LINE_AA);
    cv::putText(image, rows[i].first, {box.x + 16 + 2 * th, y + th / 3}, kFontFace(), font,
                cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
  }
}

}  // namespace plot_internal

Image RenderOverlay(const Model& model, const Scene& scene, const std::optional<Image>& background,
                    const OverlayOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("overlay options: " + why);
  if (!scene.camera.IsValid(&why)) throw InputError("overlay: invalid camera: " + why);
  const PinholeCamera& camera = scene.camera;
  cv::Mat image;
  if (background) {
    if (background->width != camera.width || background->height != camera.height) {
      throw InputError("overlay: the image is " + std::to_string(background->width) + "x" +
                       std::to_string(background->height) + " but the camera is " +
                       std::to_string(camera.width) + "x" + std::to_string(camera.height));
    }
    image = plot_internal::ToMat(*background);
  } else {
    image = cv::Mat(camera.height, camera.width, CV_8UC3, cv::Scalar(225, 225, 225));
  }
  const Policy policy(model);
  const int w =
      std::max(2, static_cast<int>(std::lround(std::max(camera.width, camera.height) / 500.0)));
  std::vector<std::pair<std::string, cv::Scalar>> legend;
  if (options.draw_sketch && scene.pixels.cols() >= 2) {
    // Wider than the cycle drawn on top, so a close fit shows as a green outline.
    plot_internal::DrawPixelPath(image, scene.pixels, true, kGreen, w + 3);
    legend.push_back({"your sketch", kGreen});
  }
  if (options.rollout_periods > 0) {
    const BaseSystemParams& b = model.base;
    // A start outside the cycle and in front of the surface (towards the camera: y_S points away).
    const Eigen::Vector3d u(b.centre.x() + 1.5 * b.radius, -0.6 * b.radius, b.centre.y());
    RolloutOptions ro;
    ro.duration = options.rollout_periods * policy.Period();
    ro.dt = policy.Period() / 200.0;
    try {
      const Trajectory t = Rollout(policy, policy.NormalisedToSurface(u), ro).front();
      const Eigen::Matrix3Xd p_W = model.X_WS * t.x;
      std::vector<bool> visible;
      const Eigen::Matrix2Xd px = plot_internal::ProjectVisible(camera, p_W, &visible);
      const cv::Scalar orange(0, 140, 255);
      plot_internal::DrawPixelPath(image, px, false, orange, std::max(1, w - 1));
      if (visible[0])
        cv::circle(image, cv::Point(static_cast<int>(px(0, 0)), static_cast<int>(px(1, 0))), w + 3,
                   orange, cv::FILLED, cv::LINE_AA);
      legend.push_back({"rollout (dot: start)", orange});
    } catch (const Error&) {
      // A diverging rollout is left out of the picture.
    }
  }
  const Eigen::Matrix3Xd cycle_W =
      plot_internal::SurfaceToWorld(model.X_WS, policy.LimitCycle(options.cycle_samples));
  std::vector<bool> visible;
  const Eigen::Matrix2Xd cycle_px = plot_internal::ProjectVisible(camera, cycle_W, &visible);
  plot_internal::DrawPixelPath(image, cycle_px, true, kRed, w);
  legend.push_back({"learned cycle", kRed});
  plot_internal::DrawOverlayLegend(image, legend);
  return plot_internal::FromMat(image);
}

}  // namespace sddt
