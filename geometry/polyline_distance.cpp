// Distance queries: CGAL AABB tree of the polyline's segments at z = 0, CGAL kd-tree over point
// sets, and the branch-and-bound Hausdorff distances built on them.
#include "sddt/polyline_distance.hpp"
#include "sddt/sketch.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <string>
#include <utility>
#include <vector>

#include <CGAL/AABB_segment_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_2.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/property_map.h>
#include <boost/iterator/counting_iterator.hpp>

#include "sddt/error.hpp"

namespace sddt {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = K::Point_3;
using Segment3 = K::Segment_3;
using SegmentVector = std::vector<Segment3>;
using Primitive = CGAL::AABB_segment_primitive<K, SegmentVector::const_iterator>;
using AabbTree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

using Point2 = K::Point_2;
using PointMap = CGAL::Pointer_property_map<Point2>::const_type;
using KdTraits = CGAL::Search_traits_adapter<std::size_t, PointMap, CGAL::Search_traits_2<K>>;
using KdDistance = CGAL::Distance_adapter<std::size_t, PointMap,
                                          CGAL::Euclidean_distance<CGAL::Search_traits_2<K>>>;
using KNeighbor = CGAL::Orthogonal_k_neighbor_search<KdTraits, KdDistance>;
using KdTree = KNeighbor::Tree;

// The trees' exact predicates overflow (CGAL then loops in exact arithmetic or traps) for
// coordinates whose squares are not finite: only points within kMaxExactCoordinate enter them.
void RequireInRange(const Eigen::Matrix2Xd& p, const char* who) {
  const std::string error = CoordinateRangeError(p, kMaxExactCoordinate);
  if (!error.empty()) throw InputError(std::string(who) + ": " + error);
}

bool InRange(const Eigen::Vector2d& q) {
  return std::abs(q.x()) <= kMaxExactCoordinate && std::abs(q.y()) <= kMaxExactCoordinate;
}

// Distance from q to the segment [a, b], with its closest point.
double PointSegmentDistance(const Eigen::Vector2d& q, const Eigen::Vector2d& a,
                            const Eigen::Vector2d& b, Eigen::Vector2d* closest) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((q - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  const Eigen::Vector2d c = a + t * ab;
  if (closest) *closest = c;
  return (q - c).norm();
}

}  // namespace

// ---- PolylineDistance -------------------------------------------------------------------------

struct PolylineDistance::Impl {
  Eigen::Matrix2Xd polyline;
  SegmentVector segments;       // the non-degenerate segments
  std::vector<int> segment_id;  // their index in the polyline
  AabbTree tree;
};

PolylineDistance::PolylineDistance(const Eigen::Matrix2Xd& closed_polyline)
    : impl_(std::make_unique<Impl>()) {
  if (closed_polyline.cols() < 2) {
    throw InputError("PolylineDistance: a closed polyline needs at least 2 points, got " +
                     std::to_string(closed_polyline.cols()));
  }
  RequireInRange(closed_polyline, "PolylineDistance");
  impl_->polyline = closed_polyline;
  const Eigen::Index n = closed_polyline.cols();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector2d a = closed_polyline.col(i), b = closed_polyline.col((i + 1) % n);
    if (a == b) continue;  // CGAL's segment primitives must not be degenerate
    impl_->segments.emplace_back(Point3(a.x(), a.y(), 0.0), Point3(b.x(), b.y(), 0.0));
    impl_->segment_id.push_back(static_cast<int>(i));
  }
  if (!impl_->segments.empty()) {
    impl_->tree.insert(impl_->segments.cbegin(), impl_->segments.cend());
    // Build now so that the const queries never build lazily (thread safety).
    impl_->tree.build();
    impl_->tree.accelerate_distance_queries();
  }
}

PolylineDistance::~PolylineDistance() = default;
PolylineDistance::PolylineDistance(PolylineDistance&&) noexcept = default;
PolylineDistance& PolylineDistance::operator=(PolylineDistance&&) noexcept = default;

int PolylineDistance::num_segments() const { return static_cast<int>(impl_->polyline.cols()); }
const Eigen::Matrix2Xd& PolylineDistance::polyline() const { return impl_->polyline; }

double PolylineDistance::Distance(const Eigen::Vector2d& q, Eigen::Vector2d* closest,
                                  int* segment) const {
  Eigen::Vector2d c;
  int id = 0;
  if (!InRange(q)) {  // never given to the tree's predicates
    if (closest) *closest = impl_->polyline.col(0);
    if (segment) *segment = 0;
    return std::numeric_limits<double>::infinity();
  }
  if (impl_->segments.empty()) {  // every point identical
    c = impl_->polyline.col(0);
  } else {
    const auto hit = impl_->tree.closest_point_and_primitive(Point3(q.x(), q.y(), 0.0));
    id = impl_->segment_id[static_cast<size_t>(hit.second - impl_->segments.cbegin())];
    // Re-project onto the 2D segment: exact clamping, and no z round-off.
    const Eigen::Index n = impl_->polyline.cols();
    PointSegmentDistance(q, impl_->polyline.col(id), impl_->polyline.col((id + 1) % n), &c);
  }
  if (closest) *closest = c;
  if (segment) *segment = id;
  return (q - c).norm();
}

void PolylineDistance::Query(const Eigen::Ref<const Eigen::Matrix2Xd>& q, Eigen::VectorXd* distance,
                             Eigen::Matrix2Xd* closest, Eigen::Matrix2Xd* gradient,
                             Eigen::VectorXi* segment) const {
  const Eigen::Index m = q.cols();
  if (distance) distance->resize(m);
  if (closest) closest->resize(2, m);
  if (gradient) gradient->resize(2, m);
  if (segment) segment->resize(m);
  for (Eigen::Index k = 0; k < m; ++k) {
    Eigen::Vector2d c;
    int id = 0;
    const Eigen::Vector2d p = q.col(k);
    const double d = Distance(p, &c, &id);
    if (distance) (*distance)(k) = d;
    if (closest) closest->col(k) = c;
    if (gradient) {
      gradient->col(k) =
          d > 0.0 && std::isfinite(d) ? Eigen::Vector2d((p - c) / d) : Eigen::Vector2d::Zero();
    }
    if (segment) (*segment)(k) = id;
  }
}

// ---- PointSetNearest --------------------------------------------------------------------------

struct PointSetNearest::Impl {
  Eigen::Matrix2Xd points;
  std::vector<Point2> cgal_points;
  PointMap map;
  std::unique_ptr<KdTree> tree;
};

PointSetNearest::PointSetNearest(const Eigen::Matrix2Xd& points) : impl_(std::make_unique<Impl>()) {
  if (points.cols() < 1) throw InputError("PointSetNearest: the point set is empty");
  RequireInRange(points, "PointSetNearest");
  impl_->points = points;
  impl_->cgal_points.reserve(static_cast<size_t>(points.cols()));
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    impl_->cgal_points.emplace_back(points(0, i), points(1, i));
  }
  const std::vector<Point2>& stored = impl_->cgal_points;
  impl_->map = CGAL::make_property_map(stored);
  impl_->tree =
      std::make_unique<KdTree>(boost::counting_iterator<std::size_t>(0),
                               boost::counting_iterator<std::size_t>(impl_->cgal_points.size()),
                               KdTree::Splitter(), KdTraits(impl_->map));
  impl_->tree->build();  // no lazy build inside the const queries
}

PointSetNearest::~PointSetNearest() = default;
PointSetNearest::PointSetNearest(PointSetNearest&&) noexcept = default;
PointSetNearest& PointSetNearest::operator=(PointSetNearest&&) noexcept = default;

const Eigen::Matrix2Xd& PointSetNearest::points() const { return impl_->points; }

double PointSetNearest::Distance(const Eigen::Vector2d& q, int* index) const {
  if (!InRange(q)) {  // never given to the kd-tree
    if (index) *index = 0;
    return std::numeric_limits<double>::infinity();
  }
  KNeighbor search(*impl_->tree, Point2(q.x(), q.y()), 1, 0.0, true, KdDistance(impl_->map));
  const std::size_t i = search.begin()->first;
  if (index) *index = static_cast<int>(i);
  return (q - impl_->points.col(static_cast<Eigen::Index>(i))).norm();
}

void PointSetNearest::Query(const Eigen::Ref<const Eigen::Matrix2Xd>& q, Eigen::VectorXd* distance,
                            Eigen::VectorXi* index) const {
  const Eigen::Index m = q.cols();
  if (distance) distance->resize(m);
  if (index) index->resize(m);
  for (Eigen::Index k = 0; k < m; ++k) {
    int i = 0;
    const double d = Distance(q.col(k), &i);
    if (distance) (*distance)(k) = d;
    if (index) (*index)(k) = i;
  }
}

// ---- Hausdorff --------------------------------------------------------------------------------
namespace {

struct Directed {
  double value = 0.0;
  Eigen::Vector2d from = Eigen::Vector2d::Zero(), to = Eigen::Vector2d::Zero();
  double error_bound = 0.0;
};

// sup over the closed polyline `source` of the distance to a target described by
//   nearest(x, &closest) -> (distance, feature) and feature_distance(x, feature) -> distance,
// where every feature is convex (a segment or a point). Branch and bound over pieces of the
// source's segments with the convexity bound documented in the header.
template <typename Nearest, typename FeatureDistance>
Directed DirectedSup(const Eigen::Matrix2Xd& source, double tolerance, const Nearest& nearest,
                     const FeatureDistance& feature_distance) {
  struct Sample {
    Eigen::Vector2d x, closest;
    double d;
    int feature;
  };
  struct Piece {
    Sample a, b;
    double upper;
    bool operator<(const Piece& o) const { return upper < o.upper; }
  };
  auto sample = [&](const Eigen::Vector2d& x) {
    Sample s{x, Eigen::Vector2d::Zero(), 0.0, 0};
    s.d = nearest(x, &s.closest, &s.feature);
    return s;
  };
  auto upper = [&](const Sample& a, const Sample& b) {
    const double via_a = std::max(a.d, feature_distance(b.x, a.feature));
    const double via_b = std::max(feature_distance(a.x, b.feature), b.d);
    return std::min(via_a, via_b);
  };

  Directed best;
  best.value = -1.0;
  auto consider = [&](const Sample& s) {
    if (s.d > best.value) {
      best.value = s.d;
      best.from = s.x;
      best.to = s.closest;
    }
  };
  const Eigen::Index n = source.cols();
  std::vector<Sample> vertices;
  vertices.reserve(static_cast<size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    vertices.push_back(sample(source.col(i)));
    consider(vertices.back());
  }
  std::priority_queue<Piece> queue;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Sample& a = vertices[static_cast<size_t>(i)];
    const Sample& b = vertices[static_cast<size_t>((i + 1) % n)];
    if (a.x == b.x) continue;
    queue.push({a, b, upper(a, b)});
  }
  // Pieces shorter than this cannot be split meaningfully in double precision.
  const double min_length = 1e-14 * std::max(BoundingBoxDiagonal(source), 1e-300);
  constexpr long kMaxSamples = 4'000'000;  // a guard, far above what the bound needs
  double unsplittable = best.value;
  long samples = 0;
  while (!queue.empty()) {
    const Piece piece = queue.top();
    if (piece.upper <= best.value + tolerance) break;
    queue.pop();
    if ((piece.b.x - piece.a.x).norm() < min_length || samples >= kMaxSamples) {
      unsplittable = std::max(unsplittable, piece.upper);
      continue;
    }
    const Sample mid = sample(0.5 * (piece.a.x + piece.b.x));
    ++samples;
    consider(mid);
    queue.push({piece.a, mid, upper(piece.a, mid)});
    queue.push({mid, piece.b, upper(mid, piece.b)});
  }
  const double remaining = queue.empty() ? best.value : std::max(best.value, queue.top().upper);
  best.error_bound = std::max(0.0, std::max(remaining, unsplittable) - best.value);
  return best;
}

Directed SupToPolyline(const Eigen::Matrix2Xd& source, const PolylineDistance& target,
                       double tolerance) {
  const Eigen::Matrix2Xd& t = target.polyline();
  const Eigen::Index n = t.cols();
  return DirectedSup(
      source, tolerance,
      [&](const Eigen::Vector2d& x, Eigen::Vector2d* closest, int* feature) {
        return target.Distance(x, closest, feature);
      },
      [&](const Eigen::Vector2d& x, int j) {
        return PointSegmentDistance(x, t.col(j), t.col((j + 1) % n), nullptr);
      });
}

HausdorffResult Combine(const Directed& ab, const Directed& ba_reversed) {
  // ba_reversed.from lies on b, .to on a.
  HausdorffResult r;
  r.a_to_b = ab.value;
  r.b_to_a = ba_reversed.value;
  if (ab.value >= ba_reversed.value) {
    r.value = ab.value;
    r.witness_a = ab.from;
    r.witness_b = ab.to;
  } else {
    r.value = ba_reversed.value;
    r.witness_a = ba_reversed.to;
    r.witness_b = ba_reversed.from;
  }
  r.error_bound = std::max(ab.error_bound, ba_reversed.error_bound);
  return r;
}

}  // namespace

HausdorffResult HausdorffPointsToPolyline(const Eigen::Matrix2Xd& points,
                                          const Eigen::Matrix2Xd& closed_polyline,
                                          double tolerance) {
  const PolylineDistance to_polyline(closed_polyline);
  const PointSetNearest to_points(points);
  if (!(tolerance > 0.0)) tolerance = 1e-9 * std::max(BoundingBoxDiagonal(closed_polyline), 1e-300);

  Directed ab;  // exact: the largest distance of a point to the polyline
  ab.value = -1.0;
  for (Eigen::Index i = 0; i < points.cols(); ++i) {
    Eigen::Vector2d c;
    const double d = to_polyline.Distance(points.col(i), &c);
    if (d > ab.value) {
      ab.value = d;
      ab.from = points.col(i);
      ab.to = c;
    }
  }
  const Directed ba = DirectedSup(
      closed_polyline, tolerance,
      [&](const Eigen::Vector2d& x, Eigen::Vector2d* closest, int* feature) {
        const double d = to_points.Distance(x, feature);
        *closest = points.col(*feature);
        return d;
      },
      [&](const Eigen::Vector2d& x, int j) { return (x - points.col(j)).norm(); });
  return Combine(ab, ba);
}

HausdorffResult HausdorffPolylines(const Eigen::Matrix2Xd& a_closed,
                                   const Eigen::Matrix2Xd& b_closed, double tolerance) {
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) {
    throw InputError("HausdorffPolylines: tolerance must be positive and finite, got " +
                     std::to_string(tolerance));
  }
  const PolylineDistance to_a(a_closed), to_b(b_closed);
  return Combine(SupToPolyline(a_closed, to_b, tolerance),
                 SupToPolyline(b_closed, to_a, tolerance));
}

Eigen::Matrix2Xd SimplifyClosedPolyline(const Eigen::Matrix2Xd& closed, double tolerance) {
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance)) {
    throw InputError("SimplifyClosedPolyline: tolerance must be >= 0 and finite");
  }
  const Eigen::Index n = closed.cols();
  if (n < 4) return closed;
  std::vector<char> keep(static_cast<size_t>(n), 0);
  // Vertex index n stands for vertex 0 again (the closing run ends there).
  auto at = [&](Eigen::Index i) { return closed.col(i % n); };
  std::vector<std::pair<Eigen::Index, Eigen::Index>> stack;
  for (Eigen::Index first = 0; first < n; first += kSimplifyRun) {
    const Eigen::Index last = std::min(first + kSimplifyRun, n);
    keep[static_cast<size_t>(first)] = 1;
    stack.assign(1, {first, last});
    while (!stack.empty()) {
      const auto [a, b] = stack.back();
      stack.pop_back();
      double worst = -1.0;
      Eigen::Index split = -1;
      for (Eigen::Index i = a + 1; i < b; ++i) {
        const double d = PointSegmentDistance(at(i), at(a), at(b), nullptr);
        if (d > worst) {
          worst = d;
          split = i;
        }
      }
      if (split < 0 || worst <= tolerance) continue;
      keep[static_cast<size_t>(split)] = 1;
      stack.push_back({a, split});
      stack.push_back({split, b});
    }
  }
  const Eigen::Index kept = std::count(keep.begin(), keep.end(), char{1});
  if (kept < 3) return closed;
  Eigen::Matrix2Xd simplified(2, kept);
  for (Eigen::Index i = 0, k = 0; i < n; ++i)
    if (keep[static_cast<size_t>(i)]) simplified.col(k++) = closed.col(i);
  return simplified;
}

}  // namespace sddt
