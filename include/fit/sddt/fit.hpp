#pragma once
// Fitting the INN so that the learned limit cycle F(C) matches a sketch in the Hausdorff sense.
// One options struct, one summary struct and one free function, whatever the backend:
//   const SurfaceSketch sketch = SurfaceSketch::Prepare(points, X_WS, admissibility_options);
//   FitOptions options;  options.solver = Solver::kIpopt;
//   FitSummary summary;  Model model = Fit(sketch, options, &summary);
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sddt/admissibility.hpp"
#include "sddt/evaluation.hpp"
#include "sddt/inn.hpp"
#include "sddt/model.hpp"

namespace sddt {

// One row of the iteration log, and what the progress callback receives.
struct FitIteration {
  int iteration = 0;
  double time_in_seconds = 0.0;
  std::string stage;                   // e.g. "smooth tau=0.1", "ipopt", "adam"
  double objective = 0.0;              // the backend's own objective
  double max_distance = 0.0;           // max over the problem's samples (normalised units)
  double hausdorff_normalised = -1.0;  // exact H / bbox diagonal when computed, else -1
};

// The solver of the fit. Each has a name (ToString / StringToSolver) used on the command line, in
// summaries and in the bench's CSV.
enum class Solver {
  kDefault,       // "default": the measured best pipeline (solvers/README.md)
  kIpopt,         // "ipopt": the epigraph program with Ipopt (SDDT_WITH_IPOPT)
  kNloptMma,      // "nlopt-mma": the epigraph program with NLopt's MMA (SDDT_WITH_NLOPT)
  kNloptCcsaq,    // "nlopt-ccsaq"
  kNloptSlsqp,    // "nlopt-slsqp"
  kNloptAuglag,   // "nlopt-auglag"
  kLbfgsSmooth,   // "lbfgs-smooth": the log-sum-exp surrogate with LBFGS (SDDT_WITH_NLOPT)
  kAdam,          // "adam": the paper's method, Adam on the discrete Hausdorff loss
  kSmoothIpopt,   // "smooth+ipopt": the smooth surrogate, then the minimax finish, its dual by Ipopt
  kSmoothMma,     // "smooth+mma": the same with NLopt's MMA on the dual (default: exact dual)
};
const char* ToString(Solver solver);
// False (and *solver untouched) for an unknown name.
bool StringToSolver(const std::string& name, Solver* solver);
// Every solver, and whether this build has its backends (SDDT_WITH_IPOPT / SDDT_WITH_NLOPT).
const std::vector<Solver>& AllSolvers();
bool IsAvailable(Solver solver);
// "default, ipopt, ..." of the solvers this build has: for help texts and error messages.
std::string AvailableSolverNames();

// What the progress callback tells the fit: go on, or stop now and return the best model so far
// (FitTermination::kUserStopped), e.g. when the user pressed Esc.
enum class CallbackReturn { kContinue, kStop };

struct FitOptions {
  Solver solver = Solver::kDefault;
  InnArchitecture architecture = DefaultArchitecture();
  // Size from the sketch's complexity rho = perimeter / bounding-box diagonal (about 2.4 for a
  // pentagon, 3 to 4 for most animals, 7.7 for the paper's eagle), measured in solvers/README.md:
  //   n = m = 100 rho rounded up to a multiple of 64, in [256, 2048], when left at 0, so the
  //   samples stay about 1% of the diagonal apart along the sketch;
  //   with grow_with_complexity, blocks = max(architecture.blocks, min(16, round(1.6 rho))).
  int sketch_samples = 0;  // n: sketch points resampled by arc length; 0: from rho
  int cycle_samples = 0;   // m: base-cycle samples for the cycle -> sketch direction; 0: n
  bool grow_with_complexity = true;
  // The fit runs in stages, the same for every solver (solvers/staged_driver.hpp):
  // Correspondence stages first: F is fitted by least squares to carry each sketch sample's
  // arc-length phase on the base cycle onto the sample, held in that order, on the sketch blurred
  // along its arc length by a Gaussian of these standard deviations (fractions of the perimeter,
  // one stage each; 0: the sketch itself). Order along the curve is what keeps the cycle from
  // folding over narrow channels and thin lobes (tangled fits). Empty: no such stages.
  std::vector<double> correspondence_blur = {0.08, 0.04, 0.02, 0.01, 0.0};
  int correspondence_evaluations = 100;  // per correspondence stage
  // Where the correspondence stages' targets sit on each blurred sketch: equally spaced along the
  // blurred curve's own arc length (true), or at the sketch's arc-length positions (false).
  bool correspondence_own_spacing = false;
  // Whether a correspondence stage whose best point fails the invertibility check keeps its latest
  // improving point that passes (true) instead of being rejected whole (false).
  bool correspondence_keep_invertible = false;
  // A bound on the length (Euclidean, in the network's parameters) of each correspondence stage's
  // first LBFGS step; 0: none. LBFGS starts with a unit step along minus the gradient, whose
  // length is the gradient's (about 4 from the default start): on 32 hidden units that step
  // already takes the map out of the ones invertible on the cycle. Used by the last two fallback
  // schedules. LBFGS only: a build without NLopt runs these stages with Adam, which ignores it.
  double correspondence_first_step = 0.0;
  // The minimax finish's deterministic budget (work units, iterations) times this; in
  // (0, 1000].
  double finish_budget_scale = 1.0;
  // Default solver: after a poor verdict (FitSummary::verdict), the fit is tried again with the fallback
  // schedules in turn (a longer finish from the result; the correspondence targets spaced along
  // each blurred curve; that on 16 blocks with a finer continuation; that with five times the
  // correspondence evaluations and respaced cycle samples; that on 32 hidden units with the least
  // squares' first step bounded; that on 48), while the best result is
  // poor and the budget lasts, and the better result is kept: a good verdict first, then the
  // smaller H (a candidate cut by the time limit is not kept). A good fit costs nothing more; an
  // explicit max_iterations runs one attempt. solvers/README.md has the measurements.
  bool fallback = true;
  // Coarse to fine: the first Hausdorff stages fit the sketch blurred by these standard deviations
  // (fractions of the perimeter, one per stage), so that the cycle finds the overall shape before
  // it is drawn into narrow features; the later stages fit the sketch itself. Empty: the sketch
  // itself throughout.
  std::vector<double> coarse_to_fine = {0.02, 0.01, 0.005, 0.002};
  // Exchange steps: between the Hausdorff stages, the worst points of the whole learned cycle that
  // no cycle sample sees join the cycle samples (up to m / 8 per stage, m in total; with
  // respace_cycle_samples the extra ones are dropped at each stage's respacing).
  bool exchange_cycle_samples = true;
  // Before each Hausdorff stage, the m base-cycle samples are re-placed at equal arc length along
  // the learned cycle (instead of at equal phases), so that an arc of the base cycle that F
  // stretches keeps its share of samples: between equal phases, such an arc's image can make
  // excursions (spikes, small back-and-forth loops) that no cycle sample sees. Used by the last
  // fallback schedule.
  bool respace_cycle_samples = false;
  bool phase_variables = true;   // one base-cycle phase per sketch point
  double regularization = 1e-5;  // alpha of the identity regulariser (forward variant)
  int regularization_samples = 64;
  std::uint64_t seed = 0;
  // Evaluation budget of the whole schedule (correspondence stages take at most a quarter);
  // 0: each solver's own default.
  int max_iterations = 0;
  double max_time_in_seconds = 120.0;
  double tolerance = 1e-6;       // relative, on the epigraph level / objective
  double mu = 1.0, alpha = 1.0;  // base system rates (model's base parameters)
  // Epigraph backends: constraints kept live per outer round (the largest distances).
  int active_constraints = 160;
  // What makes the result "good" (FitSummary::verdict): H, length and conditioning bounds.
  VerdictOptions verdict;
  // Called after every iteration with the newest log row; may be empty. Returning
  // CallbackReturn::kStop ends the fit at its next check (within one evaluation).
  std::function<CallbackReturn(const FitIteration&)> progress;

  static InnArchitecture DefaultArchitecture();
  bool IsValid(std::string* why) const;
};

enum class FitTermination {
  kConvergence,    // the backend met its tolerance (Ipopt Solve_Succeeded / Acceptable, ...)
  kNoConvergence,  // iteration or time limit: the result is usable but not converged
  kFailure,        // numerical trouble or an invalid problem; no usable model
  kUserStopped,    // the progress callback asked to stop: the best model so far, usable
};
const char* ToString(FitTermination termination);

struct FitSummary {
  FitTermination termination = FitTermination::kFailure;
  std::string message = "Fit was not called";
  std::string backend_status;  // the backend's own word, e.g. "Solve_Succeeded"
  std::string solver;
  std::string architecture;
  int num_parameters = -1;
  double complexity = -1.0;  // rho = perimeter / bbox diagonal of the sketch
  int sketch_samples = -1, cycle_samples = -1;  // n and m as used
  int iterations = -1;
  int function_evaluations = -1;
  int jacobian_evaluations = -1;
  double total_time_in_seconds = -1.0;
  // CPU time of the fitting thread: on a shared, loaded machine a fairer measure of the work than
  // the wall time (Fit is single-threaded).
  double cpu_time_in_seconds = -1.0;
  double hausdorff = -1.0;                                // sketch units
  double hausdorff_normalised = -1.0;                     // / bounding-box diagonal of the sketch
  double sketch_to_cycle = -1.0, cycle_to_sketch = -1.0;  // directed parts, sketch units
  double length_ratio = -1.0;   // learned cycle length / sketch length (CycleEvaluation)
  double max_condition = -1.0;  // of J_F along the base cycle (CycleEvaluation)
  // Whether the result is good enough to use, judged by FitOptions::verdict; the reasons when
  // poor. A converged solver can still return a poor fit (a tangled cycle, a too large H).
  FitVerdict verdict = FitVerdict::kPoor;
  std::vector<std::string> verdict_reasons = {"Fit was not called"};
  std::vector<FitIteration> log;

  bool IsSolutionUsable() const { return termination != FitTermination::kFailure; }
  std::string BriefReport() const;
  std::string FullReport() const;
  std::string ToJson() const;
};

// The network and sample counts Fit() uses for a sketch under these options (see FitOptions).
struct FitSize {
  InnArchitecture architecture;
  int sketch_samples = 0, cycle_samples = 0;
  double complexity = 0.0;  // rho = perimeter / bounding-box diagonal
};
FitSize ChooseFitSize(const Eigen::Matrix2Xd& sketch, const FitOptions& options);

// Fits a model to a validated surface sketch (SurfaceSketch::Prepare: validated once, with the
// caller's admissibility options). The returned model maps the learned cycle back into the
// sketch's units and carries the sketch's X_WS. Throws sddt::InputError for invalid options or a
// solver this build does not have.
Model Fit(const SurfaceSketch& sketch, const FitOptions& options, FitSummary* summary);

}  // namespace sddt
