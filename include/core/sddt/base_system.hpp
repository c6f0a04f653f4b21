#pragma once
// The paper's base O.A.S. system in the surface frame's normalised coordinates (x, y, z), with
// the surface the x,z-plane at y = 0. In polar coordinates (r, w) about `centre` in the x,z-plane:
//   r' = mu (1 - r^2 / R^2) r,   w' = direction * angular_speed,   y' = -alpha y.
// Its limit cycle is the circle r = R, y = 0, traced with period 2 pi / angular_speed. Its flow
// has a closed form (BaseSystem::Flow):
//   r(t) = R / sqrt(1 + (R^2 / r0^2 - 1) e^(-2 mu t)),   w(t) = w0 + direction * angular_speed * t,
//   y(t) = y0 e^(-alpha t).
#include <string>

#include <Eigen/Core>

namespace sddt {

struct BaseSystemParams {
  // Ranges IsValid() enforces. The base system lives in normalised coordinates, where the sketch
  // has mean radius 1 (a fit uses R = 1 about 0, rates 1): far outside these ranges the flow is too
  // stiff or too slow to integrate, or the cycle's image leaves the INN's range.
  static constexpr double kMinRate = 1e-3, kMaxRate = 1e3;  // mu, alpha, angular_speed
  static constexpr double kMinRadius = 1e-3, kMaxRadius = 1e3;
  static constexpr double kMaxCentre = 1e3;  // |centre.x|, |centre.y|

  double mu = 1.0;             // radial convergence rate (> 0)
  double alpha = 1.0;          // convergence rate towards the surface (> 0)
  double radius = 1.0;         // R (> 0)
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // (x, z)
  double angular_speed = 1.0;  // rad per unit time (> 0)
  int direction = +1;          // +1 counter-clockwise in (x, z), -1 clockwise

  bool IsValid(std::string* why) const;
  double Period() const;
};

// Analytic Floquet multipliers of the limit cycle: 1 (along the flow), exp(-2 mu T) (radial),
// exp(-alpha T) (towards the surface).
struct FloquetMultipliers {
  double tangential = 1.0, radial = 0.0, normal = 0.0;
};

class BaseSystem {
 public:
  explicit BaseSystem(const BaseSystemParams& params = BaseSystemParams());
  const BaseSystemParams& params() const { return params_; }

  // Planar part g(y) at a point (x, z) of the plane.
  Eigen::Vector2d PlanarVelocity(const Eigen::Vector2d& p) const noexcept;
  // Full 3D g(y), y = (x, y, z).
  Eigen::Vector3d Velocity(const Eigen::Vector3d& y) const noexcept;
  // Jacobian of the planar part.
  Eigen::Matrix2d PlanarJacobian(const Eigen::Vector2d& p) const noexcept;

  // A point on the limit cycle at phase phi (radians from the +x axis about the centre).
  Eigen::Vector2d CyclePoint(double phi) const noexcept;
  // n points equally spaced in phase, starting at phi = 0, in the direction of travel.
  Eigen::Matrix2Xd SampleCycle(int n) const;
  FloquetMultipliers AnalyticMultipliers() const;

  // The exact flow. The factors of the solution at time t that do not depend on the start, so
  // that many starts at one time share them.
  struct FlowFactors {
    double radial_decay = 1.0;   // e^(-mu t)
    double radial_growth = 0.0;  // sqrt(1 - e^(-2 mu t)), from expm1 (no cancellation near t = 0)
    double cos_turn = 1.0, sin_turn = 0.0;  // of direction * angular_speed * t
    double normal_decay = 1.0;              // e^(-alpha t)
  };
  // Throws nothing; t should be >= 0 (the flow backwards in time blows up in finite time).
  FlowFactors FlowFactorsAt(double t) const noexcept;
  // The state at time t of the trajectory from y0 = (x, y, z). The radius is computed as
  // r0 / hypot(e^(-mu t), (r0/R) sqrt(1 - e^(-2 mu t))) for r0 <= R and as
  // R / hypot(sqrt(1 - e^(-2 mu t)), (R/r0) e^(-mu t)) beyond, sums of non-negative terms that
  // neither overflow nor cancel for any t >= 0, r0 >> R or r0 << R; the centre (r0 = 0) is a fixed
  // point of the plane. Non-finite y0 gives a non-finite result.
  Eigen::Vector3d Flow(const Eigen::Vector3d& y0, const FlowFactors& factors) const noexcept;
  Eigen::Vector3d Flow(const Eigen::Vector3d& y0, double t) const noexcept {
    return Flow(y0, FlowFactorsAt(t));
  }

 private:
  BaseSystemParams params_;
};

}  // namespace sddt
