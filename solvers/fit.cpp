// Fit(): prepares the problem in normalised coordinates, runs the chosen backend (or the default
// pipeline), and maps the result back into a model in the sketch's units.
#include "sddt/fit.hpp"

#include <algorithm>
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
  s.architecture = sizing.architecture.Describe();
  s.num_parameters = static_cast<int>(sizing.architecture.NumParameters());  // <= kMaxParameters
  s.complexity = sizing.complexity;
  s.sketch_samples = sizing.sketch_samples;
  s.cycle_samples = sizing.cycle_samples;
  FitOptions sized = options;
  sized.architecture = sizing.architecture;
  sized.sketch_samples = sizing.sketch_samples;
  sized.cycle_samples = sizing.cycle_samples;

  solvers::ProblemSetup setup;
  setup.sketch_samples = ResampleByArcLength(polyline, sized.sketch_samples);
  setup.initial_phases = InitialPhases(setup.sketch_samples, direction);
  // A sketch far denser than the samples resolve (a 2-million-point trace) would make every
  // distance query and the AABB tree's build pay for vertices that change nothing.
  setup.sketch_polyline =
      polyline.cols() > kDenseSketchVertices
          ? SimplifyClosedPolyline(polyline, 1e-6 * BoundingBoxDiagonal(polyline))
          : polyline;
  setup.cycle_samples = sized.cycle_samples;
  setup.phase_variables = options.phase_variables;
  const double reach = setup.sketch_samples.colwise().norm().maxCoeff();
  setup.regularization_samples = Sunflower(options.regularization_samples, 1.1 * reach);
  setup.regularization = options.regularization;
  solvers::HausdorffProblem problem(setup, sized.architecture);
  const CouplingInn initial(sized.architecture, sized.seed);
  const Eigen::VectorXd x0 = problem.InitialVariables(initial.parameters());
  solvers::BackendContext context(sized, problem, start, sized.max_time_in_seconds, &s.log);
  solvers::BackendResult result = RunBackend(sized.solver, context, x0);

  Model model;
  model.architecture = sized.architecture;
  model.parameters = result.x.head(problem.num_parameters());
  model.base.mu = options.mu;
  model.base.alpha = options.alpha;
  model.base.radius = 1.0;
  model.base.centre.setZero();
  model.base.direction = direction;
  model.normalisation = normalisation;
  model.X_WS = sketch.X_WS();

  s.termination = result.termination;
  if (context.StoppedByUser() && result.termination != FitTermination::kFailure) {
    s.termination = FitTermination::kUserStopped;
  }
  s.backend_status = result.backend_status;
  s.message = result.message;
  s.iterations = result.iterations;
  s.function_evaluations = result.function_evaluations;
  s.jacobian_evaluations = result.jacobian_evaluations;
  if (!model.parameters.allFinite()) {
    s.termination = FitTermination::kFailure;
    s.message = "the solver returned non-finite parameters";
    s.verdict_reasons = {s.message};
  } else {
    // The same evaluation as `sddt eval`, in the sketch's units.
    const CycleEvaluation h = EvaluateCycle(model, cleaned);
    s.hausdorff = h.hausdorff;
    s.sketch_to_cycle = h.sketch_to_cycle;
    s.cycle_to_sketch = h.cycle_to_sketch;
    s.hausdorff_normalised = h.bbox_diagonal > 0 ? h.hausdorff_normalised : -1.0;
    s.length_ratio = h.length_ratio;
    s.max_condition = h.max_condition;
    const Verdict verdict = JudgeCycle(h, options.verdict);
    s.verdict = verdict.verdict;
    s.verdict_reasons = verdict.reasons;
    if (!std::isfinite(s.hausdorff)) {
      s.termination = FitTermination::kFailure;
      s.message = "non-finite Hausdorff distance";
    }
  }
  s.total_time_in_seconds =
      std::chrono::duration<double>(solvers::BackendContext::Clock::now() - start).count();
  s.cpu_time_in_seconds = ThreadCpuSeconds() - cpu_start;
  return model;
}

}  // namespace sddt
