// Admissibility of a sketch: closed, simple (CGAL exact predicates; crossings located with a box
// intersection pass and exact segment intersections), non-degenerate; warnings for corners,
// narrow necks and the drawing direction.
#include "sddt/admissibility.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Fuzzy_sphere.h>
#include <CGAL/Kd_tree.h>
#include <CGAL/Search_traits_2.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/property_map.h>
#include <boost/iterator/counting_iterator.hpp>
#include <nlohmann/json.hpp>

#include "crossings_internal.hpp"
#include "sddt/constants.hpp"
#include "sddt/error.hpp"
#include "sddt/model.hpp"
#include "sddt/sketch.hpp"
#include "stroke_repair_internal.hpp"
#include "text_internal.hpp"

namespace sddt {

// An admissible sketch is one the fit can turn into a model: the sketch range is the model's.
static_assert(kMaxSketchCoordinate == Model::kMaxCoordinate);
static_assert(kMinSketchScale == Model::kMinScale && kMaxSketchScale == Model::kMaxScale);

namespace {

using Epick = CGAL::Exact_predicates_inexact_constructions_kernel;
constexpr size_t kMaxReportedCrossings = 100;

using internal::Num;
using internal::Percent;
using internal::Pt;

// Collinear up to round-off: every point within 1e-10 of the extent from the line through the
// two points farthest apart (a relative test, so the verdict does not depend on scale or offset).
bool AllCollinear(const Eigen::Matrix2Xd& p) {
  Eigen::Index far = 0;
  (p.colwise() - p.col(0)).colwise().squaredNorm().maxCoeff(&far);
  Eigen::Index other = 0;
  (p.colwise() - p.col(far)).colwise().squaredNorm().maxCoeff(&other);
  const Eigen::Vector2d a = p.col(far), d = p.col(other) - a;
  const double length = d.norm();
  if (!(length > 0.0)) return true;
  for (Eigen::Index i = 0; i < p.cols(); ++i) {
    const Eigen::Vector2d r = p.col(i) - a;
    if (std::abs(d.x() * r.y() - d.y() * r.x()) / length > 1e-10 * length) return false;
  }
  return true;
}

// Sharp corners: turning angle between chords over +-2 samples of the curve resampled at 1/200 of
// its perimeter, so that pixel staircases and jitter do not count.
void WarnCorners(const Eigen::Matrix2Xd& closed, const AdmissibilityOptions& options,
                 std::vector<std::string>* warnings) {
  constexpr int kSamples = 200, kHalf = 2;
  const Eigen::Matrix2Xd c = ResampleByArcLength(closed, kSamples);
  std::vector<double> turning(kSamples, 0.0);
  auto at = [&](int i) { return c.col(((i % kSamples) + kSamples) % kSamples); };
  for (int i = 0; i < kSamples; ++i) {
    const Eigen::Vector2d u = at(i) - at(i - kHalf), w = at(i + kHalf) - at(i);
    turning[static_cast<size_t>(i)] =
        std::abs(std::atan2(u.x() * w.y() - u.y() * w.x(), u.dot(w))) * 180.0 / kPi;
  }
  std::vector<int> corners;
  for (int i = 0; i < kSamples; ++i) {
    const double t = turning[static_cast<size_t>(i)];
    if (!(t > options.corner_angle_deg)) continue;
    bool peak = true;  // keep one sample per corner: the local maximum (first of equal ones)
    for (int d = -kHalf; d <= kHalf && peak; ++d) {
      if (d == 0) continue;
      const double o = turning[static_cast<size_t>(((i + d) % kSamples + kSamples) % kSamples)];
      peak = d < 0 ? t > o : t >= o;
    }
    if (peak) corners.push_back(i);
  }
  if (corners.empty()) return;
  std::string where;
  for (size_t k = 0; k < corners.size() && k < 5; ++k) {
    where += (k ? ", " : "") + Pt(at(corners[k]));
  }
  if (corners.size() > 5) where += ", ...";
  warnings->push_back(std::to_string(corners.size()) + " sharp corner" +
                      (corners.size() == 1 ? "" : "s") + " (turning more than " +
                      Num(options.corner_angle_deg) + " degrees) near " + where +
                      ": not smooth, the fit approximates them");
}

// Narrow necks: two points of the curve closer than neck_fraction of its size while more than
// three times that apart along the curve.
void WarnNecks(const Eigen::Matrix2Xd& closed, const AdmissibilityOptions& options,
               std::vector<std::string>* warnings) {
  if (!(options.neck_fraction > 0.0)) return;
  const double size = BoundingBoxDiagonal(closed);
  const double radius = options.neck_fraction * size;
  const double perimeter = Perimeter(closed);
  const int n = static_cast<int>(std::clamp(std::ceil(2.0 * perimeter / radius), 64.0, 20000.0));
  const double spacing = perimeter / n;
  const Eigen::Matrix2Xd c = ResampleByArcLength(closed, n);

  using Point = Epick::Point_2;
  using Map = CGAL::Pointer_property_map<Point>::const_type;
  using Traits = CGAL::Search_traits_adapter<std::size_t, Map, CGAL::Search_traits_2<Epick>>;
  using Tree = CGAL::Kd_tree<Traits>;
  std::vector<Point> pts;
  pts.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) pts.emplace_back(c(0, i), c(1, i));
  const std::vector<Point>& stored = pts;
  const Map map = CGAL::make_property_map(stored);
  Tree tree(boost::counting_iterator<std::size_t>(0),
            boost::counting_iterator<std::size_t>(pts.size()), Tree::Splitter(), Traits(map));
  double best = radius;
  int best_i = -1, best_j = -1;
  std::vector<std::size_t> found;
  for (int i = 0; i < n; ++i) {
    found.clear();
    tree.search(std::back_inserter(found),
                CGAL::Fuzzy_sphere<Traits>(static_cast<std::size_t>(i), radius, 0.0, Traits(map)));
    for (const std::size_t js : found) {
      const int j = static_cast<int>(js);
      if (j <= i) continue;
      const int steps = std::min(j - i, n - (j - i));
      if (steps * spacing <= 3.0 * radius) continue;  // neighbours along the curve
      const double d = (c.col(i) - c.col(j)).norm();
      if (d < best) {
        best = d;
        best_i = i;
        best_j = j;
      }
    }
  }
  if (best_i < 0) return;
  warnings->push_back("narrow neck: the curve comes within " + Num(best) + " (" +
                      Percent(best / size) + " of its size) of itself between " +
                      Pt(c.col(best_i)) + " and " + Pt(c.col(best_j)) + ": hard to fit");
}

}  // namespace

bool AdmissibilityOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(max_gap_fraction >= 0.0 && max_gap_fraction < 1.0)) {
    return fail("max_gap_fraction must be in [0, 1), got " + Num(max_gap_fraction));
  }
  if (!(corner_angle_deg > 0.0 && corner_angle_deg <= 180.0)) {
    return fail("corner_angle_deg must be in (0, 180], got " + Num(corner_angle_deg));
  }
  if (!(neck_fraction >= 0.0 && neck_fraction < 0.5)) {
    return fail("neck_fraction must be in [0, 0.5), got " + Num(neck_fraction));
  }
  if (min_points < 3)
    return fail("min_points must be at least 3, got " + std::to_string(min_points));
  if (!(min_area_ratio >= 0.0 && min_area_ratio < 1.0)) {
    return fail("min_area_ratio must be in [0, 1), got " + Num(min_area_ratio));
  }
  std::string repair_why;
  if (!repair.IsValid(&repair_why)) return fail("repair: " + repair_why);
  return true;
}

AdmissibilityReport CheckAdmissibility(const Eigen::Matrix2Xd& points,
                                       const AdmissibilityOptions& options,
                                       const std::vector<int>& stroke_starts) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("AdmissibilityOptions: " + why);
  AdmissibilityReport report;
  report.orientation = "ccw";
  // Every number below (squared lengths, areas, CGAL's exact predicates) stays finite only for
  // coordinates in range, and a model holds only such a sketch's normalisation: checked here,
  // where every sketch enters (validate, fit, eval, plot), so that they agree.
  const std::string range_error = CoordinateRangeError(points, kMaxSketchCoordinate);
  if (!range_error.empty()) {
    report.errors.push_back(range_error);
    return report;
  }

  // Clean-up: exact consecutive duplicates, and an exact repeat of the first point at the end.
  const Eigen::Index n = points.cols();
  internal::CheckStrokeStarts(stroke_starts, n);
  std::vector<Eigen::Index> kept;
  std::vector<int> starts;  // stroke starts as positions in kept
  size_t next_start = 0;
  int duplicates = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const bool starts_stroke = next_start < stroke_starts.size() && i == stroke_starts[next_start];
    if (starts_stroke) ++next_start;
    if (!kept.empty() && points.col(i) == points.col(kept.back())) {
      ++duplicates;
      // A stroke starting exactly where the last one ended continues it.
      continue;
    }
    if (starts_stroke && !kept.empty()) starts.push_back(static_cast<int>(kept.size()));
    kept.push_back(i);
  }
  bool explicitly_closed = false;
  if (kept.size() > 1 && points.col(kept.back()) == points.col(kept.front())) {
    kept.pop_back();
    explicitly_closed = true;
    while (!starts.empty() && starts.back() >= static_cast<int>(kept.size())) starts.pop_back();
  }
  if (duplicates > 0) {
    report.warnings.push_back("removed " + std::to_string(duplicates) +
                              " exact consecutive duplicate point" + (duplicates == 1 ? "" : "s"));
  }
  Eigen::Matrix2Xd p(2, static_cast<Eigen::Index>(kept.size()));
  for (size_t k = 0; k < kept.size(); ++k)
    p.col(static_cast<Eigen::Index>(k)) = points.col(kept[k]);

  // The hand-drawing repairs (or, with repair off, only the strict join of strokes that meet).
  std::optional<bool> known_simple;  // the repair's own simplicity check of the final stroke
  if (options.repair.enabled || !starts.empty()) {
    StrokeInput input;
    input.points = p;
    input.stroke_starts = starts;
    input.explicitly_closed = explicitly_closed;
    input.max_gap_fraction = options.max_gap_fraction;
    const RepairedStroke repaired = RepairStroke(input, options.repair);
    auto caller_index = [&kept](int k) {
      return k < 0 ? -1 : static_cast<int>(kept[static_cast<size_t>(k)]);
    };
    for (StrokeRepair r : repaired.repairs) {
      r.first = caller_index(r.first);
      r.last = caller_index(r.last);
      report.repairs.push_back(r);
    }
    if (!repaired.errors.empty()) {
      report.points = static_cast<int>(kept.size());
      report.errors = repaired.errors;
      return report;
    }
    std::vector<Eigen::Index> mapped(repaired.source.size());
    for (size_t k = 0; k < mapped.size(); ++k)
      mapped[k] = kept[static_cast<size_t>(repaired.source[k])];
    kept = std::move(mapped);
    p = repaired.points;
    explicitly_closed = explicitly_closed || repaired.closed_at_crossing;
    known_simple = repaired.simple;
    // Jitter smoothing moves every point, so it is always listed; of the local repairs, the
    // first few.
    constexpr size_t kListed = 5;
    size_t listed = 0, local = 0;
    for (const StrokeRepair& r : report.repairs) {
      const bool always = r.kind == StrokeRepair::Kind::kJitter;
      if (!always) ++local;
      if (always || local <= kListed) {
        report.warnings.push_back("repaired the stroke: " + r.description);
        ++listed;
      }
    }
    if (report.repairs.size() > listed) {
      report.warnings.push_back(
          "repaired the stroke: " + std::to_string(report.repairs.size() - listed) +
          " more repairs (listed in the JSON report)");
    }
    for (const std::string& note : repaired.notes) report.warnings.push_back(note);
  }
  const int m = static_cast<int>(p.cols());
  report.points = m;

  // Distinct points, counted only up to min_points (what the check needs): a sort of every point
  // cost a tenth of validating a million-point sketch.
  std::set<std::pair<double, double>> seen;
  for (int k = 0; k < m && static_cast<int>(seen.size()) < options.min_points; ++k)
    seen.emplace(p(0, k), p(1, k));
  const int distinct = static_cast<int>(seen.size());

  report.perimeter = Perimeter(p);
  const double signed_area = SignedArea(p);
  report.area = std::abs(signed_area);
  report.orientation = Orientation(p);
  if (m >= 2) {
    report.gap = explicitly_closed ? 0.0 : (p.col(m - 1) - p.col(0)).norm();
    report.gap_fraction = report.perimeter > 0.0 ? report.gap / report.perimeter : 0.0;
  }
  if (distinct < options.min_points) {
    report.errors.push_back("degenerate: only " + std::to_string(distinct) + " distinct point" +
                            (distinct == 1 ? "" : "s") + ", at least " +
                            std::to_string(options.min_points) + " are needed");
    return report;
  }
  // Too small for its distance from the origin: centring would leave too few digits of the shape.
  // stableNorm: the squares of a tiny sketch's extent underflow.
  const double extent = (p.rowwise().maxCoeff() - p.rowwise().minCoeff()).stableNorm();
  const double magnitude = p.cwiseAbs().maxCoeff();
  if (!(extent >= kMinSketchScale && extent >= kMinExtentRelative * magnitude)) {
    report.errors.push_back(
        "degenerate: the sketch spans " + Num(extent) + ", less than " +
        (extent < kMinSketchScale
             ? Num(kMinSketchScale)
             : Num(kMinExtentRelative) + " of its largest coordinate " + Num(magnitude)) +
        ": too small to be fitted in double precision (shift it towards the "
        "origin or scale it up)");
    return report;
  }
  if (AllCollinear(p)) {
    report.errors.push_back("degenerate: all points are collinear, the curve encloses no area");
    return report;
  }
  // The fit's normalisation (its mean radius), which the model stores.
  const double scale = NormaliseSketch(p).scale;
  if (!(scale >= kMinSketchScale && scale <= kMaxSketchScale)) {
    report.errors.push_back("the sketch's size (mean radius " + Num(scale) + ") is outside [" +
                            Num(kMinSketchScale) + ", " + Num(kMaxSketchScale) +
                            "], the range a model holds: rescale it");
    return report;
  }

  report.closed = explicitly_closed || report.gap_fraction <= options.max_gap_fraction;
  if (!explicitly_closed) {
    if (report.closed) {
      report.warnings.push_back("closed the gap of " + Num(report.gap) + " (" +
                                Percent(report.gap_fraction) +
                                " of the perimeter) between the last point " + Pt(p.col(m - 1)) +
                                " and the first " + Pt(p.col(0)));
    } else {
      report.errors.push_back("not closed: the gap between the last point " + Pt(p.col(m - 1)) +
                              " and the first " + Pt(p.col(0)) + " is " + Num(report.gap) + ", " +
                              Percent(report.gap_fraction) + " of the perimeter (at most " +
                              Percent(options.max_gap_fraction) + " is closed automatically)");
    }
  }

  // Simple: CGAL's exact predicate decides; the crossing search locates.
  const bool polygon_simple =
      known_simple && report.closed ? *known_simple : internal::IsSimplePolygon(p);
  size_t total = 0;
  bool truncated = false;
  if (!polygon_simple || !report.closed) {
    // Map segment names back to the caller's point indices.
    report.crossings =
        internal::FindCrossings(p, report.closed, kMaxReportedCrossings, &total, &truncated);
    for (Crossing& c : report.crossings) {
      c.segment_i = static_cast<int>(kept[static_cast<size_t>(c.segment_i)]);
      c.segment_j = static_cast<int>(kept[static_cast<size_t>(c.segment_j)]);
    }
  }
  report.simple =
      report.closed ? polygon_simple && report.crossings.empty() : report.crossings.empty();
  if (report.closed && !polygon_simple && report.crossings.empty()) {
    report.errors.push_back("not simple: the curve intersects itself");
  } else if (!report.crossings.empty()) {
    const Crossing& c = report.crossings.front();
    report.errors.push_back(
        "not simple: " + std::string(truncated ? "at least " : "") + std::to_string(total) +
        " self-intersection" + (total == 1 ? "" : "s") + " (crossings or touchings); " +
        (c.touching ? "touching" : "crossing") + " at " + Pt(c.point) + " between segments " +
        std::to_string(c.segment_i) + " and " + std::to_string(c.segment_j) +
        (total > report.crossings.size()
             ? "; the first " + std::to_string(report.crossings.size()) + " are listed"
             : ""));
    // The segment that closes a gap is not drawn: say so when it is the one that crosses.
    const int closing_segment = m > 0 ? static_cast<int>(kept.back()) : -1;
    const bool gap_crosses = report.closed && !explicitly_closed && report.gap > 0.0 &&
                             std::any_of(report.crossings.begin(), report.crossings.end(),
                                         [closing_segment](const Crossing& x) {
                                           return x.segment_j == closing_segment;
                                         });
    if (gap_crosses) {
      report.errors.push_back("segment " + std::to_string(closing_segment) +
                              " is the gap closed automatically (the straight line from the last "
                              "point back to the first): it crosses the stroke, so end the "
                              "stroke nearer its start");
    }
  }

  if (report.closed && report.simple) {
    const double ratio = 4.0 * kPi * report.area / (report.perimeter * report.perimeter);
    if (!(ratio >= options.min_area_ratio)) {
      report.errors.push_back(
          "degenerate: the curve encloses almost no area (4 pi area / "
          "perimeter^2 = " +
          Num(ratio) + ", at least " + Num(options.min_area_ratio) + " is needed)");
    }
  }
  report.admissible = report.errors.empty();
  if (report.admissible) {
    WarnCorners(p, options, &report.warnings);
    WarnNecks(p, options, &report.warnings);
    if (report.orientation == "cw") {
      report.warnings.push_back("drawn clockwise: the learned system circulates clockwise");
    }
    report.cleaned = p;
  }
  return report;
}

std::string AdmissibilityReport::ToJson() const {
  nlohmann::ordered_json j;
  j["admissible"] = admissible;
  j["closed"] = closed;
  j["gap"] = gap;
  j["gap_fraction"] = gap_fraction;
  j["simple"] = simple;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const Crossing& c : crossings) {
    list.push_back({{"point", {c.point.x(), c.point.y()}},
                    {"segments", {c.segment_i, c.segment_j}},
                    {"touching", c.touching}});
  }
  j["crossings"] = list;
  j["orientation"] = orientation;
  j["points"] = points;
  j["area"] = area;
  j["perimeter"] = perimeter;
  j["warnings"] = warnings;
  j["errors"] = errors;
  nlohmann::ordered_json fixes = nlohmann::ordered_json::array();
  for (const StrokeRepair& r : repairs) {
    fixes.push_back({{"kind", ToString(r.kind)},
                     {"point", {r.point.x(), r.point.y()}},
                     {"size", r.size},
                     {"area", r.area},
                     {"points", {r.first, r.last}},
                     {"description", r.description}});
  }
  j["repairs"] = fixes;
  return j.dump(2);
}

std::string AdmissibilityReport::ToText() const {
  std::ostringstream out;
  out << "admissible: " << (admissible ? "yes" : "no") << "\n";
  out << "closed:     " << (closed ? "yes" : "no");
  if (gap > 0.0)
    out << " (gap " << Num(gap) << ", " << Percent(gap_fraction) << " of the perimeter)";
  out << "\n";
  out << "simple:     " << (simple ? "yes" : "no") << "\n";
  for (const Crossing& c : crossings) {
    out << "  " << (c.touching ? "touching" : "crossing") << " at " << Pt(c.point) << ": segments "
        << c.segment_i << " and " << c.segment_j << "\n";
  }
  out << "orientation: " << orientation << "\n";
  out << "points: " << points << ", area " << Num(area) << ", perimeter " << Num(perimeter) << "\n";
  for (const std::string& w : warnings) out << "warning: " << w << "\n";
  for (const std::string& e : errors) out << "error: " << e << "\n";
  return out.str();
}

SurfaceSketch SurfaceSketch::Prepare(const Eigen::Matrix2Xd& points, const Eigen::Isometry3d& X_WS,
                                     const AdmissibilityOptions& options,
                                     AdmissibilityReport* report) {
  AdmissibilityReport local = CheckAdmissibility(points, options);
  if (report != nullptr) *report = local;
  if (!local.admissible) {
    throw InadmissibleSketch("the sketch is not admissible:\n" + local.ToText());
  }
  return FromReport(local, X_WS, options);
}

SurfaceSketch SurfaceSketch::FromReport(const AdmissibilityReport& report,
                                        const Eigen::Isometry3d& X_WS,
                                        const AdmissibilityOptions& options) {
  if (!report.admissible || report.cleaned.cols() < 3) {
    throw InadmissibleSketch("the sketch is not admissible:\n" + report.ToText());
  }
  if (!X_WS.matrix().allFinite()) throw InputError("surface sketch: X_WS is not finite");
  if (!(X_WS.translation().cwiseAbs().maxCoeff() <= kMaxSketchCoordinate)) {
    throw InputError(
        "surface sketch: the surface frame's origin " +
        Num(X_WS.translation().cwiseAbs().maxCoeff()) +
        " is outside the coordinate range |x|, |y|, |z| <= " + Num(kMaxSketchCoordinate));
  }
  SurfaceSketch sketch;
  sketch.points_ = report.cleaned;
  sketch.X_WS_ = X_WS;
  sketch.admissibility_ = options;
  return sketch;
}

}  // namespace sddt
