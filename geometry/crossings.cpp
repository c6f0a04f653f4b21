// Self-intersections of a polyline: candidate pairs from CGAL's box intersection, then exact
// segment intersections (Epeck), so that locations group exactly.
// GCC 12 with the sanitizers' instrumentation reports a false "may be used uninitialized" in
// CGAL's Epic_converter (a std::pair<Segment_2, bool> built on both of its return paths) when
// the exact segment predicates are inlined here; the release build does not.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <algorithm>
#include <map>
#include <set>
#include <tuple>

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2_algorithms.h>
#include <CGAL/box_intersection_d.h>
#include <CGAL/intersections.h>

#include "crossings_internal.hpp"

namespace sddt::internal {
namespace {

using Epeck = CGAL::Exact_predicates_exact_constructions_kernel;
using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 2, int>;

Box SegmentBox(const Eigen::Matrix2Xd& p, int k, int next) {
  const Eigen::Vector2d a = p.col(k), b = p.col(next);
  return Box(CGAL::Bbox_2(std::min(a.x(), b.x()), std::min(a.y(), b.y()), std::max(a.x(), b.x()),
                          std::max(a.y(), b.y())),
             k);
}

}  // namespace

// Crossings and touchings of the polyline's segments (closed: the last joins the first), found
// from the pairs of segments whose bounding boxes meet, with exact intersections. Each location is
// reported once per pair of distinct passes of the curve through it.
std::vector<Crossing> FindCrossings(const Eigen::Matrix2Xd& p, bool closed, size_t max_reported,
                                    size_t* total, bool* truncated) {
  const int m = static_cast<int>(p.cols());
  const int num_segments = closed ? m : m - 1;
  std::vector<Epeck::Point_2> v;
  v.reserve(static_cast<size_t>(m));
  for (int i = 0; i < m; ++i) v.emplace_back(p(0, i), p(1, i));
  std::vector<Epeck::Segment_2> segments;
  std::vector<Box> boxes;
  for (int k = 0; k < num_segments; ++k) {
    segments.emplace_back(v[static_cast<size_t>(k)], v[static_cast<size_t>((k + 1) % m)]);
    boxes.push_back(SegmentBox(p, k, (k + 1) % m));
  }
  auto adjacent = [&](int i, int j) {
    return std::abs(i - j) == 1 || (closed && std::abs(i - j) == num_segments - 1);
  };
  // Location -> segments through it (exact points, so grouping is exact).
  std::map<Epeck::Point_2, std::set<int>> at;
  auto add = [&](const Epeck::Point_2& x, int i, int j) {
    auto& s = at[x];
    s.insert(i);
    s.insert(j);
  };
  CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), [&](const Box& a, const Box& b) {
    if (at.size() >= kMaxCrossingLocations) {
      *truncated = true;
      return;
    }
    const int i = a.info(), j = b.info();
    const auto& si = segments[static_cast<size_t>(i)];
    const auto& sj = segments[static_cast<size_t>(j)];
    if (!CGAL::do_intersect(si, sj)) return;
    const auto result = CGAL::intersection(si, sj);
    if (!result) return;
    if (const Epeck::Point_2* x = boost::get<Epeck::Point_2>(&*result)) {
      if (adjacent(i, j)) return;  // neighbours share their common vertex and nothing else
      add(*x, i, j);
    } else if (const Epeck::Segment_2* s = boost::get<Epeck::Segment_2>(&*result)) {
      // Overlapping segments: the curve runs back over itself. Report the overlap's ends (for
      // neighbours, the end that is not their shared vertex).
      for (const auto& end : {s->source(), s->target()}) {
        const bool shared_vertex = adjacent(i, j) && (end == si.source() || end == si.target()) &&
                                   (end == sj.source() || end == sj.target());
        if (!shared_vertex) add(end, i, j);
      }
    }
  });
  std::vector<Crossing> crossings;
  for (const auto& [x, through] : at) {
    // Passes of the curve through x: a pass through a vertex consists of the two segments meeting
    // there and is named by the segment ending at the vertex.
    std::map<int, bool> passes;  // name -> passes through a vertex
    for (const int k : through) {
      const auto& s = segments[static_cast<size_t>(k)];
      if (x == s.target()) {
        passes[k] = true;
      } else if (x == s.source()) {
        const int before = k > 0 ? k - 1 : (closed ? num_segments - 1 : -1);
        passes[before >= 0 ? before : k] = true;
      } else {
        passes.emplace(k, false);
      }
    }
    if (passes.size() < 2) continue;
    const Eigen::Vector2d point(CGAL::to_double(x.x()), CGAL::to_double(x.y()));
    for (auto a = passes.begin(); a != passes.end(); ++a) {
      for (auto b = std::next(a); b != passes.end(); ++b) {
        ++*total;
        if (crossings.size() >= max_reported) continue;
        crossings.push_back({point, a->first, b->first, a->second || b->second});
      }
    }
  }
  std::sort(crossings.begin(), crossings.end(), [](const Crossing& a, const Crossing& b) {
    return std::tie(a.segment_i, a.segment_j) < std::tie(b.segment_i, b.segment_j);
  });
  return crossings;
}

bool IsSimplePolygon(const Eigen::Matrix2Xd& p) {
  using Epick = CGAL::Exact_predicates_inexact_constructions_kernel;
  std::vector<Epick::Point_2> v;
  v.reserve(static_cast<size_t>(p.cols()));
  for (Eigen::Index k = 0; k < p.cols(); ++k) v.emplace_back(p(0, k), p(1, k));
  const Epick traits{};  // a named traits object: a temporary one trips -Wmaybe-uninitialized
  return CGAL::is_simple_2(v.begin(), v.end(), traits);
}

std::vector<Crossing> CrossingsBetween(const Eigen::Matrix2Xd& p, int a_begin, int a_end,
                                       int b_begin, int b_end) {
  std::vector<Box> a, b;
  for (int k = a_begin; k < a_end; ++k) a.push_back(SegmentBox(p, k, k + 1));
  for (int k = b_begin; k < b_end; ++k) b.push_back(SegmentBox(p, k, k + 1));
  auto segment = [&p](int k) {
    return Epeck::Segment_2(Epeck::Point_2(p(0, k), p(1, k)),
                            Epeck::Point_2(p(0, k + 1), p(1, k + 1)));
  };
  std::vector<Crossing> hits;
  auto to_crossing = [&hits](const Epeck::Point_2& x, int i, int j) {
    hits.push_back({Eigen::Vector2d(CGAL::to_double(x.x()), CGAL::to_double(x.y())), i, j, false});
  };
  CGAL::box_intersection_d(a.begin(), a.end(), b.begin(), b.end(), [&](const Box& x, const Box& y) {
    const int i = x.info(), j = y.info();
    const Epeck::Segment_2 si = segment(i), sj = segment(j);
    if (!CGAL::do_intersect(si, sj)) return;
    const auto result = CGAL::intersection(si, sj);
    if (!result) return;
    if (const Epeck::Point_2* q = boost::get<Epeck::Point_2>(&*result)) {
      to_crossing(*q, i, j);
    } else if (const Epeck::Segment_2* s = boost::get<Epeck::Segment_2>(&*result)) {
      to_crossing(s->source(), i, j);
      to_crossing(s->target(), i, j);
    }
  });
  std::sort(hits.begin(), hits.end(), [](const Crossing& x, const Crossing& y) {
    return std::tie(x.segment_i, x.segment_j, x.point.x(), x.point.y()) <
           std::tie(y.segment_i, y.segment_j, y.point.x(), y.point.y());
  });
  return hits;
}

}  // namespace sddt::internal
