// The paper's base O.A.S. system (eq. base_sys), written in Cartesian form about the centre:
// with d = (x - c_x, z - c_z), r = |d| and s = direction * angular_speed,
//   (x, z)' = mu (1 - r^2 / R^2) d + s (-d_z, d_x),   y' = -alpha y,
// which is r' = mu (1 - r^2/R^2) r, w' = s in polar coordinates.
#include "sddt/base_system.hpp"

#include <cmath>
#include <sstream>

#include "sddt/constants.hpp"
#include "sddt/error.hpp"

namespace sddt {
namespace {

bool InRange(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

std::string RangeError(const char* field, double lo, double hi, double found) {
  return std::string(field) + " must be a number in [" + ShortestNumber(lo) + ", " +
         ShortestNumber(hi) + "], found " + ShortestNumber(found);
}

}  // namespace

bool BaseSystemParams::IsValid(std::string* why) const {
  std::string reason;
  if (!InRange(mu, kMinRate, kMaxRate)) {
    reason = RangeError("mu", kMinRate, kMaxRate, mu);
  } else if (!InRange(alpha, kMinRate, kMaxRate)) {
    reason = RangeError("alpha", kMinRate, kMaxRate, alpha);
  } else if (!InRange(radius, kMinRadius, kMaxRadius)) {
    reason = RangeError("radius", kMinRadius, kMaxRadius, radius);
  } else if (!InRange(centre.x(), -kMaxCentre, kMaxCentre)) {
    reason = RangeError("centre[0]", -kMaxCentre, kMaxCentre, centre.x());
  } else if (!InRange(centre.y(), -kMaxCentre, kMaxCentre)) {
    reason = RangeError("centre[1]", -kMaxCentre, kMaxCentre, centre.y());
  } else if (!InRange(angular_speed, kMinRate, kMaxRate)) {
    reason = RangeError("angular_speed", kMinRate, kMaxRate, angular_speed);
  } else if (direction != 1 && direction != -1) {
    reason = "direction must be +1 (counter-clockwise) or -1 (clockwise)";
  }
  if (why != nullptr) *why = reason;
  return reason.empty();
}

double BaseSystemParams::Period() const { return kTwoPi / angular_speed; }

BaseSystem::BaseSystem(const BaseSystemParams& params) : params_(params) {
  std::string why;
  if (!params_.IsValid(&why)) throw InputError("base system: " + why);
}

Eigen::Vector2d BaseSystem::PlanarVelocity(const Eigen::Vector2d& p) const noexcept {
  const Eigen::Vector2d d = p - params_.centre;
  const double radial = params_.mu * (1.0 - d.squaredNorm() / (params_.radius * params_.radius));
  const double s = params_.direction * params_.angular_speed;
  return Eigen::Vector2d(radial * d.x() - s * d.y(), radial * d.y() + s * d.x());
}

Eigen::Vector3d BaseSystem::Velocity(const Eigen::Vector3d& y) const noexcept {
  const Eigen::Vector2d v = PlanarVelocity(Eigen::Vector2d(y.x(), y.z()));
  return Eigen::Vector3d(v.x(), -params_.alpha * y.y(), v.y());
}

Eigen::Matrix2d BaseSystem::PlanarJacobian(const Eigen::Vector2d& p) const noexcept {
  const Eigen::Vector2d d = p - params_.centre;
  const double inv_r2 = 1.0 / (params_.radius * params_.radius);
  const double radial = params_.mu * (1.0 - d.squaredNorm() * inv_r2);
  const double s = params_.direction * params_.angular_speed;
  // d(radial * d)/dd = radial I - 2 mu / R^2 d d^T; the rotation part is constant.
  Eigen::Matrix2d J =
      radial * Eigen::Matrix2d::Identity() - 2.0 * params_.mu * inv_r2 * d * d.transpose();
  J(0, 1) -= s;
  J(1, 0) += s;
  return J;
}

Eigen::Vector2d BaseSystem::CyclePoint(double phi) const noexcept {
  return params_.centre + params_.radius * Eigen::Vector2d(std::cos(phi), std::sin(phi));
}

Eigen::Matrix2Xd BaseSystem::SampleCycle(int n) const {
  if (n < 1) {
    std::ostringstream message;
    message << "SampleCycle: need at least one sample, got " << n;
    throw InputError(message.str());
  }
  Eigen::Matrix2Xd points(2, n);
  for (int i = 0; i < n; ++i) {
    points.col(i) = CyclePoint(params_.direction * kTwoPi * i / n);
  }
  return points;
}

FloquetMultipliers BaseSystem::AnalyticMultipliers() const {
  // Linearising r' = mu (1 - r^2/R^2) r at r = R gives -2 mu; y' = -alpha y gives -alpha.
  const double T = params_.Period();
  FloquetMultipliers m;
  m.tangential = 1.0;
  m.radial = std::exp(-2.0 * params_.mu * T);
  m.normal = std::exp(-params_.alpha * T);
  return m;
}

BaseSystem::FlowFactors BaseSystem::FlowFactorsAt(double t) const noexcept {
  FlowFactors f;
  f.radial_decay = std::exp(-params_.mu * t);
  f.radial_growth = std::sqrt(-std::expm1(-2.0 * params_.mu * t));
  const double turn = params_.direction * params_.angular_speed * t;
  f.cos_turn = std::cos(turn);
  f.sin_turn = std::sin(turn);
  f.normal_decay = std::exp(-params_.alpha * t);
  return f;
}

Eigen::Vector3d BaseSystem::Flow(const Eigen::Vector3d& y0, const FlowFactors& f) const noexcept {
  // s = r^2 solves the logistic s' = 2 mu s (1 - s / R^2): s(t) = R^2 s0 / (s0 + (R^2 - s0) E) with
  // E = e^(-2 mu t), whose denominator is E R^2 + s0 (1 - E), both terms non-negative.
  const double dx = y0.x() - params_.centre.x(), dz = y0.z() - params_.centre.y();
  const double r0 = std::hypot(dx, dz);
  const double R = params_.radius;
  Eigen::Vector3d y(params_.centre.x(), f.normal_decay * y0.y(), params_.centre.y());
  if (r0 == 0.0) return y;  // the centre: a fixed point of the plane (no 0 / 0)
  const double r = r0 <= R ? r0 / std::hypot(f.radial_decay, (r0 / R) * f.radial_growth)
                           : R / std::hypot(f.radial_growth, (R / r0) * f.radial_decay);
  // The unit direction turned by w(t) - w0, scaled to r(t).
  const double ux = dx / r0, uz = dz / r0;
  y.x() += r * (f.cos_turn * ux - f.sin_turn * uz);
  y.z() += r * (f.sin_turn * ux + f.cos_turn * uz);
  return y;
}

}  // namespace sddt
