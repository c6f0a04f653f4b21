#pragma once
// The fit's schedule, the same for every solver (measurements in solvers/README.md):
//  1. Correspondence stages. F is fitted by least squares to carry each sketch sample's base-cycle
//     phase (its arc-length position, held fixed) onto the sample, on the sketch blurred by
//     FitOptions::correspondence_blur in turn. The arc-length correspondence keeps the order along
//     the curve, so the cycle is drawn into narrow channels and along thin lobes instead of
//     folding over them from both sides (the tangled, zig-zag fits a Hausdorff objective alone
//     settles in: it pays nothing for order).
//  2. Hausdorff stages. The solver's own program (the smooth surrogate at a falling temperature,
//     the epigraph program, Adam) on the sketch blurred by FitOptions::coarse_to_fine, then on the
//     sketch itself. Between stages the phases are re-assigned (without phase variables) and the
//     worst points of the whole cycle that no cycle sample sees join the samples (exchange steps,
//     FitOptions::exchange_cycle_samples); with FitOptions::respace_cycle_samples the samples are
//     first re-placed at equal arc length along the learned cycle.
// A backend only solves one stage's problem as the driver set it up (backend.hpp). Every log row
// names its stage ("stage 7/10 blur 1%: smooth tau=0.1*max").
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "backend.hpp"
#include "sddt/fit.hpp"

namespace sddt::solvers {

struct FitStage {
  enum class Kind { kCorrespondence, kHausdorff };
  Kind kind = Kind::kHausdorff;
  double blur = 0.0;        // of the targets, a fraction of the perimeter (0: the sketch itself)
  double tau_ratio = 0.01;  // smooth surrogate's temperature, a fraction of the largest term
  int evaluations = 0;      // the stage's budget (0: the backend's own, e.g. until converged)
  // "correspondence blur 8%", "blur 2%", "sketch".
  std::string Describe() const;
};

// What the driver needs of a solver.
struct StageBackend {
  std::string name;
  // Whether the stages' temperatures matter (the smooth surrogate): then the Hausdorff stages are
  // at least five, from tau = 1 to 0.01 times the largest term, else one per blur and one on the
  // sketch.
  bool uses_temperature = false;
  // Budget of all Hausdorff stages together when FitOptions::max_iterations is 0 (0: none, each
  // stage runs until its solver stops).
  int default_evaluations = 0;
  std::function<BackendResult(BackendContext&, const FitStage&, const Eigen::VectorXd&)> run;
  // Throws sddt::InputError when the backend refuses this problem (e.g. SLSQP above its size):
  // called before any stage runs. May be empty.
  std::function<void(const HausdorffProblem&)> check;
  // Run once after the last stage, on the sketch, from the stages' result (log rows "finish: ...",
  // the last "finish: done"): e.g. the minimax finish (minimax_finish.hpp). Empty: none. A finish
  // that fails leaves the stages' result.
  std::function<BackendResult(BackendContext&, const Eigen::VectorXd&)> finish;
};

// The minimax finish with the dual solved exactly by the active-set method ("active-set"), by
// Ipopt ("ipopt") or by an NLopt algorithm ("mma", "ccsaq", "slsqp"), as a StageBackend::finish.
// Throws sddt::InputError when this build does not have the solver.
std::function<BackendResult(BackendContext&, const Eigen::VectorXd&)> MakeMinimaxFinish(
    const std::string& dual_solver);

// The backend of a solver (smooth+ipopt, smooth+mma and default: the smooth stages with a
// finish). Throws sddt::InputError when this build does not have it.
StageBackend MakeStageBackend(Solver solver);

// The stages RunStaged runs for these options and this backend, with their budgets.
std::vector<FitStage> MakeSchedule(const FitOptions& options, const StageBackend& backend);

// Runs the schedule from x0 and returns the last stage's result (the problem's targets are the
// sketch again afterwards). A failed stage is skipped (the next starts where it started); the
// result is a failure when every Hausdorff stage failed (the solver did not solve).
BackendResult RunStaged(BackendContext& context, const Eigen::VectorXd& x0,
                        const StageBackend& backend);

// Where BlurredSketch puts its n samples on the blurred curve.
enum class BlurSpacing {
  // At the arc-length positions of an n-point resampling of the sketch (each sample is the blur
  // of the sketch sample with its index).
  kSketchArcLength,
  // Equally spaced along the blurred curve's own arc length, the first at the blur of the
  // sketch's first point. The blur shrinks a channel or a thin lobe to a short stub that keeps
  // all of the feature's samples: at the sketch's positions, samples held at equal phases would
  // ask F to squeeze a large share of the base cycle into a few percent of the curve (J_F close
  // to singular, beyond double precision on a leaf with deep sinuses). The correspondence stages
  // use it with FitOptions::correspondence_own_spacing (the default fit's fallback schedules).
  kOwnArcLength,
};

// The closed polyline blurred along its arc length by a circular Gaussian of standard deviation
// sigma (a fraction of the perimeter): n samples spaced as asked, and the blurred polyline (about
// 40 points per sigma, 1 024 to 4 n). Its cost does not grow with n beyond the resampling.
void BlurredSketch(const Eigen::Matrix2Xd& polyline, int n, double sigma, Eigen::Matrix2Xd* samples,
                   Eigen::Matrix2Xd* dense, BlurSpacing spacing = BlurSpacing::kSketchArcLength);

}  // namespace sddt::solvers
