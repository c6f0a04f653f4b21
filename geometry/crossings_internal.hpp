#pragma once
// Self-intersections of a polyline (CGAL box intersection and exact segment intersections), shared
// by the admissibility check, which reports them, and the stroke repair, which removes the loops
// they close. Internal to sddt::geometry: the public headers speak Eigen only.
#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "sddt/admissibility.hpp"

namespace sddt::internal {

// A scribble can cross itself O(n^2) times; past this many locations the search stops
// constructing intersections and the count becomes a lower bound.
inline constexpr std::size_t kMaxCrossingLocations = 2000;

// Crossings and touchings of the polyline's segments (closed: the last joins the first). Each
// location is reported once per pair of distinct passes of the curve through it, sorted by
// (segment_i, segment_j); at most `max_reported` are returned, `*total` counts them all and
// `*truncated` is set when the search stopped at kMaxCrossingLocations.
std::vector<Crossing> FindCrossings(const Eigen::Matrix2Xd& p, bool closed,
                                    std::size_t max_reported, std::size_t* total, bool* truncated);

// CGAL's exact predicate: is the closed polygon through the points simple (no crossing, no
// touching, no repeated vertex)?
bool IsSimplePolygon(const Eigen::Matrix2Xd& p);

// Crossings of a segment in [a_begin, a_end) with one in [b_begin, b_end) of the open polyline
// (segment k joins point k to k + 1; the ranges do not overlap). A collinear overlap gives its
// ends. segment_i is the one from the first range.
std::vector<Crossing> CrossingsBetween(const Eigen::Matrix2Xd& p, int a_begin, int a_end,
                                       int b_begin, int b_end);

}  // namespace sddt::internal
