#pragma once
// How close a learned system is to its sketch: the exact Hausdorff distance of the learned cycle
// (EvaluateCycle, what `sddt eval` and the fit's summary report), and the paper's evaluation by
// rolling it out: trajectories from three initial
// positions off the surface, the samples in contact with it (|y| below a threshold) kept, and the
// Hausdorff distance between those points and the sketch polyline. One evaluator for every
// method (SDDT policies, the base system, Neural ODEs): it only needs a 3D vector field in the
// surface frame, in sketch units.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sddt/model.hpp"
#include "sddt/rollout.hpp"

namespace sddt {

// Exact Hausdorff distance between a model's learned cycle and a sketch polyline, both in sketch
// units: the cycle is sampled densely enough that the result is exact to `tolerance` (default:
// 1e-6 of the sketch's bounding-box diagonal). Also the two measures of a tangled cycle that a
// small H can hide: its length against the sketch's, and how anisotropic F is along it.
struct CycleEvaluation {
  double hausdorff = 0.0, hausdorff_normalised = 0.0;
  double sketch_to_cycle = 0.0, cycle_to_sketch = 0.0;
  Eigen::Vector2d witness_sketch = Eigen::Vector2d::Zero(), witness_cycle = Eigen::Vector2d::Zero();
  double bbox_diagonal = 0.0;
  int cycle_samples = 0;
  // Length of the densely sampled cycle, and of the sketch resampled by arc length at
  // kLengthSamples points (so pixel staircase jitter does not count), both in sketch units.
  static constexpr int kLengthSamples = 1024;
  double cycle_length = 0.0, sketch_length = 0.0;
  double length_ratio = 0.0;  // cycle_length / sketch_length: 1 when the cycle neither folds nor cuts
  // Largest condition number (largest / smallest singular value) of J_F on the base cycle,
  // sampled at kConditionSamples equal phases: a fold squeezes F and makes it huge.
  static constexpr int kConditionSamples = 4096;
  double max_condition = 0.0;
};
CycleEvaluation EvaluateCycle(const Model& model, const Eigen::Matrix2Xd& sketch,
                              double tolerance = 0.0);

// When a fit is good enough to drive a robot along (the fit's summary, `sddt eval`, the bench).
struct VerdictOptions {
  double max_hausdorff_normalised = 0.01;  // H / bounding-box diagonal of the sketch
  double max_length_error = 0.10;          // |length_ratio - 1|
  // Sharp but faithful fits stay orders of magnitude below it, folded cycles exceed it by orders
  // of magnitude (measurements in solvers/README.md).
  double max_condition = 1e4;
  bool IsValid(std::string* why) const;
};

enum class FitVerdict { kGood, kPoor };
const char* ToString(FitVerdict verdict);  // "good", "poor"

struct Verdict {
  FitVerdict verdict = FitVerdict::kPoor;
  std::vector<std::string> reasons;  // one sentence per failed criterion; empty when good
};
Verdict JudgeCycle(const CycleEvaluation& evaluation, const VerdictOptions& options = {});
// What `sddt eval --json` prints (and the Python module's Model.evaluate returns): the
// evaluation's fields, "sketch_admissible", "verdict" and "verdict_reasons"; compact.
std::string EvaluationJson(const CycleEvaluation& evaluation, const Verdict& verdict,
                           bool sketch_admissible);


struct ContactEvaluationOptions {
  // Duration of each rollout, in periods of the system. With the starts below and alpha = 1 the
  // trajectories touch down after about 1.5 periods, so 6 periods leave about 4.5 in contact.
  double periods = 6.0;
  int samples_per_period = 4000;  // sample spacing of the contact points (and of the H error)
  // In contact: |y| < contact_threshold * s, s = NormaliseSketch(sketch).scale (the sketch's
  // mean radius): the paper's 1e-4 in normalised units.
  double contact_threshold = 1e-4;
  double abs_tol = 1e-8, rel_tol = 1e-8;  // Dormand-Prince, abs_tol relative to s
  // How a model's rollouts are computed: by default its exact flow F(phi_t(F^-1(x0))) (closed
  // form, no tolerance); kDopri5 and kRk4 integrate its vector field. The VectorField overload has
  // no model, so there kExact means Dormand-Prince (as it always did); kRk4 is taken as asked.
  RolloutOptions::Method method = RolloutOptions::Method::kExact;
  bool IsValid(std::string* why) const;
};

// The three documented starts in the surface frame (sketch units), with c the sketch's centroid,
// (w, h) its bounding box's width and height and D its diagonal:
//   1. above the inside:  (c_x + 0.1 w, 0.5 D, c_z + 0.1 h)   (off-centre: the centre of the base
//      circle is an unstable equilibrium of the plane's dynamics)
//   2. off to one side:   (x_max + 0.25 w, 0.25 D, c_z)
//   3. off to the other:  (x_min - 0.25 w, 0.75 D, z_min - 0.25 h)
Eigen::Matrix3Xd ContactEvaluationStarts(const Eigen::Matrix2Xd& sketch);

struct ContactEvaluation {
  bool ok = false;                     // at least one contact point and every rollout stayed finite
  std::string message;                 // why not, when !ok
  double hausdorff = -1.0;             // contact points (all starts) vs sketch, sketch units
  double hausdorff_normalised = -1.0;  // / bounding-box diagonal
  Eigen::Vector3d per_start_normalised = Eigen::Vector3d::Constant(-1.0);  // -1: no contact
  int contact_points = 0;
  double bbox_diagonal = 0.0;
  Eigen::Matrix2Xd points;  // the contact points (x, z), sketch units
};

// Rolls `field` out from ContactEvaluationStarts(sketch) for options.periods * period, with
// Dormand-Prince (or RK4 when options.method asks for it). A diverging rollout is reported
// (ok = false), never thrown.
ContactEvaluation EvaluateContact(
    const VectorField& field, double period, const Eigen::Matrix2Xd& sketch,
    const ContactEvaluationOptions& options = ContactEvaluationOptions());
// The same for a model (its Policy, its base period), by default with its exact flow.
ContactEvaluation EvaluateContact(
    const Model& model, const Eigen::Matrix2Xd& sketch,
    const ContactEvaluationOptions& options = ContactEvaluationOptions());

// The limit set of a free-form planar system without a known cycle: the Hausdorff distance
// between its trajectory from `start` (plane point, sketch units, y = 0) over the time window
// [first_period * period, last_period * period] and the sketch. Used as the Neural ODE's "cycle H"
// (laps 2 and 3 after the trained first lap). Returns -1 if the trajectory diverges.
double TrajectoryHausdorff(const VectorField& field, double period, const Eigen::Vector2d& start,
                           const Eigen::Matrix2Xd& sketch, double first_period, double last_period,
                           int samples_per_period = 4000);

}  // namespace sddt
