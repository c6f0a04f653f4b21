// The paper's method, kept as the baseline: Adam on the discrete Hausdorff distance between the
// m learned-cycle samples F(c_j) and the n sketch samples (both directions, point to point,
// through kd-trees), plus the identity regulariser. Only theta moves; phases play no part.
#include <cmath>
#include <limits>

#include "adam/adam.hpp"
#include "backend.hpp"
#include "sddt/constants.hpp"

namespace sddt::solvers {
namespace {


struct DiscreteHausdorff {
  double value = 0.0;
  int cycle_index = 0;     // the cycle sample of the realising pair
  Eigen::Vector2d target;  // its partner on the sketch
};

DiscreteHausdorff Evaluate(const Eigen::Matrix2Xd& cycle, const Eigen::Matrix2Xd& sketch,
                           const PointSetNearest& sketch_tree) {
  DiscreteHausdorff h;
  Eigen::VectorXd d_cs, d_sc;
  Eigen::VectorXi i_cs, i_sc;
  sketch_tree.Query(cycle, &d_cs, &i_cs);
  PointSetNearest cycle_tree(cycle);
  cycle_tree.Query(sketch, &d_sc, &i_sc);
  Eigen::Index j_max, i_max;
  const double cs = d_cs.maxCoeff(&j_max), sc = d_sc.maxCoeff(&i_max);
  if (cs >= sc) {
    h = {cs, static_cast<int>(j_max), sketch.col(i_cs[j_max])};
  } else {
    h = {sc, i_sc[i_max], sketch.col(i_max)};
  }
  return h;
}

}  // namespace

BackendResult RunAdam(BackendContext& context, const Eigen::VectorXd& x0) {
  HausdorffProblem& problem = context.problem();
  const FitOptions& options = context.options();
  const ProblemSetup& setup = problem.setup();
  const int p = problem.num_parameters();
  const int m = setup.cycle_samples;
  const int iterations = options.max_iterations > 0 ? options.max_iterations : 5000;
  // The paper's settings: learning rate 1e-3, default Adam moments, no clipping.
  const double lr = 1e-3;

  Eigen::Matrix2Xd base(2, m);
  for (int j = 0; j < m; ++j) base.col(j) << std::cos(kTwoPi * j / m), std::sin(kTwoPi * j / m);
  // The stage's targets (the sketch, or a blurred sketch in the driver's early stages).
  const Eigen::Matrix2Xd& targets = problem.targets();
  const PointSetNearest sketch_tree(targets);
  CouplingInn inn(problem.architecture());

  BackendResult result;
  result.x = x0;
  Eigen::VectorXd theta = x0.head(p);
  Adam adam(p);
  Eigen::VectorXd best_theta = theta, grad, reg_grad;
  double best = std::numeric_limits<double>::infinity();
  Eigen::VectorXd x = x0;
  int it = 0;
  for (; it < iterations && !context.TimeUp(); ++it) {
    inn.set_parameters(theta);
    InnTape tape;
    const Eigen::Matrix2Xd cycle = inn.Forward(base, nullptr, nullptr, &tape);
    const DiscreteHausdorff h = Evaluate(cycle, targets, sketch_tree);
    x.head(p) = theta;
    const double reg = problem.Regularization(x, &reg_grad);
    const double loss = h.value + reg;
    if (!std::isfinite(loss)) break;
    if (h.value < best) {
      best = h.value;
      best_theta = theta;
    }
    // Subgradient of the max: only the realising cycle sample moves.
    Eigen::Matrix2Xd g = Eigen::Matrix2Xd::Zero(2, m);
    if (h.value > 0) g.col(h.cycle_index) = (cycle.col(h.cycle_index) - h.target) / h.value;
    inn.Backward(tape, g, &grad);
    grad += reg_grad;
    adam.Step(theta, grad, lr);
    if ((it + 1) % 25 == 0) context.Report("adam", loss, h.value * h.value);
  }
  result.x.head(p) = best_theta;
  result.iterations = it;
  result.function_evaluations = result.jacobian_evaluations = it;
  result.backend_status = it >= iterations ? "iteration limit" : "time limit";
  result.termination =
      best_theta.allFinite() ? FitTermination::kNoConvergence : FitTermination::kFailure;
  result.message =
      "Adam ran " + std::to_string(it) + " iterations (no convergence test, as in the paper)";
  if (!best_theta.allFinite()) result.x = x0;
  return result;
}

}  // namespace sddt::solvers
