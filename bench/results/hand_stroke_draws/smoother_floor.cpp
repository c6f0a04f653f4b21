// How close the stroke repair's jitter smoother gets to the outline a jittery stroke was drawn
// from, with no other defect in the stroke: the dataset outlines (or circles of radius R, no
// corners and no pixel staircase) sampled every pixel at uneven gaps, one closed lap, Gaussian
// jitter of JITTER px per coordinate, smoothed by the library's SmoothJitter at its own noise
// estimate. Per stroke: the largest distance of the smoothed stroke from the outline and of the
// outline from the smoothed stroke (px), where, and how much the outline turns there (degrees
// over +-6 px of arc). With --fixed H, points where the smoothed stroke turns less than 20
// degrees over +-8 px are re-estimated by one centred local quadratic of half-width H px
// (tricube weights): what a window fixed by hand, not chosen point by point, does on the smooth
// stretches.
//   smoother_floor JITTER DRAWS [--fixed H] [SHAPE|circleR ...]   (every manifest shape by default)
// Built by run.sh beside this file.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "sddt/sketch.hpp"
#include "testing/shapes.hpp"

namespace sddt::internal {  // geometry/jitter_internal.hpp (exported by libsddt_geometry)
double EstimateJitter(const std::vector<Eigen::Vector2d>& closed_curve, bool on_grid);
std::vector<Eigen::Vector2d> SmoothJitter(const std::vector<Eigen::Vector2d>& closed_curve,
                                          double sigma, double max_window);
}  // namespace sddt::internal

using Eigen::Matrix2Xd;
using Eigen::Vector2d;

// The largest distance of a point of p from the closed polyline c, and that point.
double Farthest(const Matrix2Xd& p, const Matrix2Xd& c, Vector2d* where) {
  double worst = 0;
  const Eigen::Index n = c.cols();
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    double best = 1e300;
    for (Eigen::Index k = 0; k < n; ++k) {
      const Vector2d a = c.col(k), d = c.col((k + 1) % n) - a;
      const double t = d.squaredNorm() > 0 ? std::clamp((p.col(i) - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0;
      best = std::min(best, (a + t * d - p.col(i)).squaredNorm());
    }
    if (best > worst) {
      worst = best;
      *where = p.col(i);
    }
  }
  return std::sqrt(worst);
}

// Turning (degrees) of the closed polyline c over +-r of arc around its vertex nearest q.
double Turning(const Matrix2Xd& c, const Vector2d& q, double r) {
  const Eigen::Index n = c.cols();
  Eigen::Index centre = 0;
  for (Eigen::Index k = 1; k < n; ++k)
    if ((c.col(k) - q).squaredNorm() < (c.col(centre) - q).squaredNorm()) centre = k;
  auto walk = [&](int dir) {
    double s = 0;
    Eigen::Index k = centre;
    while (s < r) {
      const Eigen::Index j = ((k + dir) % n + n) % n;
      s += (c.col(j) - c.col(k)).norm();
      k = j;
    }
    return k;
  };
  const Vector2d u = c.col(centre) - c.col(walk(-1)), v = c.col(walk(1)) - c.col(centre);
  return std::acos(std::clamp(u.normalized().dot(v.normalized()), -1.0, 1.0)) * 180 / M_PI;
}

// Point i of the closed curve p moved along the normal onto a centred local quadratic.
Vector2d LocalQuadratic(const std::vector<Vector2d>& p, const std::vector<double>& s, int i, double h) {
  const int n = static_cast<int>(p.size());
  const double length = s.back();
  std::vector<Vector2d> q{p[i]};
  std::vector<double> w{1.0};
  Vector2d ends[2] = {p[i], p[i]};
  for (int dir = -1; dir <= 1; dir += 2)
    for (int k = 1; k < n / 2; ++k) {
      const int j = ((i + dir * k) % n + n) % n;
      double d = dir > 0 ? s[j] - s[i] : s[i] - s[j];
      if (d < 0) d += length;
      if (d >= h) break;
      const double r = d / h, c = 1 - r * r * r;
      q.push_back(p[j]);
      w.push_back(c * c * c);
      ends[dir > 0] = p[j];
    }
  const Vector2d chord = ends[1] - ends[0];
  if (!(chord.norm() > 0)) return p[i];
  const Vector2d t = chord.normalized(), normal(-t.y(), t.x());
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < q.size(); ++k) {
    const double u = (q[k] - p[i]).dot(t) / h;
    const Eigen::Vector3d row(1, u, u * u);
    m += w[k] * row * row.transpose();
    b += w[k] * (q[k] - p[i]).dot(normal) * row;
  }
  return p[i] + m.ldlt().solve(b)(0) * normal;
}

std::vector<Vector2d> FixedOnSmoothStretches(const std::vector<Vector2d>& drawn,
                                             const std::vector<Vector2d>& smoothed, double h) {
  const int n = static_cast<int>(drawn.size());
  std::vector<double> s(n + 1, 0.0);
  for (int k = 0; k < n; ++k) s[k + 1] = s[k] + (drawn[(k + 1) % n] - drawn[k]).norm();
  std::vector<Vector2d> out = smoothed;
  for (int i = 0; i < n; ++i) {
    auto walk = [&](int dir) {
      double d = 0;
      int k = i;
      while (d < 8.0) {
        const int j = ((k + dir) % n + n) % n;
        d += (smoothed[j] - smoothed[k]).norm();
        k = j;
      }
      return k;
    };
    const Vector2d u = smoothed[i] - smoothed[walk(-1)], v = smoothed[walk(1)] - smoothed[i];
    if (!(u.norm() > 0) || !(v.norm() > 0)) continue;
    if (std::acos(std::clamp(u.normalized().dot(v.normalized()), -1.0, 1.0)) * 180 / M_PI < 20)
      out[i] = LocalQuadratic(drawn, s, i, h);
  }
  return out;
}

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s JITTER DRAWS [--fixed H] [SHAPE|circleR ...]\n", argv[0]);
    return 2;
  }
  const double jitter = std::atof(argv[1]);
  const int draws = std::atoi(argv[2]);
  int first = 3;
  double fixed = 0;
  if (argc > 4 && std::strcmp(argv[3], "--fixed") == 0) {
    fixed = std::atof(argv[4]);
    first = 5;
  }
  const std::string dir = "datasets/silhouettes/";  // run from the source root
  std::vector<std::string> names(argv + first, argv + argc);
  if (names.empty()) names = sddt::testing::ManifestNames(dir);
  std::vector<double> worst;
  for (const std::string& name : names) {
    Matrix2Xd outline;
    if (name.rfind("circle", 0) == 0) {
      const double radius = std::atof(name.c_str() + 6);
      const int vertices = 1000;
      outline.resize(2, vertices);
      for (int k = 0; k < vertices; ++k)
        outline.col(k) = Vector2d(250 + radius * std::cos(2 * M_PI * k / vertices),
                                  250 + radius * std::sin(2 * M_PI * k / vertices));
    } else {
      outline = sddt::ReadSketch(dir + name + ".csv").points;
    }
    for (int draw = 0; draw < draws; ++draw) {
      sddt::testing::HandStrokeParams h;
      h.points = static_cast<int>(sddt::Perimeter(outline));
      h.start = 0.2;
      h.seed = 100 + draw;
      h.jitter = jitter;
      const Matrix2Xd stroke = sddt::testing::HandStroke(outline, h);
      std::vector<Vector2d> drawn;  // one lap: the last sample repeats the first's place
      for (Eigen::Index k = 0; k + 1 < stroke.cols(); ++k) drawn.push_back(stroke.col(k));
      const double sigma = sddt::internal::EstimateJitter(drawn, false);
      std::vector<Vector2d> smoothed =
          sddt::internal::SmoothJitter(drawn, sigma, 0.03 * sddt::Perimeter(stroke));
      if (fixed > 0) smoothed = FixedOnSmoothStretches(drawn, smoothed, fixed);
      Matrix2Xd curve(2, static_cast<Eigen::Index>(smoothed.size()));
      for (size_t k = 0; k < smoothed.size(); ++k) curve.col(static_cast<Eigen::Index>(k)) = smoothed[k];
      Vector2d at_curve, at_outline;
      const double from_curve = Farthest(curve, outline, &at_curve);
      const double from_outline = Farthest(outline, curve, &at_outline);
      worst.push_back(std::max(from_curve, from_outline));
      std::printf("%-14s draw %d sigma^ %.3f stroke->outline %.2f at (%.0f, %.0f) turning %3.0f"
                  "  outline->stroke %.2f at (%.0f, %.0f) turning %3.0f\n",
                  name.c_str(), draw, sigma, from_curve, at_curve.x(), at_curve.y(),
                  Turning(outline, at_curve, 6), from_outline, at_outline.x(), at_outline.y(),
                  Turning(outline, at_outline, 6));
    }
  }
  std::sort(worst.begin(), worst.end());
  char window[64] = "";
  if (fixed > 0) std::snprintf(window, sizeof window, ", fixed window %g px", fixed);
  std::printf("jitter %.2f px, %zu strokes%s: worst distance either way, median %.2f px (quartiles "
              "%.2f, %.2f; largest %.2f)\n",
              jitter, worst.size(), window, worst[worst.size() / 2], worst[worst.size() / 4],
              worst[3 * worst.size() / 4], worst.back());
}
