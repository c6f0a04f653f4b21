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
  int sketch_samples = 256;      // n: sketch points resampled by arc length
  int cycle_samples = 256;       // m: base-cycle samples for the cycle -> sketch direction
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
