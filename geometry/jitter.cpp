// The jitter estimate and the corner-preserving smoother of the stroke repair. The smoother is
// local polynomial regression with windows chosen per point by the intersection of confidence
// intervals (Goldenshluger and Nemirovski's rule, as in Katkovnik's LPA-ICI): a window grows while
// its estimate stays consistent with the smaller windows', so it stays small where the curve bends
// sharply and grows where the curve is straight. One-sided windows keep corners: the side that
// does not straddle the corner grows, the other stops.
#include "jitter_internal.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

namespace sddt::internal {
namespace {

constexpr int kNoiseNeighbours = 3;  // each side, for the noise estimate
constexpr int kMaxNoiseSamples = 20000;
constexpr double kExactFit = 0.01;   // of the median: a window the curve fits exactly
constexpr double kExactShare = 0.1;  // more such windows than this share: not noise
// Fewer points than this are never taken for a hand's stroke (a few clicked corners).
constexpr int kMinJitterPoints = 64;
constexpr int kMaxSidePoints = 64;
constexpr double kWindowGrowth = 1.25;
constexpr double kIntervalHalfWidth = 2.0;  // in standard deviations
constexpr double kMaxMove = 4.0;            // in sigma
constexpr double kMaxMedianQuanta = 64.0;   // a grid's median step, at most, in quanta
constexpr double kGridTolerance = 1e-6;     // relative, for steps read back from decimal text

// The unit direction from a window's first point to its last (in drawing order). Not the points'
// principal axis: a few noisy points can be nearly isotropic, and their axis then swings with the
// last bit of their coordinates. The fits below have a linear term, so a frame a little off the
// tangent moves their value at the centre only to second order. Zero when the ends coincide.
Eigen::Vector2d ChordDirection(const Eigen::Vector2d& first, const Eigen::Vector2d& last) {
  const Eigen::Vector2d d = last - first;
  const double length = d.norm();
  return length > 0 ? Eigen::Vector2d(d / length) : Eigen::Vector2d::Zero();
}

// Weighted polynomial fit of the normal offset v(u) through `q` (relative to the centre point c,
// in the frame of the unit tangent t; u scaled by `scale`). Returns false when the fit is
// degenerate; else the offset at u = 0 along `normal` and the norm of its equivalent kernel.
template <int kTerms>
bool FitOffset(const std::vector<Eigen::Vector2d>& q, const std::vector<double>& w,
               const Eigen::Vector2d& c, const Eigen::Vector2d& t, double scale, double* offset,
               double* kernel_norm, Eigen::Vector2d* normal) {
  if (t.isZero()) return false;
  const Eigen::Vector2d n(-t.y(), t.x());
  using Vec = Eigen::Matrix<double, kTerms, 1>;
  using Mat = Eigen::Matrix<double, kTerms, kTerms>;
  Mat m = Mat::Zero();
  std::vector<Vec> rows(q.size());
  for (size_t k = 0; k < q.size(); ++k) {
    const double u = (q[k] - c).dot(t) / scale;
    double power = 1;
    for (int j = 0; j < kTerms; ++j, power *= u) rows[k](j) = power;
    m += w[k] * rows[k] * rows[k].transpose();
  }
  const Eigen::FullPivLU<Mat> lu(m);
  if (lu.rank() < kTerms || !(std::abs(lu.determinant()) > 1e-10 * std::pow(m.trace(), kTerms)))
    return false;
  const Vec e0 = lu.solve(Vec::Unit(0));  // M^-1 e0, so the kernel is w_k rows_k . e0
  double a = 0, l2 = 0;
  for (size_t k = 0; k < q.size(); ++k) {
    const double l = w[k] * rows[k].dot(e0);
    a += l * (q[k] - c).dot(n);
    l2 += l * l;
  }
  *offset = a;
  *kernel_norm = std::sqrt(l2);
  *normal = n;
  return std::isfinite(a) && std::isfinite(l2);
}

struct Neighbour {
  int index;
  double distance;  // arc length from the centre
};

}  // namespace

double CoordinateQuantum(const Eigen::Matrix2Xd& points) {
  const Eigen::Index n = points.cols();
  if (n < 3) return 0;
  std::vector<double> steps;
  for (Eigen::Index k = 1; k < n; ++k)
    for (int d = 0; d < 2; ++d) {
      const double step = std::abs(points(d, k) - points(d, k - 1));
      if (step > 0) steps.push_back(step);
    }
  if (steps.empty()) return 0;
  const double smallest = *std::min_element(steps.begin(), steps.end());
  const auto mid = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), mid, steps.end());
  const double median = *mid;
  // The smallest step may be a multiple of the grid's (a sparse stroke on pixels). A grid whose
  // steps are mostly hundreds of quanta is no grid: any set of numbers is close to multiples of
  // a small enough quantum.
  for (int divisor = 1; divisor <= 4; ++divisor) {
    const double quantum = smallest / divisor;
    if (median > kMaxMedianQuanta * quantum) break;
    bool on_grid = true;
    for (Eigen::Index k = 1; k < n && on_grid; ++k)
      for (int d = 0; d < 2 && on_grid; ++d) {
        const double r = std::abs(points(d, k) - points(d, k - 1)) / quantum;
        on_grid = std::abs(r - std::round(r)) <= kGridTolerance * std::max(1.0, r);
      }
    if (on_grid) return quantum;
  }
  return 0;
}

namespace {

// The residual of point i about the least-squares quadratic through it and its kNoiseNeighbours
// on either side, along that fit's normal, with the fit's kernel (the weights of the window's
// points in the fitted value at i). False for a degenerate window.
bool CentreResidual(const std::vector<Eigen::Vector2d>& p, int i, double* residual,
                    Eigen::Vector2d* normal, std::vector<double>* kernel) {
  const int n = static_cast<int>(p.size());
  constexpr int kWindow = 2 * kNoiseNeighbours + 1;
  std::array<Eigen::Vector2d, kWindow> q;
  double spread = 0;
  for (int k = -kNoiseNeighbours; k <= kNoiseNeighbours; ++k) {
    q[static_cast<size_t>(k + kNoiseNeighbours)] = p[static_cast<size_t>(((i + k) % n + n) % n)];
    spread = std::max(
        spread, (q[static_cast<size_t>(k + kNoiseNeighbours)] - p[static_cast<size_t>(i)]).norm());
  }
  const Eigen::Vector2d t = ChordDirection(q.front(), q.back());
  if (!(spread > 0) || t.isZero()) return false;
  *normal = Eigen::Vector2d(-t.y(), t.x());
  Eigen::Matrix<double, kWindow, 3> a;
  Eigen::Matrix<double, kWindow, 1> v;
  for (int k = 0; k < kWindow; ++k) {
    const Eigen::Vector2d d = q[static_cast<size_t>(k)] - p[static_cast<size_t>(i)];
    const double u = d.dot(t) / spread;
    a.row(k) << 1.0, u, u * u;
    v(k) = d.dot(*normal);
  }
  const Eigen::Matrix3d m = a.transpose() * a;
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(m);
  if (lu.rank() < 3 || !(std::abs(lu.determinant()) > 1e-10 * std::pow(m.trace(), 3))) return false;
  const Eigen::Matrix<double, kWindow, 1> l = a * lu.solve(Eigen::Vector3d::Unit(0));
  kernel->assign(l.data(), l.data() + kWindow);
  *residual = v(kNoiseNeighbours) - l.dot(v);  // v at the centre is 0
  return std::isfinite(*residual);
}

}  // namespace

double EstimateJitter(const std::vector<Eigen::Vector2d>& p, bool on_grid) {
  // Residuals about a local fit hold the fit's model error as well as the noise: a coarse exact
  // polygon (a circle in 40 points) leaves residuals of one sign. Model error changes slowly
  // along the curve and the noise does not, so the estimate is taken from the differences of
  // consecutive residuals, each divided by its own spread for unit noise (both fits' kernels).
  const int n = static_cast<int>(p.size());
  if (n < kMinJitterPoints) return 0;
  constexpr int kWindow = 2 * kNoiseNeighbours + 1;
  // A point exactly on the line through its neighbours is exact data too (a polygon a few points
  // per edge: no window of the fits lies inside an edge, but these points do). Not on a grid,
  // where rounding puts a jittery stroke's points on such lines as often.
  std::ptrdiff_t collinear = 0;
  const int stride = std::max(1, n / kMaxNoiseSamples);
  std::vector<double> scaled;
  std::vector<double> la, lb, c(kWindow + 1);
  // With every point sampled, point i + 1's fit is the next step's point i: kept, not redone.
  double rb = 0;
  Eigen::Vector2d nb = Eigen::Vector2d::Zero();
  bool b_ok = false;
  int b_index = -1;
  for (int i = 0; i < n; i += stride) {
    double ra = 0;
    Eigen::Vector2d na = Eigen::Vector2d::Zero();
    bool a_ok;
    if (b_index == i) {
      std::swap(la, lb);
      ra = rb;
      na = nb;
      a_ok = b_ok;
    } else {
      a_ok = CentreResidual(p, i, &ra, &na, &la);
    }
    {
      const Eigen::Vector2d& before = p[static_cast<size_t>((i + n - 1) % n)];
      const Eigen::Vector2d& after = p[static_cast<size_t>((i + 1) % n)];
      const Eigen::Vector2d u = p[static_cast<size_t>(i)] - before, v = after - before;
      collinear +=
          !on_grid && std::abs(u.x() * v.y() - u.y() * v.x()) <= 1e-12 * u.norm() * v.norm();
    }
    b_index = (i + 1) % n;
    b_ok = CentreResidual(p, b_index, &rb, &nb, &lb);
    if (!a_ok || !b_ok) continue;
    const double rb_aligned = na.dot(nb) < 0 ? -rb : rb;  // the fits' normals point one way
    // ra - rb as weights on the points i - K .. i + 1 + K.
    std::fill(c.begin(), c.end(), 0.0);
    c[kNoiseNeighbours] += 1;
    c[kNoiseNeighbours + 1] -= 1;
    for (int k = 0; k < kWindow; ++k) {
      c[static_cast<size_t>(k)] -= la[static_cast<size_t>(k)];
      c[static_cast<size_t>(k + 1)] += lb[static_cast<size_t>(k)];
    }
    double unit = 0;
    for (const double x : c) unit += x * x;
    if (unit <= 0.05) continue;
    scaled.push_back(std::abs(ra - rb_aligned) / std::sqrt(unit));
  }
  if (scaled.empty()) return 0;
  const auto mid = scaled.begin() + static_cast<std::ptrdiff_t>(scaled.size() / 2);
  std::nth_element(scaled.begin(), mid, scaled.end());
  const double median = *mid;
  // Exact data with corners close together (a polygon a few points per edge) leave no window
  // without a corner, but every window inside an edge fits exactly. Noise fits no window exactly
  // (under 1 % of a normal's values lie within 1 % of its median absolute value).
  const auto exact = std::count_if(scaled.begin(), scaled.end(),
                                   [median](double x) { return x <= kExactFit * median; }) +
                     collinear;
  if (static_cast<double>(exact) > kExactShare * static_cast<double>(scaled.size())) return 0;
  return 1.4826 * median;
}

namespace {

// Each point's estimate, before the limit on its move.
std::vector<Eigen::Vector2d> Estimates(const std::vector<Eigen::Vector2d>& p, double sigma,
                                       double max_window) {
  const int n = static_cast<int>(p.size());
  std::vector<Eigen::Vector2d> out = p;
  std::vector<double> s(static_cast<size_t>(n) + 1, 0.0);
  for (int k = 0; k < n; ++k)
    s[static_cast<size_t>(k) + 1] =
        s[static_cast<size_t>(k)] +
        (p[static_cast<size_t>((k + 1) % n)] - p[static_cast<size_t>(k)]).norm();
  const double length = s.back();
  const double h_min = std::max(2 * sigma, 2 * length / n);
  const double h_max = std::max(h_min, max_window);
  std::vector<Neighbour> side[2];
  std::vector<Eigen::Vector2d> q;
  std::vector<double> w;
  for (int i = 0; i < n; ++i) {
    // Each side's points up to h_max or kMaxSidePoints, nearest first.
    for (int dir = 0; dir < 2; ++dir) {
      side[dir].clear();
      for (int k = 1; k < n / 2 && static_cast<int>(side[dir].size()) < kMaxSidePoints; ++k) {
        const int j = dir ? (i + k) % n : ((i - k) % n + n) % n;
        double d = dir ? s[static_cast<size_t>(j)] - s[static_cast<size_t>(i)]
                       : s[static_cast<size_t>(i)] - s[static_cast<size_t>(j)];
        if (d < 0) d += length;
        if (d > h_max) break;
        side[dir].push_back({j, d});
      }
    }
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    double weight_sum = 0;
    // 0: centred (quadratic); 1: before the point, 2: after it (linear).
    for (int kind = 0; kind < 3; ++kind) {
      const bool centred = kind == 0;
      const int min_points = centred ? 5 : 4;
      double lo = -std::numeric_limits<double>::infinity();
      double hi = std::numeric_limits<double>::infinity();
      bool found = false;
      Eigen::Vector2d best = p[static_cast<size_t>(i)];
      double best_sd = 0;
      // The window's reach: it can grow no further once it holds every gathered point.
      double reach = 0;
      for (int dir = 0; dir < 2; ++dir)
        if ((centred || dir == kind - 1) && !side[dir].empty())
          reach = std::max(reach, side[dir].back().distance);
      for (double h = h_min;; h *= kWindowGrowth) {
        q.assign(1, p[static_cast<size_t>(i)]);
        w.assign(1, 1.0);
        Eigen::Vector2d ends[2] = {p[static_cast<size_t>(i)], p[static_cast<size_t>(i)]};
        for (int dir = 0; dir < 2; ++dir) {
          if (!centred && dir != kind - 1) continue;
          for (const Neighbour& nb : side[dir]) {
            if (nb.distance >= h) break;
            const double r = nb.distance / h;
            const double c = 1 - r * r * r;
            q.push_back(p[static_cast<size_t>(nb.index)]);
            w.push_back(c * c * c);  // tricube
            ends[dir] = q.back();
          }
        }
        const Eigen::Vector2d tangent = ChordDirection(ends[0], ends[1]);
        if (static_cast<int>(q.size()) >= min_points) {
          double offset = 0, kernel = 0;
          Eigen::Vector2d normal;
          const Eigen::Vector2d& c = p[static_cast<size_t>(i)];
          const bool ok = centred ? FitOffset<3>(q, w, c, tangent, h, &offset, &kernel, &normal)
                                  : FitOffset<2>(q, w, c, tangent, h, &offset, &kernel, &normal);
          if (ok) {
            const double sd = sigma * kernel;
            lo = std::max(lo, offset - kIntervalHalfWidth * sd);
            hi = std::min(hi, offset + kIntervalHalfWidth * sd);
            if (lo > hi) break;
            best = p[static_cast<size_t>(i)] + offset * normal;
            best_sd = sd;
            found = true;
          }
        }
        if (h > reach || h >= h_max) break;
      }
      if (!found || !(best_sd > 0)) continue;
      const double weight = 1 / (best_sd * best_sd);
      sum += weight * best;
      weight_sum += weight;
    }
    if (!(weight_sum > 0)) continue;
    const Eigen::Vector2d estimate = sum / weight_sum;
    if (estimate.allFinite()) out[static_cast<size_t>(i)] = estimate;
  }
  return out;
}

}  // namespace

std::vector<Eigen::Vector2d> SmoothJitter(const std::vector<Eigen::Vector2d>& p, double sigma,
                                          double max_window) {
  if (p.size() < 8 || !(sigma > 0)) return p;
  std::vector<Eigen::Vector2d> out = Estimates(p, sigma, max_window);
  for (size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d move = out[i] - p[i];
    if (move.norm() > kMaxMove * sigma) out[i] = p[i] + move * (kMaxMove * sigma / move.norm());
  }
  return out;
}

}  // namespace sddt::internal
