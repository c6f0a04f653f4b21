#pragma once
// The learned policy f(x) = J_F(F^-1(x)) g(F^-1(x)) in the surface frame, in the sketch's units,
// and in world coordinates through the surface frame's pose. F acts on (x, z); y is the identity.
#include <vector>

#include <Eigen/Core>

#include "sddt/base_system.hpp"
#include "sddt/inn.hpp"
#include "sddt/model.hpp"

namespace sddt {

// Scratch for one control thread; make it once with Policy::MakeWorkspace(). A workspace is only
// valid for policies it is compatible with (Policy::IsCompatible).
struct PolicyWorkspace {
  InnWorkspace inn;
};

class Policy {
 public:
  // Throws sddt::InputError for an invalid model, and sddt::Error when its learned cycle
  // (kCheckedCycleSamples samples) fails CheckImages (sddt/inn.hpp).
  explicit Policy(const Model& model);
  static constexpr int kCheckedCycleSamples = 64;

  const Model& model() const { return model_; }
  const CouplingInn& inn() const { return inn_; }
  const BaseSystem& base() const { return base_; }
  PolicyWorkspace MakeWorkspace() const;
  // True when ws was made for a model of this policy's INN shape (width, depth, Fourier
  // features), as by MakeWorkspace(): the precondition of every query that takes a workspace.
  // Check a workspace from elsewhere once, not in the control loop.
  bool IsCompatible(const PolicyWorkspace& ws) const noexcept;

  // Single-point queries: allocate nothing, throw nothing (also with the Jacobian), and need a
  // compatible workspace. The optional Jacobian is exact (analytic, not finite differences):
  // with y = F^-1(x), Df(x) = [d/dy (J_F(y) g(y))] J_F(y)^-1.
  //
  // Velocity at a point of the surface frame (sketch units); J_v_p = dv/dp_S. The normalisation
  // scales positions and velocities alike, so J_v_p equals the normalised Jacobian.
  Eigen::Vector3d Velocity(const Eigen::Vector3d& p_S, PolicyWorkspace& ws,
                           Eigen::Matrix3d* J_v_p = nullptr) const noexcept;
  // Velocity in world coordinates at a world point; J_v_p = dv_W/dp_W = R_WS J_S R_WS^T.
  Eigen::Vector3d VelocityWorld(const Eigen::Vector3d& p_W, PolicyWorkspace& ws,
                                Eigen::Matrix3d* J_v_p = nullptr) const noexcept;
  // Same dynamics in the INN's normalised coordinates (u_x, u_y, u_z); J_v_u = dv/du.
  Eigen::Vector3d NormalisedVelocity(const Eigen::Vector3d& u, PolicyWorkspace& ws,
                                     Eigen::Matrix3d* J_v_u = nullptr) const noexcept;
  // Batched velocities in the surface frame (points as columns); throws sddt::Error, naming the
  // point, for a velocity that is not finite.
  Eigen::Matrix3Xd Velocity(const Eigen::Ref<const Eigen::Matrix3Xd>& p_S) const;

  // The learned limit cycle F(C) sampled at n equal phases of the base cycle, in sketch units.
  // Throws sddt::Error, naming the sample, when the samples fail CheckImages (sddt/inn.hpp).
  Eigen::Matrix2Xd LimitCycle(int n) const;
  double Period() const { return base_.params().Period(); }

  Eigen::Vector3d SurfaceToNormalised(const Eigen::Vector3d& p_S) const noexcept;
  Eigen::Vector3d NormalisedToSurface(const Eigen::Vector3d& u) const noexcept;

 private:
  Model model_;
  CouplingInn inn_;
  BaseSystem base_;
};

}  // namespace sddt
