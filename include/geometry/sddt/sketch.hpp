#pragma once
// A user's sketch: reading it (CSV or JSON), writing it, and the preparation steps the fit needs
// (perimeter, area, orientation, arc-length resampling, light smoothing, normalisation).
//
// Points are the columns of a Matrix2Xd in the user's units. A "closed" polyline does not repeat
// its first point: the closing segment joins the last column to the first.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sddt/normalisation.hpp"

namespace sddt {

// The coordinates a sketch may have (checked once, by CheckAdmissibility, which every sketch
// passes before validate, fit, eval or plot use it): |x|, |y| <= kMaxSketchCoordinate, a size
// (NormaliseSketch's scale, the mean radius) in [kMinSketchScale, kMaxSketchScale] (the ranges a
// model file holds: Model::kMaxCoordinate, kMinScale, kMaxScale), and a bounding-box diagonal of
// at least kMinExtentRelative of its largest |coordinate|, so that once centred its points are
// rounded by at most ~1e-6 of its size (a double's spacing at |x| is 2.2e-16 |x|).
inline constexpr double kMaxSketchCoordinate = 1e12;
inline constexpr double kMinSketchScale = 1e-12, kMaxSketchScale = 1e12;
inline constexpr double kMinExtentRelative = 1e-10;
// What the distance queries and the preparation steps below accept (|x|, |y|): squared lengths
// and their sums (perimeter^2 of 1e8 points is below 1e218) stay far inside a double's range and
// CGAL's exact predicates never meet an overflow (past ~1e154 squared lengths are infinite).
inline constexpr double kMaxExactCoordinate = 1e100;
// Index of the first point with a coordinate that is not finite or beyond `limit` in absolute
// value; -1 when every point is in range.
Eigen::Index FirstPointOutOfRange(const Eigen::Matrix2Xd& points, double limit);
// "point I is not finite (x, y)" or "point I (x, y) is outside the coordinate range |x|, |y| <=
// LIMIT"; empty when every point is in range.
std::string CoordinateRangeError(const Eigen::Matrix2Xd& points, double limit);

struct Sketch {
  Eigen::Matrix2Xd points;         // as read, exact consecutive duplicates removed
  std::string source;              // file name (or the name given to the stream readers)
  std::vector<std::string> notes;  // clean-up done while reading, e.g. removed duplicates
  std::vector<int> lines;          // 1-based source line of each point (same size as points)
  // A sketch drawn in several strokes (JSON "strokes"): where each stroke after the first begins,
  // indices into points; empty for one stroke. CheckAdmissibility joins them.
  std::vector<int> stroke_starts;
};

// Reads a sketch, choosing the format by content ('{' or '[' first: JSON, else CSV). CSV: one
// "x,y" per line (a comma, or else whitespace, between the two numbers), an optional header line,
// '#' comments and blank lines. JSON: {"points": [[x, y], ...]} (or a bare [[x, y], ...]), or a
// sketch drawn in several strokes, {"strokes": [[[x, y], ...], ...]}.
// Throws sddt::InputError naming file:line (unreadable or empty file, non-numeric token, NaN or
// Inf, a row with other than two columns, no points).
// The file is read by ReadInputFile (sddt/input_file.hpp): at most 256 MiB, a directory is
// refused, a pipe or /dev/stdin is read with that bound.
Sketch ReadSketch(const std::string& path);
// The same on text already read; `source_name` names it in messages.
Sketch ReadSketchText(const std::string& text, const std::string& source_name);
Sketch ReadSketchCsv(std::istream& in, const std::string& source_name);
Sketch ReadSketchJson(std::istream& in, const std::string& source_name);
// Writes "x,y" then one row per point at full precision (%.17g), through a temporary file renamed
// into place. Throws sddt::InputError when the file cannot be written.
void WriteSketchCsv(const Eigen::Matrix2Xd& points, const std::string& path);

// Closed-polyline measures (the last point joins the first).
double Perimeter(const Eigen::Matrix2Xd& closed);
double SignedArea(const Eigen::Matrix2Xd& closed);  // > 0 counter-clockwise
// "ccw" or "cw" from the sign of the area ("ccw" when |area| <= 1e-12 perimeter^2).
std::string Orientation(const Eigen::Matrix2Xd& closed);
// Area-weighted centroid of the polygon; the vertex mean when the area is (relatively) zero.
Eigen::Vector2d Centroid(const Eigen::Matrix2Xd& closed);
// Diagonal of the axis-aligned bounding box (0 for no points): the size H is normalised by.
double BoundingBoxDiagonal(const Eigen::Matrix2Xd& points);

// Cumulative arc length / perimeter at each vertex, in [0, 1), starting at 0.
Eigen::VectorXd ArcLengthParameter(const Eigen::Matrix2Xd& closed);
// A point of a closed polyline: on the segment from vertex `segment` to the next, at `fraction`
// (in [0, 1]) of that segment's length.
struct PolylinePosition {
  Eigen::Index segment = 0;
  double fraction = 0.0;
};
// Where the arc lengths 0, L / n, ..., (n - 1) L / n fall along the closed polyline (L its
// perimeter), zero-length segments skipped. Throws sddt::InputError when n < 1 or L is not finite
// and positive.
std::vector<PolylinePosition> EqualArcLengthPositions(const Eigen::Matrix2Xd& closed, int n);
// n >= 3 points equally spaced by arc length along the closed polyline, the first at
// closed.col(0), in the drawing direction. Every output point lies on the input polyline.
Eigen::Matrix2Xd ResampleByArcLength(const Eigen::Matrix2Xd& closed, int n);
// The same with n = max(3, round(perimeter / spacing)); spacing > 0 in sketch units.
Eigen::Matrix2Xd ResampleBySpacing(const Eigen::Matrix2Xd& closed, double spacing);
// Taubin lambda/mu smoothing (lambda = 0.5, mu = -0.53) of a closed polyline: removes jitter of a
// few points' wavelength without the shrinking of plain Laplacian smoothing.
Eigen::Matrix2Xd SmoothClosed(const Eigen::Matrix2Xd& closed, int iterations);
// Circular Gaussian smoothing of a closed polyline of (nearly) equally spaced points, such as a
// traced outline: sigma in the polyline's units of arc length, turned into a number of points by
// the mean spacing; the kernel reaches 3 sigma, at most half the curve. Unlike SmoothClosed it
// shrinks curved parts a little. Throws sddt::InputError for a negative or non-finite sigma.
Eigen::Matrix2Xd GaussianSmoothClosed(const Eigen::Matrix2Xd& closed, double sigma);

// centre = Centroid(closed), scale = mean distance of the arc-length-resampled curve to the
// centre, so the normalised sketch has mean radius 1. Throws sddt::InputError for a sketch of
// zero size or non-finite points.
Normalisation NormaliseSketch(const Eigen::Matrix2Xd& closed);
// Batch versions of Normalisation::ToNormalised / FromNormalised.
Eigen::Matrix2Xd ToNormalised(const Normalisation& normalisation, const Eigen::Matrix2Xd& points);
Eigen::Matrix2Xd FromNormalised(const Normalisation& normalisation, const Eigen::Matrix2Xd& u);

}  // namespace sddt
