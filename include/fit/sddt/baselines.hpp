#pragma once
// The two baselines of the paper's Table 1, fitted to the same sketch as SDDT:
//  - the base system: the circle (centre, radius) closest to the sketch in the Hausdorff sense,
//    as a Model whose INN is the identity (orbitally asymptotically stable by construction);
//  - a Neural ODE: a free-form MLP vector field on the surface plane (with the y attractor kept),
//    trained so that its trajectory from the first sketch point follows the ordered sketch over
//    one period. It is not O.A.S.; evaluate it by rolling out (see evaluation.hpp).
#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "sddt/inn.hpp"
#include "sddt/model.hpp"

namespace sddt {

// ---------------------------------------------------------------------------------------------
// Base-system baseline.

struct BaseCircleOptions {
  // NLopt derivative-free local optimiser: "sbplx" (LN_SBPLX) or "neldermead" (LN_NELDERMEAD).
  std::string algorithm = "sbplx";
  int max_evaluations = 1000;
  double relative_tolerance = 1e-6;  // xtol_rel on (centre, radius), normalised coordinates
  int restarts = 1;                  // fresh simplex around the best point (nonsmooth objective)
  bool IsValid(std::string* why) const;
};

struct BaseCircleResult {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // sketch units
  double radius = -1.0;                              // sketch units
  double hausdorff = -1.0;                           // of the optimal circle, sketch units
  double hausdorff_normalised = -1.0;                // / bounding-box diagonal
  double initial_hausdorff = -1.0;  // of the start: centroid and mean radius (sketch units)
  int evaluations = 0;
  double total_time_in_seconds = 0.0;
};

// Minimises the Hausdorff distance between the circle and the sketch polyline over (centre,
// radius), from the centroid and the mean radius of the sketch: the sketch -> circle part exactly,
// the circle -> sketch part on 1024 circle points (within 0.0031 r); the result's distances are
// HausdorffPolylines' (a 512-gon circle against the sketch, exact to 1e-7 mean radii).
// Deterministic. Throws sddt::InputError for a degenerate sketch or invalid options, and when
// sddt was built without NLopt (SDDT_WITH_NLOPT=OFF), whose simplex methods do the search.
BaseCircleResult FitBaseCircle(const Eigen::Matrix2Xd& sketch,
                               const BaseCircleOptions& options = BaseCircleOptions());

// The base system around that circle: Model::Identity(radius, centre, architecture).
Model BaseSystemModel(const BaseCircleResult& circle,
                      const InnArchitecture& architecture = InnArchitecture());

// ---------------------------------------------------------------------------------------------
// Neural ODE baseline.

// v(u) = W3 tanh(W2 tanh(W1 u + b1) + b2) + b3 on normalised plane coordinates u (sketch
// normalised by NormaliseSketch), with y' = -alpha y. Parameters are laid out W1 (width x 2,
// column-major), b1, W2 (width x width), b2, W3 (2 x width), b3.
class NeuralOde {
 public:
  static constexpr double kPeriod = 6.283185307179586;  // the training horizon T = 2 pi

  NeuralOde() = default;
  // Throws sddt::InputError when the sizes do not match or a value is not finite.
  NeuralOde(int width, const Normalisation& normalisation, double alpha,
            const Eigen::VectorXd& parameters);
  // Glorot-uniform weights from a seeded generator, zero biases.
  static NeuralOde Random(int width, const Normalisation& normalisation, double alpha,
                          std::uint64_t seed);
  // The widest network the constructors (and NeuralOdeOptions::IsValid) accept.
  static constexpr int kMaxWidth = 1024;
  // W1 2w, b1 w, W2 w^2, b2 w, W3 2w, b3 2: in 64 bits, exact for every int width.
  static std::int64_t NumParameters(int width) {
    const std::int64_t w = width;
    return w * w + 6 * w + 2;
  }

  int width() const { return width_; }
  double alpha() const { return alpha_; }
  const Normalisation& normalisation() const { return normalisation_; }
  const Eigen::VectorXd& parameters() const { return parameters_; }
  void set_parameters(const Eigen::VectorXd& parameters);

  // Planar field in normalised coordinates.
  Eigen::Vector2d NormalisedVelocity(const Eigen::Vector2d& u) const;
  // Vector-Jacobian product at u: g_u = J_u^T g, and g_theta += J_theta^T g (g_theta sized
  // NumParameters; may be nullptr).
  void VelocityVjp(const Eigen::Vector2d& u, const Eigen::Vector2d& g, Eigen::Vector2d* g_u,
                   Eigen::VectorXd* g_theta) const;
  // Full 3D field in the surface frame, sketch units: planar (x, z) from the MLP, y' = -alpha y.
  Eigen::Vector3d Velocity(const Eigen::Vector3d& p_S) const;

 private:
  int width_ = 0;
  Normalisation normalisation_;
  double alpha_ = 1.0;
  Eigen::VectorXd parameters_;
};

// Training loss: x_0 = targets.col(0), RK4 with `substeps` steps of h = T / (K substeps) per
// sample interval, x_k after k intervals (k = 1..K, x_K compared with the first target, closing
// the lap); loss = mean_k |x_k - target_k|^2 in normalised coordinates. Gradient (if non-null)
// by reverse-mode through the unrolled RK4 (exact up to round-off). A non-finite trajectory
// returns +infinity and a zero gradient.
double NeuralOdeRolloutLoss(const NeuralOde& ode, const Eigen::Matrix2Xd& targets_normalised,
                            int substeps, Eigen::VectorXd* gradient);

// Planar trajectory of the ODE in normalised coordinates, same RK4 as the loss: column k is the
// state after k sample intervals (k = 0..K * laps).
Eigen::Matrix2Xd NeuralOdeTrajectory(const NeuralOde& ode, const Eigen::Vector2d& u0, int samples,
                                     int substeps, int laps);

struct NeuralOdeOptions {
  int width = 32;
  int samples = 128;  // K: sketch points resampled by arc length = RK4 sample intervals per lap
  int substeps = 2;   // RK4 steps per sample interval
  // Collocation warm start: Adam iterations matching v(s_k) to the sketch's finite-difference
  // velocity (s_{k+1} - s_{k-1}) / (2 h) before the rollout loss (cheap and makes random
  // initialisations train reliably).
  int pretrain_iterations = 500;
  int iterations = 1500;  // Adam iterations on the rollout loss
  double learning_rate = 3e-3;
  double final_learning_rate = 3e-4;  // exponential decay over the rollout iterations
  double alpha = 1.0;                 // y' = -alpha y (same as the base system's default)
  std::uint64_t seed = 0;
  double max_time_in_seconds = 120.0;
  bool IsValid(std::string* why) const;
};

struct NeuralOdeSummary {
  bool converged = false;  // ran all iterations (false: time limit)
  std::string message = "FitNeuralOde was not called";
  int iterations = -1;
  int num_parameters = -1;
  double initial_loss = -1.0, final_loss = -1.0;  // rollout loss, normalised units squared
  double total_time_in_seconds = -1.0;
};

// Trains the Neural ODE on a closed sketch (user units, the drawing order is the direction of
// travel). Deterministic for a seed. Returns the parameters of the lowest rollout loss seen.
// Throws sddt::InputError for invalid options or a degenerate sketch.
NeuralOde FitNeuralOde(const Eigen::Matrix2Xd& sketch, const NeuralOdeOptions& options,
                       NeuralOdeSummary* summary);

}  // namespace sddt
