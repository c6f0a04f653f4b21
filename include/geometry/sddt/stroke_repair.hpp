#pragma once
// Hand-drawn strokes: telling what a person meant from the noise of drawing it. A closed loop drawn
// with a mouse or a finger overshoots or stops short of its start, carries jitter loops a fraction
// of a pixel wide, pauses (a cluster of points) and jerks (a spike a few pixels long); the pen may
// be lifted and the loop drawn in several strokes; and the hand trembles (jitter: noise at every
// point). RepairStroke removes exactly those, reporting
// each repair with its location and size, and leaves every crossing between distant parts of the
// stroke (a figure-eight, a stroke traced twice, a real loop) for the admissibility check to
// refuse. CheckAdmissibility runs it first (AdmissibilityOptions::repair), so `validate`, `fit`
// and the sketch window clean a stroke the same way.
//
// Every threshold is relative to the stroke's size (its bounding-box diagonal or its length), so
// pixels and metres are repaired alike.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace sddt {

struct StrokeRepairOptions {
  // false: no repair at all (`--no-repair`): strokes are joined only where one ends exactly where
  // the next starts, and every crossing is refused.
  bool enabled = true;
  // The closing crossing of an overshoot is searched between the first and the last this fraction
  // of the stroke's length (in (0, 0.25]).
  double closing_fraction = 0.10;
  // A self-intersection closes a negligible loop, which is cut off at the crossing, when the
  // smaller side spans at most loop_span of the stroke's length or encloses at most loop_area
  // times the squared bounding-box diagonal. A thin one within loop_span (a stem or a tail whose
  // two sides the jitter made cross: at least 4 point spacings long, its mean width at most 6 %
  // of its length) is uncrossed instead, its points kept in reverse order; should the stroke still
  // cross itself after that, every loop is cut.
  double loop_span = 0.01;
  double loop_area = 1e-4;
  // A back-tracking spike: the stroke runs out and back along itself for at most spike_length of
  // the diagonal (its two sides closer than 0.3 of the distance from the tip).
  double spike_length = 0.01;
  // A hesitation: at least 10 consecutive points inside a box of 2 * hesitation_radius of the
  // diagonal whose path is at least 3 times longer than the box (the hand paused and dithered).
  double hesitation_radius = 0.005;
  // Largest gap between the end of one stroke and the start of the next that is joined, as a
  // fraction of the joined stroke's length.
  double stroke_gap = 0.05;
  // Jitter: when the stroke's estimated noise (a robust standard deviation of each point about a
  // local quadratic through its neighbours) is above both jitter_quanta times the coordinate
  // quantum (the step of the grid the input points lie on: 1 for pixels, 0 for points on no grid)
  // and jitter_min of the diagonal, every point is moved onto a local-polynomial estimate of the
  // curve, with windows chosen per point so that corners stay sharp. A pixel outline's staircase
  // and its straight runs fit exactly: it is quantisation, not jitter, and stays as it is. Where
  // the smoothed stroke would cross itself, short loops are cut off and the rest is kept as drawn;
  // when that cannot be done without moving the stroke away from what was drawn, the stroke is
  // left as drawn, with a note.
  bool smooth_jitter = true;
  double jitter_quanta = 0.6;
  double jitter_min = 2e-4;

  bool IsValid(std::string* why) const;
};

struct StrokeRepair {
  enum class Kind { kJoin, kOvershoot, kLoop, kHesitation, kSpike, kJitter };
  Kind kind = Kind::kLoop;
  Eigen::Vector2d point = Eigen::Vector2d::Zero();  // where: crossing, cluster centre, tip, gap
  // join: the gap; overshoot: the length trimmed; loop: the loop's length; hesitation: the
  // cluster's radius; spike: its length; jitter: the estimated noise (a standard deviation), with
  // `point` where the smoothing moved a point most. Sketch units.
  double size = 0;
  double area = 0;  // loop: the area it enclosed
  // The input points removed or replaced: first..last (indices into the points given to
  // RepairStroke; first > last wraps past the end, as an overshoot's trimmed ends do); -1 when
  // none (a join). Jitter: the first and last point of the stroke (every point may move).
  int first = -1, last = -1;
  std::string description;  // one line, with the numbers
};
// "join", "overshoot", "loop", "hesitation", "spike" or "jitter".
const char* ToString(StrokeRepair::Kind kind);

struct RepairedStroke {
  Eigen::Matrix2Xd points;  // the repaired stroke, in drawing order
  // For each repaired point, the input point it is or follows (a crossing point inserted on
  // segment k gets k), so locations in the repaired stroke map back to the input.
  std::vector<int> source;
  // An overshoot was cut at its closing crossing, or the last stroke ends exactly where the first
  // begins: the stroke is closed as drawn (its closing segment is not a gap).
  bool closed_at_crossing = false;
  std::vector<StrokeRepair> repairs;
  std::vector<std::string> errors;  // strokes too far apart to join
  std::vector<std::string> notes;   // a repair considered and not made, and why
  // Whether the repaired stroke, closed, is a simple polygon, when the loop repair's last check
  // found out (CGAL's exact predicate); empty otherwise.
  std::optional<bool> simple;
};

struct StrokeInput {
  Eigen::Matrix2Xd points;  // consecutive points, no exact consecutive duplicates
  // Where each stroke after the first begins (indices into points, increasing); empty: one stroke.
  std::vector<int> stroke_starts;
  // The last point was an exact repeat of the first (removed): closed as drawn, no overshoot.
  bool explicitly_closed = false;
  // A stroke whose end-to-start gap is at most this fraction of its closed length is closed
  // (the admissibility check closes the gap); a larger gap leaves it open.
  double max_gap_fraction = 0.05;
};

// Repairs a stroke. Throws sddt::InputError for invalid options or stroke starts.
RepairedStroke RepairStroke(const StrokeInput& input, const StrokeRepairOptions& options = {});

}  // namespace sddt
