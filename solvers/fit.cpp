// Fit(): prepares the problem in normalised coordinates, runs the chosen backend (or the default
// pipeline), and maps the result back into a model in the sketch's units.
#include "sddt/fit.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "backend.hpp"
#include "epigraph.hpp"
#include "hausdorff_problem.hpp"
#include "sddt/admissibility.hpp"
#include "sddt/base_system.hpp"
#include "sddt/constants.hpp"
#include "sddt/error.hpp"
#include "sddt/evaluation.hpp"
#include "sddt/polyline_distance.hpp"
#include "sddt/sketch.hpp"
#include "staged_driver.hpp"

namespace sddt {
namespace {


double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Sunflower (Vogel) spiral: n nearly uniform, deterministic points in a disc.
Eigen::Matrix2Xd Sunflower(int n, double radius) {
  Eigen::Matrix2Xd p(2, n);
  const double golden = 2.39996322972865332;
  for (int k = 0; k < n; ++k) {
    const double r = radius * std::sqrt((k + 0.5) / n);
    p.col(k) << r * std::cos(k * golden), r * std::sin(k * golden);
  }
  return p;
}

// Phases of the sketch samples on the base circle: uniform in arc length (so that no sketch
// stretch starts out without cycle to cover it), in the drawing direction, rotated to agree on
// average with the samples' polar angles (where the identity map puts them).
Eigen::VectorXd InitialPhases(const Eigen::Matrix2Xd& samples, int direction) {
  const int n = static_cast<int>(samples.cols());
  Eigen::VectorXd phases(n);
  double c = 0.0, s = 0.0;
  for (int k = 0; k < n; ++k) {
    const double arc = direction * kTwoPi * k / n;
    const double polar = std::atan2(samples(1, k), samples(0, k));
    c += std::cos(polar - arc);
    s += std::sin(polar - arc);
  }
  const double offset = std::atan2(s, c);
  for (int k = 0; k < n; ++k) phases[k] = offset + direction * kTwoPi * k / n;
  return phases;
}

// The staged driver with the solver's backend (smooth+ipopt and smooth+mma: the smooth stages
// and a minimax finish on the sketch from where they ended).
solvers::BackendResult RunBackend(Solver solver, solvers::BackendContext& context,
                                  const Eigen::VectorXd& x0) {
  return solvers::RunStaged(context, x0, solvers::MakeStageBackend(solver));
}

// One run of the whole pipeline and its evaluation.
struct Attempt {
  FitOptions options;
  solvers::BackendResult result;
  Model model;
  bool evaluated = false;  // false: no result that can be evaluated (see `unusable`)
  std::string unusable;    // why not, when not evaluated
  CycleEvaluation evaluation;
  Verdict verdict;
  bool stopped_by_user = false, time_up = false;
};

// Whether a is a better result than b: a good verdict first, then the smaller exact H.
bool Better(const Attempt& a, const Attempt& b) {
  if (!a.evaluated || !std::isfinite(a.evaluation.hausdorff)) return false;
  if (!b.evaluated || !std::isfinite(b.evaluation.hausdorff)) return true;
  const bool a_good = a.verdict.verdict == FitVerdict::kGood;
  const bool b_good = b.verdict.verdict == FitVerdict::kGood;
  if (a_good != b_good) return a_good;
  return a.evaluation.hausdorff < b.evaluation.hausdorff;
}

// What the fit tries after a poor verdict (FitOptions::fallback), in order, each only while the
// best result so far is still poor (solvers/README.md, "Fallback after a poor verdict").
struct Fallback {
  std::string name;
  FitOptions options;
  bool finish_only = false;  // only the finish, from the best result so far (same sizes)
  // > 0: skipped when the budget left is below this many times the wall time the schedule before
  // it took (a schedule cut by the time limit is not kept: starting one that cannot finish only
  // makes the user wait).
  double cost_vs_previous = 0.0;
};

std::vector<Fallback> FallbackSchedules(const FitOptions& sized) {
  std::vector<Fallback> out;
  // 1. A longer minimax finish from the result, for the near misses whose cycle follows the
  //    sketch but whose H stays above the tolerance when the finish's budget runs out (on the
  //    eagle the set-up alone spends the default one).
  Fallback finish;
  finish.name = "longer finish";
  finish.options = sized;
  finish.options.finish_budget_scale = 8.0;
  finish.finish_only = true;
  out.push_back(finish);
  // 2. The whole fit again with the correspondence targets equally spaced along each blurred
  //    curve (a blurred lobe or channel keeps its share of the cycle instead of crowding it into a
  //    stub), a correspondence stage keeping its latest invertible point instead of being
  //    rejected whole, a first blur of 16 % and 300 least-squares evaluations per level; and the
  //    longer finish.
  Fallback spaced;
  spaced.name = "spaced correspondence";
  spaced.options = sized;
  spaced.options.correspondence_blur = {0.16, 0.08, 0.04, 0.02, 0.01, 0.005, 0.0};
  spaced.options.correspondence_evaluations = 300;
  spaced.options.correspondence_own_spacing = true;
  spaced.options.correspondence_keep_invertible = true;
  spaced.options.finish_budget_scale = 8.0;
  out.push_back(spaced);
  // 3. The same on 16 coupling blocks with a finer continuation: blur levels a factor sqrt(2)
  //    apart from 8 % to 0.25 % of the perimeter, then the sketch, 200 evaluations each. For
  //    the cycles that still fold (spiral arms, deep sinuses).
  Fallback fine = spaced;
  fine.name = "fine continuation";
  fine.options.architecture.blocks = std::max(sized.architecture.blocks, 16);
  fine.options.correspondence_blur = {0.08,  0.057, 0.04,   0.028,  0.02,   0.014,
                                       0.01,  0.007, 0.005,  0.0035, 0.0025, 0.0};
  fine.options.correspondence_evaluations = 200;
  out.push_back(fine);
  // 4. The same continuation with five times the least-squares evaluations per level (the
  //    correspondence residual on the sketch is what the Hausdorff stages start from: on a leaf
  //    with deep sinuses 200 evaluations leave it twice as large) and the cycle samples respaced
  //    along the learned cycle before each Hausdorff stage (FitOptions::respace_cycle_samples).
  Fallback thorough = fine;
  thorough.name = "thorough continuation";
  thorough.options.correspondence_evaluations = 1000;
  thorough.options.respace_cycle_samples = true;
  out.push_back(thorough);
  // 5. The thorough continuation on subnets twice as wide (32 hidden units), with the least
  //    squares' first LBFGS step bounded: on the wider network the unit first step along minus
  //    the gradient leaves the invertible maps, the stage keeps its start and the continuation
  //    never recovers. For the near misses and loops the 16-unit subnets leave (eagle, a cloud).
  Fallback wide = thorough;
  wide.name = "wide continuation";
  wide.options.architecture.width = std::max(sized.architecture.width, 32);
  wide.options.correspondence_first_step = 0.1;
  // It took 78 to 101 s on the dataset's poor fits, where the thorough continuation takes 35 to 50.
  wide.cost_vs_previous = 2.0;
  out.push_back(wide);
  // 6. The same on subnets three times as wide (48 hidden units), for the shapes still poor on
  //    32: leaves whose veins make narrow channels between deep sinuses. Wider is not better
  //    everywhere (on an eagle and a cloud that the fifth schedule makes good, 48 units alone are
  //    worse), so it comes last and only a better result is kept.
  Fallback wider = wide;
  wider.name = "wider continuation";
  wider.options.architecture.width = std::max(sized.architecture.width, 48);
  // 93 to 122 s on oak-leaf and the eagle, where the fifth schedule took 65 to 78.
  wider.cost_vs_previous = 1.6;
  // A network already 48 wide would run the fifth schedule again, to the same result.
  if (wider.options.architecture.width > wide.options.architecture.width) out.push_back(wider);
  return out;
}

}  // namespace

const char* ToString(Solver solver) {
  switch (solver) {
    case Solver::kDefault:
      return "default";
    case Solver::kIpopt:
      return "ipopt";
    case Solver::kNloptMma:
      return "nlopt-mma";
    case Solver::kNloptCcsaq:
      return "nlopt-ccsaq";
    case Solver::kNloptSlsqp:
      return "nlopt-slsqp";
    case Solver::kNloptAuglag:
      return "nlopt-auglag";
    case Solver::kLbfgsSmooth:
      return "lbfgs-smooth";
    case Solver::kAdam:
      return "adam";
    case Solver::kSmoothIpopt:
      return "smooth+ipopt";
    case Solver::kSmoothMma:
      return "smooth+mma";
  }
  return "unknown";
}

const std::vector<Solver>& AllSolvers() {
  static const std::vector<Solver> all = {
      Solver::kDefault,     Solver::kIpopt,       Solver::kNloptMma, Solver::kNloptCcsaq,
      Solver::kNloptSlsqp,  Solver::kNloptAuglag, Solver::kLbfgsSmooth, Solver::kAdam,
      Solver::kSmoothIpopt, Solver::kSmoothMma};
  return all;
}

bool StringToSolver(const std::string& name, Solver* solver) {
  for (Solver candidate : AllSolvers()) {
    if (name == ToString(candidate)) {
      *solver = candidate;
      return true;
    }
  }
  return false;
}

bool IsAvailable(Solver solver) {
  bool ipopt = false, nlopt = false;
#if defined(SDDT_WITH_IPOPT)
  ipopt = true;
#endif
#if defined(SDDT_WITH_NLOPT)
  nlopt = true;
#endif
  switch (solver) {
    case Solver::kAdam:
      return true;
    case Solver::kIpopt:
      return ipopt;
    case Solver::kSmoothIpopt:
      return ipopt && nlopt;
    default:
      return nlopt;
  }
}

std::string AvailableSolverNames() {
  std::string list;
  for (Solver solver : AllSolvers()) {
    if (IsAvailable(solver)) list += (list.empty() ? "" : ", ") + std::string(ToString(solver));
  }
  return list;
}

InnArchitecture FitOptions::DefaultArchitecture() {
  InnArchitecture a;
  a.blocks = 8;
  a.width = 16;
  a.depth = 1;
  a.fourier_frequencies = 6;
  a.activation = Activation::kTanh;
  a.clamp = 2.0;
  return a;
}

bool FitOptions::IsValid(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  if (!IsAvailable(solver)) {
    return fail(std::string("solver '") + ToString(solver) +
                "' is not in this build (built with: " + AvailableSolverNames() + ")");
  }
  std::string arch_why;
  if (!architecture.IsValid(&arch_why)) return fail("architecture: " + arch_why);
  if (sketch_samples != 0 && (sketch_samples < 8 || sketch_samples > 100000))
    return fail("sketch_samples must be 0 (automatic) or in [8, 100000]");
  if (cycle_samples != 0 && (cycle_samples < 8 || cycle_samples > 100000))
    return fail("cycle_samples must be 0 (automatic) or in [8, 100000]");
  for (double sigma : coarse_to_fine) {
    if (!(sigma >= 0.0) || sigma > 0.25)
      return fail("coarse_to_fine: every blur must be in [0, 0.25] of the perimeter");
  }
  for (double sigma : correspondence_blur) {
    if (!(sigma >= 0.0) || sigma > 0.25)
      return fail("correspondence_blur: every blur must be in [0, 0.25] of the perimeter");
  }
  if (correspondence_evaluations < 1 || correspondence_evaluations > 1000000)
    return fail("correspondence_evaluations must be in [1, 1000000]");
  if (!(finish_budget_scale > 0.0) || finish_budget_scale > 1000.0)
    return fail("finish_budget_scale must be in (0, 1000]");
  if (!(correspondence_first_step >= 0.0) || !std::isfinite(correspondence_first_step))
    return fail("correspondence_first_step must be finite and >= 0");
  if (!(regularization >= 0.0) || !std::isfinite(regularization))
    return fail("regularization must be >= 0");
  if (regularization_samples < 0) return fail("regularization_samples must be >= 0");
  if (max_iterations < 0) return fail("max_iterations must be >= 0");
  if (!(max_time_in_seconds > 0.0)) return fail("max_time_in_seconds must be > 0");
  if (!(tolerance > 0.0) || tolerance >= 1.0) return fail("tolerance must be in (0, 1)");
  // The range a model file holds (BaseSystemParams), checked before the fit rather than after it.
  if (!(mu >= BaseSystemParams::kMinRate && mu <= BaseSystemParams::kMaxRate) ||
      !(alpha >= BaseSystemParams::kMinRate && alpha <= BaseSystemParams::kMaxRate))
    return fail("mu and alpha must be in [" + ShortestNumber(BaseSystemParams::kMinRate) + ", " +
                ShortestNumber(BaseSystemParams::kMaxRate) + "]");
  if (active_constraints < 1) return fail("active_constraints must be >= 1");
  std::string verdict_why;
  if (!verdict.IsValid(&verdict_why)) return fail("verdict: " + verdict_why);
  return true;
}

const char* ToString(FitTermination termination) {
  switch (termination) {
    case FitTermination::kConvergence:
      return "CONVERGENCE";
    case FitTermination::kNoConvergence:
      return "NO_CONVERGENCE";
    case FitTermination::kFailure:
      return "FAILURE";
    case FitTermination::kUserStopped:
      return "USER_STOPPED";
  }
  return "FAILURE";
}

std::string FitSummary::BriefReport() const {
  std::ostringstream out;
  out << "sddt fit: " << solver << ", " << ToString(termination) << " (" << backend_status
      << "), H = " << std::setprecision(6) << hausdorff << " (" << std::setprecision(4)
      << hausdorff_normalised << " of the bbox diagonal), " << ToString(verdict) << ", "
      << iterations << " iterations, " << std::setprecision(3) << total_time_in_seconds
      << " s (CPU " << cpu_time_in_seconds << " s)";
  return out.str();
}

std::string FitSummary::FullReport() const {
  std::ostringstream out;
  out << "Solver summary (sddt fit)\n"
      << "  solver                    " << solver << "\n"
      << "  architecture              " << architecture << "\n"
      << "  parameters                " << num_parameters << "\n"
      << "  complexity (perimeter/diagonal) " << complexity << "\n"
      << "  samples n, m              " << sketch_samples << ", " << cycle_samples << "\n"
      << "  termination               " << ToString(termination) << "\n"
      << "  backend status            " << backend_status << "\n"
      << "  message                   " << message << "\n"
      << "  iterations                " << iterations << "\n"
      << "  function evaluations      " << function_evaluations << "\n"
      << "  jacobian evaluations      " << jacobian_evaluations << "\n"
      << "  total time (s)            " << total_time_in_seconds << "\n"
      << "  CPU time (s)              " << cpu_time_in_seconds << "\n"
      << "  Hausdorff (sketch units)  " << std::setprecision(8) << hausdorff << "\n"
      << "  Hausdorff / bbox diagonal " << hausdorff_normalised << "\n"
      << "  sketch -> cycle           " << sketch_to_cycle << "\n"
      << "  cycle -> sketch           " << cycle_to_sketch << "\n"
      << "  cycle length / sketch's   " << length_ratio << "\n"
      << "  max condition of J_F      " << max_condition << "\n"
      << "  verdict                   " << ToString(verdict) << "\n";
  for (const std::string& reason : verdict_reasons) out << "    " << reason << "\n";
  return out.str();
}

std::string FitSummary::ToJson() const {
  nlohmann::json j;
  j["solver"] = solver;
  j["architecture"] = architecture;
  j["num_parameters"] = num_parameters;
  j["complexity"] = complexity;
  j["sketch_samples"] = sketch_samples;
  j["cycle_samples"] = cycle_samples;
  j["termination"] = ToString(termination);
  j["backend_status"] = backend_status;
  j["message"] = message;
  j["iterations"] = iterations;
  j["function_evaluations"] = function_evaluations;
  j["jacobian_evaluations"] = jacobian_evaluations;
  j["total_time_in_seconds"] = total_time_in_seconds;
  j["cpu_time_in_seconds"] = cpu_time_in_seconds;
  j["hausdorff"] = hausdorff;
  j["hausdorff_normalised"] = hausdorff_normalised;
  j["sketch_to_cycle"] = sketch_to_cycle;
  j["cycle_to_sketch"] = cycle_to_sketch;
  j["length_ratio"] = length_ratio;
  j["max_condition"] = max_condition;
  j["verdict"] = ToString(verdict);
  j["verdict_reasons"] = verdict_reasons;
  nlohmann::json rows = nlohmann::json::array();
  for (const FitIteration& row : log) {
    rows.push_back({{"iteration", row.iteration},
                    {"time_in_seconds", row.time_in_seconds},
                    {"stage", row.stage},
                    {"objective", row.objective},
                    {"max_distance", row.max_distance}});
  }
  j["log"] = rows;
  return j.dump(2);
}

// The perimeter is that of a 1024-point arc-length resampling, so pixel-level staircase jitter in
// an outline does not count as detail.
FitSize ChooseFitSize(const Eigen::Matrix2Xd& polyline, const FitOptions& options) {
  if (polyline.cols() < 3 || !polyline.allFinite()) {
    throw InputError("fit: the sketch needs at least 3 finite points");
  }
  FitSize sizing;
  const Eigen::Matrix2Xd coarse = ResampleByArcLength(polyline, 1024);
  const double perimeter = Perimeter(coarse);
  const double diagonal = BoundingBoxDiagonal(polyline);
  sizing.complexity = diagonal > 0.0 ? perimeter / diagonal : 0.0;
  const double rho = sizing.complexity;
  const int automatic =
      std::clamp(64 * static_cast<int>(std::ceil(100.0 * rho / 64.0)), 256, 2048);
  sizing.sketch_samples = options.sketch_samples > 0 ? options.sketch_samples : automatic;
  sizing.cycle_samples = options.cycle_samples > 0 ? options.cycle_samples : sizing.sketch_samples;
  sizing.architecture = options.architecture;
  if (options.grow_with_complexity) {
    const int grown = std::min(16, static_cast<int>(std::lround(1.6 * rho)));
    sizing.architecture.blocks = std::max(options.architecture.blocks, grown);
  }
  return sizing;
}

Model Fit(const SurfaceSketch& sketch, const FitOptions& options, FitSummary* summary) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("fit options: " + why);
  // Validated once, by SurfaceSketch::Prepare: closed, duplicates dropped, simple.
  const Eigen::Matrix2Xd& cleaned = sketch.points();
  FitSummary local;
  FitSummary& s = summary ? *summary : local;
  s = FitSummary();
  s.solver = ToString(options.solver);
  const auto start = solvers::BackendContext::Clock::now();
  const double cpu_start = ThreadCpuSeconds();

  // Normalise: centroid at the origin, mean radius 1, so the base cycle is the unit circle and
  // every tolerance below is relative to the sketch's size.
  const Normalisation normalisation = NormaliseSketch(cleaned);
  const Eigen::Matrix2Xd polyline = ToNormalised(normalisation, cleaned);
  const int direction = SignedArea(polyline) >= 0.0 ? +1 : -1;

  const FitSize sizing = ChooseFitSize(polyline, options);
  // Growing the blocks can pass the parameter limit; and the epigraph backends' dense Jacobian of
  // their live rows (at most max_live_factor * active_constraints of the n + 2 m terms, P doubles
  // each) must fit in memory: both checked in 64 bits before allocating. The smooth surrogate and
  // Adam keep only vectors of P.
  if (!sizing.architecture.IsValid(&why)) throw InputError("fit: sized architecture: " + why);
  const bool epigraph = options.solver != Solver::kDefault &&
                        options.solver != Solver::kLbfgsSmooth && options.solver != Solver::kAdam;
  constexpr std::int64_t kMaxJacobianBytes = std::int64_t{4} << 30;
  const std::int64_t rows =
      std::min<std::int64_t>(sizing.sketch_samples + 2 * std::int64_t{sizing.cycle_samples},
                             solvers::EpigraphDriverOptions().max_live_factor *
                                 std::int64_t{std::max(1, options.active_constraints)});
  const std::int64_t jacobian_bytes =
      rows * sizing.architecture.NumParameters() * std::int64_t{sizeof(double)};
  if (epigraph && jacobian_bytes > kMaxJacobianBytes) {
    throw InputError("fit: " + std::string(ToString(options.solver)) + " with " +
                     std::to_string(sizing.architecture.NumParameters()) + " parameters and " +
                     std::to_string(rows) + " live constraint rows needs a constraint Jacobian of " +
                     std::to_string(jacobian_bytes >> 20) + " MiB; at most " +
                     std::to_string(kMaxJacobianBytes >> 20) +
                     " MiB are allowed: use a smaller network, fewer active constraints or the "
                     "default solver");
  }
  FitOptions sized = options;
  sized.architecture = sizing.architecture;
  sized.sketch_samples = sizing.sketch_samples;
  sized.cycle_samples = sizing.cycle_samples;

  // One attempt of the whole pipeline under these (sized) options, evaluated like `sddt eval`.
  auto attempt = [&](const FitOptions& o, const Eigen::VectorXd* finish_from = nullptr) {
    Attempt a;
    a.options = o;
    solvers::ProblemSetup setup;
    setup.sketch_samples = ResampleByArcLength(polyline, o.sketch_samples);
    setup.initial_phases = InitialPhases(setup.sketch_samples, direction);
    // A sketch far denser than the samples resolve (a 2-million-point trace) would make every
    // distance query and the AABB tree's build pay for vertices that change nothing.
    setup.sketch_polyline =
        polyline.cols() > kDenseSketchVertices
            ? SimplifyClosedPolyline(polyline, 1e-6 * BoundingBoxDiagonal(polyline))
            : polyline;
    setup.cycle_samples = o.cycle_samples;
    setup.phase_variables = o.phase_variables;
    const double reach = setup.sketch_samples.colwise().norm().maxCoeff();
    setup.regularization_samples = Sunflower(o.regularization_samples, 1.1 * reach);
    setup.regularization = o.regularization;
    solvers::HausdorffProblem problem(setup, o.architecture);
    const CouplingInn initial(o.architecture, o.seed);
    const Eigen::VectorXd x0 = problem.InitialVariables(initial.parameters());
    solvers::BackendContext context(o, problem, start, o.max_time_in_seconds, &s.log);
    if (finish_from == nullptr) {
      try {
        a.result = RunBackend(o.solver, context, x0);
      } catch (const InputError&) {
        throw;
      } catch (const Error& e) {  // e.g. a stage's cycle beyond double precision: no result
        a.unusable = e.what();
        a.stopped_by_user = context.StoppedByUser();
        a.time_up = context.TimeUp();
        return a;
      }
    } else {
      // Only the backend's finish, from a result of the same problem.
      const solvers::StageBackend backend = solvers::MakeStageBackend(o.solver);
      context.SetStagePrefix("finish");
      a.result = backend.finish ? backend.finish(context, *finish_from) : solvers::BackendResult();
      if (a.result.termination == FitTermination::kFailure ||
          a.result.x.size() != finish_from->size()) {
        a.result.x = *finish_from;
      }
      context.SetStagePrefix("");
    }
    a.stopped_by_user = context.StoppedByUser();
    a.time_up = context.TimeUp();
    a.model.architecture = o.architecture;
    a.model.parameters = a.result.x.head(problem.num_parameters());
    a.model.base.mu = options.mu;
    a.model.base.alpha = options.alpha;
    a.model.base.radius = 1.0;
    a.model.base.centre.setZero();
    a.model.base.direction = direction;
    a.model.normalisation = normalisation;
    a.model.X_WS = sketch.X_WS();
    if (!a.model.parameters.allFinite()) {
      a.unusable = "the solver returned non-finite parameters";
      return a;
    }
    try {
      // The same evaluation as `sddt eval`, in the sketch's units.
      a.evaluation = EvaluateCycle(a.model, cleaned);
      a.verdict = JudgeCycle(a.evaluation, options.verdict);
      a.evaluated = true;
    } catch (const InputError&) {
      throw;
    } catch (const Error& e) {  // a cycle beyond double precision: no model file could hold it
      a.unusable = e.what();
    }
    return a;
  };
  // A first attempt that cannot be used (e.g. its network is not invertible in double precision
  // on the cycle) is a failed result, not the end of the fit: the fallbacks below still run.
  Attempt best = attempt(sized);
  // After a poor verdict: the fallback schedules, each while the best result is still poor and
  // the budget lasts; a candidate is kept only when it is better and ran to its end (a candidate
  // cut by the time limit is not kept, so the result does not depend on the machine's load more
  // than the first attempt's does). A good first fit costs nothing more. An explicit evaluation
  // budget covers one attempt: no fallback. Only the default pipeline has one (the other solvers
  // are the comparisons, run as they are).
  std::string tried;  // what the fallbacks gave, for the message
  auto note_tried = [&tried](const std::string& what) {
    tried += (tried.empty() ? "" : "; ") + what;
  };
  if (options.fallback && options.solver == Solver::kDefault && options.max_iterations == 0) {
    double previous_seconds = 0.0;  // wall time of the schedule before
    const bool first_usable = best.evaluated;
    for (const Fallback& fallback : FallbackSchedules(sized)) {
      if (best.evaluated && best.verdict.verdict == FitVerdict::kGood) break;
      if (best.stopped_by_user || best.time_up) break;
      if (fallback.finish_only && !best.evaluated) {  // nothing usable to finish from
        note_tried(fallback.name + " skipped (no usable result to finish)");
        continue;
      }
      const auto schedule_start = solvers::BackendContext::Clock::now();
      const double left =
          options.max_time_in_seconds -
          std::chrono::duration<double>(schedule_start - start).count();
      const double needed = fallback.cost_vs_previous * previous_seconds;
      if (fallback.cost_vs_previous > 0.0 && left < needed) {
        std::ostringstream note;
        note << fallback.name << " skipped (about " << std::lround(needed) << " s needed, "
             << std::lround(std::max(0.0, left)) << " s of the time budget left)";
        note_tried(note.str());
        previous_seconds = needed;  // what it would have taken: the next estimate builds on it
        continue;
      }
      const std::size_t first_row = s.log.size();
      Attempt candidate;
      try {
        candidate = fallback.finish_only ? attempt(fallback.options, &best.result.x)
                                         : attempt(fallback.options);
      } catch (const Error& e) {  // any other failure of a fallback: not a result
        candidate.evaluated = false;
        candidate.unusable = e.what();
      }
      if (fallback.finish_only && candidate.evaluated) {
        // The stages' counts and status carry over to the finished result.
        solvers::BackendResult merged = best.result;
        merged.x = candidate.result.x;
        merged.iterations += candidate.result.iterations;
        merged.function_evaluations += candidate.result.function_evaluations;
        merged.jacobian_evaluations += candidate.result.jacobian_evaluations;
        merged.backend_status += "; " + fallback.name + ": " + candidate.result.backend_status;
        candidate.result = merged;
      }
      for (std::size_t r = first_row; r < s.log.size(); ++r) {
        s.log[r].stage = "fallback " + fallback.name + ": " + s.log[r].stage;
      }
      std::ostringstream note;
      note << fallback.name << " ";
      if (candidate.evaluated) {
        note << "H " << std::setprecision(3) << candidate.evaluation.hausdorff_normalised;
        if (candidate.verdict.verdict == FitVerdict::kGood) note << " good";
      } else {  // "failed (the image of the circle is unusable at phase 1.04)"
        note << "failed (" << candidate.unusable.substr(0, candidate.unusable.find(':')) << ")";
      }
      if (candidate.time_up || candidate.stopped_by_user) {
        note << " (cut by the time limit, not kept)";
        best.time_up |= candidate.time_up;
        best.stopped_by_user |= candidate.stopped_by_user;
      } else if (Better(candidate, best)) {
        note << " (kept)";
        best = std::move(candidate);
      }
      note_tried(note.str());
      previous_seconds =
          std::chrono::duration<double>(solvers::BackendContext::Clock::now() - schedule_start)
              .count();
    }
    if (!tried.empty()) {
      best.result.message +=
          std::string(first_usable ? "; poor verdict" : "; first attempt unusable") +
          ", fallbacks: " + tried;
    }
  }

  const solvers::BackendResult& result = best.result;
  s.architecture = best.options.architecture.Describe();
  s.num_parameters = static_cast<int>(best.options.architecture.NumParameters());
  s.complexity = sizing.complexity;
  s.sketch_samples = best.options.sketch_samples;
  s.cycle_samples = best.options.cycle_samples;
  s.termination = result.termination;
  if (best.stopped_by_user && result.termination != FitTermination::kFailure) {
    s.termination = FitTermination::kUserStopped;
  }
  s.backend_status = result.backend_status;
  s.message = result.message;
  s.iterations = result.iterations;
  s.function_evaluations = result.function_evaluations;
  s.jacobian_evaluations = result.jacobian_evaluations;
  if (!best.evaluated) {
    s.termination = FitTermination::kFailure;
    s.message = "no usable result: " + best.unusable;
    if (!tried.empty()) s.message += "; fallbacks: " + tried;
    s.verdict_reasons = {best.unusable};
  } else {
    const CycleEvaluation& h = best.evaluation;
    s.hausdorff = h.hausdorff;
    s.sketch_to_cycle = h.sketch_to_cycle;
    s.cycle_to_sketch = h.cycle_to_sketch;
    s.hausdorff_normalised = h.bbox_diagonal > 0 ? h.hausdorff_normalised : -1.0;
    s.length_ratio = h.length_ratio;
    s.max_condition = h.max_condition;
    s.verdict = best.verdict.verdict;
    s.verdict_reasons = best.verdict.reasons;
    if (!std::isfinite(s.hausdorff)) {
      s.termination = FitTermination::kFailure;
      s.message = "non-finite Hausdorff distance";
    }
  }
  s.total_time_in_seconds =
      std::chrono::duration<double>(solvers::BackendContext::Clock::now() - start).count();
  s.cpu_time_in_seconds = ThreadCpuSeconds() - cpu_start;
  return best.model;
}

}  // namespace sddt
