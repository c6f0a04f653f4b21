#pragma once
// The paper's evaluation of a learned system by rolling it out: trajectories from three initial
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

struct ContactEvaluationOptions {
  // Duration of each rollout, in periods of the system. With the starts below and alpha = 1 the
  // trajectories touch down after about 1.5 periods, so 6 periods leave about 4.5 in contact.
  double periods = 6.0;
  int samples_per_period = 4000;  // sample spacing of the contact points (and of the H error)
  // In contact: |y| < contact_threshold * s, s = NormaliseSketch(sketch).scale (the sketch's
  // mean radius): the paper's 1e-4 in normalised units.
  double contact_threshold = 1e-4;
  double abs_tol = 1e-8, rel_tol = 1e-8;  // Dormand-Prince, abs_tol relative to s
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

// Rolls `field` out from ContactEvaluationStarts(sketch) for options.periods * period.
// A diverging rollout is reported (ok = false), never thrown.
ContactEvaluation EvaluateContact(
    const VectorField& field, double period, const Eigen::Matrix2Xd& sketch,
    const ContactEvaluationOptions& options = ContactEvaluationOptions());
// The same for a model (its Policy, its base period).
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
