#pragma once
// Fitting the INN so that the learned limit cycle F(C) matches a sketch in the Hausdorff sense.
// One options struct, one summary struct and one free function, whatever the backend:
//   FitOptions options;  options.solver = "ipopt";
//   FitSummary summary;  Model model = Fit(sketch, options, &summary);
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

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

struct FitOptions {
  // "default" (the measured best pipeline, see solvers/README.md), "ipopt", "nlopt-mma",
  // "nlopt-ccsaq", "nlopt-slsqp", "nlopt-auglag", "lbfgs-smooth", "adam", and the pipelines
  // "smooth+ipopt", "smooth+mma" (the smooth surrogate, then an epigraph finish).
  std::string solver = "default";
  InnArchitecture architecture = DefaultArchitecture();
  // Size from the sketch's complexity rho = perimeter / bounding-box diagonal (about 2.4 for a
  // pentagon, 3 to 4 for most animals, 7.7 for the paper's eagle), measured in solvers/README.md:
  //   n = m = 100 rho rounded up to a multiple of 64, in [256, 2048], when left at 0, so the
  //   samples stay about 1% of the diagonal apart along the sketch;
  //   with grow_with_complexity, blocks = max(architecture.blocks, min(16, round(1.6 rho))).
  int sketch_samples = 0;  // n: sketch points resampled by arc length; 0: from rho
  int cycle_samples = 0;   // m: base-cycle samples for the cycle -> sketch direction; 0: n
  bool grow_with_complexity = true;
  // Coarse to fine: the first stages of the smooth surrogate fit the sketch blurred along its arc
  // length by a Gaussian of these standard deviations (fractions of the perimeter, one per stage),
  // so that the cycle finds the overall shape before it is drawn into narrow features; the later
  // stages fit the sketch itself. Empty: the sketch itself throughout.
  std::vector<double> coarse_to_fine = {0.02, 0.01, 0.005, 0.002};
  // Exchange steps: between the smooth surrogate's stages, the worst points of the whole learned
  // cycle that no cycle sample sees join the cycle samples (up to m / 8 per stage, m in total).
  bool exchange_cycle_samples = true;
  bool phase_variables = true;   // one base-cycle phase per sketch point
  double regularization = 1e-5;  // alpha of the identity regulariser (forward variant)
  int regularization_samples = 64;
  std::uint64_t seed = 0;
  int max_iterations = 0;  // 0: the backend's own default
  double max_time_in_seconds = 120.0;
  double tolerance = 1e-6;       // relative, on the epigraph level / objective
  double mu = 1.0, alpha = 1.0;  // base system rates (model's base parameters)
  // Epigraph backends: constraints kept live per outer round (the largest distances).
  int active_constraints = 160;
  // Called after every iteration with the newest log row; may be empty.
  std::function<void(const FitIteration&)> progress;

  static InnArchitecture DefaultArchitecture();
  bool IsValid(std::string* why) const;
};

enum class FitTermination {
  kConvergence,    // the backend met its tolerance (Ipopt Solve_Succeeded / Acceptable, ...)
  kNoConvergence,  // iteration or time limit: the result is usable but not converged
  kFailure,        // numerical trouble or an invalid problem; no usable model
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

// Fits a model to a sketch (the closed polyline in the user's units). The sketch is checked with
// CheckAdmissibility first (default options; a small gap is closed, duplicates dropped): an
// inadmissible one throws sddt::InadmissibleSketch before any solver runs. The returned model maps
// the learned cycle back into the sketch's units. Throws sddt::InputError for invalid options.
Model Fit(const Eigen::Matrix2Xd& sketch, const FitOptions& options, FitSummary* summary);

// Exact Hausdorff distance between a model's learned cycle and a sketch polyline, both in sketch
// units: the cycle is sampled densely enough that the result is exact to `tolerance` (default:
// 1e-6 of the sketch's bounding-box diagonal).
struct CycleEvaluation {
  double hausdorff = 0.0, hausdorff_normalised = 0.0;
  double sketch_to_cycle = 0.0, cycle_to_sketch = 0.0;
  Eigen::Vector2d witness_sketch = Eigen::Vector2d::Zero(), witness_cycle = Eigen::Vector2d::Zero();
  double bbox_diagonal = 0.0;
  int cycle_samples = 0;
};
CycleEvaluation EvaluateCycle(const Model& model, const Eigen::Matrix2Xd& sketch,
                              double tolerance = 0.0);

}  // namespace sddt
