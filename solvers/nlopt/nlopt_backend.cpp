// NLopt backends for the epigraph program: MMA and CCSA-Q (conservative, built for many
// constraints with dense gradients), SLSQP (dense BFGS: small networks only) and AUGLAG around
// LBFGS. Each active-set round is one nlopt::opt over EpigraphSubproblem; the objective and the
// vector constraint share the subproblem's cached evaluation at each x.
#include "nlopt/nlopt_backend.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include "sddt/error.hpp"

namespace sddt::solvers {
namespace {

struct CallbackData {
  EpigraphSubproblem* sub = nullptr;
  const std::string* stage = nullptr;
  int evaluations = 0;
  bool time_up = false;  // forced stop because of the time budget
  std::string error;     // forced stop because a callback threw
};

// Stops the optimizer from inside a callback (nlopt's C++ wrapper turns forced_stop into
// NLOPT_FORCED_STOP); any other exception is recorded first.
[[noreturn]] void Stop(CallbackData* data, const std::exception* e) {
  if (e) data->error = e->what();
  throw nlopt::forced_stop();
}

// Checked on entry as well as after an evaluation: after a forced stop NLopt may call back
// several times (a line search, the constraints) before it looks at the flag, and each of those
// calls must not cost a full evaluation.
void StopIfTimeUp(CallbackData* data) {
  if (data->time_up || data->sub->context().TimeUp()) {
    data->time_up = true;
    Stop(data, nullptr);
  }
}

double ObjectiveCallback(unsigned n, const double* x, double* grad, void* opaque) {
  auto* data = static_cast<CallbackData*>(opaque);
  StopIfTimeUp(data);
  double value = 0.0;
  try {
    value = data->sub->Objective(x);
    if (grad) data->sub->ObjectiveGradient(x, grad);
  } catch (const nlopt::forced_stop&) {
    throw;
  } catch (const std::exception& e) {
    Stop(data, &e);
  }
  (void)n;
  ++data->evaluations;
  data->sub->ReportIteration(*data->stage, value);
  if (data->sub->context().TimeUp()) {
    data->time_up = true;
    Stop(data, nullptr);
  }
  // NLopt handles inf but not NaN: a non-finite trial point is just a very bad one.
  return std::isfinite(value) ? value : HUGE_VAL;
}

void ConstraintCallback(unsigned m, double* result, unsigned n, const double* x, double* grad,
                        void* opaque) {
  auto* data = static_cast<CallbackData*>(opaque);
  StopIfTimeUp(data);
  const auto started = BackendContext::Clock::now();
  try {
    data->sub->Constraints(x, result);
    if (grad) data->sub->DenseJacobianRowMajor(x, grad);
  } catch (const std::exception& e) {
    Stop(data, &e);
  }
  // The constraints are the expensive evaluation (the objective is t).
  data->sub->context().NoteEvaluationSeconds(
      std::chrono::duration<double>(BackendContext::Clock::now() - started).count());
  for (unsigned r = 0; r < m; ++r) {
    if (!std::isfinite(result[r])) result[r] = HUGE_VAL;
  }
  (void)n;
}

nlopt::algorithm AlgorithmOf(const std::string& name) {
  if (name == "mma") return nlopt::LD_MMA;
  if (name == "ccsaq") return nlopt::LD_CCSAQ;
  if (name == "slsqp") return nlopt::LD_SLSQP;
  if (name == "auglag") return nlopt::AUGLAG;
  throw InputError("fit: unknown NLopt algorithm '" + name +
                   "' (expected mma, ccsaq, slsqp or auglag)");
}

class NloptRoundSolver : public EpigraphRoundSolver {
 public:
  NloptRoundSolver(std::string algorithm, NloptSettings settings, double tolerance)
      : algorithm_(std::move(algorithm)),
        id_(AlgorithmOf(algorithm_)),
        settings_(settings),
        tolerance_(tolerance) {}

  std::string name() const override { return "nlopt-" + algorithm_; }
  int default_round_iterations() const override {
    if (settings_.round_evaluations > 0) return settings_.round_evaluations;
    // Short rounds: the live set and the trust radius adapt more often (measured: 100
    // MMA evaluations on the default network reach 0.019 with rounds of 10, 0.057 with 60).
    return id_ == nlopt::AUGLAG ? 400 : 10;
  }

  EpigraphRoundOutcome Solve(EpigraphSubproblem& sub, int max_iterations, double time_in_seconds,
                             const std::string& stage) override {
    EpigraphRoundOutcome outcome;
    const unsigned n = static_cast<unsigned>(sub.num_variables());
    const unsigned m = static_cast<unsigned>(sub.num_constraints());
    if (id_ == nlopt::LD_SLSQP && static_cast<int>(n) > settings_.slsqp_max_variables) {
      outcome.status = "REFUSED";
      outcome.message = "SLSQP: " + std::to_string(n) + " variables exceed the limit of " +
                        std::to_string(settings_.slsqp_max_variables);
      outcome.fatal = true;
      return outcome;
    }
    CallbackData data;
    data.sub = &sub;
    data.stage = &stage;
    std::vector<double> z(n);
    {
      const Eigen::VectorXd z0 = sub.StartPoint();
      std::copy(z0.data(), z0.data() + n, z.begin());
    }
    nlopt::result result = nlopt::FAILURE;
    try {
      nlopt::opt opt(id_, n);
      std::vector<double> lower(n), upper(n);
      sub.Bounds(lower.data(), upper.data());
      opt.set_lower_bounds(lower);
      opt.set_upper_bounds(upper);
      // Unbounded variables: MMA and CCSA-Q take their first trust radius from the initial step.
      std::vector<double> step(n, settings_.initial_step);
      step[sub.tau_index()] = 0.1;
      opt.set_initial_step(step);
      opt.set_min_objective(ObjectiveCallback, &data);
      opt.add_inequality_mconstraint(ConstraintCallback, &data,
                                     std::vector<double>(m, settings_.constraint_tolerance));
      opt.set_maxeval(std::max(1, max_iterations));
      opt.set_maxtime(std::max(1e-3, time_in_seconds));
      opt.set_ftol_rel(tolerance_);
      if (id_ == nlopt::LD_MMA || id_ == nlopt::LD_CCSAQ) {
        opt.set_param("dual_ftol_rel", settings_.dual_ftol_rel);
        opt.set_param("dual_maxeval", settings_.dual_maxeval);
      }
      if (id_ == nlopt::AUGLAG) {
        nlopt::opt local(nlopt::LD_LBFGS, n);
        local.set_ftol_rel(1e-8);
        local.set_vector_storage(10);
        opt.set_local_optimizer(local);
      }
      double f = 0.0;
      try {
        result = opt.optimize(z, f);
      } catch (const nlopt::roundoff_limited&) {
        result = nlopt::ROUNDOFF_LIMITED;
      } catch (const nlopt::forced_stop&) {
        result = nlopt::FORCED_STOP;
      } catch (const std::bad_alloc&) {
        result = nlopt::OUT_OF_MEMORY;
      } catch (const std::invalid_argument& e) {
        result = nlopt::INVALID_ARGS;
        outcome.message = e.what();
      } catch (const std::runtime_error& e) {
        result = nlopt::FAILURE;
        outcome.message = e.what();
      }
    } catch (const std::exception& e) {  // setting the problem up failed
      result = nlopt::INVALID_ARGS;
      outcome.message = e.what();
    }
    outcome.status = NloptStatusName(static_cast<int>(result));
    outcome.iterations = data.evaluations;
    if (!data.error.empty()) outcome.message = data.error;
    if (result == nlopt::FORCED_STOP) {
      // Our own stop: the time budget is a usable stop, an exception in a callback is not.
      outcome.termination =
          data.error.empty() ? FitTermination::kNoConvergence : FitTermination::kFailure;
    } else {
      outcome.termination = NloptTermination(static_cast<int>(result));
    }
    outcome.fatal = result == nlopt::INVALID_ARGS || result == nlopt::OUT_OF_MEMORY;
    // On return NLopt leaves its best point in z; the tracker has the best over all terms too.
    outcome.z = Eigen::Map<const Eigen::VectorXd>(z.data(), n);
    return outcome;
  }

 private:
  std::string algorithm_;
  nlopt::algorithm id_;
  NloptSettings settings_;
  double tolerance_;
};

}  // namespace

std::string NloptStatusName(int result) {
  switch (static_cast<nlopt::result>(result)) {
    case nlopt::FAILURE:
      return "FAILURE";
    case nlopt::INVALID_ARGS:
      return "INVALID_ARGS";
    case nlopt::OUT_OF_MEMORY:
      return "OUT_OF_MEMORY";
    case nlopt::ROUNDOFF_LIMITED:
      return "ROUNDOFF_LIMITED";
    case nlopt::FORCED_STOP:
      return "FORCED_STOP";
    case nlopt::SUCCESS:
      return "SUCCESS";
    case nlopt::STOPVAL_REACHED:
      return "STOPVAL_REACHED";
    case nlopt::FTOL_REACHED:
      return "FTOL_REACHED";
    case nlopt::XTOL_REACHED:
      return "XTOL_REACHED";
    case nlopt::MAXEVAL_REACHED:
      return "MAXEVAL_REACHED";
    case nlopt::MAXTIME_REACHED:
      return "MAXTIME_REACHED";
    default:
      break;
  }
  return "NLOPT_RESULT_" + std::to_string(result);
}

FitTermination NloptTermination(int result) {
  switch (static_cast<nlopt::result>(result)) {
    case nlopt::SUCCESS:
    case nlopt::STOPVAL_REACHED:
    case nlopt::FTOL_REACHED:
    case nlopt::XTOL_REACHED:
      return FitTermination::kConvergence;
    case nlopt::MAXEVAL_REACHED:
    case nlopt::MAXTIME_REACHED:
    case nlopt::FORCED_STOP:
    // Round-off stopped progress: the point is the best NLopt found, usable, but no convergence
    // test was met; the driver's feasibility-and-stall test decides.
    case nlopt::ROUNDOFF_LIMITED:
      return FitTermination::kNoConvergence;
    default:
      return FitTermination::kFailure;
  }
}

int NloptVariableCount(const HausdorffProblem& problem) {
  return problem.num_parameters() + problem.num_phases() + 1;
}

void CheckNloptProblemSize(const HausdorffProblem& problem, const std::string& algorithm,
                           const NloptSettings& settings) {
  if (algorithm == "slsqp" && NloptVariableCount(problem) > settings.slsqp_max_variables) {
    throw InputError(
        "fit: nlopt-slsqp keeps a dense BFGS matrix of (variables)^2 entries and is "
        "limited to " +
        std::to_string(settings.slsqp_max_variables) +
        " variables; this network and sample count give " +
        std::to_string(NloptVariableCount(problem)) +
        " (use a smaller --width/--blocks, or nlopt-mma / ipopt)");
  }
}

BackendResult RunNloptWithSettings(BackendContext& context, const Eigen::VectorXd& x0,
                                   const std::string& algorithm, const NloptSettings& settings) {
  NloptRoundSolver solver(algorithm, settings, std::max(1e-12, context.options().tolerance));
  CheckNloptProblemSize(context.problem(), algorithm, settings);
  EpigraphDriverOptions driver = DriverOptionsFrom(context.options());
  if (settings.trust_radius >= 0.0) driver.trust_radius = settings.trust_radius;
  return SolveEpigraph(context, x0, solver, driver);
}

BackendResult RunNlopt(BackendContext& context, const Eigen::VectorXd& x0,
                       const std::string& algorithm) {
  return RunNloptWithSettings(context, x0, algorithm, NloptSettings());
}

}  // namespace sddt::solvers
