// The smooth surrogate: f = tau log sum_k exp(term_k / tau) + alpha reg, a soft maximum of the
// squared distances, minimised without constraints by NLopt's LBFGS while the temperature falls
// (tau is a fraction of the current largest term, from "about the mean" to "about the max").
#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "backend.hpp"
#include "sddt/sketch.hpp"

namespace sddt::solvers {
namespace {

struct SmoothState {
  BackendContext* context = nullptr;
  double tau = 1.0;
  std::string stage;
  int evaluations = 0;
  Eigen::VectorXd best_x;
  double best_max = std::numeric_limits<double>::infinity();
  Eigen::VectorXd sq, grad;
};

// Soft maximum and its weights (softmax), computed around the max so nothing overflows.
double SoftMax(const Eigen::VectorXd& sq, double tau, Eigen::VectorXd* weights) {
  const double top = sq.maxCoeff();
  *weights = ((sq.array() - top) / tau).exp().matrix();
  const double total = weights->sum();
  *weights /= total;
  return top + tau * std::log(total);
}

double Objective(unsigned n, const double* x_raw, double* grad_raw, void* data) {
  auto* state = static_cast<SmoothState*>(data);
  HausdorffProblem& problem = state->context->problem();
  const Eigen::Map<const Eigen::VectorXd> x(x_raw, n);
  const Eigen::VectorXd xv = x;
  const double tau = state->tau;
  const double value = problem.WeightedGradient(
      xv, [tau](const Eigen::VectorXd& sq, Eigen::VectorXd* w) { return SoftMax(sq, tau, w); },
      &state->sq, &state->grad);
  if (grad_raw) Eigen::Map<Eigen::VectorXd>(grad_raw, n) = state->grad;
  ++state->evaluations;
  const double max_term = state->sq.maxCoeff();
  if (max_term < state->best_max && std::isfinite(value)) {
    state->best_max = max_term;
    state->best_x = xv;
  }
  if (state->evaluations % 10 == 0) state->context->Report(state->stage, value, max_term);
  if (state->context->TimeUp()) throw nlopt::forced_stop();
  return std::isfinite(value) ? value : std::numeric_limits<double>::max();
}

// The sketch blurred along its arc length by a circular Gaussian of standard deviation sigma (a
// fraction of the perimeter): n samples in the same arc-length positions as the sketch samples,
// and a polyline four times denser.
void BlurredSketch(const Eigen::Matrix2Xd& polyline, int n, double sigma, Eigen::Matrix2Xd* samples,
                   Eigen::Matrix2Xd* dense_out) {
  const int dense_count = 4 * n;
  const Eigen::Matrix2Xd dense = ResampleByArcLength(polyline, dense_count);
  const double s = sigma * dense_count;  // in dense samples
  const int half = std::min(static_cast<int>(std::ceil(3.0 * s)), dense_count / 2);
  Eigen::VectorXd kernel(2 * half + 1);
  for (int i = -half; i <= half; ++i) kernel[i + half] = std::exp(-0.5 * i * i / (s * s));
  kernel /= kernel.sum();
  Eigen::Matrix2Xd blurred = Eigen::Matrix2Xd::Zero(2, dense_count);
  for (int k = 0; k < dense_count; ++k) {
    for (int i = -half; i <= half; ++i) {
      const int source = ((k + i) % dense_count + dense_count) % dense_count;
      blurred.col(k) += kernel[i + half] * dense.col(source);
    }
  }
  samples->resize(2, n);
  for (int k = 0; k < n; ++k) samples->col(k) = blurred.col(4 * k);
  *dense_out = blurred;
}

}  // namespace

BackendResult RunSmoothLbfgs(BackendContext& context, const Eigen::VectorXd& x0) {
  HausdorffProblem& problem = context.problem();
  const FitOptions& options = context.options();
  BackendResult result;
  result.x = x0;
  SmoothState state;
  state.context = &context;
  state.best_x = x0;
  Eigen::VectorXd sq;
  problem.Terms(x0, &sq);
  state.best_max = sq.maxCoeff();

  // tau as a fraction of the current largest term (and, stage by stage, the coarse-to-fine blur
  // of the targets: see FitOptions::coarse_to_fine): 1 is close to a (weighted) mean, 0.01 is
  // within a few percent of the max.
  const std::vector<double> ratios = {1.0, 0.3, 0.1, 0.03, 0.01};
  const int total_evaluations = options.max_iterations > 0 ? options.max_iterations : 1500;
  std::vector<double> x(x0.data(), x0.data() + x0.size());
  nlopt::result status = nlopt::SUCCESS;
  std::string status_word = "SUCCESS";
  const std::vector<double>& blur = options.coarse_to_fine;
  // After the terms change (new targets, phases or cycle samples), the best point is the one the
  // last stage ended on, judged afresh.
  auto restart_here = [&]() {
    state.best_x = Eigen::Map<const Eigen::VectorXd>(x.data(), x.size());
    problem.Terms(state.best_x, &sq);
    state.best_max = sq.maxCoeff();
  };
  for (std::size_t s = 0; s < ratios.size() && !context.TimeUp(); ++s) {
    const double sigma = s < blur.size() ? blur[s] : 0.0;
    const double previous_sigma = s > 0 && s - 1 < blur.size() ? blur[s - 1] : 0.0;
    if (sigma > 0.0) {
      Eigen::Matrix2Xd samples, dense;
      BlurredSketch(problem.setup().sketch_polyline, problem.num_sketch_terms(), sigma, &samples,
                    &dense);
      problem.SetTargets(samples, dense);
    } else if (previous_sigma > 0.0) {
      problem.SetTargets(problem.setup().sketch_samples, problem.setup().sketch_polyline);
    }
    bool changed = sigma > 0.0 || previous_sigma > 0.0;
    if (s > 0 && problem.num_phases() == 0) {
      // Without phase variables the phases are re-assigned between stages (outer iterations) to
      // the nearest points of the current cycle.
      problem.ReassignPhases(Eigen::Map<const Eigen::VectorXd>(x.data(), x.size()));
      changed = true;
    }
    if (s > 0 && options.exchange_cycle_samples) {
      const int most = std::max(1, problem.setup().cycle_samples / 8);
      changed |= problem.AddWorstCyclePoints(
                     Eigen::Map<const Eigen::VectorXd>(x.data(), x.size()), most) > 0;
    }
    if (changed) restart_here();
    problem.Terms(Eigen::Map<const Eigen::VectorXd>(x.data(), x.size()), &sq);
    state.tau = std::max(ratios[s] * sq.maxCoeff(), 1e-14);
    std::ostringstream stage;
    stage << "smooth tau=" << ratios[s] << "*max";
    if (sigma > 0.0) stage << " blur " << 100.0 * sigma << "%";
    state.stage = stage.str();
    nlopt::opt opt(nlopt::LD_LBFGS, static_cast<unsigned>(x.size()));
    opt.set_min_objective(Objective, &state);
    opt.set_vector_storage(10);
    opt.set_maxeval(std::max(10, total_evaluations / static_cast<int>(ratios.size())));
    opt.set_ftol_rel(options.tolerance);
    const double remaining = context.RemainingSeconds();
    if (remaining <= 0) break;
    opt.set_maxtime(remaining);
    double value = 0.0;
    try {
      status = opt.optimize(x, value);
      status_word = "LBFGS stage " + std::to_string(s + 1) + ": " +
                    nlopt_result_to_string(static_cast<nlopt_result>(status));
    } catch (const nlopt::forced_stop&) {
      status_word = "time limit";
      break;
    } catch (const nlopt::roundoff_limited&) {
      status_word = "ROUNDOFF_LIMITED";  // usable: LBFGS cannot make more progress at this tau
    } catch (const std::exception& e) {
      status_word = std::string("NLopt failure: ") + e.what();
    }
    // Continue the next stage from the best point seen (LBFGS may end on a worse evaluation).
    std::copy(state.best_x.data(), state.best_x.data() + state.best_x.size(), x.begin());
  }
  // Whatever stage it stopped in, a later finish measures against the sketch itself.
  if (!blur.empty()) {
    problem.SetTargets(problem.setup().sketch_samples, problem.setup().sketch_polyline);
  }
  result.x = state.best_x;
  result.backend_status = status_word;
  result.function_evaluations = result.jacobian_evaluations = state.evaluations;
  result.iterations = state.evaluations;
  if (!result.x.allFinite()) {
    result.x = x0;
    result.termination = FitTermination::kFailure;
    result.message = "non-finite variables";
  } else {
    result.termination =
        context.TimeUp() ? FitTermination::kNoConvergence : FitTermination::kConvergence;
    result.message = context.TimeUp() ? "time limit reached" : "temperature continuation done";
  }
  return result;
}

}  // namespace sddt::solvers
