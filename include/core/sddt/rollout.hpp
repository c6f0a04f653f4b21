#pragma once
// Rollouts of a policy (or of any 3D vector field) from one or many starts: fixed-step RK4,
// adaptive Dormand-Prince 5(4) with dense output, or (policies only) the exact flow in closed
// form, all sampled on the same time grid t_k = min(k dt, duration), so the last sample is at
// exactly `duration`.
//
// Exact: the learned system is conjugate to the base system through its INN F, so its flow is
// x(t) = F(phi_t(F^-1(x0))) with phi_t the base system's closed-form flow (BaseSystem::Flow). One
// batched inverse pass maps the starts, one batched forward pass maps every sample: no step size,
// no stiffness far out (where the cubic base field makes explicit steps diverge), and no error but
// rounding at every t.
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sddt/policy.hpp"

namespace sddt {

struct RolloutOptions {
  // kExact needs a policy (a plain vector field has no closed-form flow).
  enum class Method { kRk4, kDopri5, kExact };

  double duration = 0.0;  // total time (> 0); must be set
  double dt = 0.01;       // sample spacing, and the step of RK4 (> 0)
  // The library's default stays kRk4, which every overload takes; `sddt rollout` and the contact
  // evaluation default to kExact.
  Method method = Method::kRk4;
  double abs_tol = 1e-9;  // Dormand-Prince error tolerances (> 0)
  double rel_tol = 1e-9;
  // Starts and samples in world coordinates (through the model's X_WS) instead of the surface
  // frame. Only for policies: a plain vector field has no frame.
  bool world = false;

  bool IsValid(std::string* why) const;
};
// "rk4", "dopri5" or "exact".
const char* ToString(RolloutOptions::Method method);
// "rk4", "dopri5" or "exact"; throws sddt::InputError otherwise.
RolloutOptions::Method RolloutMethodFromString(const std::string& name);

struct Trajectory {
  Eigen::VectorXd t;   // sample times, t[0] = 0
  Eigen::Matrix3Xd x;  // states at those times, one column each
};

// Any autonomous 3D vector field, e.g. a BaseSystem's Velocity.
using VectorField = std::function<Eigen::Vector3d(const Eigen::Vector3d&)>;

// One trajectory per column of `starts` (sketch units, surface frame unless options.world).
// Throws sddt::InputError for invalid options and sddt::Error, naming the trajectory and the
// time, when a state becomes non-finite (the rollout never returns NaN). With kExact, also
// sddt::Error naming the trajectory when its start cannot be mapped to the base system: farther
// than kMaxImageMagnitude normalised units from the sketch (sddt/inn.hpp), or F^-1 of it not
// finite, or F(F^-1(x0)) not back within 1e-6 max(1, |x0|, |F^-1(x0)|) of x0 (normalised units).
// The first sample of an exact trajectory is its start as given (what the others return too).
std::vector<Trajectory> Rollout(const Policy& policy, const Eigen::Matrix3Xd& starts,
                                const RolloutOptions& options);
// kExact is refused with sddt::InputError: a plain vector field has no model to be exact with.
std::vector<Trajectory> Rollout(const VectorField& field, const Eigen::Matrix3Xd& starts,
                                const RolloutOptions& options);

}  // namespace sddt
