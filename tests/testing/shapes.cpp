#include "testing/shapes.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <random>
#include <vector>

#include "sddt/sketch.hpp"

namespace sddt::testing {
namespace {
constexpr double kPi = 3.14159265358979323846;
}

std::vector<std::string> ManifestNames(const std::string& dataset_dir) {
  std::vector<std::string> names;
  std::ifstream in(dataset_dir + "/manifest.csv");
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line))
    if (!line.empty()) names.push_back(line.substr(0, line.find(',')));
  return names;
}

Eigen::Matrix2Xd Ellipse(double a, double b, int n, double phase, const Eigen::Vector2d& centre) {
  Eigen::Matrix2Xd p(2, n);
  for (int k = 0; k < n; ++k) {
    const double t = phase + 2.0 * kPi * k / n;
    p.col(k) = centre + Eigen::Vector2d(a * std::cos(t), b * std::sin(t));
  }
  return p;
}

Eigen::Matrix2Xd Circle(double r, int n, double phase, const Eigen::Vector2d& centre) {
  return Ellipse(r, r, n, phase, centre);
}

Eigen::Matrix2Xd RoundedSquare(double half_side, double corner_radius, int n) {
  const double h = half_side, rc = std::clamp(corner_radius, 0.0, half_side);
  const double straight = 2.0 * (h - rc);  // length of each straight side
  const double arc = 0.5 * kPi * rc;       // length of each corner
  const double side = straight + arc;
  const double perimeter = 4.0 * side;
  Eigen::Matrix2Xd p(2, n);
  for (int k = 0; k < n; ++k) {
    const double s = perimeter * k / n;
    const int q =
        std::min(3, static_cast<int>(s / side));  // quarter: 0 right, 1 top, 2 left, 3 bottom
    const double u = s - q * side;
    // Local frame of quarter q: side runs along direction d from the start point, corner centre c.
    const double angle = 0.5 * kPi * q;
    const Eigen::Vector2d out(std::cos(angle), std::sin(angle));     // outward normal of the side
    const Eigen::Vector2d along(-std::sin(angle), std::cos(angle));  // ccw tangent
    Eigen::Vector2d point;
    if (u <= straight) {
      point = h * out + (-(h - rc) + u) * along;
    } else {
      const double phi = (u - straight) / std::max(rc, 1e-300);
      const Eigen::Vector2d c = (h - rc) * out + (h - rc) * along;
      point = c + rc * (std::cos(phi) * out + std::sin(phi) * along);
    }
    p.col(k) = point;
  }
  return p;
}

Eigen::Matrix2Xd Star(int tips, double r_outer, double r_inner, int points_per_edge) {
  const int corners = 2 * tips;
  std::vector<Eigen::Vector2d> c(corners);
  for (int k = 0; k < corners; ++k) {
    const double t = kPi * k / tips;
    const double r = (k % 2 == 0) ? r_outer : r_inner;
    c[k] = Eigen::Vector2d(r * std::cos(t), r * std::sin(t));
  }
  Eigen::Matrix2Xd p(2, corners * points_per_edge);
  for (int k = 0; k < corners; ++k) {
    for (int j = 0; j < points_per_edge; ++j) {
      const double f = static_cast<double>(j) / points_per_edge;
      p.col(k * points_per_edge + j) = (1.0 - f) * c[k] + f * c[(k + 1) % corners];
    }
  }
  return p;
}

Eigen::Matrix2Xd FigureEight(int n) {
  Eigen::Matrix2Xd p(2, n);
  for (int k = 0; k < n; ++k) {
    const double t = 2.0 * kPi * (k + 0.5) / n;
    p.col(k) = Eigen::Vector2d(std::sin(t), std::sin(t) * std::cos(t));
  }
  return p;
}

Eigen::Matrix2Xd TouchingLoop() {
  Eigen::Matrix2Xd p(2, 11);
  p << 0, 4, 4, 3, 2, 1, 0, 0, 0, 0, 0,  //
      0, 0, 4, 4, 0, 4, 4, 3, 2, 1, 0.5;
  return p;
}

Eigen::Matrix2Xd SpiralCrossingChord(int n) {
  const double t_end = 2.0 * kPi + 0.3;
  Eigen::Matrix2Xd p(2, n);
  for (int k = 0; k < n; ++k) {
    const double t = t_end * k / (n - 1);
    const double r = 1.0 + 0.01 * t / (2.0 * kPi);
    p.col(k) = Eigen::Vector2d(r * std::cos(t), r * std::sin(t));
  }
  return p;
}

Eigen::Matrix2Xd CollinearPoints(int n) {
  Eigen::Matrix2Xd p(2, n);
  for (int k = 0; k < n; ++k) {
    const double f = static_cast<double>(k) / std::max(1, n - 1);
    p.col(k) = Eigen::Vector2d(f, 0.5 * f);
  }
  return p;
}

Eigen::Matrix2Xd BoxPoints(int n, double lo, double hi, unsigned seed) {
  std::uint64_t state = 0x9E3779B97F4A7C15ull ^ seed;
  auto next = [&state]() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  Eigen::Matrix2Xd p(2, n);
  for (int k = 0; k < n; ++k) {
    const double x = next();
    const double y = next();
    p.col(k) = Eigen::Vector2d(lo + (hi - lo) * x, lo + (hi - lo) * y);
  }
  return p;
}

Eigen::Matrix2Xd Transformed(const Eigen::Matrix2Xd& points, double s,
                             const Eigen::Vector2d& offset) {
  return (s * points).colwise() + offset;
}

Eigen::Matrix2Xd Reversed(const Eigen::Matrix2Xd& points) { return points.rowwise().reverse(); }

namespace {

// The closed polygon through `corners` with each side subdivided into pieces about `spacing` long.
Eigen::Matrix2Xd Subdivided(const std::vector<Eigen::Vector2d>& corners, double spacing) {
  std::vector<Eigen::Vector2d> points;
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const Eigen::Vector2d& a = corners[i];
    const Eigen::Vector2d& b = corners[(i + 1) % corners.size()];
    const int pieces = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing)));
    for (int k = 0; k < pieces; ++k) points.push_back(a + (b - a) * (double(k) / pieces));
  }
  Eigen::Matrix2Xd out(2, static_cast<Eigen::Index>(points.size()));
  for (std::size_t k = 0; k < points.size(); ++k) out.col(static_cast<Eigen::Index>(k)) = points[k];
  return out;
}

}  // namespace

Eigen::Matrix2Xd NarrowChannelC(double channel_fraction, double spacing) {
  const double outer = 1.0, inner = 0.5;
  const double half = 0.5 * channel_fraction * 2.0 * std::sqrt(2.0) * outer;
  const double a_out = std::asin(half / outer), a_in = std::asin(half / inner);
  std::vector<Eigen::Vector2d> corners;
  // Outer arc ccw from the channel's upper wall round to its lower wall.
  const int outer_pieces = static_cast<int>(std::ceil(2.0 * kPi * outer / spacing));
  for (int k = 0; k <= outer_pieces; ++k) {
    const double t = a_out + (2.0 * kPi - 2.0 * a_out) * k / outer_pieces;
    corners.emplace_back(outer * std::cos(t), outer * std::sin(t));
  }
  // The lower wall in to the hole, the hole's rim clockwise, the upper wall out.
  const int inner_pieces = static_cast<int>(std::ceil(2.0 * kPi * inner / spacing));
  for (int k = 0; k <= inner_pieces; ++k) {
    const double t = (2.0 * kPi - a_in) - (2.0 * kPi - 2.0 * a_in) * k / inner_pieces;
    corners.emplace_back(inner * std::cos(t), inner * std::sin(t));
  }
  return Subdivided(corners, spacing);
}

Eigen::Matrix2Xd Comb(int teeth, double tooth_width, double tooth_length, double spacing) {
  const double bar = 0.2;
  const double gap = (1.0 - teeth * tooth_width) / std::max(1, teeth - 1);
  std::vector<Eigen::Vector2d> corners = {{0.0, 0.0}, {1.0, 0.0}};
  for (int k = 0; k < teeth; ++k) {
    const double right = 1.0 - k * (tooth_width + gap), left = right - tooth_width;
    corners.emplace_back(right, bar + tooth_length);
    corners.emplace_back(left, bar + tooth_length);
    if (k + 1 < teeth) {
      corners.emplace_back(left, bar);
      corners.emplace_back(left - gap, bar);
    }
  }
  return Subdivided(corners, spacing);
}

HandStrokeParams FitStudyHandStroke(const Eigen::Matrix2Xd& outline, double jitter, unsigned seed) {
  HandStrokeParams h;
  h.points = static_cast<int>(Perimeter(outline));
  h.start = 0.2;
  h.seed = seed;
  h.overshoot = 0.04;
  h.jitter = jitter;
  h.hesitation_at = 0.3;
  h.spike = 3.0;
  return h;
}

Eigen::Matrix2Xd HandStroke(const Eigen::Matrix2Xd& outline, const HandStrokeParams& params,
                            Eigen::Vector2d* spike_tip) {
  const Eigen::Index n = outline.cols();
  std::vector<double> s(static_cast<size_t>(n) + 1, 0.0);
  for (Eigen::Index k = 0; k < n; ++k)
    s[static_cast<size_t>(k) + 1] =
        s[static_cast<size_t>(k)] + (outline.col((k + 1) % n) - outline.col(k)).norm();
  const double perimeter = s.back();
  auto at = [&](double a) {
    a = std::fmod(a, perimeter);
    if (a < 0) a += perimeter;
    const auto it = std::upper_bound(s.begin(), s.end(), a);
    const Eigen::Index k =
        std::min<Eigen::Index>(static_cast<Eigen::Index>(it - s.begin()) - 1, n - 1);
    const double seg = s[static_cast<size_t>(k) + 1] - s[static_cast<size_t>(k)];
    const double t = seg > 0 ? (a - s[static_cast<size_t>(k)]) / seg : 0.0;
    return Eigen::Vector2d(outline.col(k) + t * (outline.col((k + 1) % n) - outline.col(k)));
  };
  std::mt19937_64 rng(params.seed);
  std::lognormal_distribution<double> gap(0.0, 0.5);
  std::normal_distribution<double> noise(0.0, 1.0);
  const double run = (1.0 + params.overshoot - params.undershoot) * perimeter;
  std::vector<double> arcs{0.0};
  for (int k = 1; k < params.points; ++k) arcs.push_back(arcs.back() + gap(rng));
  for (double& a : arcs) a = params.start * perimeter + a * run / arcs.back();
  std::vector<Eigen::Vector2d> stroke;
  const int hesitation =
      params.hesitation_at >= 0 ? static_cast<int>(params.hesitation_at * params.points) : -1;
  const int spike = params.spike > 0 ? static_cast<int>(params.spike_at * params.points) : -1;
  for (int k = 0; k < params.points; ++k) {
    const double a = arcs[static_cast<size_t>(k)];
    const Eigen::Vector2d p = at(a) + params.jitter * Eigen::Vector2d(noise(rng), noise(rng));
    stroke.push_back(p);
    if (k == hesitation) {
      for (int h = 0; h < 20; ++h)
        stroke.push_back(
            p + 0.4 * Eigen::Vector2d(noise(rng), noise(rng)).cwiseMax(-1.0).cwiseMin(1.0));
    }
    if (k == spike) {
      const Eigen::Vector2d tangent = (at(a + 0.5) - at(a - 0.5)).normalized();
      const Eigen::Vector2d normal(tangent.y(), -tangent.x());  // outward for a ccw outline
      stroke.push_back(p + params.spike * normal + 0.15 * tangent);
      if (spike_tip != nullptr) *spike_tip = stroke.back();
      stroke.push_back(p + 0.3 * tangent);
    }
  }
  Eigen::Matrix2Xd out(2, static_cast<Eigen::Index>(stroke.size()));
  for (size_t k = 0; k < stroke.size(); ++k) out.col(static_cast<Eigen::Index>(k)) = stroke[k];
  return out;
}

}  // namespace sddt::testing
