#include "staged_driver.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <sstream>

#include "adam/adam.hpp"
#include "minimax_finish.hpp"
#if defined(SDDT_WITH_NLOPT)
#include "nlopt/nlopt_backend.hpp"
#endif
#include "sddt/error.hpp"
#include "sddt/sketch.hpp"

namespace sddt::solvers {
namespace {

std::string Percent(double fraction) {
  std::ostringstream out;
  out << 100.0 * fraction << "%";
  return out.str();
}

#if !defined(SDDT_WITH_NLOPT)
// The correspondence least squares without NLopt: Adam on the same objective (phases held).
BackendResult CorrespondenceByAdam(BackendContext& context, const Eigen::VectorXd& x0,
                                   int evaluations) {
  HausdorffProblem& problem = context.problem();
  const int p = problem.num_parameters();
  Eigen::VectorXd x = x0, theta = x0.head(p), sq, grad;
  Adam adam(p);
  int it = 0;
  for (; it < evaluations && !context.TimeUp(); ++it) {
    x.head(p) = theta;
    const double value = problem.CorrespondenceGradient(x, &sq, &grad);
    if (!std::isfinite(value)) break;
    adam.Step(theta, grad, 1e-2);
    if ((it + 1) % 25 == 0) context.Report("correspondence adam", value, sq.maxCoeff());
  }
  BackendResult result;
  result.x = x;
  result.iterations = result.function_evaluations = result.jacobian_evaluations = it;
  result.termination = x.allFinite() ? FitTermination::kNoConvergence : FitTermination::kFailure;
  result.backend_status = "Adam: " + std::to_string(it) + " steps";
  if (!x.allFinite()) result.x = x0;
  return result;
}
#endif

BackendResult RunCorrespondence(BackendContext& context, const Eigen::VectorXd& x0,
                                int evaluations) {
#if defined(SDDT_WITH_NLOPT)
  return RunCorrespondenceLbfgs(context, x0, evaluations);
#else
  return CorrespondenceByAdam(context, x0, evaluations);
#endif
}

// One stage of an epigraph backend or Adam: the backend's own solve under the stage's budget.
StageBackend WholeProgram(
    std::string name, int default_evaluations,
    std::function<BackendResult(BackendContext&, const Eigen::VectorXd&)> run) {
  StageBackend backend;
  backend.name = std::move(name);
  backend.default_evaluations = default_evaluations;
  backend.run = [run = std::move(run)](BackendContext& context, const FitStage& stage, const Eigen::VectorXd& x) {
    FitOptions options = context.options();
    options.max_iterations = stage.evaluations;
    BackendContext staged(context, options);
    return run(staged, x);
  };
  return backend;
}

#if defined(SDDT_WITH_NLOPT)
// An NLopt epigraph algorithm; each refuses a problem too large for it before any stage runs.
StageBackend NloptProgram(const std::string& algorithm) {
  StageBackend backend =
      WholeProgram("nlopt-" + algorithm, 0, [algorithm](BackendContext& c, const Eigen::VectorXd& x) {
        return RunNlopt(c, x, algorithm);
      });
  backend.check = [algorithm](const HausdorffProblem& p) { CheckNloptProblemSize(p, algorithm); };
  return backend;
}

// The smooth surrogate's stages at a falling temperature.
StageBackend SmoothStages() {
  StageBackend smooth;
  smooth.name = "lbfgs-smooth";
  smooth.uses_temperature = true;
  smooth.default_evaluations = 1500;
  smooth.run = [](BackendContext& context, const FitStage& stage, const Eigen::VectorXd& x) {
    return RunSmoothStage(context, x, stage.tau_ratio, stage.evaluations);
  };
  return smooth;
}

// The smooth stages, then the minimax finish with `dual` solving its subproblem.
StageBackend SmoothStagesThenFinish(std::string name, const std::string& dual) {
  StageBackend backend = SmoothStages();
  backend.name = std::move(name);
  backend.finish = MakeMinimaxFinish(dual);
  return backend;
}
#endif

}  // namespace

std::function<BackendResult(BackendContext&, const Eigen::VectorXd&)> MakeMinimaxFinish(
    const std::string& dual_solver) {
  std::shared_ptr<SimplexQpSolver> dual;
  if (dual_solver == "active-set") dual = MakeActiveSetSimplexQpSolver();
#if defined(SDDT_WITH_IPOPT)
  if (dual_solver == "ipopt") dual = MakeIpoptSimplexQpSolver();
#endif
#if defined(SDDT_WITH_NLOPT)
  if (!dual && dual_solver != "ipopt") dual = MakeNloptSimplexQpSolver(dual_solver);
#endif
  if (!dual) {
    throw InputError("fit: the minimax finish's dual solver '" + dual_solver +
                     "' is not in this build");
  }
  return [dual](BackendContext& context, const Eigen::VectorXd& x) {
    MinimaxFinishOptions finish;
    const double scale = context.options().finish_budget_scale;
    if (scale != 1.0) {
      // The deterministic budget (work units, iterations) scales.
      finish.work_units *= scale;
      finish.max_iterations = static_cast<int>(std::lround(finish.max_iterations * scale));
    }
    return RunMinimaxFinish(context, x, *dual, finish);
  };
}

std::string FitStage::Describe() const {
  if (kind == Kind::kCorrespondence) {
    return blur > 0.0 ? "correspondence blur " + Percent(blur) : "correspondence";
  }
  return blur > 0.0 ? "blur " + Percent(blur) : "sketch";
}

StageBackend MakeStageBackend(Solver solver) {
  switch (solver) {
    case Solver::kAdam:
      // The paper's 5000 steps over the whole schedule.
      return WholeProgram("adam", 5000, RunAdam);
#if defined(SDDT_WITH_IPOPT)
    case Solver::kIpopt:
      return WholeProgram("ipopt", 0, RunIpopt);
#endif
#if defined(SDDT_WITH_NLOPT)
    case Solver::kNloptMma:
      return NloptProgram("mma");
    case Solver::kNloptCcsaq:
      return NloptProgram("ccsaq");
    case Solver::kNloptSlsqp:
      return NloptProgram("slsqp");
    case Solver::kNloptAuglag:
      return NloptProgram("auglag");
    case Solver::kLbfgsSmooth:
      return SmoothStages();
    case Solver::kDefault:
      // The smooth stages and the minimax finish (solvers/README.md: the median exact H over the
      // paper's eight shapes falls by a third), its dual solved exactly by the active-set method
      // (the same finish as MMA's or Ipopt's dual, without their solvers' cost).
      return SmoothStagesThenFinish("default", "active-set");
    case Solver::kSmoothMma:
      return SmoothStagesThenFinish("smooth+mma", "mma");
#if defined(SDDT_WITH_IPOPT)
    case Solver::kSmoothIpopt:
      return SmoothStagesThenFinish("smooth+ipopt", "ipopt");
#endif
#endif
    default:
      break;
  }
  throw InputError(std::string("fit: solver '") + ToString(solver) +
                   "' has no single-stage backend in this build");
}

std::vector<FitStage> MakeSchedule(const FitOptions& options, const StageBackend& backend) {
  std::vector<FitStage> stages;
  const bool explicit_budget = options.max_iterations > 0;
  int budget = explicit_budget ? options.max_iterations : backend.default_evaluations;
  // Correspondence stages: their own evaluations, or at most a quarter of an explicit budget.
  const int levels = static_cast<int>(options.correspondence_blur.size());
  if (levels > 0) {
    int each = options.correspondence_evaluations;
    if (explicit_budget) each = std::min(each, std::max(1, options.max_iterations / (4 * levels)));
    for (double sigma : options.correspondence_blur) {
      FitStage stage;
      stage.kind = FitStage::Kind::kCorrespondence;
      stage.blur = sigma;
      stage.evaluations = each;
      stages.push_back(stage);
    }
    if (explicit_budget) budget = std::max(1, budget - each * levels);
  }
  const int blurs = static_cast<int>(options.coarse_to_fine.size());
  const int count = backend.uses_temperature ? std::max(5, blurs + 1) : blurs + 1;
  for (int s = 0; s < count; ++s) {
    FitStage stage;
    stage.blur = s < blurs ? options.coarse_to_fine[s] : 0.0;
    // From about the mean (1) to within a few percent of the max (0.01).
    stage.tau_ratio = count > 1 ? std::pow(0.01, static_cast<double>(s) / (count - 1)) : 0.01;
    stage.evaluations = budget > 0 ? std::max(backend.uses_temperature ? 10 : 1, budget / count) : 0;
    stages.push_back(stage);
  }
  return stages;
}

void BlurredSketch(const Eigen::Matrix2Xd& polyline, int n, double sigma, Eigen::Matrix2Xd* samples,
                   Eigen::Matrix2Xd* dense_out, BlurSpacing spacing) {
  // The blur runs on a grid fine enough for its scale (about 40 points per sigma, at least 1 024,
  // at most 4 n) and the n samples are read off it by linear interpolation: the cost is about
  // 6 sigma M^2 <= 10^4 / sigma operations whatever n, where a 4 n grid cost 24 sigma n^2 (minutes
  // at n = 10^5).
  const int grid = static_cast<int>(std::clamp(std::ceil(40.0 / std::max(sigma, 1e-6)), 1024.0,
                                               std::max(1024.0, 4.0 * n)));
  const Eigen::Matrix2Xd dense = ResampleByArcLength(polyline, grid);
  const double s = sigma * grid;  // in grid samples
  const int half = std::min(static_cast<int>(std::ceil(3.0 * s)), grid / 2);
  Eigen::VectorXd kernel(2 * half + 1);
  for (int i = -half; i <= half; ++i) kernel[i + half] = std::exp(-0.5 * i * i / (s * s));
  kernel /= kernel.sum();
  Eigen::Matrix2Xd blurred = Eigen::Matrix2Xd::Zero(2, grid);
  for (int k = 0; k < grid; ++k) {
    for (int i = -half; i <= half; ++i) {
      const int source = ((k + i) % grid + grid) % grid;
      blurred.col(k) += kernel[i + half] * dense.col(source);
    }
  }
  *dense_out = blurred;
  if (spacing == BlurSpacing::kOwnArcLength) {
    // The first sample stays the blur of the sketch's first one, so the phases' offset holds.
    *samples = ResampleByArcLength(blurred, n);
    return;
  }
  samples->resize(2, n);
  for (int k = 0; k < n; ++k) {
    const double u = static_cast<double>(k) * grid / n;
    const int i = std::min(static_cast<int>(u), grid - 1);
    const double f = u - i;
    samples->col(k) = (1.0 - f) * blurred.col(i) + f * blurred.col((i + 1) % grid);
  }
}

BackendResult RunStaged(BackendContext& context, const Eigen::VectorXd& x0,
                        const StageBackend& backend) {
  HausdorffProblem& problem = context.problem();
  const FitOptions& options = context.options();
  const std::vector<FitStage> stages = MakeSchedule(options, backend);
  const int count = static_cast<int>(stages.size());
  const bool phase_variables = problem.num_phases() > 0;
  if (backend.check) backend.check(problem);

  BackendResult result;
  result.x = x0;
  result.termination = FitTermination::kFailure;
  result.backend_status = "no stage ran";
  result.message = "no stage ran";
  Eigen::VectorXd x = x0;
  bool usable = false, failed_stage = false, solved = false;
  double current_blur = 0.0;
  FitStage::Kind current_kind = FitStage::Kind::kHausdorff;
  bool first_hausdorff = true;
  for (int i = 0; i < count && !context.TimeUp(); ++i) {
    const FitStage& stage = stages[i];
    const bool hausdorff = stage.kind == FitStage::Kind::kHausdorff;
    // The targets change with the blur, and with the kind of stage at the same blur (spacing).
    if (stage.blur != current_blur || (stage.blur > 0.0 && stage.kind != current_kind)) {
      if (stage.blur > 0.0) {
        Eigen::Matrix2Xd samples, dense;
        // Correspondence stages hold the phases at equal steps: with correspondence_own_spacing
        // their targets are equally spaced along the blurred curve itself (see BlurSpacing).
        BlurredSketch(problem.setup().sketch_polyline, problem.num_sketch_terms(), stage.blur,
                      &samples, &dense,
                      hausdorff || !options.correspondence_own_spacing
                          ? BlurSpacing::kSketchArcLength
                          : BlurSpacing::kOwnArcLength);
        problem.SetTargets(samples, dense);
      } else {
        problem.SetTargets(problem.setup().sketch_samples, problem.setup().sketch_polyline);
      }
      current_blur = stage.blur;
      current_kind = stage.kind;
    }
    if (!phase_variables) {
      // Phases are data: the arc-length phases while fitting correspondences, then the nearest
      // points of the current cycle, stage by stage.
      if (hausdorff) {
        problem.ReassignPhases(x);
      } else {
        problem.ResetPhases();
      }
    }
    if (hausdorff && options.respace_cycle_samples) problem.RespaceCycleSamples(x);
    if (hausdorff && !first_hausdorff && options.exchange_cycle_samples) {
      problem.AddWorstCyclePoints(x, std::max(1, problem.setup().cycle_samples / 8));
    }
    std::ostringstream prefix;
    prefix << "stage " << i + 1 << "/" << count << " " << stage.Describe();
    context.SetStagePrefix(prefix.str());
    BackendResult outcome = hausdorff ? backend.run(context, stage, x)
                                      : RunCorrespondence(context, x, stage.evaluations);
    if (hausdorff) first_hausdorff = false;
    result.iterations += outcome.iterations;
    result.function_evaluations += outcome.function_evaluations;
    result.jacobian_evaluations += outcome.jacobian_evaluations;
    result.backend_status = prefix.str() + ": " + outcome.backend_status;
    // A stage whose network stops being invertible in double precision on the cycle (a folded,
    // degenerate map: no model file could hold it) is rejected like a failed one. 1 024 phases
    // include the 64 a model reader checks.
    std::string degenerate;
    if (outcome.termination != FitTermination::kFailure &&
        !problem.CycleIsInvertible(outcome.x, 1024, &degenerate)) {
      outcome.termination = FitTermination::kFailure;
      outcome.message = "rejected: " + degenerate;
    }
    if (outcome.termination == FitTermination::kFailure) {
      failed_stage = true;
      result.message = prefix.str() + " failed (" + outcome.message + "); continued from its start";
      if (!context.TimeUp()) {  // the log says so too, at the point the next stage starts from
        Eigen::VectorXd terms;
        problem.Terms(x, &terms);
        context.Report("failed, skipped: " + outcome.message, terms.maxCoeff(), terms.maxCoeff());
      }
      continue;
    }
    x = outcome.x;
    usable = true;
    solved |= hausdorff;
    // One row per stage whatever the backend's own reporting cadence: where the stage ended
    // (not once the budget is spent: a full evaluation is not free at large sample counts).
    if (!context.TimeUp()) {
      Eigen::VectorXd terms;
      problem.Terms(x, &terms);
      context.Report("done", terms.maxCoeff(), terms.maxCoeff());
    }
    result.termination = outcome.termination;
    result.message = outcome.message;
  }
  context.SetStagePrefix("");
  if (current_blur != 0.0) {
    problem.SetTargets(problem.setup().sketch_samples, problem.setup().sketch_polyline);
  }
  if (backend.finish && solved && !context.TimeUp()) {
    context.SetStagePrefix("finish");
    BackendResult finish = backend.finish(context, x);
    result.iterations += finish.iterations;
    result.function_evaluations += finish.function_evaluations;
    result.jacobian_evaluations += finish.jacobian_evaluations;
    result.backend_status += "; finish: " + finish.backend_status;
    if (finish.termination != FitTermination::kFailure && finish.x.size() == x.size()) {
      x = finish.x;
      result.message += "; " + finish.message;
    } else {
      result.message += "; finish failed (" + finish.message + "), the stages' result kept";
    }
    Eigen::VectorXd terms;
    problem.Terms(x, &terms);
    context.Report("done", terms.maxCoeff(), terms.maxCoeff());
    context.SetStagePrefix("");
  }
  result.x = x;
  if (failed_stage && !solved) {
    // The solver failed at every Hausdorff stage it reached: no fit of its own to report.
    result.termination = FitTermination::kFailure;
  } else if (!usable && !failed_stage) {
    // The budget ran out before the first stage: the start itself is the (poor) result.
    result.termination = FitTermination::kNoConvergence;
    result.backend_status = "no stage ran";
    result.message = context.StoppedByUser() ? "stopped before the first stage"
                                             : "time limit reached before the first stage";
  } else if (usable && context.TimeUp()) {
    result.termination = FitTermination::kNoConvergence;
    result.message = context.StoppedByUser() ? "stopped" : "time limit reached";
  }
  return result;
}

}  // namespace sddt::solvers
