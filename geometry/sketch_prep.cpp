// Preparation of a closed sketch: measures, arc-length resampling, smoothing, normalisation.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "sddt/error.hpp"
#include "sddt/sketch.hpp"

namespace sddt {
namespace {

// Finite and within kMaxExactCoordinate, so that the sums of squares below cannot overflow.
void RequireInRange(const Eigen::Matrix2Xd& p, const char* what) {
  const std::string error = CoordinateRangeError(p, kMaxExactCoordinate);
  if (!error.empty()) throw InputError(std::string(what) + ": " + error);
}

// Cumulative arc length at each vertex plus the closed perimeter at the end (size n + 1).
Eigen::VectorXd Cumulative(const Eigen::Matrix2Xd& closed) {
  const Eigen::Index n = closed.cols();
  Eigen::VectorXd c(n + 1);
  c(0) = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    c(i + 1) = c(i) + (closed.col((i + 1) % n) - closed.col(i)).norm();
  }
  return c;
}

}  // namespace

Eigen::Index FirstPointOutOfRange(const Eigen::Matrix2Xd& points, double limit) {
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    // Written so that NaN fails too.
    if (!(std::abs(points(0, i)) <= limit && std::abs(points(1, i)) <= limit)) {
      return i;
    }
  }
  return -1;
}

std::string CoordinateRangeError(const Eigen::Matrix2Xd& points, double limit) {
  const Eigen::Index i = FirstPointOutOfRange(points, limit);
  if (i < 0) return "";
  char text[200];
  if (!points.col(i).allFinite()) {
    std::snprintf(text, sizeof text, "point %lld is not finite (%g, %g)",
                  static_cast<long long>(i), points(0, i), points(1, i));
  } else {
    std::snprintf(text, sizeof text,
                  "point %lld (%.6g, %.6g) is outside the coordinate range |x|, |y| <= %.0e",
                  static_cast<long long>(i), points(0, i), points(1, i), limit);
  }
  return text;
}

double BoundingBoxDiagonal(const Eigen::Matrix2Xd& points) {
  if (points.cols() == 0) return 0.0;
  return (points.rowwise().maxCoeff() - points.rowwise().minCoeff()).norm();
}

double Perimeter(const Eigen::Matrix2Xd& closed) {
  if (closed.cols() < 2) return 0.0;
  return Cumulative(closed)(closed.cols());
}

double SignedArea(const Eigen::Matrix2Xd& closed) {
  const Eigen::Index n = closed.cols();
  if (n < 3) return 0.0;
  // Shift to the vertex mean first: the shoelace sum of far-from-origin points cancels badly.
  const Eigen::Vector2d o = closed.rowwise().mean();
  double twice = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector2d a = closed.col(i) - o, b = closed.col((i + 1) % n) - o;
    twice += a.x() * b.y() - b.x() * a.y();
  }
  return 0.5 * twice;
}

std::string Orientation(const Eigen::Matrix2Xd& closed) {
  // A (relatively) zero area, e.g. a figure-eight, has no direction: call it ccw rather than let
  // round-off decide.
  const double perimeter = Perimeter(closed);
  return SignedArea(closed) < -1e-12 * perimeter * perimeter ? "cw" : "ccw";
}

Eigen::Vector2d Centroid(const Eigen::Matrix2Xd& closed) {
  const Eigen::Index n = closed.cols();
  if (n == 0) return Eigen::Vector2d::Zero();
  const Eigen::Vector2d o = closed.rowwise().mean();
  double twice = 0.0;
  Eigen::Vector2d weighted = Eigen::Vector2d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector2d a = closed.col(i) - o, b = closed.col((i + 1) % n) - o;
    const double cross = a.x() * b.y() - b.x() * a.y();
    twice += cross;
    weighted += cross * (a + b);
  }
  const double perimeter = Perimeter(closed);
  // A (nearly) zero-area polygon has no meaningful area centroid.
  if (!(std::abs(0.5 * twice) > 1e-12 * perimeter * perimeter)) return o;
  return o + weighted / (3.0 * twice);
}

Eigen::VectorXd ArcLengthParameter(const Eigen::Matrix2Xd& closed) {
  const Eigen::Index n = closed.cols();
  if (n == 0) return Eigen::VectorXd();
  const Eigen::VectorXd c = Cumulative(closed);
  const double perimeter = c(n);
  if (!(perimeter > 0.0)) throw InputError("ArcLengthParameter: the sketch has zero length");
  return c.head(n) / perimeter;
}

namespace {

// The positions of the arc lengths c(end) k / n, k < n, from the cumulative lengths c of a closed
// polyline with a positive perimeter (Cumulative).
std::vector<PolylinePosition> PositionsAlong(const Eigen::VectorXd& c, int n) {
  const Eigen::Index m = c.size() - 1;
  const double perimeter = c(m);
  std::vector<PolylinePosition> out(static_cast<std::size_t>(n));
  Eigen::Index j = 0;
  for (int k = 0; k < n; ++k) {
    const double s = perimeter * k / n;
    // Segment j with c(j) <= s < c(j + 1); zero-length segments are skipped.
    while (j < m - 1 && c(j + 1) <= s) ++j;
    const double length = c(j + 1) - c(j);
    out[static_cast<std::size_t>(k)] = {
        j, length > 0.0 ? std::clamp((s - c(j)) / length, 0.0, 1.0) : 0.0};
  }
  return out;
}

}  // namespace

std::vector<PolylinePosition> EqualArcLengthPositions(const Eigen::Matrix2Xd& closed, int n) {
  if (n < 1) throw InputError("EqualArcLengthPositions: need n >= 1, got " + std::to_string(n));
  if (closed.cols() < 2) throw InputError("EqualArcLengthPositions: need at least 2 points");
  const Eigen::VectorXd c = Cumulative(closed);
  const double perimeter = c(closed.cols());
  if (!(perimeter > 0.0) || !std::isfinite(perimeter)) {
    throw InputError("EqualArcLengthPositions: the polyline's length is not finite and positive");
  }
  return PositionsAlong(c, n);
}

Eigen::Matrix2Xd ResampleByArcLength(const Eigen::Matrix2Xd& closed, int n) {
  if (n < 3) throw InputError("ResampleByArcLength: need n >= 3, got " + std::to_string(n));
  RequireInRange(closed, "ResampleByArcLength");
  const Eigen::Index m = closed.cols();
  if (m < 2) throw InputError("ResampleByArcLength: need at least 2 points");
  const Eigen::VectorXd c = Cumulative(closed);
  if (!(c(m) > 0.0)) throw InputError("ResampleByArcLength: the sketch has zero length");
  const std::vector<PolylinePosition> positions = PositionsAlong(c, n);
  Eigen::Matrix2Xd out(2, n);
  for (int k = 0; k < n; ++k) {
    const auto [j, t] = positions[static_cast<std::size_t>(k)];
    out.col(k) = (1.0 - t) * closed.col(j) + t * closed.col((j + 1) % m);
  }
  return out;
}

Eigen::Matrix2Xd ResampleBySpacing(const Eigen::Matrix2Xd& closed, double spacing) {
  if (!(spacing > 0.0) || !std::isfinite(spacing)) {
    throw InputError("ResampleBySpacing: spacing must be positive and finite, got " +
                     std::to_string(spacing));
  }
  const double count = std::round(Perimeter(closed) / spacing);
  if (!(count < 1e8)) throw InputError("ResampleBySpacing: spacing too small for the sketch");
  return ResampleByArcLength(closed, std::max(3, static_cast<int>(count)));
}

Eigen::Matrix2Xd SmoothClosed(const Eigen::Matrix2Xd& closed, int iterations) {
  const Eigen::Index n = closed.cols();
  if (n < 3 || iterations <= 0) return closed;
  // Taubin's lambda|mu pair: a shrinking step then an inflating one, a low-pass filter that keeps
  // the curve's size (kPB = 1/lambda + 1/mu ~ 0.1).
  constexpr double kLambda = 0.5, kMu = -0.53;
  Eigen::Matrix2Xd p = closed, next(2, n);
  auto step = [&](double factor) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector2d mid = 0.5 * (p.col((i + n - 1) % n) + p.col((i + 1) % n));
      next.col(i) = p.col(i) + factor * (mid - p.col(i));
    }
    p.swap(next);
  };
  for (int it = 0; it < iterations; ++it) {
    step(kLambda);
    step(kMu);
  }
  return p;
}

Eigen::Matrix2Xd GaussianSmoothClosed(const Eigen::Matrix2Xd& closed, double sigma) {
  if (!(sigma >= 0.0) || !std::isfinite(sigma)) {
    throw InputError("GaussianSmoothClosed: sigma must be finite and >= 0, got " +
                     std::to_string(sigma));
  }
  const Eigen::Index n = closed.cols();
  const double sigma_samples = sigma * n / std::max(Perimeter(closed), 1e-12);
  // Clamped before the cast: a zero-length curve makes sigma_samples huge.
  const Eigen::Index half =
      static_cast<Eigen::Index>(std::min(static_cast<double>(n / 2), std::ceil(3 * sigma_samples)));
  if (half < 1) return closed;
  std::vector<double> weights(2 * half + 1);
  double total = 0;
  for (Eigen::Index k = -half; k <= half; ++k) {
    weights[k + half] = std::exp(-0.5 * (k * k) / (sigma_samples * sigma_samples));
    total += weights[k + half];
  }
  Eigen::Matrix2Xd out = Eigen::Matrix2Xd::Zero(2, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index k = -half; k <= half; ++k) {
      out.col(i) += weights[k + half] / total * closed.col(((i + k) % n + n) % n);
    }
  }
  return out;
}

Normalisation NormaliseSketch(const Eigen::Matrix2Xd& closed) {
  RequireInRange(closed, "NormaliseSketch");
  if (closed.cols() < 3) throw InputError("NormaliseSketch: need at least 3 points");
  Normalisation normalisation;
  normalisation.centre = Centroid(closed);
  const int n = static_cast<int>(std::clamp<Eigen::Index>(2 * closed.cols(), 256, 100000));
  const Eigen::Matrix2Xd resampled = ResampleByArcLength(closed, n);
  normalisation.scale = (resampled.colwise() - normalisation.centre).colwise().norm().mean();
  if (!(normalisation.scale > 0.0) || !std::isfinite(normalisation.scale)) {
    throw InputError("NormaliseSketch: the sketch has zero size");
  }
  return normalisation;
}

Eigen::Matrix2Xd ToNormalised(const Normalisation& normalisation, const Eigen::Matrix2Xd& points) {
  return (points.colwise() - normalisation.centre) / normalisation.scale;
}

Eigen::Matrix2Xd FromNormalised(const Normalisation& normalisation, const Eigen::Matrix2Xd& u) {
  return (normalisation.scale * u).colwise() + normalisation.centre;
}

}  // namespace sddt
