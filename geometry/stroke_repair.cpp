// Repairs of a hand-drawn stroke: pen lifts joined, hesitation clusters merged, an overshoot cut
// at its closing crossing, negligible loops cut off at their crossing, back-tracking spikes
// removed, jitter smoothed. Each step is local and bounded by a threshold relative to the stroke's
// size, so a crossing between distant parts of the stroke always survives for the admissibility
// check.
#include "sddt/stroke_repair.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <map>
#include <optional>
#include <tuple>

#include "crossings_internal.hpp"
#include "jitter_internal.hpp"
#include "sddt/error.hpp"
#include "sddt/polyline_distance.hpp"
#include "sddt/sketch.hpp"
#include "stroke_repair_internal.hpp"
#include "text_internal.hpp"

namespace sddt {
namespace {

// Enough rounds for loops nested in loops; each round removes or uncrosses at least one.
constexpr int kMaxLoopRounds = 64;
// A loop at least this many mean point spacings long whose mean width (twice its area over its
// length) is at most this fraction of its length is a thin feature whose two sides the jitter
// made cross (a stem, a tail, a spur one or two noise widths across), not a loop: its crossing is
// undone by drawing it the other way round (reversing its points) instead of cutting it off. A
// circle's ratio is 1 / (2 pi) = 0.16, a 4:1 rectangle's 0.08, an 8:1 one's 0.05.
constexpr double kThinLoopSpacings = 4.0;
constexpr double kThinLoopWidth = 0.06;
constexpr int kMinHesitationPoints = 10;
// A spike's two sides stay within this fraction of the distance from its tip.
constexpr double kSpikeWidth = 0.3;
constexpr int kSpikeSteps = 8;  // the walk from a tip, in steps of spike_length / kSpikeSteps
// The smoother's largest window (half-width), as a fraction of the stroke's length.
constexpr double kJitterWindow = 0.03;
// A loop the smoothing leaves (between reordered points, at a corner) is at most this many sigma
// or point spacings long; no drawn point may end up farther than kJitterFeatureSigmas from the
// result (Gaussian noise reaches that once in millions of points).
constexpr double kJitterLoopSigmas = 4.0;
constexpr double kJitterLoopSpacings = 8.0;
constexpr double kJitterFeatureSigmas = 5.0;
// Where the smoothed stroke crosses itself, the points within this many of each crossing get
// their drawn positions back, then twice as many, and so on, for at most kJitterKeepRounds.
constexpr int kJitterKeepPoints = 2;
constexpr int kJitterKeepRounds = 8;

// Repairs are read by people: four digits.
std::string Num(double v) { return internal::Num(v, 4); }
std::string Pt(const Eigen::Vector2d& p) { return internal::Pt(p, 4); }
using internal::Percent;

// The stroke being repaired: points and, for each, the input point it comes from.
struct Work {
  std::vector<Eigen::Vector2d> p;
  std::vector<int> src;
  int size() const { return static_cast<int>(p.size()); }
  void Add(const Eigen::Vector2d& x, int from) {
    if (!p.empty() && p.back() == x) return;  // no zero-length segments
    p.push_back(x);
    src.push_back(from);
  }
  Eigen::Matrix2Xd Matrix() const {
    Eigen::Matrix2Xd m(2, size());
    for (int k = 0; k < size(); ++k) m.col(k) = p[static_cast<size_t>(k)];
    return m;
  }
  // A closed stroke does not repeat its first point at the end; true when one was dropped.
  bool DropClosingRepeat() {
    if (p.size() < 2 || p.back() != p.front()) return false;
    p.pop_back();
    src.pop_back();
    return true;
  }
};

// Cumulative arc length at each vertex (open polyline), and the length of the closing segment.
std::vector<double> ArcLengths(const Work& w) {
  std::vector<double> s(w.p.size(), 0.0);
  for (size_t k = 1; k < w.p.size(); ++k) s[k] = s[k - 1] + (w.p[k] - w.p[k - 1]).norm();
  return s;
}

double Diagonal(const Work& w) {
  Eigen::Vector2d lo = w.p.front(), hi = w.p.front();
  for (const auto& x : w.p) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  return (hi - lo).norm();
}

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// ---- pen lifts ---------------------------------------------------------------------------------
// Strokes joined end to end in the given order; a stroke drawn the other way (its end nearer the
// previous stroke's end than its start) is reversed first.
Work JoinStrokes(const StrokeInput& in, const StrokeRepairOptions& options, RepairedStroke* out) {
  const int n = static_cast<int>(in.points.cols());
  std::vector<int> bounds{0};
  for (const int s : in.stroke_starts) bounds.push_back(s);
  bounds.push_back(n);
  struct Join {
    int stroke;  // 1-based number of the stroke that starts after the gap
    Eigen::Vector2d from, to;
    bool reversed;
  };
  std::vector<Join> joins;
  Work w;
  double length = 0;
  for (size_t k = 0; k + 1 < bounds.size(); ++k) {
    const int b = bounds[k], e = bounds[k + 1];
    bool reverse = false;
    if (k > 0 && options.enabled && e - b > 1) {
      const Eigen::Vector2d end = w.p.back();
      reverse = (in.points.col(e - 1) - end).norm() < (in.points.col(b) - end).norm();
    }
    if (k > 0) {
      const Eigen::Vector2d to = in.points.col(reverse ? e - 1 : b);
      joins.push_back({static_cast<int>(k) + 1, w.p.back(), to, reverse});
    }
    for (int i = 0; i < e - b; ++i) {
      const int idx = reverse ? e - 1 - i : b + i;
      const Eigen::Vector2d x = in.points.col(idx);
      if (!w.p.empty()) length += (x - w.p.back()).norm();
      w.Add(x, idx);
    }
  }
  for (const Join& j : joins) {
    const double gap = (j.to - j.from).norm();
    if (gap == 0.0 && !j.reversed) continue;
    const std::string where = "between the end of stroke " + std::to_string(j.stroke - 1) + " at " +
                              Pt(j.from) + " and the " + (j.reversed ? "end" : "start") +
                              " of stroke " + std::to_string(j.stroke) + " at " + Pt(j.to);
    if (!options.enabled) {
      out->errors.push_back("pen lifted: a gap of " + Num(gap) + " " + where +
                            " (joining strokes is a repair, turned off by --no-repair)");
      continue;
    }
    const double fraction = length > 0 ? gap / length : 0.0;
    if (fraction > options.stroke_gap) {
      out->errors.push_back("pen lifted: the gap " + where + " is " + Num(gap) + ", " +
                            Percent(fraction) + " of the stroke's length (at most " +
                            Percent(options.stroke_gap) + " is joined)");
      continue;
    }
    StrokeRepair r;
    r.kind = StrokeRepair::Kind::kJoin;
    r.point = 0.5 * (j.from + j.to);
    r.size = gap;
    r.description = "joined stroke " + std::to_string(j.stroke) +
                    (j.reversed ? " (reversed)" : "") + " to stroke " +
                    std::to_string(j.stroke - 1) + " across a gap of " + Num(gap) + " at " +
                    Pt(r.point);
    out->repairs.push_back(r);
  }
  return w;
}

// ---- hesitation --------------------------------------------------------------------------------
// For each point, the run of consecutive points from it that fits in a box of 2 r (r = the
// hesitation radius). A run of at least 10 points and three times the typical run (the median:
// a dense but moving stroke is not a pause) whose path is at least twice its box (the hand
// dithered in place rather than moved on) is a cluster; its inner points become their mean.
void MergeHesitations(Work* w, double diagonal, const StrokeRepairOptions& options,
                      RepairedStroke* out) {
  const int n = w->size();
  if (n < kMinHesitationPoints + 2) return;
  const double r = options.hesitation_radius * diagonal;
  const std::vector<double> s = ArcLengths(*w);
  std::vector<int> end(static_cast<size_t>(n));
  std::vector<double> box(static_cast<size_t>(n));
  // Two pointers: the run from i + 1 reaches at least as far as the run from i. Monotone deques
  // hold the window's extreme coordinates.
  std::deque<int> min_x, max_x, min_y, max_y;
  auto push = [&](std::deque<int>& d, int j, int axis, bool is_min) {
    while (!d.empty() &&
           (is_min ? w->p[d.back()][axis] >= w->p[j][axis] : w->p[d.back()][axis] <= w->p[j][axis]))
      d.pop_back();
    d.push_back(j);
  };
  auto extent = [&]() {
    const Eigen::Vector2d lo(w->p[min_x.front()].x(), w->p[min_y.front()].y());
    const Eigen::Vector2d hi(w->p[max_x.front()].x(), w->p[max_y.front()].y());
    return (hi - lo).norm();
  };
  int j = -1;
  for (int i = 0; i < n; ++i) {
    for (auto* d : {&min_x, &max_x, &min_y, &max_y})
      while (!d->empty() && d->front() < i) d->pop_front();
    if (j < i) {
      j = i;
      push(min_x, j, 0, true);
      push(max_x, j, 0, false);
      push(min_y, j, 1, true);
      push(max_y, j, 1, false);
    }
    while (j + 1 < n) {
      const Eigen::Vector2d& q = w->p[static_cast<size_t>(j + 1)];
      const Eigen::Vector2d lo(std::min(w->p[min_x.front()].x(), q.x()),
                               std::min(w->p[min_y.front()].y(), q.y()));
      const Eigen::Vector2d hi(std::max(w->p[max_x.front()].x(), q.x()),
                               std::max(w->p[max_y.front()].y(), q.y()));
      if ((hi - lo).norm() > 2.0 * r) break;
      ++j;
      push(min_x, j, 0, true);
      push(max_x, j, 0, false);
      push(min_y, j, 1, true);
      push(max_y, j, 1, false);
    }
    end[static_cast<size_t>(i)] = j;
    box[static_cast<size_t>(i)] = extent();
  }
  std::vector<int> runs(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) runs[static_cast<size_t>(i)] = end[static_cast<size_t>(i)] - i + 1;
  std::nth_element(runs.begin(), runs.begin() + n / 2, runs.end());
  const int needed = std::max(kMinHesitationPoints, 3 * runs[static_cast<size_t>(n / 2)]);
  auto is_cluster = [&](int i) {
    const int e = end[static_cast<size_t>(i)];
    return e - i + 1 >= needed && s[static_cast<size_t>(e)] - s[static_cast<size_t>(i)] >=
                                      2.0 * box[static_cast<size_t>(i)];
  };
  Work merged;
  int i = 0;
  bool any = false;
  while (i < n) {
    if (!is_cluster(i)) {
      merged.Add(w->p[static_cast<size_t>(i)], w->src[static_cast<size_t>(i)]);
      ++i;
      continue;
    }
    int last = end[static_cast<size_t>(i)];  // overlapping cluster runs merge into one
    for (int k = i + 1; k <= last && k < n; ++k)
      if (is_cluster(k)) last = std::max(last, end[static_cast<size_t>(k)]);
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int k = i + 1; k < last; ++k) mean += w->p[static_cast<size_t>(k)];
    mean /= std::max(1, last - i - 1);
    double radius = 0;
    for (int k = i + 1; k < last; ++k)
      radius = std::max(radius, (w->p[static_cast<size_t>(k)] - mean).norm());
    merged.Add(w->p[static_cast<size_t>(i)], w->src[static_cast<size_t>(i)]);
    if (last - i > 1) merged.Add(mean, w->src[static_cast<size_t>(i + 1)]);
    StrokeRepair rep;
    rep.kind = StrokeRepair::Kind::kHesitation;
    rep.point = mean;
    rep.size = radius;
    rep.first = w->src[static_cast<size_t>(i + 1)];
    rep.last = w->src[static_cast<size_t>(std::max(i + 1, last - 1))];
    rep.description = "merged a hesitation of " + std::to_string(last - i - 1) + " points within " +
                      Num(radius) + " of " + Pt(mean);
    out->repairs.push_back(rep);
    any = true;
    i = last;  // the cluster's last point is kept: the stroke leaves from it
  }
  if (any) *w = std::move(merged);
}

// ---- overshoot ---------------------------------------------------------------------------------
// The stroke's end passes its start: cut both at their crossing (between the first and the last
// closing_fraction of the stroke), or, when the end runs beside the start without crossing it,
// at the end's point nearest the start (the rest is then an ordinary small gap).
void TrimOvershoot(Work* w, double max_gap_fraction, const StrokeRepairOptions& options,
                   RepairedStroke* out) {
  const int n = w->size();
  if (n < 6) return;
  const std::vector<double> s = ArcLengths(*w);
  const double length = s.back();
  if (!(length > 0)) return;
  int head_end = 0;  // head segments [0, head_end), tail segments [tail_begin, n - 1)
  while (head_end < n - 1 && s[static_cast<size_t>(head_end)] < options.closing_fraction * length)
    ++head_end;
  int tail_begin = n - 1;
  while (tail_begin > 0 &&
         s[static_cast<size_t>(tail_begin)] > (1.0 - options.closing_fraction) * length)
    --tail_begin;
  if (tail_begin < head_end + 1) return;  // too few segments to tell a head from a tail

  const Eigen::Matrix2Xd p = w->Matrix();
  const std::vector<Crossing> hits = internal::CrossingsBetween(p, 0, head_end, tail_begin, n - 1);
  if (!hits.empty()) {
    // The crossing that keeps the most of the stroke; any others left near it are jitter loops.
    const Crossing* best = nullptr;
    double best_trimmed = std::numeric_limits<double>::infinity();
    for (const Crossing& c : hits) {
      const int i = c.segment_i, j = c.segment_j;
      const double trimmed = s[static_cast<size_t>(i)] + (c.point - p.col(i)).norm() +
                             (length - s[static_cast<size_t>(j)] - (c.point - p.col(j)).norm());
      if (trimmed < best_trimmed) {
        best_trimmed = trimmed;
        best = &c;
      }
    }
    const int i = best->segment_i, j = best->segment_j;
    Work cut;
    cut.Add(best->point, w->src[static_cast<size_t>(i)]);
    for (int k = i + 1; k <= j; ++k)
      cut.Add(w->p[static_cast<size_t>(k)], w->src[static_cast<size_t>(k)]);
    cut.DropClosingRepeat();
    StrokeRepair r;
    r.kind = StrokeRepair::Kind::kOvershoot;
    r.point = best->point;
    r.size = best_trimmed;
    r.first = j + 1 < n ? w->src[static_cast<size_t>(j + 1)] : -1;
    r.last = w->src[static_cast<size_t>(i)];
    r.description = "trimmed an overshoot of " + Num(best_trimmed) + " (" +
                    Percent(best_trimmed / length) +
                    " of the stroke) where its end crosses its "
                    "start at " +
                    Pt(best->point);
    out->repairs.push_back(r);
    *w = std::move(cut);
    out->closed_at_crossing = true;
    return;
  }
  // No crossing: the point of the tail nearest the start, if it is not the end itself.
  const Eigen::Vector2d start = p.col(0), end = p.col(n - 1);
  const double gap = (end - start).norm();
  double best = std::numeric_limits<double>::infinity();
  int best_j = -1;
  Eigen::Vector2d best_point = end;
  for (int j = tail_begin; j < n - 1; ++j) {
    const Eigen::Vector2d a = p.col(j), d = p.col(j + 1) - a;
    const double t = std::clamp((start - a).dot(d) / std::max(d.squaredNorm(), 1e-300), 0.0, 1.0);
    const Eigen::Vector2d q = a + t * d;
    const double dist = (q - start).norm();
    if (dist < best) {
      best = dist;
      best_j = j;
      best_point = q;
    }
  }
  // Only a clear pass beside the start (at most half the end's gap) that would close, by an end
  // that lies beside the head (nearer its inside than the start): a stroke that stops short of
  // a start in a concavity passes near the start too, but ends beside nothing.
  double end_to_head = std::numeric_limits<double>::infinity();
  for (int i = 0; i < head_end; ++i) {
    const Eigen::Vector2d a = p.col(i), d = p.col(i + 1) - a;
    const double t = std::clamp((end - a).dot(d) / std::max(d.squaredNorm(), 1e-300), 0.0, 1.0);
    end_to_head = std::min(end_to_head, (a + t * d - end).norm());
  }
  if (best_j < 0 || best_point == end || !(best <= 0.5 * gap) || !(end_to_head <= 0.5 * gap) ||
      !(best <= max_gap_fraction * length))
    return;
  Work cut;
  for (int k = 0; k <= best_j; ++k)
    cut.Add(w->p[static_cast<size_t>(k)], w->src[static_cast<size_t>(k)]);
  cut.Add(best_point, w->src[static_cast<size_t>(best_j)]);
  const double trimmed =
      length - s[static_cast<size_t>(best_j)] - (best_point - p.col(best_j)).norm();
  StrokeRepair r;
  r.kind = StrokeRepair::Kind::kOvershoot;
  r.point = best_point;
  r.size = trimmed;
  r.first = w->src[static_cast<size_t>(best_j + 1)];
  r.last = w->src.back();
  r.description = "trimmed an overshoot of " + Num(trimmed) + " (" + Percent(trimmed / length) +
                  " of the stroke) where its end passes its start at " + Pt(best_point) + ", " +
                  Num(best) + " away";
  out->repairs.push_back(r);
  *w = std::move(cut);
}

// ---- loops -------------------------------------------------------------------------------------
struct Loop {
  int i, j;           // the crossing's segments, i < j
  Eigen::Vector2d x;  // the crossing
  bool inner;         // the loop is points i+1..j (else, closed only: j+1..end, 0..i)
  double span, area;
};

// One round: every crossing's smaller side, removed (or, thin, uncrossed) when negligible; loops
// that touch each other wait for the next round. Returns false when nothing was changed.
// `*simple` is set when the round found the closed stroke simple (nothing to do). With
// `uncrossed`, thin loops are uncrossed and counted there; without, every loop is cut.
bool RemoveLoopsOnce(Work* w, bool closed, double diagonal, const StrokeRepairOptions& options,
                     int* uncrossed, RepairedStroke* out, std::optional<bool>* simple) {
  simple->reset();
  const int m = w->size();
  if (m < 4) return false;
  const Eigen::Matrix2Xd p = w->Matrix();
  if (closed && internal::IsSimplePolygon(p)) {
    *simple = true;
    return false;
  }
  std::size_t total = 0;
  bool truncated = false;
  const std::vector<Crossing> crossings = internal::FindCrossings(
      p, closed, std::numeric_limits<std::size_t>::max(), &total, &truncated);
  if (truncated || crossings.empty()) return false;  // a scribble is refused, not repaired

  const std::vector<double> s = ArcLengths(*w);
  const double perimeter = s.back() + (closed ? (p.col(m - 1) - p.col(0)).norm() : 0.0);
  // Prefix sums of the shoelace terms: the area of any run closed through the crossing in O(1).
  std::vector<double> shoelace(static_cast<size_t>(m), 0.0);
  for (int k = 1; k < m; ++k)
    shoelace[static_cast<size_t>(k)] =
        shoelace[static_cast<size_t>(k - 1)] + Cross(p.col(k - 1), p.col(k));
  const double closing = Cross(p.col(m - 1), p.col(0));
  std::vector<Loop> removable;
  for (const Crossing& c : crossings) {
    const int i = c.segment_i, j = c.segment_j;
    if (i + 1 > j || j >= m) continue;
    const Eigen::Vector2d x = c.point;
    const double span_inner = (x - p.col(i + 1)).norm() + s[static_cast<size_t>(j)] -
                              s[static_cast<size_t>(i + 1)] + (p.col(j) - x).norm();
    const double area_inner =
        0.5 * std::abs(Cross(x, p.col(i + 1)) + shoelace[static_cast<size_t>(j)] -
                       shoelace[static_cast<size_t>(i + 1)] + Cross(p.col(j), x));
    Loop loop{i, j, x, true, span_inner, area_inner};
    if (closed && j + 1 <= m && perimeter - span_inner < span_inner) {
      // The outer side: x, p[j+1..m-1], p[0..i], x.
      const double run = (j + 1 < m ? shoelace[static_cast<size_t>(m - 1)] -
                                          shoelace[static_cast<size_t>(j + 1)] + closing
                                    : 0.0) +
                         shoelace[static_cast<size_t>(i)];
      const Eigen::Vector2d first = p.col((j + 1) % m);
      loop = {i,
              j,
              x,
              false,
              perimeter - span_inner,
              0.5 * std::abs(Cross(x, first) + run + Cross(p.col(i), x))};
    }
    if (loop.span <= options.loop_span * perimeter ||
        loop.area <= options.loop_area * diagonal * diagonal)
      removable.push_back(loop);
  }
  if (removable.empty()) return false;
  std::sort(removable.begin(), removable.end(),
            [](const Loop& a, const Loop& b) { return a.span < b.span; });
  std::vector<char> used(static_cast<size_t>(m), 0);
  std::vector<const Loop*> chosen;
  for (const Loop& loop : removable) {
    if (!loop.inner) {
      if (chosen.empty()) chosen.push_back(&loop);
      break;  // an outer loop moves the start: alone in its round
    }
    bool free = true;
    for (int k = loop.i; k <= loop.j + 1 && k < m && free; ++k)
      free = !used[static_cast<size_t>(k)];
    if (!free) continue;
    for (int k = loop.i; k <= loop.j + 1 && k < m; ++k) used[static_cast<size_t>(k)] = 1;
    chosen.push_back(&loop);
  }
  if (chosen.empty()) return false;
  const double spacing = perimeter / m;
  // (At least two points between the crossing segments: reversing one point changes nothing.)
  auto thin = [&](const Loop& loop) {
    return uncrossed != nullptr && loop.inner && loop.j - loop.i >= 2 &&
           loop.span >= kThinLoopSpacings * spacing &&
           loop.span <= options.loop_span * perimeter &&
           2.0 * loop.area <= kThinLoopWidth * loop.span * loop.span;
  };
  auto record = [&](const Loop& loop, int first, int last, bool uncross) {
    StrokeRepair r;
    r.kind = StrokeRepair::Kind::kLoop;
    r.point = loop.x;
    r.size = loop.span;
    r.area = loop.area;
    r.first = first;
    r.last = last;
    r.description = (uncross ? "uncrossed a thin loop " : "removed a loop ") + Num(loop.span) +
                    " long (" + Percent(loop.span / perimeter) + " of the stroke) enclosing " +
                    Num(loop.area) + " at its crossing " + Pt(loop.x) +
                    (uncross ? " (its points kept, in reverse order)" : "");
    out->repairs.push_back(r);
  };
  Work next;
  if (!chosen.front()->inner) {
    const Loop& loop = *chosen.front();
    record(loop, w->src[static_cast<size_t>((loop.j + 1) % m)],
           w->src[static_cast<size_t>(loop.i)], false);
    next.Add(loop.x, w->src[static_cast<size_t>(loop.i)]);
    for (int k = loop.i + 1; k <= loop.j; ++k)
      next.Add(w->p[static_cast<size_t>(k)], w->src[static_cast<size_t>(k)]);
  } else {
    std::map<int, const Loop*> at;  // first removed point -> loop
    for (const Loop* loop : chosen) at[loop->i + 1] = loop;
    for (int k = 0; k < m; ++k) {
      const auto hit = at.find(k);
      if (hit == at.end()) {
        next.Add(w->p[static_cast<size_t>(k)], w->src[static_cast<size_t>(k)]);
        continue;
      }
      const Loop& loop = *hit->second;
      // The loop's input points, whatever order an earlier uncrossing left their sources in.
      const auto sources =
          std::minmax_element(w->src.begin() + loop.i + 1, w->src.begin() + loop.j + 1);
      const bool uncross = thin(loop);
      record(loop, *sources.first, *sources.second, uncross);
      if (uncross) {
        // p[i] -> p[j], p[j-1], ..., p[i+1] -> p[j+1]: the two segments that crossed become the
        // two that do not (a 2-opt move), and every drawn point stays.
        for (int q = loop.j; q > loop.i; --q)
          next.Add(w->p[static_cast<size_t>(q)], w->src[static_cast<size_t>(q)]);
        ++*uncrossed;
      } else {
        next.Add(loop.x, w->src[static_cast<size_t>(loop.i)]);
      }
      k = loop.j;  // resume after the loop's last point
    }
  }
  if (closed) next.DropClosingRepeat();
  if (next.size() < 3) return false;
  *w = std::move(next);
  return true;
}

// Returns whether the final closed stroke is simple when the last round found out (the check
// then need not sort its vertices again).
// With `uncrossed`, thin loops are uncrossed and counted there (RemoveLoopsOnce).
std::optional<bool> RemoveLoops(Work* w, bool closed, double diagonal,
                                const StrokeRepairOptions& options, RepairedStroke* out,
                                int* uncrossed) {
  std::optional<bool> simple;
  for (int round = 0; round < kMaxLoopRounds; ++round)
    if (!RemoveLoopsOnce(w, closed, diagonal, options, uncrossed, out, &simple)) return simple;
  return std::nullopt;
}

// ---- spikes ------------------------------------------------------------------------------------
// A tip where the stroke runs out and back along itself: the points at equal arc length before
// and after it stay within kSpikeWidth of their distance from the tip, for at least a quarter of
// spike_length and at most spike_length (a longer needle is a shape, not a jerk of the hand).
// The excursion is replaced by the midpoint of its base.
bool RemoveSpikes(Work* w, bool closed, double diagonal, const StrokeRepairOptions& options,
                  RepairedStroke* out) {
  const int m = w->size();
  if (m < 5) return false;
  std::vector<double> s = ArcLengths(*w);
  const double perimeter = s.back() + (closed ? (w->p.back() - w->p.front()).norm() : 0.0);
  const double max_length = options.spike_length * diagonal;
  const double step = max_length / kSpikeSteps;
  if (!(step > 0) || 2.5 * max_length >= perimeter) return false;
  // The point at arc length a (wrapped when closed; nullopt past an open stroke's ends).
  auto at = [&](double a) -> std::optional<Eigen::Vector2d> {
    if (closed) {
      a = std::fmod(a, perimeter);
      if (a < 0) a += perimeter;
    } else if (a < 0 || a > s.back()) {
      return std::nullopt;
    }
    const auto it = std::upper_bound(s.begin(), s.end(), a);
    const int k = static_cast<int>(it - s.begin()) - 1;
    const Eigen::Vector2d& from = w->p[static_cast<size_t>(k)];
    const Eigen::Vector2d& to = w->p[static_cast<size_t>((k + 1) % m)];
    const double seg =
        (k + 1 < m ? s[static_cast<size_t>(k + 1)] : perimeter) - s[static_cast<size_t>(k)];
    return seg > 0 ? from + (to - from) * ((a - s[static_cast<size_t>(k)]) / seg) : from;
  };
  auto together = [&](int k, double sigma) {
    const auto a = at(s[static_cast<size_t>(k)] - sigma), b = at(s[static_cast<size_t>(k)] + sigma);
    return a && b && (*a - *b).norm() <= kSpikeWidth * sigma;
  };
  std::vector<char> removed(static_cast<size_t>(m), 0);
  std::vector<std::optional<Eigen::Vector2d>> insert_before(static_cast<size_t>(m));
  bool any = false;
  for (int k = 0; k < m; ++k) {
    if (!together(k, step)) continue;
    int q = 1;
    while (q <= kSpikeSteps + 1 && together(k, (q + 1) * step)) ++q;
    if (q < 2 || q > kSpikeSteps) continue;  // too small to tell from jitter, or a long needle
    const double sigma = q * step;
    const Eigen::Vector2d a = *at(s[static_cast<size_t>(k)] - sigma);
    const Eigen::Vector2d b = *at(s[static_cast<size_t>(k)] + sigma);
    const Eigen::Vector2d base = 0.5 * (a + b);
    const double height = (w->p[static_cast<size_t>(k)] - base).norm();
    if (height < 0.5 * sigma) continue;  // crumpled, not a spike (a loop or a cluster)
    // Vertices strictly inside (s_k - sigma, s_k + sigma), cyclically.
    std::vector<int> inside;
    for (int d = 0; d < m; ++d) {
      const int v = ((k - d) % m + m) % m;
      double back = s[static_cast<size_t>(k)] - s[static_cast<size_t>(v)];
      if (closed && back < 0) back += perimeter;
      if (!closed && v > k) break;
      if (back >= sigma) break;
      inside.push_back(v);
    }
    std::reverse(inside.begin(), inside.end());
    int after = -1;
    for (int d = 1; d < m; ++d) {
      const int v = (k + d) % m;
      if (!closed && k + d >= m) break;
      double ahead = s[static_cast<size_t>(v)] - s[static_cast<size_t>(k)];
      if (closed && ahead < 0) ahead += perimeter;
      if (ahead >= sigma) {
        after = v;
        break;
      }
      inside.push_back(v);
    }
    if (after < 0 || static_cast<int>(inside.size()) + 3 > m) continue;
    bool free = !insert_before[static_cast<size_t>(after)] && !removed[static_cast<size_t>(after)];
    for (const int v : inside)
      free = free && !removed[static_cast<size_t>(v)] && !insert_before[static_cast<size_t>(v)];
    if (!free) continue;
    for (const int v : inside) removed[static_cast<size_t>(v)] = 1;
    insert_before[static_cast<size_t>(after)] = base;
    StrokeRepair r;
    r.kind = StrokeRepair::Kind::kSpike;
    r.point = w->p[static_cast<size_t>(k)];
    r.size = height;
    r.first = w->src[static_cast<size_t>(inside.front())];
    r.last = w->src[static_cast<size_t>(inside.back())];
    if (inside.back() >= inside.front()) {
      // Not across the closing point: the sources' range, in whatever order an uncrossed loop
      // left them.
      for (const int v : inside) {
        r.first = std::min(r.first, w->src[static_cast<size_t>(v)]);
        r.last = std::max(r.last, w->src[static_cast<size_t>(v)]);
      }
    }
    r.description = "removed a spike " + Num(height) + " long at " + Pt(r.point);
    out->repairs.push_back(r);
    any = true;
  }
  if (!any) return false;
  Work next;
  for (int k = 0; k < m; ++k) {
    if (insert_before[static_cast<size_t>(k)])
      next.Add(*insert_before[static_cast<size_t>(k)], w->src[static_cast<size_t>(k)]);
    if (!removed[static_cast<size_t>(k)])
      next.Add(w->p[static_cast<size_t>(k)], w->src[static_cast<size_t>(k)]);
  }
  if (closed) next.DropClosingRepeat();
  *w = std::move(next);
  return true;
}

bool IsClosed(const Work& w, bool explicitly, double max_gap_fraction) {
  if (explicitly) return true;
  const std::vector<double> s = ArcLengths(w);
  const double gap = (w.p.back() - w.p.front()).norm();
  const double perimeter = s.back() + gap;
  return perimeter > 0 && gap <= max_gap_fraction * perimeter;
}

// ---- jitter ------------------------------------------------------------------------------------
// The last repair: the curve is closed and simple, so the smoother sees neither the defects above
// nor a crossing. The smoothed curve can still cross itself: between points the jitter reordered
// (one drawn a little behind the one before), where the estimates from either side of a corner
// overlap, or across a notch narrower than the noise. Loops a few noise widths or point spacings
// long are cut off, as any jitter loop; what still crosses gets its drawn positions back, over a
// stretch that doubles until no crossing is left. Whatever the path, no drawn point may end up
// farther from the result than the noise explains, or the stroke is left as drawn, with a note.
void SmoothStrokeJitter(Work* w, double quantum, double diagonal,
                        const StrokeRepairOptions& options, RepairedStroke* out) {
  const double sigma = internal::EstimateJitter(w->p, quantum > 0);
  const double floor = std::max(options.jitter_quanta * quantum, options.jitter_min * diagonal);
  if (!(sigma > floor)) return;
  const int m = w->size();
  const Eigen::Matrix2Xd drawn = w->Matrix();
  const double length = Perimeter(drawn);
  const std::vector<Eigen::Vector2d> smoothed =
      internal::SmoothJitter(w->p, sigma, kJitterWindow * length);
  // Every drawn point within what the noise explains of the result (one direction only).
  auto explains_drawing = [&](const Work& c) {
    const PolylineDistance to_result(c.Matrix());
    for (Eigen::Index k = 0; k < drawn.cols(); ++k)
      if (!(to_result.Distance(drawn.col(k)) <= kJitterFeatureSigmas * sigma)) return false;
    return true;
  };
  // Loops cut by their length only (a notch is narrow too). Sources here index the points before
  // smoothing.
  auto cut_loops = [&](double span) {
    Work c;
    for (int k = 0; k < m; ++k) {
      c.p.push_back(smoothed[static_cast<size_t>(k)]);
      c.src.push_back(k);
    }
    StrokeRepairOptions tiny = options;
    tiny.loop_span = std::min(options.loop_span, span / length);
    tiny.loop_area = 0;
    RepairedStroke loops;
    // (The smoothed stroke's crossings are cut, not uncrossed: they are the smoothing's own.)
    const bool simple =
        RemoveLoops(&c, true, diagonal, tiny, &loops, nullptr) == std::optional<bool>(true);
    return std::make_tuple(std::move(c), simple, loops.repairs.size());
  };
  auto [candidate, simple, loops_cut] =
      cut_loops(std::max(kJitterLoopSigmas * sigma, kJitterLoopSpacings * length / m));
  // A longer cut may take away what was drawn (the tip of a notch or of a stem whose sides the
  // smoothing made cross): then only the shortest loops are cut. `explained` holds for the
  // candidate as long as it is this first one.
  const bool explained = simple && explains_drawing(candidate);
  if (!explained) std::tie(candidate, simple, loops_cut) = cut_loops(kJitterLoopSigmas * sigma);
  // What still crosses is kept as drawn. A crossing point the loop cut inserted goes back to its
  // segment's first point, which repeats the point before it: repeats are dropped.
  for (int round = 0; round <= kJitterKeepRounds && !simple; ++round) {
    std::size_t total = 0;
    bool truncated = false;
    const std::vector<Crossing> crossings = internal::FindCrossings(
        candidate.Matrix(), true, internal::kMaxCrossingLocations, &total, &truncated);
    simple = total == 0;
    if (simple || round == kJitterKeepRounds) break;
    const int c_size = candidate.size();
    std::vector<char> restore(static_cast<size_t>(c_size), 0);
    const int reach = kJitterKeepPoints << round;
    for (const Crossing& c : crossings)
      for (const int segment : {c.segment_i, c.segment_j})
        for (int k = segment - reach; k <= segment + 1 + reach; ++k)
          restore[static_cast<size_t>(((k % c_size) + c_size) % c_size)] = 1;
    Work next;
    for (int k = 0; k < c_size; ++k) {
      const int from = candidate.src[static_cast<size_t>(k)];
      next.Add(restore[static_cast<size_t>(k)] ? w->p[static_cast<size_t>(from)]
                                               : candidate.p[static_cast<size_t>(k)],
               from);
    }
    next.DropClosingRepeat();
    candidate = std::move(next);
  }
  if (!simple || !(explained || explains_drawing(candidate))) {
    out->notes.push_back("jitter of about " + Num(sigma) + " was left as drawn: smoothing it " +
                         (simple ? "would move the stroke away from what was drawn"
                                 : "would make the stroke cross itself"));
    return;
  }
  // What the result did, point by point: moved, or kept as drawn although the smoother moved it.
  double largest = 0;
  Eigen::Vector2d most_moved = candidate.p.front();
  int kept_count = 0;
  for (int k = 0; k < candidate.size(); ++k) {
    const size_t from = static_cast<size_t>(candidate.src[static_cast<size_t>(k)]);
    const Eigen::Vector2d& at = candidate.p[static_cast<size_t>(k)];
    if (at != smoothed[from] && at != w->p[from]) continue;  // a crossing a loop cut inserted
    const double moved = (at - w->p[from]).norm();
    if (moved > largest) {
      largest = moved;
      most_moved = at;
    }
    kept_count += moved == 0 && smoothed[from] != w->p[from];
  }
  StrokeRepair r;
  r.kind = StrokeRepair::Kind::kJitter;
  r.point = most_moved;
  r.size = sigma;
  // Every point may move; sources run backwards through a stroke joined reversed.
  r.first = *std::min_element(w->src.begin(), w->src.end());
  r.last = *std::max_element(w->src.begin(), w->src.end());
  r.description = "smoothed jitter of about " + Num(sigma) + " (" + Num(sigma / diagonal * 100) +
                  " % of the diagonal); the largest move, " + Num(largest) + ", at " + Pt(r.point);
  if (loops_cut > 0) r.description += "; " + std::to_string(loops_cut) + " loops it left cut off";
  if (kept_count > 0)
    r.description += "; " + std::to_string(kept_count) +
                     " points kept as drawn where the smoothed stroke would cross itself";
  out->repairs.push_back(r);
  for (int& from : candidate.src) from = w->src[static_cast<size_t>(from)];
  *w = std::move(candidate);
}

}  // namespace

void internal::CheckStrokeStarts(const std::vector<int>& stroke_starts, Eigen::Index n) {
  for (size_t k = 0; k < stroke_starts.size(); ++k) {
    const int start = stroke_starts[k];
    const int before = k == 0 ? 0 : stroke_starts[k - 1];
    if (start <= before || start >= n) {
      throw InputError("stroke " + std::to_string(k + 2) + " starts at point " +
                       std::to_string(start) + ": expected a start after point " +
                       std::to_string(before) + " and before " + std::to_string(n) +
                       " (an empty stroke?)");
    }
  }
}

const char* ToString(StrokeRepair::Kind kind) {
  switch (kind) {
    case StrokeRepair::Kind::kJoin:
      return "join";
    case StrokeRepair::Kind::kOvershoot:
      return "overshoot";
    case StrokeRepair::Kind::kLoop:
      return "loop";
    case StrokeRepair::Kind::kHesitation:
      return "hesitation";
    case StrokeRepair::Kind::kSpike:
      return "spike";
    case StrokeRepair::Kind::kJitter:
      return "jitter";
  }
  return "unknown";
}

bool StrokeRepairOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  auto in = [](double v, double lo, double hi) { return v >= lo && v <= hi; };
  if (!in(closing_fraction, 1e-6, 0.25))
    return fail("closing_fraction must be in (0, 0.25], got " + Num(closing_fraction));
  if (!in(loop_span, 0.0, 0.25))
    return fail("loop_span must be in [0, 0.25], got " + Num(loop_span));
  if (!in(loop_area, 0.0, 0.01))
    return fail("loop_area must be in [0, 0.01], got " + Num(loop_area));
  if (!in(spike_length, 0.0, 0.1))
    return fail("spike_length must be in [0, 0.1], got " + Num(spike_length));
  if (!in(hesitation_radius, 0.0, 0.05))
    return fail("hesitation_radius must be in [0, 0.05], got " + Num(hesitation_radius));
  if (!in(stroke_gap, 0.0, 0.5))
    return fail("stroke_gap must be in [0, 0.5], got " + Num(stroke_gap));
  if (!in(jitter_quanta, 0.0, 100.0))
    return fail("jitter_quanta must be in [0, 100], got " + Num(jitter_quanta));
  if (!in(jitter_min, 0.0, 0.05))
    return fail("jitter_min must be in [0, 0.05], got " + Num(jitter_min));
  return true;
}

RepairedStroke RepairStroke(const StrokeInput& input, const StrokeRepairOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("StrokeRepairOptions: " + why);
  internal::CheckStrokeStarts(input.stroke_starts, input.points.cols());
  if (!input.points.allFinite()) throw InputError("RepairStroke: the points must be finite");
  RepairedStroke out;
  Work w = JoinStrokes(input, options, &out);
  bool explicitly_closed = input.explicitly_closed;
  // The last stroke ends exactly where the first began.
  if (!input.stroke_starts.empty() && w.DropClosingRepeat()) {
    explicitly_closed = true;
    out.closed_at_crossing = true;
  }
  if (options.enabled && out.errors.empty() && w.size() >= 5) {
    const double diagonal = Diagonal(w);
    if (diagonal > 0) {
      MergeHesitations(&w, diagonal, options, &out);
      if (!explicitly_closed) TrimOvershoot(&w, input.max_gap_fraction, options, &out);
      const bool closed =
          out.closed_at_crossing || IsClosed(w, explicitly_closed, input.max_gap_fraction);
      // Loops, then spikes, then the loops the spikes' removal leaves. Thin loops are uncrossed
      // rather than cut; should the stroke still cross itself after some were, it all runs again
      // with every loop cut, as before (a stroke is never refused for keeping what was drawn).
      const Work before_loops = w;
      const RepairedStroke reported = out;
      int uncrossed = 0;
      for (const bool uncross_thin : {true, false}) {
        if (!uncross_thin) {
          w = before_loops;
          out = reported;
        }
        int* count = uncross_thin ? &uncrossed : nullptr;
        out.simple = RemoveLoops(&w, closed, diagonal, options, &out, count);
        // Spikes next to each other wait for the next pass, as loops do.
        bool spikes = false;
        for (int pass = 0;
             pass < kMaxLoopRounds && RemoveSpikes(&w, closed, diagonal, options, &out); ++pass)
          spikes = true;
        if (spikes) out.simple = RemoveLoops(&w, closed, diagonal, options, &out, count);
        if (!closed || out.simple == true || uncrossed == 0) break;
      }
      if (options.smooth_jitter && closed && out.simple == true)
        SmoothStrokeJitter(&w, internal::CoordinateQuantum(input.points), diagonal, options, &out);
    }
  }
  out.points = w.Matrix();
  out.source = w.src;
  return out;
}

}  // namespace sddt
