// Distance queries (AABB tree, kd-tree) against brute force; gradients against finite
// differences; Hausdorff distances against analytic answers and dense sampling.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "sddt/error.hpp"
#include "sddt/polyline_distance.hpp"
#include "sddt/sketch.hpp"
#include "testing/shapes.hpp"

namespace sddt {
namespace {

constexpr double kPi = 3.14159265358979323846;

double SegmentDistance(const Eigen::Vector2d& q, const Eigen::Vector2d& a,
                       const Eigen::Vector2d& b) {
  const double t = std::clamp((q - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
  return (q - (a + t * (b - a))).norm();
}
double BruteDistance(const Eigen::Vector2d& q, const Eigen::Matrix2Xd& closed) {
  double best = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < closed.cols(); ++i) {
    best = std::min(best, SegmentDistance(q, closed.col(i), closed.col((i + 1) % closed.cols())));
  }
  return best;
}
// Lower bound of the directed Hausdorff distance by dense sampling of the source polyline.
double DenseDirected(const Eigen::Matrix2Xd& from, const Eigen::Matrix2Xd& to, int per_segment) {
  double best = 0;
  for (Eigen::Index i = 0; i < from.cols(); ++i) {
    const Eigen::Vector2d a = from.col(i), b = from.col((i + 1) % from.cols());
    for (int k = 0; k < per_segment; ++k) {
      best = std::max(best, BruteDistance(a + (b - a) * (double(k) / per_segment), to));
    }
  }
  return best;
}

TEST(PolylineDistance, MatchesBruteForceOnRandomQueries) {
  for (const double scale : {1.0, 1e-6, 1e9}) {
    const Eigen::Matrix2Xd star = testing::Transformed(testing::Star(7, 1.0, 0.4, 5), scale,
                                                       Eigen::Vector2d(2 * scale, -scale));
    const PolylineDistance tree(star);
    EXPECT_EQ(tree.num_segments(), star.cols());
    const Eigen::Matrix2Xd q = testing::BoxPoints(500, -1.5 * scale, 3.5 * scale, 7);
    Eigen::VectorXd d;
    Eigen::Matrix2Xd closest, gradient;
    Eigen::VectorXi segment;
    tree.Query(q, &d, &closest, &gradient, &segment);
    ASSERT_EQ(d.size(), 500);
    for (int k = 0; k < 500; ++k) {
      const double brute = BruteDistance(q.col(k), star);
      EXPECT_NEAR(d(k), brute, 1e-12 * scale) << k;
      EXPECT_NEAR((q.col(k) - closest.col(k)).norm(), d(k), 1e-12 * scale);
      const int s = segment(k);
      ASSERT_GE(s, 0);
      ASSERT_LT(s, star.cols());
      EXPECT_LT(SegmentDistance(closest.col(k), star.col(s), star.col((s + 1) % star.cols())),
                1e-12 * scale);
      EXPECT_NEAR(gradient.col(k).norm(), 1.0, 1e-12);
    }
  }
}

TEST(PolylineDistance, GradientMatchesFiniteDifferences) {
  const Eigen::Matrix2Xd e = testing::Ellipse(2.0, 1.0, 90);
  const PolylineDistance tree(e);
  const Eigen::Matrix2Xd q = testing::BoxPoints(300, -3.0, 3.0, 11);
  Eigen::VectorXd d;
  Eigen::Matrix2Xd gradient;
  tree.Query(q, &d, nullptr, &gradient);
  const double h = 1e-7;
  int checked = 0;
  for (int k = 0; k < q.cols(); ++k) {
    if (d(k) < 1e-3) continue;
    Eigen::Vector2d fd;
    for (int axis = 0; axis < 2; ++axis) {
      Eigen::Vector2d plus = q.col(k), minus = q.col(k);
      plus(axis) += h;
      minus(axis) -= h;
      fd(axis) = (tree.Distance(plus) - tree.Distance(minus)) / (2 * h);
    }
    EXPECT_LT((fd - gradient.col(k)).norm(), 1e-6) << "query " << k << " d " << d(k);
    ++checked;
  }
  EXPECT_GT(checked, 250);
}

TEST(PolylineDistance, OnTheCurveAndDegenerateInput) {
  const Eigen::Matrix2Xd c = testing::Circle(1.0, 16);
  const PolylineDistance tree(c);
  Eigen::VectorXd d;
  Eigen::Matrix2Xd gradient;
  Eigen::VectorXi segment;
  tree.Query(c, &d, nullptr, &gradient, &segment);
  EXPECT_EQ(d.maxCoeff(), 0.0);
  EXPECT_EQ(gradient.cwiseAbs().maxCoeff(), 0.0);  // zero gradient where d == 0
  const Eigen::Vector2d mid = 0.5 * (c.col(3) + c.col(4));
  int s = -1;
  EXPECT_LT(tree.Distance(mid, nullptr, &s), 1e-15);
  EXPECT_EQ(s, 3);
  // Repeated points (zero-length segments) are fine; a single repeated point is a point.
  Eigen::Matrix2Xd dup(2, 4);
  dup << 0, 1, 1, 0,  //
      0, 0, 0, 1;
  EXPECT_NEAR(PolylineDistance(dup).Distance(Eigen::Vector2d(1, 1)), std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(PolylineDistance(Eigen::Matrix2Xd::Ones(2, 3)).Distance(Eigen::Vector2d(4, 5)), 5.0,
              1e-15);
  EXPECT_THROW(PolylineDistance(Eigen::Matrix2Xd::Zero(2, 1)), InputError);
  Eigen::Matrix2Xd nan = c;
  nan(0, 2) = NAN;
  EXPECT_THROW(PolylineDistance{nan}, InputError);
  // Moved-from trees stay usable through the new owner.
  PolylineDistance moved = PolylineDistance(c);
  EXPECT_NEAR(moved.Distance(Eigen::Vector2d::Zero()), std::cos(kPi / 16), 1e-15);
}

TEST(PointSetNearest, MatchesBruteForce) {
  const Eigen::Matrix2Xd pts = testing::BoxPoints(400, -1, 1, 3);
  const PointSetNearest nearest(pts);
  const Eigen::Matrix2Xd q = testing::BoxPoints(300, -1.5, 1.5, 4);
  Eigen::VectorXd d;
  Eigen::VectorXi index;
  nearest.Query(q, &d, &index);
  for (int k = 0; k < q.cols(); ++k) {
    const double brute = (pts.colwise() - q.col(k)).colwise().norm().minCoeff();
    EXPECT_NEAR(d(k), brute, 1e-15);
    EXPECT_NEAR((pts.col(index(k)) - q.col(k)).norm(), brute, 1e-15);
  }
  EXPECT_THROW(PointSetNearest(Eigen::Matrix2Xd(2, 0)), InputError);
}

TEST(Hausdorff, ConcentricCirclePolygonsGiveTheRadiusDifference) {
  const int n = 128;
  const double tolerance = 1e-9;
  const Eigen::Matrix2Xd a = testing::Circle(1.0, n), b = testing::Circle(1.01, n);
  const HausdorffResult same = HausdorffPolylines(a, b, tolerance);
  EXPECT_NEAR(same.value, 0.01, tolerance + 1e-14);
  // a's vertices and edges see b's edges at 0.01 cos(pi / n); b's vertices see a's vertices at
  // 0.01.
  EXPECT_NEAR(same.a_to_b, 0.01 * std::cos(kPi / n), tolerance + 1e-14);
  EXPECT_NEAR(same.b_to_a, 0.01, tolerance + 1e-14);
  EXPECT_LE(same.error_bound, tolerance);
  EXPECT_NEAR((same.witness_a - same.witness_b).norm(), same.value, 1e-14);

  // Rotated by half a step: the farthest point of b is a vertex, its nearest on a an edge midpoint.
  const Eigen::Matrix2Xd c = testing::Circle(1.01, n, kPi / n);
  const HausdorffResult shifted = HausdorffPolylines(a, c, tolerance);
  const double expected = 1.01 - std::cos(kPi / n);
  EXPECT_NEAR(shifted.value, expected, tolerance + 1e-14);
  EXPECT_NEAR(shifted.b_to_a, expected, tolerance + 1e-14);
  // a's edge midpoints face c's vertices: cos(pi / n) (1.01 - cos(pi / n)) to c's edge lines.
  EXPECT_NEAR(shifted.a_to_b, std::cos(kPi / n) * (1.01 - std::cos(kPi / n)), tolerance + 1e-14);
  EXPECT_NEAR(shifted.witness_b.norm(), 1.01, 1e-12);
  EXPECT_NEAR(shifted.witness_a.norm(), std::cos(kPi / n), 1e-12);
  // Symmetric.
  const HausdorffResult reverse = HausdorffPolylines(c, a, tolerance);
  EXPECT_NEAR(reverse.value, shifted.value, 1e-15);
  EXPECT_NEAR(reverse.a_to_b, shifted.b_to_a, 1e-15);
  EXPECT_THROW(HausdorffPolylines(a, c, 0.0), InputError);
}

TEST(Hausdorff, PolylinesAgreeWithDenseSampling) {
  const Eigen::Matrix2Xd star = testing::Star(5, 1.2, 0.5, 2);
  const Eigen::Matrix2Xd ellipse = testing::Ellipse(1.0, 0.8, 37, 0.2, Eigen::Vector2d(0.1, 0));
  const double tolerance = 1e-6;
  const HausdorffResult h = HausdorffPolylines(star, ellipse, tolerance);
  const int per_segment = 150;  // spacing <= 0.003: dense values within 0.0015 of the truth
  const double ab = DenseDirected(star, ellipse, per_segment);
  const double ba = DenseDirected(ellipse, star, per_segment);
  // Dense sampling is a lower bound within half its spacing of the truth; the result is within
  // `tolerance` below the truth.
  EXPECT_GE(h.a_to_b + tolerance, ab);
  EXPECT_GE(h.b_to_a + tolerance, ba);
  EXPECT_NEAR(h.a_to_b, ab, 3e-3);
  EXPECT_NEAR(h.b_to_a, ba, 3e-3);
  EXPECT_DOUBLE_EQ(h.value, std::max(h.a_to_b, h.b_to_a));
  EXPECT_LE(h.error_bound, tolerance);
  EXPECT_NEAR(BruteDistance(h.witness_a, star), 0.0, 1e-12);
  EXPECT_NEAR(BruteDistance(h.witness_b, ellipse), 0.0, 1e-12);
  EXPECT_NEAR((h.witness_a - h.witness_b).norm(), h.value, 1e-12);
}

TEST(Hausdorff, PointsToPolyline) {
  const Eigen::Matrix2Xd e = testing::Ellipse(2.0, 1.0, 50);
  // The vertices against their own polygon: points -> polyline is 0; polyline -> points is the
  // distance of the longest edge's midpoint to its ends.
  const HausdorffResult self = HausdorffPointsToPolyline(e, e);
  EXPECT_EQ(self.a_to_b, 0.0);
  double half_longest = 0;
  for (int i = 0; i < e.cols(); ++i) {
    half_longest = std::max(half_longest, 0.5 * (e.col((i + 1) % e.cols()) - e.col(i)).norm());
  }
  EXPECT_NEAR(self.b_to_a, half_longest, 1e-9);
  EXPECT_NEAR(self.value, half_longest, 1e-9);
  // Points off the curve: the exact part is the largest point distance.
  Eigen::Matrix2Xd pts = testing::Ellipse(2.3, 1.0, 20);
  const HausdorffResult off = HausdorffPointsToPolyline(pts, e);
  double largest = 0;
  for (int i = 0; i < pts.cols(); ++i) largest = std::max(largest, BruteDistance(pts.col(i), e));
  EXPECT_NEAR(off.a_to_b, largest, 1e-13);
  EXPECT_GE(off.b_to_a + 1e-9, DenseDirected(e, pts, 50) - 1e-15);
}

// Every vertex of `simplified` is a vertex of `closed`, in the same order, starting at the first.
bool Same(const Eigen::Matrix2Xd& a, const Eigen::Matrix2Xd& b) {
  return a.cols() == b.cols() && a == b;
}

bool IsOrderedSubset(const Eigen::Matrix2Xd& simplified, const Eigen::Matrix2Xd& closed) {
  Eigen::Index j = 0;
  for (Eigen::Index i = 0; i < simplified.cols(); ++i, ++j) {
    while (j < closed.cols() && closed.col(j) != simplified.col(i)) ++j;
    if (j == closed.cols()) return false;
  }
  return simplified.col(0) == closed.col(0);
}

TEST(SimplifyClosedPolyline, StaysWithinTheToleranceBothWays) {
  // A dense five-lobed curve with fine ripples: detail at every scale the tolerances cut at.
  const int n = 60000;
  Eigen::Matrix2Xd dense(2, n);
  for (int i = 0; i < n; ++i) {
    const double t = 2.0 * kPi * i / n;
    const double r = 1.0 + 0.3 * std::cos(5 * t) + 0.002 * std::sin(97 * t);
    dense.col(i) << r * std::cos(t), r * std::sin(t);
  }
  Eigen::Index previous = n + 1;
  for (const double tolerance : {1e-6, 1e-4, 1e-2}) {
    const Eigen::Matrix2Xd s = SimplifyClosedPolyline(dense, tolerance);
    EXPECT_TRUE(IsOrderedSubset(s, dense)) << tolerance;
    EXPECT_LT(s.cols(), previous) << tolerance;  // a coarser tolerance keeps fewer vertices
    previous = s.cols();
    const HausdorffResult h = HausdorffPolylines(s, dense, 1e-9);
    EXPECT_LE(h.value, tolerance + 1e-9) << tolerance;
    // And it is not simply the input: most vertices go even at the finest tolerance.
    EXPECT_LT(s.cols(), n / 4) << tolerance;
  }
  // At 1e-2 the ripples (amplitude 2e-3) are gone but the lobes stay.
  const Eigen::Matrix2Xd coarse = SimplifyClosedPolyline(dense, 1e-2);
  EXPECT_GT(coarse.cols(), 10);
  EXPECT_LT(coarse.cols(), 200);
}

TEST(SimplifyClosedPolyline, KeepsAVertexThatOvershootsItsChord) {
  // The stroke runs out to (2, 0) and back to (1, 0) along the same line: on the chord's line
  // but 1 away from the chord segment, so it must stay.
  Eigen::Matrix2Xd p(2, 6);
  p << 0, 1, 2, 1, 1, 0,  //
      0, 0, 0, 0, 1, 1;
  const Eigen::Matrix2Xd s = SimplifyClosedPolyline(p, 0.1);
  bool kept = false;
  for (Eigen::Index i = 0; i < s.cols(); ++i) kept |= s.col(i) == Eigen::Vector2d(2, 0);
  EXPECT_TRUE(kept);
  EXPECT_LE(HausdorffPolylines(s, p, 1e-12).value, 0.1);
  EXPECT_TRUE(IsOrderedSubset(s, p));
}

TEST(SimplifyClosedPolyline, SmallInputAndBadTolerance) {
  const Eigen::Matrix2Xd square = testing::Ellipse(1.0, 1.0, 4);
  // Corners farther than the tolerance from every chord all stay.
  EXPECT_TRUE(Same(SimplifyClosedPolyline(square, 0.5), square));
  const Eigen::Matrix2Xd triangle = testing::Ellipse(1.0, 1.0, 3);
  EXPECT_TRUE(Same(SimplifyClosedPolyline(triangle, 10.0), triangle));
  // A tolerance that would leave fewer than 3 vertices leaves the input as it is.
  const Eigen::Matrix2Xd circle = testing::Circle(1.0, 100);
  EXPECT_TRUE(Same(SimplifyClosedPolyline(circle, 100.0), circle));
  // Exactly collinear intermediate points go at tolerance 0; corners stay.
  Eigen::Matrix2Xd square8(2, 8);
  square8 << 0, 1, 2, 2, 2, 1, 0, 0,  //
      0, 0, 0, 1, 2, 2, 2, 1;
  EXPECT_EQ(SimplifyClosedPolyline(square8, 0.0).cols(), 4);
  EXPECT_THROW(SimplifyClosedPolyline(circle, -1.0), InputError);
  EXPECT_THROW(SimplifyClosedPolyline(circle, std::nan("")), InputError);
}

}  // namespace
}  // namespace sddt
