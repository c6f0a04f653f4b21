#pragma once
// Is a sketch a curve the fit can reach? The paper (Proposition 1) reaches any smooth simple
// closed curve, so the sketch must be closed (up to a small gap, closed automatically), simple (no
// crossing or touching) and non-degenerate (enough distinct points, non-zero enclosed area).
// Sharp corners, narrow necks and the drawing direction are warnings only.
//
// Every tolerance is relative to the sketch's own size, so the verdict does not depend on the
// units (a shape at 1e-6 or 1e9 scale validates like the same shape at unit scale).
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sddt/stroke_repair.hpp"

namespace sddt {

struct AdmissibilityOptions {
  // Largest gap between the last and the first point, as a fraction of the closed perimeter, that
  // is closed automatically; a larger gap makes the sketch inadmissible.
  double max_gap_fraction = 0.05;
  // A turning of the curve by more than this (degrees), measured at the scale of 1/100 of the
  // perimeter, is reported as a sharp corner.
  double corner_angle_deg = 60;
  // The curve coming within this fraction of its bounding-box diagonal of a part of itself that
  // is far along the curve is reported as a narrow neck.
  double neck_fraction = 0.02;
  // Fewest distinct points.
  int min_points = 5;
  // Smallest isoperimetric ratio 4 pi area / perimeter^2 (1 for a circle).
  double min_area_ratio = 1e-3;
  // What a hand-drawn stroke is cleaned of before the checks (sddt/stroke_repair.hpp): an
  // overshoot, jitter loops, hesitations, spikes, pen lifts. repair.enabled = false is the strict
  // check (`--no-repair`).
  StrokeRepairOptions repair;

  bool IsValid(std::string* why) const;
};

// A crossing or touching of two segments. Segment i joins cleaned point i to point i + 1 (the
// last segment closes the curve), indices in the points given to CheckAdmissibility. When the
// curve passes the location through a vertex, the segment ending at that vertex is named.
struct Crossing {
  Eigen::Vector2d point = Eigen::Vector2d::Zero();
  int segment_i = -1, segment_j = -1;  // segment_i < segment_j
  bool touching = false;  // a vertex lies on the other pass (no transversal crossing of interiors)
};

struct AdmissibilityReport {
  bool admissible = false, closed = false, simple = false;
  double gap = 0;           // distance between the last and the first point, sketch units
  double gap_fraction = 0;  // gap / closed perimeter
  std::vector<Crossing> crossings;
  std::string orientation;         // "ccw" or "cw"
  int points = 0;                  // points after clean-up
  double area = 0, perimeter = 0;  // enclosed |area| and closed perimeter, sketch units
  std::vector<std::string> warnings, errors;
  // What the stroke repair did (empty when the stroke needed none, or with repair off); point
  // indices in it are the caller's.
  std::vector<StrokeRepair> repairs;
  Eigen::Matrix2Xd cleaned;  // closed, duplicates removed, ready to fit; empty when inadmissible

  // The JSON of `sddt validate --json`: {"admissible", "closed", "gap", "simple", "crossings":
  // [{"point": [x, y], "segments": [i, j]}], "orientation", "points", "area", "perimeter",
  // "warnings", "errors"} plus "gap_fraction" and "touching" per crossing, and "repairs": [{"kind",
  // "point": [x, y], "size", "area", "points": [first, last], "description"}].
  std::string ToJson() const;
  std::string ToText() const;
};

// Decides admissibility of the sketch points (in drawing order, the first point not repeated or
// repeated exactly at the end), after the stroke repair (options.repair). `stroke_starts`: where
// each stroke after the first begins, for a sketch drawn in several strokes (Sketch::
// stroke_starts); empty for one. Non-finite points make the sketch inadmissible (an error).
// Throws sddt::InputError for invalid options or stroke starts.
AdmissibilityReport CheckAdmissibility(const Eigen::Matrix2Xd& points,
                                       const AdmissibilityOptions& options = {},
                                       const std::vector<int>& stroke_starts = {});

// A sketch on the surface that passed CheckAdmissibility: what the fit takes. Only Prepare makes
// one, so a SurfaceSketch is validated exactly once, with the options its maker chose, and `sddt
// validate` and `sddt fit` agree for every option.
class SurfaceSketch {
 public:
  // Validates `points` (surface-frame (x, z), sketch units) with `options`; throws
  // sddt::InadmissibleSketch with the report's text when inadmissible (the report is filled
  // either way when given). X_WS is the pose of the surface frame in the world.
  static SurfaceSketch Prepare(const Eigen::Matrix2Xd& points,
                               const Eigen::Isometry3d& X_WS = Eigen::Isometry3d::Identity(),
                               const AdmissibilityOptions& options = {},
                               AdmissibilityReport* report = nullptr);
  // The same from a report of CheckAdmissibility(points, options) the caller already has.
  static SurfaceSketch FromReport(const AdmissibilityReport& report, const Eigen::Isometry3d& X_WS,
                                  const AdmissibilityOptions& options);

  const Eigen::Matrix2Xd& points() const { return points_; }  // closed, cleaned (report.cleaned)
  const Eigen::Isometry3d& X_WS() const { return X_WS_; }
  const AdmissibilityOptions& admissibility() const { return admissibility_; }

 private:
  SurfaceSketch() = default;
  Eigen::Matrix2Xd points_;
  Eigen::Isometry3d X_WS_ = Eigen::Isometry3d::Identity();
  AdmissibilityOptions admissibility_;
};

}  // namespace sddt
