// The robot figure (include/sddt/plot.hpp, RenderRobotPlot): the arm at a few instants from the
// side and from above, the tool path on the surface, the joint traces within their limits.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "axes.hpp"
#include "plot_internal.hpp"
#include "sddt/error.hpp"
#include "sddt/projector.hpp"
#include "sddt/plot.hpp"
#include "sddt/policy.hpp"

namespace sddt {
namespace {

using plot_internal::Axes;
using plot_internal::Bounds;
using plot_internal::LegendEntry;
using View = Eigen::Matrix<double, 2, 3>;

const cv::Scalar kOrange(0, 140, 255);  // the tool path

// A distinct colour per joint (OpenCV's rainbow-like map, evenly spaced).
cv::Scalar JointColour(int i, int n) {
  static const cv::Mat lut = [] {
    cv::Mat ramp(1, 256, CV_8UC1), coloured;
    for (int k = 0; k < 256; ++k) ramp.at<unsigned char>(k) = static_cast<unsigned char>(k);
    cv::applyColorMap(ramp, coloured, cv::COLORMAP_TURBO);
    return coloured;
  }();
  const int k = n <= 1 ? 0 : static_cast<int>(std::lround(20 + 215.0 * i / (n - 1)));
  const cv::Vec3b c = lut.at<cv::Vec3b>(0, k);
  return cv::Scalar(c[0], c[1], c[2]);
}

// The arm, the tool path and the learned cycle, seen through `view` (world to plot coordinates).
void DrawArmView(const RobotRun& run, const Eigen::Matrix3Xd& cycle_W, const View& view,
                 const std::string& title, const std::string& h, const std::string& v,
                 cv::Mat& image, const cv::Rect& cell, std::vector<PlotPanel>* out) {
  Bounds bounds;
  bounds.Add(Eigen::Matrix2Xd(view * cycle_W));
  if (run.tool_path_W.cols() > 0) bounds.Add(Eigen::Matrix2Xd(view * run.tool_path_W));
  for (const Eigen::Matrix3Xd& arm : run.arm_W) bounds.Add(Eigen::Matrix2Xd(view * arm));
  Axes ax(image, cell, title, view, bounds, h, v);
  const int w = ax.line();
  ax.Curve(view * cycle_W, true, plot_internal::kRed, w);
  if (run.tool_path_W.cols() >= 2) ax.Curve(view * run.tool_path_W, false, kOrange, w);
  const int instants = static_cast<int>(run.arm_W.size());
  for (int i = 0; i < instants; ++i) {
    const double shade = instants <= 1 ? 0.0 : static_cast<double>(i) / (instants - 1);
    const int grey = static_cast<int>(std::lround(190 - 150 * shade));
    const cv::Scalar colour(grey, grey, grey);
    const Eigen::Matrix2Xd arm = view * run.arm_W[static_cast<std::size_t>(i)];
    ax.Curve(arm, false, colour, w + 2);
    for (Eigen::Index k = 0; k < arm.cols(); ++k) ax.Marker(arm.col(k), colour, w + 1, true);
  }
  std::vector<LegendEntry> legend = {{"learned cycle", plot_internal::kRed, w},
                                     {"tool path", kOrange, w}};
  if (instants > 0) {
    char text[96];
    std::snprintf(text, sizeof text, "arm at t = %.3g .. %.3g s (darker later)",
                  run.arm_times_s.front(), run.arm_times_s.back());
    legend.push_back({text, cv::Scalar(90, 90, 90), w + 2});
  }
  ax.Legend(legend);
  out->push_back(ax.panel());
}

}  // namespace

Plot RenderRobotPlot(const Model& model, const Eigen::Matrix2Xd& sketch, const RobotRun& run,
                     const PlotOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("plot options: " + why);
  const Eigen::Index n = run.positions.rows(), points = run.time_s.size();
  if (run.positions.cols() != points || run.tool_path_W.cols() != points ||
      static_cast<Eigen::Index>(run.joint_names.size()) != n || run.q_min.size() != n ||
      run.q_max.size() != n || run.arm_W.size() != run.arm_times_s.size() || points < 2) {
    throw InputError("robot plot: the run's joint names, positions, times, tool path and limits "
                     "must agree in size (and have at least two points)");
  }
  if (!run.positions.allFinite() || !run.tool_path_W.allFinite() || !run.time_s.allFinite() ||
      !sketch.allFinite()) {
    throw InputError("robot plot: the run or the sketch has non-finite values");
  }
  const Policy policy(model);
  const Eigen::Matrix2Xd learned = policy.LimitCycle(options.cycle_samples);
  const Eigen::Matrix3Xd cycle_W = SurfaceFrame{model.X_WS}.ToWorld(learned);
  cv::Mat image(options.height, options.width, CV_8UC3, cv::Scalar(255, 255, 255));
  Plot plot;
  const int cw = options.width / 2, ch = options.height / 2;
  auto cell = [&](int i) { return cv::Rect((i % 2) * cw, (i / 2) * ch, cw, ch); };

  // 1, 2: the arm from the side and from above.
  const View side = (View() << 1, 0, 0, 0, 0, 1).finished();
  const View top = (View() << 1, 0, 0, 0, 1, 0).finished();
  DrawArmView(run, cycle_W, side, "Arm, side view", "world x (m)", "world z (m)", image, cell(0),
              &plot.panels);
  DrawArmView(run, cycle_W, top, "Arm, top view", "world x (m)", "world y (m)", image, cell(1),
              &plot.panels);

  // 3: the tool path on the surface, over the sketch and the learned cycle.
  {
    const Eigen::Matrix3Xd path_S = model.X_WS.inverse() * run.tool_path_W;
    Eigen::Matrix2Xd path_ab(2, points);
    path_ab.row(0) = path_S.row(0);
    path_ab.row(1) = path_S.row(2);
    Bounds bounds;
    bounds.Add(learned);
    if (sketch.cols() > 0) bounds.Add(sketch);
    bounds.Add(path_ab);
    Axes ax(image, cell(2), "Tool path on the surface", (View() << 1, 0, 0, 0, 0, 1).finished(),
            bounds, "a (m)", "b (m)");
    const int w = ax.line();
    std::vector<LegendEntry> legend;
    if (sketch.cols() > 0) {
      ax.Curve(sketch, true, plot_internal::kGreen, w + 3);
      legend.push_back({"sketch", plot_internal::kGreen, w + 3});
    }
    ax.Curve(learned, true, plot_internal::kRed, w);
    ax.Curve(path_ab, false, kOrange, std::max(1, w - 1));
    ax.Marker(path_ab.col(0), kOrange, w + 3, true);
    legend.push_back({"learned cycle", plot_internal::kRed, w});
    legend.push_back({"tool path (dot: start)", kOrange, w});
    ax.Legend(legend);
    plot.panels.push_back(ax.panel());
  }

  // 4: joint traces, time over the run's duration against the position within the joint's range.
  {
    const double t0 = run.time_s[0], duration = std::max(run.time_s[points - 1] - t0, 1e-12);
    Bounds bounds;
    bounds.Add(Eigen::Vector2d(0.0, -0.05));
    bounds.Add(Eigen::Vector2d(1.0, 1.05));
    char h_label[64];
    std::snprintf(h_label, sizeof h_label, "t / %.4g s", duration);
    Axes ax(image, cell(3), "Joints within their limits", (View() << 1, 0, 0, 0, 0, 1).finished(),
            bounds, h_label, "(q - q_min) / (q_max - q_min)");
    const int w = ax.line();
    ax.Segment({0.0, 0.0}, {1.0, 0.0}, plot_internal::kBlack, w);
    ax.Segment({0.0, 1.0}, {1.0, 1.0}, plot_internal::kBlack, w);
    std::vector<LegendEntry> legend;
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Matrix2Xd trace(2, points);
      const double range = std::max(run.q_max[i] - run.q_min[i], 1e-12);
      for (Eigen::Index k = 0; k < points; ++k) {
        trace(0, k) = (run.time_s[k] - t0) / duration;
        trace(1, k) = (run.positions(i, k) - run.q_min[i]) / range;
      }
      const cv::Scalar colour = JointColour(static_cast<int>(i), static_cast<int>(n));
      ax.Curve(trace, false, colour, std::max(1, w - 1));
      legend.push_back({run.joint_names[static_cast<std::size_t>(i)], colour, w});
    }
    legend.push_back({"limits", plot_internal::kBlack, w});
    ax.Legend(legend);
    plot.panels.push_back(ax.panel());
  }
  plot.image = plot_internal::FromMat(image);
  return plot;
}

}  // namespace sddt
