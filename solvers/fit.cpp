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
#include "hausdorff_problem.hpp"
#include "sddt/admissibility.hpp"
#include "sddt/constants.hpp"
#include "sddt/error.hpp"
#include "sddt/polyline_distance.hpp"
#include "sddt/sketch.hpp"

namespace sddt {
namespace {


const std::vector<std::string>& SolverNames() {
  static const std::vector<std::string> names = {"default",      "ipopt",       "nlopt-mma",
                                                 "nlopt-ccsaq",  "nlopt-slsqp", "nlopt-auglag",
                                                 "lbfgs-smooth", "adam"};
  return names;
}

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

// A smooth start, then an epigraph finish on the exact max from where it ended.
solvers::BackendResult SmoothThenEpigraph(solvers::BackendContext& context,
                                          const Eigen::VectorXd& x0, const std::string& finisher) {
  solvers::BackendResult smooth = solvers::RunSmoothLbfgs(context, x0);
  if (smooth.termination == FitTermination::kFailure || context.TimeUp()) return smooth;
  solvers::BackendResult finish = finisher == "ipopt" ? solvers::RunIpopt(context, smooth.x)
                                                      : solvers::RunNlopt(context, smooth.x, "mma");
  finish.iterations += smooth.iterations;
  finish.function_evaluations += smooth.function_evaluations;
  finish.jacobian_evaluations += smooth.jacobian_evaluations;
  finish.backend_status = smooth.backend_status + "; " + finish.backend_status;
  if (finish.termination == FitTermination::kFailure) {
    // A failed finish must not discard a usable smooth fit.
    smooth.backend_status = finish.backend_status;
    smooth.message = "epigraph finish failed (" + finish.message + "); smooth result kept";
    return smooth;
  }
  return finish;
}

solvers::BackendResult RunBackend(const std::string& solver, solvers::BackendContext& context,
                                  const Eigen::VectorXd& x0) {
  if (solver == "ipopt") return solvers::RunIpopt(context, x0);
  if (solver == "nlopt-mma") return solvers::RunNlopt(context, x0, "mma");
  if (solver == "nlopt-ccsaq") return solvers::RunNlopt(context, x0, "ccsaq");
  if (solver == "nlopt-slsqp") return solvers::RunNlopt(context, x0, "slsqp");
  if (solver == "nlopt-auglag") return solvers::RunNlopt(context, x0, "auglag");
  if (solver == "adam") return solvers::RunAdam(context, x0);
  if (solver == "smooth+ipopt") return SmoothThenEpigraph(context, x0, "ipopt");
  if (solver == "smooth+mma") return SmoothThenEpigraph(context, x0, "mma");
  // "lbfgs-smooth", and the default pipeline (evidence in solvers/README.md): the smooth surrogate
  // with temperature continuation; the epigraph finishes above measured no better per second.
  return solvers::RunSmoothLbfgs(context, x0);
}

}  // namespace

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
  const auto& names = SolverNames();
  if (std::find(names.begin(), names.end(), solver) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    return fail("unknown solver '" + solver + "': expected one of " + list);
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
  if (!(regularization >= 0.0) || !std::isfinite(regularization))
    return fail("regularization must be >= 0");
  if (regularization_samples < 0) return fail("regularization_samples must be >= 0");
  if (max_iterations < 0) return fail("max_iterations must be >= 0");
  if (!(max_time_in_seconds > 0.0)) return fail("max_time_in_seconds must be > 0");
  if (!(tolerance > 0.0) || tolerance >= 1.0) return fail("tolerance must be in (0, 1)");
  if (!(mu > 0.0) || !(alpha > 0.0)) return fail("mu and alpha must be > 0");
  if (active_constraints < 1) return fail("active_constraints must be >= 1");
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
  }
  return "FAILURE";
}

std::string FitSummary::BriefReport() const {
  std::ostringstream out;
  out << "sddt fit: " << solver << ", " << ToString(termination) << " (" << backend_status
      << "), H = " << std::setprecision(6) << hausdorff << " (" << std::setprecision(4)
      << hausdorff_normalised << " of the bbox diagonal), " << iterations << " iterations, "
      << std::setprecision(3) << total_time_in_seconds << " s (CPU " << cpu_time_in_seconds
      << " s)";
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
      << "  cycle -> sketch           " << cycle_to_sketch << "\n";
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

Model Fit(const Eigen::Matrix2Xd& sketch, const FitOptions& options, FitSummary* summary) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("fit options: " + why);
  if (sketch.cols() < 3 || !sketch.allFinite()) {
    throw InputError("fit: the sketch needs at least 3 finite points");
  }
  // Refused before any solver runs; a small gap is closed and duplicates dropped as validate does.
  const AdmissibilityReport admissibility = CheckAdmissibility(sketch);
  if (!admissibility.admissible) {
    throw InadmissibleSketch("fit: the sketch is not admissible:\n" + admissibility.ToText());
  }
  FitSummary local;
  FitSummary& s = summary ? *summary : local;
  s = FitSummary();
  s.solver = options.solver;
  const auto start = solvers::BackendContext::Clock::now();
  const double cpu_start = ThreadCpuSeconds();

  // Normalise: centroid at the origin, mean radius 1, so the base cycle is the unit circle and
  // every tolerance below is relative to the sketch's size.
  const Normalisation normalisation = NormaliseSketch(admissibility.cleaned);
  const Eigen::Matrix2Xd polyline = ToNormalised(normalisation, admissibility.cleaned);
  const int direction = SignedArea(polyline) >= 0.0 ? +1 : -1;

  const FitSize sizing = ChooseFitSize(polyline, options);
  s.architecture = sizing.architecture.Describe();
  s.num_parameters = sizing.architecture.NumParameters();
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
  setup.sketch_polyline = polyline;
  setup.cycle_samples = sized.cycle_samples;
  setup.phase_variables = options.phase_variables;
  const double reach = setup.sketch_samples.colwise().norm().maxCoeff();
  setup.regularization_samples = Sunflower(options.regularization_samples, 1.1 * reach);
  setup.regularization = options.regularization;
  solvers::HausdorffProblem problem(setup, sized.architecture);
  const CouplingInn initial(sized.architecture, sized.seed);
  const Eigen::VectorXd x0 = problem.InitialVariables(initial.parameters());
  // Without phase variables the phases are data: the nearest points of the initial cycle.
  if (!sized.phase_variables) problem.ReassignPhases(x0);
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

  s.termination = result.termination;
  s.backend_status = result.backend_status;
  s.message = result.message;
  s.iterations = result.iterations;
  s.function_evaluations = result.function_evaluations;
  s.jacobian_evaluations = result.jacobian_evaluations;
  if (!model.parameters.allFinite()) {
    s.termination = FitTermination::kFailure;
    s.message = "the solver returned non-finite parameters";
  } else {
    const HausdorffResult h = problem.ExactHausdorff(result.x);
    const double diagonal = BoundingBoxDiagonal(admissibility.cleaned);
    s.hausdorff = h.value * normalisation.scale;
    s.sketch_to_cycle = h.a_to_b * normalisation.scale;
    s.cycle_to_sketch = h.b_to_a * normalisation.scale;
    s.hausdorff_normalised = diagonal > 0 ? s.hausdorff / diagonal : -1.0;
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

CycleEvaluation EvaluateCycle(const Model& model, const Eigen::Matrix2Xd& sketch,
                              double tolerance) {
  if (sketch.cols() < 2 || !sketch.allFinite()) {
    throw InputError("eval: the sketch needs at least 2 finite points");
  }
  CycleEvaluation e;
  e.bbox_diagonal = BoundingBoxDiagonal(sketch);
  if (tolerance <= 0.0) tolerance = 1e-6 * e.bbox_diagonal;
  CouplingInn inn(model.architecture);
  inn.set_parameters(model.parameters);
  // A polyline within a quarter of the tolerance of the learned cycle (adaptively bisected where
  // the cycle bends), and the polyline-to-polyline distance exact to another quarter.
  const double scale = model.normalisation.scale > 0 ? model.normalisation.scale : 1.0;
  Eigen::Matrix2Xd cycle = SampleImageOfCircle(inn, model.base.centre, model.base.radius,
                                               0.25 * tolerance / scale);
  cycle = FromNormalised(model.normalisation, cycle);
  const HausdorffResult previous = HausdorffPolylines(sketch, cycle, 0.25 * tolerance);
  e.cycle_samples = static_cast<int>(cycle.cols());
  e.hausdorff = previous.value;
  e.sketch_to_cycle = previous.a_to_b;
  e.cycle_to_sketch = previous.b_to_a;
  e.hausdorff_normalised = e.bbox_diagonal > 0 ? e.hausdorff / e.bbox_diagonal : 0.0;
  // witness_a lies on the sketch and witness_b on the cycle.
  e.witness_sketch = previous.witness_a;
  e.witness_cycle = previous.witness_b;
  return e;
}

}  // namespace sddt
