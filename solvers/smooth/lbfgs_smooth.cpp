// The smooth surrogate: f = tau log sum_k exp(term_k / tau) + alpha reg, a soft maximum of the
// squared distances, minimised without constraints by NLopt's LBFGS; the staged driver lowers the
// temperature from stage to stage (tau is a fraction of the current largest term, from "about the
// mean" to "about the max"). Also the least-squares solver of the driver's correspondence stages.
#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "backend.hpp"

namespace sddt::solvers {
namespace {

// A correspondence point must pass the staged driver's invertibility check (as many phases, the
// round-trip margin of HausdorffProblem::CycleIsInvertible).
constexpr int kInvertibilityPhases = 1024;
// How many of the latest improving points a correspondence stage keeps to fall back on.
constexpr std::size_t kKeptImprovements = 64;

struct SmoothState {
  BackendContext* context = nullptr;
  double tau = 1.0;
  std::string stage;
  int evaluations = 0;
  Eigen::VectorXd best_x;
  double best_merit = std::numeric_limits<double>::infinity();  // of best_x (see Objective)
  Eigen::VectorXd sq, grad;
  // Correspondence stage: the mean of the sketch terms alone, phases held where they are.
  bool correspondence = false;
  // Whether the result must keep F invertible on the base cycle with a margin: then every point
  // that improved on the best is kept (in order), and Finish returns the last of them that passes
  // (usually the best itself: one check per stage; the latest kKeptImprovements are kept).
  bool keep_invertible = false;
  std::vector<Eigen::VectorXd> improvements;
  // Least squares with FitOptions::correspondence_first_step: the objective LBFGS sees is the
  // least squares times `scale`, set at the first evaluation of each run (scale_pending) so that
  // its first trial step, a unit step along minus the gradient, is at most that long. The
  // quasi-Newton steps after it are invariant to a constant factor; what is not: a steepest-descent
  // restart inside the run (its unit step is on the scaled gradient too) and NLopt's absolute
  // gradient stop (1e-8 on the scaled gradient). 1 when the gradient is already shorter, so the
  // objective is then the same to the bit.
  double first_step = 0.0;
  bool scale_pending = false;
  double scale = 1.0;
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
  // After a forced stop, LBFGS's line search may still call back several times before it looks
  // at the flag: those calls must not cost a full evaluation each (seconds at large n).
  if (state->context->TimeUp()) throw nlopt::forced_stop();
  HausdorffProblem& problem = state->context->problem();
  const Eigen::Map<const Eigen::VectorXd> x(x_raw, n);
  const Eigen::VectorXd xv = x;
  const auto started = BackendContext::Clock::now();
  const double tau = state->tau;
  const bool correspondence = state->correspondence;
  double value = 0.0;
  if (correspondence) {
    Eigen::VectorXd grad_theta;
    value = problem.CorrespondenceGradient(xv, &state->sq, &grad_theta);
    state->grad.setZero(n);
    state->grad.head(problem.num_parameters()) = grad_theta;
    if (state->scale_pending) {
      state->scale_pending = false;
      const double norm = grad_theta.norm();
      state->scale = std::isfinite(norm) && norm > state->first_step && state->first_step > 0.0
                         ? state->first_step / norm
                         : 1.0;
    }
  } else {
    value = problem.WeightedGradient(
        xv, [tau](const Eigen::VectorXd& sq, Eigen::VectorXd* w) { return SoftMax(sq, tau, w); },
        &state->sq, &state->grad);
  }
  if (grad_raw) Eigen::Map<Eigen::VectorXd>(grad_raw, n) = state->scale * state->grad;
  ++state->evaluations;
  state->context->NoteEvaluationSeconds(
      std::chrono::duration<double>(BackendContext::Clock::now() - started).count());
  const double max_term = state->sq.maxCoeff();
  // The smooth stages keep the point of the smallest max, the least squares that of the smallest
  // objective (LBFGS may end elsewhere, e.g. after a failed line search).
  const double merit = correspondence ? value : max_term;
  if (merit < state->best_merit && std::isfinite(value)) {
    state->best_merit = merit;
    state->best_x = xv;
    if (state->keep_invertible) {
      if (state->improvements.size() >= kKeptImprovements) {
        state->improvements.erase(state->improvements.begin());
      }
      state->improvements.push_back(xv);
    }
  }
  if (state->evaluations % 10 == 0) state->context->Report(state->stage, value, max_term);
  if (state->context->TimeUp()) throw nlopt::forced_stop();
  return std::isfinite(value) ? state->scale * value : std::numeric_limits<double>::max();
}

// One LBFGS run on `state`'s objective from x; the best point seen is in state.best_x.
std::string Minimize(SmoothState& state, std::vector<double>& x, int evaluations, double ftol) {
  nlopt::opt opt(nlopt::LD_LBFGS, static_cast<unsigned>(x.size()));
  opt.set_min_objective(Objective, &state);
  opt.set_vector_storage(10);
  opt.set_maxeval(std::max(1, evaluations));
  opt.set_ftol_rel(ftol);
  opt.set_maxtime(std::max(1e-3, state.context->RemainingSeconds()));
  double value = 0.0;
  try {
    const nlopt::result status = opt.optimize(x, value);
    return nlopt_result_to_string(static_cast<nlopt_result>(status));
  } catch (const nlopt::forced_stop&) {
    return "time limit";
  } catch (const nlopt::roundoff_limited&) {
    return "ROUNDOFF_LIMITED";  // usable: LBFGS cannot make more progress here
  } catch (const std::exception& e) {
    return std::string("NLopt failure: ") + e.what();
  }
}

BackendResult Finish(BackendContext& context, const SmoothState& state, const Eigen::VectorXd& x0,
                     const std::string& status, const std::string& done) {
  BackendResult result;
  result.x = state.best_x;
  if (state.keep_invertible) {
    // The newest improving point whose cycle round trip keeps the margin; else the start.
    const HausdorffProblem& problem = context.problem();
    result.x = x0;
    for (auto it = state.improvements.rbegin(); it != state.improvements.rend(); ++it) {
      if (problem.CycleIsInvertible(*it, kInvertibilityPhases, nullptr)) {
        result.x = *it;
        break;
      }
    }
  }
  result.backend_status = "LBFGS: " + status;
  result.function_evaluations = result.jacobian_evaluations = state.evaluations;
  result.iterations = state.evaluations;
  if (!result.x.allFinite()) {
    result.x = x0;
    result.termination = FitTermination::kFailure;
    result.message = "non-finite variables";
  } else {
    // NLopt's generic failure (LBFGS's line search giving up, typically near a minimum) still
    // leaves the best point it saw: usable, like ROUNDOFF_LIMITED.
    result.termination =
        context.TimeUp() ? FitTermination::kNoConvergence : FitTermination::kConvergence;
    result.message = context.TimeUp() ? "time limit reached" : done;
  }
  return result;
}

}  // namespace

BackendResult RunSmoothStage(BackendContext& context, const Eigen::VectorXd& x0, double tau_ratio,
                             int evaluations) {
  HausdorffProblem& problem = context.problem();
  SmoothState state;
  state.context = &context;
  state.best_x = x0;
  Eigen::VectorXd sq;
  problem.Terms(x0, &sq);
  state.best_merit = sq.maxCoeff();
  // tau as a fraction of the current largest term: 1 is close to a (weighted) mean, 0.01 is
  // within a few percent of the max.
  state.tau = std::max(tau_ratio * state.best_merit, 1e-14);
  std::ostringstream stage;
  stage << "smooth tau=" << tau_ratio << "*max";
  state.stage = stage.str();
  std::vector<double> x(x0.data(), x0.data() + x0.size());
  const std::string status = Minimize(state, x, evaluations, context.options().tolerance);
  return Finish(context, state, x0, status, "smooth stage done");
}

BackendResult RunCorrespondenceLbfgs(BackendContext& context, const Eigen::VectorXd& x0,
                                     int evaluations) {
  SmoothState state;
  state.context = &context;
  state.correspondence = true;
  // The least squares can pass through (and end at) maps that squeeze part of the cycle beyond
  // double precision; with correspondence_keep_invertible the stage then keeps its latest
  // improving point before that instead of being rejected whole by the driver (the start itself
  // passed the check, or an earlier stage would have been rejected).
  state.keep_invertible = context.options().correspondence_keep_invertible;
  state.first_step = context.options().correspondence_first_step;
  state.best_x = x0;
  state.stage = "correspondence least squares";
  std::string status;
  // A failed line search (NLopt's generic failure, e.g. after a first step far into the
  // coupling's saturation) restarts LBFGS from the best point, while evaluations remain.
  for (int restart = 0; restart < 4 && state.evaluations < evaluations; ++restart) {
    std::vector<double> x(state.best_x.data(), state.best_x.data() + state.best_x.size());
    const int before = state.evaluations;
    state.scale_pending = state.first_step > 0.0;
    state.scale = 1.0;
    status = Minimize(state, x, evaluations - state.evaluations, 1e-9);
    if (status.rfind("NLopt failure", 0) != 0 || state.evaluations - before < 2) break;
  }
  return Finish(context, state, x0, status, "correspondence stage done");
}

}  // namespace sddt::solvers
