#pragma once
// Jitter of a hand-drawn stroke: how much there is, and a curve estimate that removes it while
// keeping corners sharp. Internal to sddt::geometry; the stroke repair (RepairStroke) uses it.
#include <vector>

#include <Eigen/Core>

namespace sddt::internal {

// The step of the grid every point lies on (1 for pixel coordinates, 0.01 for them scaled by
// 0.01), or 0 when the points lie on no grid. A grid's staircase is quantisation, not a hand's
// jitter: the stroke repair smooths only noise well above it.
double CoordinateQuantum(const Eigen::Matrix2Xd& points);

// A robust estimate of the noise across a closed curve (a standard deviation, in its units): the
// median of the differences of consecutive points' residuals about local quadratics through each
// point and its 3 neighbours on either side, each divided by its own spread for unit noise and
// scaled by 1.4826 (the median absolute value of a unit normal). Differences cancel the fits'
// model error, which changes slowly along a curve. 0 (no noise) for fewer than 64 points, and
// when more than a tenth of the windows fit exactly or (points `on_grid` aside, which rounding
// puts on such lines) of the points lie exactly on the line through their neighbours (exact
// data: a polygon, a pixel outline's straight runs). About
// 20 000 points, evenly spread, are used at most.
double EstimateJitter(const std::vector<Eigen::Vector2d>& closed_curve, bool on_grid);

// The closed curve with each point moved onto a local-polynomial estimate of the curve without
// noise of standard deviation `sigma`. Each point gets three estimates, from a window centred on
// it (quadratic) and from windows on either side of it (linear), and each window's half-width is
// chosen by the intersection-of-confidence-intervals rule: it grows by 1.25 from 2 sigma (or two
// point spacings) while the estimates' intervals of +- 2 standard deviations still share a point,
// up to `max_window` of arc length or 64 points on a side. The three are averaged with inverse
// variance weights, so at a corner the side that does not straddle it dominates and the corner
// stays sharp. A point moves at most 4 sigma.
std::vector<Eigen::Vector2d> SmoothJitter(const std::vector<Eigen::Vector2d>& closed_curve,
                                          double sigma, double max_window);

}  // namespace sddt::internal
