#pragma once
// Distances between query points, point sets and closed polylines: the one place sddt computes
// them (the solvers and `sddt eval` call these). CGAL's AABB tree and kd-tree work behind a pimpl;
// this header speaks Eigen only.
//
// Coordinates must lie in |x|, |y| <= kMaxExactCoordinate (1e100, sddt/sketch.hpp): the
// constructors throw sddt::InputError naming the first point outside it, and a query point outside
// it (or not finite) gets the distance +infinity (a zero gradient) without reaching CGAL's exact
// predicates, which overflow there.
#include <memory>

#include <Eigen/Core>

namespace sddt {

// Distance to a closed polyline (the last point joins the first), through a CGAL AABB tree of its
// segments embedded at z = 0. Built once; Query is const and safe to call from several threads.
class PolylineDistance {
 public:
  // At least 2 points in range. Segment i joins point i to point (i + 1) % n.
  explicit PolylineDistance(const Eigen::Matrix2Xd& closed_polyline);
  ~PolylineDistance();
  PolylineDistance(PolylineDistance&&) noexcept;
  PolylineDistance& operator=(PolylineDistance&&) noexcept;

  // For each query column: the distance to the polyline, the closest point on it, the gradient of
  // the distance with respect to the query point ((q - closest) / d, the zero vector when d == 0)
  // and the index of the segment holding the closest point. Outputs are resized; pass nullptr to
  // skip one.
  void Query(const Eigen::Ref<const Eigen::Matrix2Xd>& q, Eigen::VectorXd* distance,
             Eigen::Matrix2Xd* closest = nullptr, Eigen::Matrix2Xd* gradient = nullptr,
             Eigen::VectorXi* segment = nullptr) const;
  // One point; returns the distance.
  double Distance(const Eigen::Vector2d& q, Eigen::Vector2d* closest = nullptr,
                  int* segment = nullptr) const;

  int num_segments() const;
  const Eigen::Matrix2Xd& polyline() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Nearest neighbour in a fixed point set, through a CGAL kd-tree (Search_traits_2 with
// Orthogonal_k_neighbor_search). Built once; Query is const and thread-safe.
class PointSetNearest {
 public:
  explicit PointSetNearest(const Eigen::Matrix2Xd& points);  // at least 1 point in range
  ~PointSetNearest();
  PointSetNearest(PointSetNearest&&) noexcept;
  PointSetNearest& operator=(PointSetNearest&&) noexcept;

  // For each query column, the distance to and the column index of the nearest point.
  void Query(const Eigen::Ref<const Eigen::Matrix2Xd>& q, Eigen::VectorXd* distance,
             Eigen::VectorXi* index = nullptr) const;
  double Distance(const Eigen::Vector2d& q, int* index = nullptr) const;

  const Eigen::Matrix2Xd& points() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Directed and symmetric Hausdorff distances. a_to_b = sup over a of the distance to b, b_to_a the
// reverse, value = max of the two; witness_a (on a) and witness_b (on b) realise `value`: the
// farthest point of the farther direction and its closest point on the other set.
struct HausdorffResult {
  double value = 0.0;
  double a_to_b = 0.0, b_to_a = 0.0;
  Eigen::Vector2d witness_a = Eigen::Vector2d::Zero(), witness_b = Eigen::Vector2d::Zero();
  // Bound on the error: the true value lies in [value, value + error_bound].
  double error_bound = 0.0;
};

// a = the points, b = the closed polyline. points -> polyline is exact (the AABB tree); polyline
// -> points is a branch-and-bound over the polyline's segments (see HausdorffPolylines), exact to
// `tolerance` (<= 0: 1e-9 of the polyline's bounding-box diagonal).
HausdorffResult HausdorffPointsToPolyline(const Eigen::Matrix2Xd& points,
                                          const Eigen::Matrix2Xd& closed_polyline,
                                          double tolerance = 0.0);

// Hausdorff distance between two closed polylines, exact to `tolerance` (> 0, in the points'
// units): each directed part is a branch-and-bound over the segments of the source polyline. On a
// piece [s0, s1] of a source segment, the distance to the target is at most the larger of the
// distances of s0 and s1 to the target segment closest to s0 (a distance to a convex set is convex
// along a line), so a piece whose bound is within `tolerance` of the best value found needs no
// further splitting. Result: value <= true value <= value + tolerance (error_bound reports the
// achieved bound). Points where the closest target segment does not change are settled at once,
// so the cost grows with the number of vertices, not with 1 / tolerance.
HausdorffResult HausdorffPolylines(const Eigen::Matrix2Xd& a_closed,
                                   const Eigen::Matrix2Xd& b_closed, double tolerance);

// A closed polyline through a subset of `closed`'s vertices, in order and starting at the first,
// whose Hausdorff distance to `closed` is at most `tolerance` (>= 0): Douglas-Peucker with the
// distance to the chord *segment* (with the distance to the chord's line, a vertex overshooting
// the chord's end could be dropped), run on consecutive runs of at most kSimplifyRun vertices so
// that a spiral-like input costs O(n kSimplifyRun), not O(n^2). Both directions hold: every vertex
// left out lies within `tolerance` of its chord, and every point of a chord within `tolerance` of
// the vertices it replaces. Returns `closed` when fewer than 3 vertices would remain.
// Used on sketches far denser than a fit resolves, so that distance queries and the exact H stay
// bounded in time and memory (kDenseSketchVertices).
inline constexpr Eigen::Index kSimplifyRun = 512;
Eigen::Matrix2Xd SimplifyClosedPolyline(const Eigen::Matrix2Xd& closed, double tolerance);
// Sketches with more vertices than this are simplified (to a millionth of their bounding-box
// diagonal) before the fit's distance queries and the exact evaluation; smaller ones are used as
// given.
inline constexpr Eigen::Index kDenseSketchVertices = 16384;

}  // namespace sddt
