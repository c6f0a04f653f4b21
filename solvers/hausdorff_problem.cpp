#include "hausdorff_problem.hpp"

#include <algorithm>
#include <cmath>

#include "sddt/constants.hpp"
#include "sddt/error.hpp"
#include "sddt/parallel.hpp"
#include "sddt/sketch.hpp"

namespace sddt::solvers {
namespace {

// Fewer queries than this per worker are answered on one thread: a query costs about a
// microsecond, handing a share to a kept worker about as much.
constexpr Eigen::Index kMinQueriesPerWorker = 64;

Eigen::Vector2d Circle(double phi) { return {std::cos(phi), std::sin(phi)}; }

}  // namespace

HausdorffProblem::HausdorffProblem(ProblemSetup setup, const InnArchitecture& architecture)
    : setup_(std::move(setup)),
      inn_(architecture),
      targets_(setup_.sketch_samples),
      sketch_distance_(setup_.sketch_polyline),
      fixed_phases_(setup_.initial_phases) {
  if (setup_.sketch_samples.cols() < 3) throw InputError("fit: need at least 3 sketch samples");
  if (setup_.initial_phases.size() != setup_.sketch_samples.cols()) {
    throw InputError("fit: one initial phase per sketch sample expected");
  }
  if (setup_.cycle_samples < 3) throw InputError("fit: need at least 3 cycle samples");
  cycle_points_.resize(2, setup_.cycle_samples);
  for (int j = 0; j < setup_.cycle_samples; ++j) {
    cycle_points_.col(j) = Circle(kTwoPi * j / setup_.cycle_samples);
  }
}

Eigen::VectorXd HausdorffProblem::InitialVariables(const Eigen::VectorXd& theta) const {
  Eigen::VectorXd x(num_variables());
  x.head(num_parameters()) = theta;
  if (setup_.phase_variables) x.tail(num_phases()) = setup_.initial_phases;
  return x;
}

double HausdorffProblem::Phase(const Eigen::VectorXd& x, int k) const {
  return setup_.phase_variables ? x[num_parameters() + k] : fixed_phases_[k];
}

void HausdorffProblem::SetTheta(const Eigen::VectorXd& x) const {
  inn_.set_parameters(x.head(num_parameters()));
}

Eigen::Matrix2Xd HausdorffProblem::BasePoints(const Eigen::VectorXd& x,
                                              const std::vector<int>* terms) const {
  const int n = num_sketch_terms();
  const int count = terms ? static_cast<int>(terms->size()) : num_terms();
  Eigen::Matrix2Xd y(2, count);
  for (int r = 0; r < count; ++r) {
    const int k = terms ? (*terms)[r] : r;
    y.col(r) = k < n ? Circle(Phase(x, k)) : Eigen::Vector2d(cycle_points_.col(k - n));
  }
  return y;
}

void HausdorffProblem::Terms(const Eigen::VectorXd& x, Eigen::VectorXd* sq) const {
  SetTheta(x);
  const int n = num_sketch_terms();
  const Eigen::Matrix2Xd images = inn_.Forward(BasePoints(x, nullptr));
  sq->resize(num_terms());
  sq->head(n) = (targets_ - images.leftCols(n)).colwise().squaredNorm().transpose();
  Eigen::VectorXd d;
  CycleDistances(images.rightCols(num_cycle_terms()), &d, nullptr);
  sq->tail(num_cycle_terms()) = d.array().square().matrix();
}

double HausdorffProblem::WeightedGradient(const Eigen::VectorXd& x, const Eigen::VectorXd& w,
                                          Eigen::VectorXd* sq, Eigen::VectorXd* grad) const {
  return WeightedGradient(
      x,
      [&w](const Eigen::VectorXd& terms, Eigen::VectorXd* weights) {
        *weights = w;
        return w.dot(terms);
      },
      sq, grad);
}

double HausdorffProblem::WeightedGradient(const Eigen::VectorXd& x, const Weighing& weigh,
                                          Eigen::VectorXd* sq, Eigen::VectorXd* grad) const {
  SetTheta(x);
  const int n = num_sketch_terms(), m = num_cycle_terms();
  const int r = RegularizationColumns();
  Eigen::Matrix2Xd y(2, n + m + r);
  y.leftCols(n + m) = BasePoints(x, nullptr);
  y.rightCols(r) = setup_.regularization_samples.leftCols(r);
  const Eigen::Matrix2Xd images = inn_.Forward(y, nullptr, nullptr, &tape_);

  sq->resize(n + m);
  const Eigen::Matrix2Xd diff = images.leftCols(n) - targets_;
  sq->head(n) = diff.colwise().squaredNorm().transpose();
  Eigen::VectorXd d;
  Eigen::Matrix2Xd closest;
  CycleDistances(images.middleCols(n, m), &d, &closest);
  sq->tail(m) = d.array().square().matrix();
  Eigen::VectorXd w;
  double value = weigh(*sq, &w);
  // Cotangents: d term / d image, weighted.
  Eigen::Matrix2Xd g = Eigen::Matrix2Xd::Zero(2, y.cols());
  g.leftCols(n) = 2.0 * diff * w.head(n).asDiagonal();
  g.middleCols(n, m) = 2.0 * (images.middleCols(n, m) - closest) * w.tail(m).asDiagonal();
  value += RegularizationPart(images, &g);
  Eigen::VectorXd grad_theta;
  Eigen::Matrix2Xd grad_y;
  inn_.Backward(tape_, g, &grad_theta, setup_.phase_variables ? &grad_y : nullptr);
  grad->resize(num_variables());
  grad->head(num_parameters()) = grad_theta;
  if (setup_.phase_variables) {
    for (int k = 0; k < n; ++k) {
      const double phi = x[num_parameters() + k];
      (*grad)[num_parameters() + k] = grad_y(0, k) * -std::sin(phi) + grad_y(1, k) * std::cos(phi);
    }
  }
  return value;
}

void HausdorffProblem::CycleDistances(const Eigen::Ref<const Eigen::Matrix2Xd>& images,
                                      Eigen::VectorXd* distance, Eigen::Matrix2Xd* closest) const {
  const Eigen::Index m = images.cols();
  const int workers = static_cast<int>(
      std::clamp<Eigen::Index>(m / kMinQueriesPerWorker, 1, std::max(1, inn_.threads())));
  if (workers == 1) {
    sketch_distance_.Query(images, distance, closest);
    return;
  }
  distance->resize(m);
  if (closest) closest->resize(2, m);
  RunOnWorkers(workers, [&](int w) {
    const Eigen::Index first = m * w / workers, count = m * (w + 1) / workers - first;
    Eigen::VectorXd part_distance;
    Eigen::Matrix2Xd part_closest;
    sketch_distance_.Query(images.middleCols(first, count), &part_distance,
                           closest ? &part_closest : nullptr);
    distance->segment(first, count) = part_distance;
    if (closest) closest->middleCols(first, count) = part_closest;
  });
}

int HausdorffProblem::RegularizationColumns() const {
  const int r = static_cast<int>(setup_.regularization_samples.cols());
  return setup_.regularization > 0.0 ? r : 0;
}

double HausdorffProblem::RegularizationPart(const Eigen::Matrix2Xd& images,
                                            Eigen::Matrix2Xd* g) const {
  const int r = RegularizationColumns();
  if (r == 0) return 0.0;
  const Eigen::Matrix2Xd offset = images.rightCols(r) - setup_.regularization_samples;
  g->rightCols(r) = (2.0 * setup_.regularization / r) * offset;
  return setup_.regularization * offset.squaredNorm() / r;
}

double HausdorffProblem::CorrespondenceGradient(const Eigen::VectorXd& x, Eigen::VectorXd* sq,
                                                Eigen::VectorXd* grad_theta) const {
  SetTheta(x);
  const int n = num_sketch_terms();
  const int r = RegularizationColumns();
  Eigen::Matrix2Xd y(2, n + r);
  for (int k = 0; k < n; ++k) y.col(k) = Circle(Phase(x, k));
  y.rightCols(r) = setup_.regularization_samples.leftCols(r);
  const Eigen::Matrix2Xd images = inn_.Forward(y, nullptr, nullptr, &tape_);
  const Eigen::Matrix2Xd diff = images.leftCols(n) - targets_;
  *sq = diff.colwise().squaredNorm().transpose();
  double value = sq->mean();
  Eigen::Matrix2Xd g(2, y.cols());
  g.leftCols(n) = (2.0 / n) * diff;
  value += RegularizationPart(images, &g);
  inn_.Backward(tape_, g, grad_theta);
  return value;
}

void HausdorffProblem::TermJacobian(const Eigen::VectorXd& x, const std::vector<int>& terms,
                                    Eigen::VectorXd* sq, Eigen::MatrixXd* d_theta,
                                    Eigen::VectorXd* d_phase) const {
  SetTheta(x);
  const int n = num_sketch_terms();
  const int count = static_cast<int>(terms.size());
  const Eigen::Matrix2Xd y = BasePoints(x, &terms);
  const Eigen::Matrix2Xd images = inn_.Forward(y, nullptr, nullptr, &tape_);
  Eigen::Matrix2Xd g(2, count);
  sq->resize(count);
  for (int r = 0; r < count; ++r) {
    const int k = terms[r];
    Eigen::Vector2d target;
    if (k < n) {
      target = targets_.col(k);
    } else {
      sketch_distance_.Distance(images.col(r), &target);
    }
    const Eigen::Vector2d diff = images.col(r) - target;
    (*sq)[r] = diff.squaredNorm();
    g.col(r) = 2.0 * diff;
  }
  Eigen::Matrix2Xd grad_y;
  inn_.Backward(tape_, g, nullptr, &grad_y, d_theta);
  d_phase->setZero(count);
  if (!setup_.phase_variables) return;
  for (int r = 0; r < count; ++r) {
    if (terms[r] >= n) continue;
    const double phi = Phase(x, terms[r]);
    (*d_phase)[r] = grad_y(0, r) * -std::sin(phi) + grad_y(1, r) * std::cos(phi);
  }
}

double HausdorffProblem::Regularization(const Eigen::VectorXd& x,
                                        Eigen::VectorXd* grad_theta) const {
  const int r = static_cast<int>(setup_.regularization_samples.cols());
  if (!(setup_.regularization > 0.0) || r == 0) {
    if (grad_theta) grad_theta->setZero(num_parameters());
    return 0.0;
  }
  SetTheta(x);
  const Eigen::Matrix2Xd offset =
      inn_.Forward(setup_.regularization_samples, nullptr, nullptr, &tape_) -
      setup_.regularization_samples;
  if (grad_theta) {
    inn_.Backward(tape_, (2.0 * setup_.regularization / r) * offset, grad_theta);
  }
  return setup_.regularization * offset.squaredNorm() / r;
}

void HausdorffProblem::ReassignPhases(const Eigen::VectorXd& x, int samples) {
  if (setup_.phase_variables) return;
  const Eigen::Matrix2Xd cycle = LearnedCycle(x, samples);
  PointSetNearest nearest(cycle);
  Eigen::VectorXd d;
  Eigen::VectorXi index;
  nearest.Query(targets_, &d, &index);
  for (int k = 0; k < num_sketch_terms(); ++k) fixed_phases_[k] = kTwoPi * index[k] / samples;
}

bool HausdorffProblem::RespaceCycleSamples(const Eigen::VectorXd& x) {
  const int m = setup_.cycle_samples;
  const int dense = 16 * m;
  const Eigen::Matrix2Xd cycle = LearnedCycle(x, dense);
  std::vector<PolylinePosition> positions;
  try {
    // The phases where the cycle's length reaches j / m of the whole, linear within a dense step.
    positions = EqualArcLengthPositions(cycle, m);
  } catch (const InputError&) {  // a cycle of no finite length: keep the samples
    return false;
  }
  Eigen::Matrix2Xd respaced(2, m);
  for (int j = 0; j < m; ++j) {
    const PolylinePosition& p = positions[static_cast<std::size_t>(j)];
    respaced.col(j) = Circle(kTwoPi * (static_cast<double>(p.segment) + p.fraction) / dense);
  }
  cycle_points_ = respaced;
  return true;
}

int HausdorffProblem::AddWorstCyclePoints(const Eigen::VectorXd& x, int max_new) {
  const int room = 2 * setup_.cycle_samples - num_cycle_terms();
  max_new = std::min(max_new, room);
  if (max_new <= 0) return 0;
  SetTheta(x);
  // What the samples see now.
  Eigen::VectorXd sampled;
  sketch_distance_.Query(inn_.Forward(cycle_points_), &sampled);
  const double seen = sampled.maxCoeff();
  // The whole cycle, to a small fraction of the samples' spacing.
  std::vector<double> phases;
  const Eigen::Matrix2Xd dense = SampleImageOfCircle(inn_, Eigen::Vector2d::Zero(), 1.0, 1e-4,
                                                     4 * setup_.cycle_samples, 1 << 18, &phases);
  Eigen::VectorXd d;
  sketch_distance_.Query(dense, &d);
  const Eigen::Index count = d.size();
  std::vector<std::pair<double, double>> peaks;  // (distance, phase)
  for (Eigen::Index k = 0; k < count; ++k) {
    const double before = d[(k + count - 1) % count], after = d[(k + 1) % count];
    if (d[k] > seen && d[k] >= before && d[k] >= after) peaks.emplace_back(d[k], phases[k]);
  }
  std::sort(peaks.begin(), peaks.end(), [](const auto& a, const auto& b) { return a > b; });
  const int added = std::min(max_new, static_cast<int>(peaks.size()));
  if (added == 0) return 0;
  const Eigen::Index old_count = cycle_points_.cols();
  cycle_points_.conservativeResize(2, old_count + added);
  for (int i = 0; i < added; ++i) cycle_points_.col(old_count + i) = Circle(peaks[i].second);
  return added;
}

void HausdorffProblem::SetTargets(const Eigen::Matrix2Xd& samples,
                                  const Eigen::Matrix2Xd& polyline) {
  if (samples.cols() != setup_.sketch_samples.cols()) {
    throw InputError("fit: SetTargets needs one target per sketch sample");
  }
  targets_ = samples;
  sketch_distance_ = PolylineDistance(polyline);
}

bool HausdorffProblem::CycleIsInvertible(const Eigen::VectorXd& x, int samples,
                                         std::string* why) const {
  SetTheta(x);
  Eigen::Matrix2Xd y(2, samples);
  for (int j = 0; j < samples; ++j) y.col(j) = Circle(kTwoPi * j / samples);
  const Eigen::Matrix2Xd images = inn_.Forward(y);
  const ImageCheck check = CheckImages(inn_, y, images);
  if (!check.ok()) {
    if (why) *why = check.reason;
    return false;
  }
  // CheckImages allows a round trip off by 1e-6; a result that barely passes at these phases can
  // fail between them, where the final evaluation samples the cycle densely (seen on oak-leaf: a
  // whole fit lost to "the image of the circle is unusable"). Ask for 100 times less.
  const Eigen::Matrix2Xd back = inn_.Inverse(images);
  for (int j = 0; j < samples; ++j) {
    const double scale = std::max({1.0, images.col(j).norm(), y.col(j).norm()});
    const double error = (back.col(j) - y.col(j)).norm();
    if (!(error <= kRoundTripMargin * scale)) {
      if (why) {
        *why = "the round trip F^-1(F(c)) is off by " + ShortestNumber(error) +
               " at phase " + ShortestNumber(kTwoPi * j / samples) + ", more than the " +
               ShortestNumber(kRoundTripMargin) +
               " a fit's result must keep (100 times inside what a model file allows)";
      }
      return false;
    }
  }
  return true;
}

Eigen::Matrix2Xd HausdorffProblem::LearnedCycle(const Eigen::VectorXd& x, int n) const {
  SetTheta(x);
  Eigen::Matrix2Xd y(2, n);
  for (int j = 0; j < n; ++j) y.col(j) = Circle(kTwoPi * j / n);
  return inn_.Forward(y);
}

HausdorffResult HausdorffProblem::ExactHausdorff(const Eigen::VectorXd& x, double tolerance) const {
  // Normalised units (the sketch's mean radius is 1): the value is exact to about 1e-5, a few
  // millionths of the bounding-box diagonal, far below any accuracy of interest.
  SetTheta(x);
  const Eigen::Matrix2Xd cycle = SampleImageOfCircle(inn_, Eigen::Vector2d::Zero(), 1.0, tolerance);
  return HausdorffPolylines(setup_.sketch_polyline, cycle, 1e-6);
}

}  // namespace sddt::solvers
