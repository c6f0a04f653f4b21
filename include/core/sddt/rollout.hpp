#pragma once
// Rollouts of a policy (or of any 3D vector field) from one or many starts: fixed-step RK4 or
// adaptive Dormand-Prince 5(4) with dense output, both sampled on the same time grid
// t_k = min(k dt, duration), so the last sample is at exactly `duration`.
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sddt/policy.hpp"

namespace sddt {

struct RolloutOptions {
  enum class Method { kRk4, kDopri5 };

  double duration = 0.0;  // total time (> 0); must be set
  double dt = 0.01;       // sample spacing, and the step of RK4 (> 0)
  Method method = Method::kRk4;
  double abs_tol = 1e-9;  // Dormand-Prince error tolerances (> 0)
  double rel_tol = 1e-9;
  // Starts and samples in world coordinates (through the model's X_WS) instead of the surface
  // frame. Only for policies: a plain vector field has no frame.
  bool world = false;

  bool IsValid(std::string* why) const;
};
const char* ToString(RolloutOptions::Method method);
// "rk4" or "dopri5"; throws sddt::InputError otherwise.
RolloutOptions::Method RolloutMethodFromString(const std::string& name);

struct Trajectory {
  Eigen::VectorXd t;   // sample times, t[0] = 0
  Eigen::Matrix3Xd x;  // states at those times, one column each
};

// Any autonomous 3D vector field, e.g. a BaseSystem's Velocity.
using VectorField = std::function<Eigen::Vector3d(const Eigen::Vector3d&)>;

// One trajectory per column of `starts` (sketch units, surface frame unless options.world).
// Throws sddt::InputError for invalid options and sddt::Error, naming the trajectory and the
// time, when a state becomes non-finite (the rollout never returns NaN).
std::vector<Trajectory> Rollout(const Policy& policy, const Eigen::Matrix3Xd& starts,
                                const RolloutOptions& options);
std::vector<Trajectory> Rollout(const VectorField& field, const Eigen::Matrix3Xd& starts,
                                const RolloutOptions& options);

}  // namespace sddt
