// RenderOverlay: the learned cycle and a rollout seen through the scene's camera, over the user's
// stroke (include/sddt/plot.hpp).
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "plot_internal.hpp"
#include "sddt/camera.hpp"
#include "sddt/error.hpp"
#include "sddt/projector.hpp"
#include "sddt/plot.hpp"
#include "sddt/policy.hpp"
#include "sddt/rollout.hpp"

namespace sddt {

bool OverlayOptions::IsValid(std::string* why) const {
  if (cycle_samples < 16) {
    if (why) *why = "cycle_samples must be >= 16";
    return false;
  }
  if (!(rollout_periods >= 0) || !std::isfinite(rollout_periods)) {
    if (why) *why = "rollout_periods must be >= 0";
    return false;
  }
  if (!tool_path_W.allFinite()) {
    if (why) *why = "tool_path_W must be finite";
    return false;
  }
  return true;
}

namespace plot_internal {
namespace {

// Pixels of world points through the camera (cv::projectPoints); points behind the camera get
// NaN and visible[k] = false.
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

}  // namespace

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

}  // namespace plot_internal

using plot_internal::kGreen;
using plot_internal::kRed;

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
  if (options.tool_path_W.cols() >= 2) {
    std::vector<bool> visible;
    const Eigen::Matrix2Xd px = plot_internal::ProjectVisible(camera, options.tool_path_W, &visible);
    const cv::Scalar orange(0, 140, 255);
    plot_internal::DrawPixelPath(image, px, false, orange, std::max(1, w - 1));
    if (visible[0])
      cv::circle(image, cv::Point(static_cast<int>(px(0, 0)), static_cast<int>(px(1, 0))), w + 3,
                 orange, cv::FILLED, cv::LINE_AA);
    legend.push_back({"robot tool path (dot: start)", orange});
  } else if (options.rollout_periods > 0) {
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
      SurfaceFrame{model.X_WS}.ToWorld(policy.LimitCycle(options.cycle_samples));
  std::vector<bool> visible;
  const Eigen::Matrix2Xd cycle_px = plot_internal::ProjectVisible(camera, cycle_W, &visible);
  plot_internal::DrawPixelPath(image, cycle_px, true, kRed, w);
  legend.push_back({"learned cycle", kRed});
  plot_internal::DrawOverlayLegend(image, legend);
  return plot_internal::FromMat(image);
}

}  // namespace sddt
