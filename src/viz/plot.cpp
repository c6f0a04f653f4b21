// RenderPlot: the figure kinds, their options, and the layout of one figure or of the `all` sheet.
// The axes are in axes.cpp, the figures in figures_surface.cpp, figure_trajectories.cpp and
// info_panel.cpp. See include/sddt/plot.hpp for the colours and layout.
#include "sddt/plot.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "figures.hpp"
#include "plot_internal.hpp"
#include "sddt/error.hpp"

namespace sddt {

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

Eigen::Vector2d PlotPanel::ToPixel(const Eigen::Vector3d& p_S) const {
  const Eigen::Vector2d hv = view * p_S;
  return origin + pixels_per_unit * Eigen::Vector2d(hv.x(), -hv.y());
}

using plot_internal::DrawCircles;
using plot_internal::DrawCycles;
using plot_internal::DrawField;
using plot_internal::DrawInfo;
using plot_internal::DrawTrajectories;
using plot_internal::DrawTransport;

Plot RenderPlot(const Model& model, const Eigen::Matrix2Xd& sketch, const PlotOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("plot options: " + why);
  if (!sketch.allFinite()) throw InputError("plot: the sketch has non-finite points");
  const plot_internal::Scene2 s(model, sketch, options.cycle_samples);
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

}  // namespace sddt
