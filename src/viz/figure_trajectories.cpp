// The trajectories figure (figures.hpp): seeded 3D rollouts around the learned cycle in four views.
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "figures.hpp"
#include "plot_internal.hpp"
#include "sddt/constants.hpp"
#include "sddt/error.hpp"
#include "sddt/rollout.hpp"

namespace sddt::plot_internal {
namespace {

const std::vector<cv::Scalar>& Palette() {
  static const std::vector<cv::Scalar> p = {{180, 105, 255}, {0, 140, 255},  {180, 130, 0},
                                            {40, 90, 140},   {150, 50, 150}, {0, 170, 170},
                                            {120, 120, 120}, {220, 170, 40}};
  return p;
}

}  // namespace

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

}  // namespace sddt::plot_internal
