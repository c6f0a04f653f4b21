#pragma once
// Synthetic closed sketches shared by the tests and benchmarks. Every shape is a Matrix2Xd of
// points (columns) that does NOT repeat its first point at the end: the closing segment joins the
// last column to the first. Shapes are deterministic (no randomness).
#include <string>
#include <vector>

#include <Eigen/Core>

namespace sddt::testing {

// The shape names a dataset folder's manifest.csv lists (its first column, after the header), in
// order; empty when the file cannot be read.
std::vector<std::string> ManifestNames(const std::string& dataset_dir);

// Ellipse with semi-axes a (x) and b (y) centred at `centre`, n points counter-clockwise,
// the first at angle `phase` (radians).
Eigen::Matrix2Xd Ellipse(double a, double b, int n, double phase = 0.0,
                         const Eigen::Vector2d& centre = Eigen::Vector2d::Zero());
// Circle of radius r: Ellipse(r, r, n, phase, centre).
Eigen::Matrix2Xd Circle(double r, int n, double phase = 0.0,
                        const Eigen::Vector2d& centre = Eigen::Vector2d::Zero());

// Square of side 2 * half_side centred at the origin with quarter-circle corners of radius
// corner_radius (0 gives sharp corners), about n points spaced evenly by arc length, ccw.
Eigen::Matrix2Xd RoundedSquare(double half_side, double corner_radius, int n);

// Star polygon with `tips` tips alternating between radii r_outer and r_inner, each edge
// subdivided into points_per_edge points, ccw; sharp corners at every tip and notch.
Eigen::Matrix2Xd Star(int tips, double r_outer, double r_inner, int points_per_edge = 8);

// Lemniscate of Gerono (x = sin t, y = sin t cos t) with n points (n even) sampled at
// t = 2 pi (k + 1/2) / n, so it crosses itself at the origin in the interior of two segments:
// the closing segment n - 1 and segment n / 2 - 1.
Eigen::Matrix2Xd FigureEight(int n);
inline constexpr int FigureEightCrossingSegmentA(int n) { return n / 2 - 1; }
inline constexpr int FigureEightCrossingSegmentB(int n) { return n - 1; }

// Two rooms sharing one point: vertex 4, (2, 0), lies in the interior of segment 0 from (0, 0)
// to (4, 0). Vertices: (0,0) (4,0) (4,4) (3,4) (2,0) (1,4) (0,4) (0,3) (0,2) (0,1) (0,0.5), so
// the closing gap is 2 % of the perimeter.
Eigen::Matrix2Xd TouchingLoop();
inline constexpr int kTouchingLoopVertex = 4;   // the vertex that touches
inline constexpr int kTouchingLoopSegment = 0;  // the segment it touches

// An outward spiral r = 1 + 0.01 t / (2 pi), t in [0, 2 pi + 0.3], with n points; the gap
// between its ends is under 5 % of the perimeter, and the closing chord (segment n - 1) dips
// inside r = 1 and crosses the spiral's first turn near angle 0.24 rad.
Eigen::Matrix2Xd SpiralCrossingChord(int n);

// A "C": the annulus between radii 1 and 0.5 about the origin with a straight channel along +x
// of the given width (a fraction of the bounding-box diagonal 2 sqrt 2) cut from the outside to
// the hole, so the outside reaches the hole through it. Points about `spacing` apart, ccw.
Eigen::Matrix2Xd NarrowChannelC(double channel_fraction, double spacing = 0.01);

// A comb: a bar [0, 1] x [0, 0.2] with `teeth` teeth of width `tooth_width` and length
// `tooth_length` rising from it, evenly spread, the outer ones flush with the bar's ends.
// Points about `spacing` apart along every side, ccw.
Eigen::Matrix2Xd Comb(int teeth, double tooth_width, double tooth_length, double spacing = 0.01);

// n distinct points on the segment from (0, 0) to (1, 0.5): no enclosed area.
Eigen::Matrix2Xd CollinearPoints(int n);

// Deterministic pseudo-random points in the box [lo, hi]^2 (a fixed LCG, no global state).
Eigen::Matrix2Xd BoxPoints(int n, double lo, double hi, unsigned seed = 1);

// s * points + offset (for scale and translation invariance tests).
Eigen::Matrix2Xd Transformed(const Eigen::Matrix2Xd& points, double s,
                             const Eigen::Vector2d& offset = Eigen::Vector2d::Zero());
// The points in reverse order (drawn the other way round).
Eigen::Matrix2Xd Reversed(const Eigen::Matrix2Xd& points);

// A stroke shaped like mouse or touch input along a closed outline (units: the outline's, read as
// pixels): `points` samples at uneven arc-length gaps (log-normal, sigma 0.5) starting at phase
// `start` (a fraction of the perimeter), running (1 + overshoot - undershoot) times round, with
// Gaussian jitter of `jitter` px. Optionally a hesitation (20 points dithering within 0.4 px at
// the fraction `hesitation_at` of the stroke) and a back-tracking spike `spike` px long along
// the outward normal at `spike_at` (the stroke goes out and comes back 0.3 px further on).
struct HandStrokeParams {
  int points = 600;
  double start = 0.0, overshoot = 0.0, undershoot = 0.0, jitter = 0.0;
  double hesitation_at = -1.0;  // < 0: none
  double spike = 0.0, spike_at = 0.5;
  unsigned seed = 1;
};
// `spike_tip`, when given, receives the spike's tip (unchanged without a spike).
Eigen::Matrix2Xd HandStroke(const Eigen::Matrix2Xd& outline, const HandStrokeParams& params,
                            Eigen::Vector2d* spike_tip = nullptr);
// The hand strokes the fit is judged on (StrokeRepairFit, bench/results/hand_stroke*): a sample
// every pixel of the outline's perimeter, from a fifth of the way round, 4 % overshoot, a
// hesitation at 30 % and a 3 px spike, with `jitter` px of jitter drawn from `seed`.
HandStrokeParams FitStudyHandStroke(const Eigen::Matrix2Xd& outline, double jitter, unsigned seed);

}  // namespace sddt::testing
