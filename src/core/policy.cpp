// The learned policy f(x) = J_F(F^-1(x)) g(F^-1(x)). The INN and g act on normalised coordinates
// u = (p - centre) / scale; a velocity in sketch units per time is scale times the normalised one.
#include "sddt/policy.hpp"

#include <sstream>

#include "sddt/error.hpp"

namespace sddt {
namespace {

const Model& Validated(const Model& model) {
  std::string why;
  if (!model.IsValid(&why)) throw InputError("invalid model: " + why);
  return model;
}

}  // namespace

Policy::Policy(const Model& model)
    : model_(Validated(model)), inn_(model.architecture), base_(model.base) {
  inn_.set_parameters(model_.parameters);
  // Every use of a policy starts from its cycle: a network that overflows on it (finite but huge
  // weights) is refused here, once, rather than giving inf, NaN or a cycle of identical points.
  LimitCycle(kCheckedCycleSamples);
}

PolicyWorkspace Policy::MakeWorkspace() const { return PolicyWorkspace{inn_.MakeWorkspace()}; }

bool Policy::IsCompatible(const PolicyWorkspace& ws) const noexcept {
  return inn_.IsCompatible(ws.inn);
}

Eigen::Vector3d Policy::NormalisedVelocity(const Eigen::Vector3d& u, PolicyWorkspace& ws,
                                           Eigen::Matrix3d* J_v_u) const noexcept {
  Eigen::Vector2d y;
  Eigen::Matrix2d J_x_y, J_y_x;
  Hessians2 H_x_yy;
  const bool jacobian = J_v_u != nullptr;
  inn_.InverseWithJacobian(Eigen::Vector2d(u.x(), u.z()), &y, &J_x_y, ws.inn,
                           jacobian ? &H_x_yy : nullptr, jacobian ? &J_y_x : nullptr);
  const Eigen::Vector2d g = base_.PlanarVelocity(y);
  const Eigen::Vector2d v = J_x_y * g;
  const double alpha = base_.params().alpha;
  if (jacobian) {
    // d/dy (J_F(y) g(y)) = (d/dy J_F(y) w at w = g) + J_F Dg, then the chain rule through
    // y = F^-1(x). The normal direction does not mix with the plane.
    const Eigen::Matrix2d D_y =
        JacobianTimesVectorDerivative(H_x_yy, g) + J_x_y * base_.PlanarJacobian(y);
    const Eigen::Matrix2d D_x = D_y * J_y_x;
    *J_v_u << D_x(0, 0), 0.0, D_x(0, 1),  //
        0.0, -alpha, 0.0,                  //
        D_x(1, 0), 0.0, D_x(1, 1);
  }
  return Eigen::Vector3d(v.x(), -alpha * u.y(), v.y());
}

Eigen::Vector3d Policy::Velocity(const Eigen::Vector3d& p_S, PolicyWorkspace& ws,
                                 Eigen::Matrix3d* J_v_p) const noexcept {
  // v = scale f(u(p)) with du/dp = I / scale: the scales cancel in the Jacobian.
  return model_.normalisation.scale * NormalisedVelocity(SurfaceToNormalised(p_S), ws, J_v_p);
}

Eigen::Vector3d Policy::VelocityWorld(const Eigen::Vector3d& p_W, PolicyWorkspace& ws,
                                      Eigen::Matrix3d* J_v_p) const noexcept {
  const Eigen::Matrix3d& R_WS = model_.X_WS.linear();
  const Eigen::Vector3d p_S = R_WS.transpose() * (p_W - model_.X_WS.translation());
  Eigen::Matrix3d J_S;
  const Eigen::Vector3d v_W = R_WS * Velocity(p_S, ws, J_v_p != nullptr ? &J_S : nullptr);
  if (J_v_p != nullptr) *J_v_p = R_WS * J_S * R_WS.transpose();
  return v_W;
}

Eigen::Matrix3Xd Policy::Velocity(const Eigen::Ref<const Eigen::Matrix3Xd>& p_S) const {
  const Normalisation& n = model_.normalisation;
  const Eigen::Index m = p_S.cols();
  Eigen::Matrix2Xd u(2, m);
  u.row(0) = (p_S.row(0).array() - n.centre.x()) / n.scale;
  u.row(1) = (p_S.row(2).array() - n.centre.y()) / n.scale;
  // f = J_F(y) g(y) at y = F^-1(u): one inverse pass, then one forward pass carrying the base
  // velocity as its tangent (no per-point Jacobian is formed).
  const Eigen::Matrix2Xd y = inn_.Inverse(u);
  Eigen::Matrix2Xd g(2, m);
  for (Eigen::Index k = 0; k < m; ++k) g.col(k) = base_.PlanarVelocity(y.col(k));
  const Eigen::Matrix2Xd planar = n.scale * inn_.JacobianVectorProduct(y, g);
  Eigen::Matrix3Xd v(3, m);
  v.row(0) = planar.row(0);
  v.row(2) = planar.row(1);
  // The scale cancels in the normal direction: y' = -alpha y in any units.
  v.row(1) = -base_.params().alpha * p_S.row(1);
  for (Eigen::Index k = 0; k < m; ++k) {
    if (!v.col(k).allFinite()) {
      std::ostringstream message;
      message << "the policy's velocity at (" << p_S(0, k) << ", " << p_S(1, k) << ", "
              << p_S(2, k) << ") is not finite (the model's weights overflow there)";
      throw Error(message.str());
    }
  }
  return v;
}

Eigen::Matrix2Xd Policy::LimitCycle(int n) const {
  const Eigen::Matrix2Xd y = base_.SampleCycle(n);
  const Eigen::Matrix2Xd u = inn_.Forward(y);
  if (const ImageCheck check = CheckImages(inn_, y, u); !check.ok()) {
    std::ostringstream message;
    message << "the model's learned cycle is unusable at sample " << check.column << " of " << n
            << ": " << check.reason
            << " (the model's weights are too large for double precision)";
    throw Error(message.str());
  }
  const Normalisation& norm = model_.normalisation;
  return (norm.scale * u).colwise() + norm.centre;
}

Eigen::Vector3d Policy::SurfaceToNormalised(const Eigen::Vector3d& p_S) const noexcept {
  const Normalisation& n = model_.normalisation;
  return Eigen::Vector3d((p_S.x() - n.centre.x()) / n.scale, p_S.y() / n.scale,
                         (p_S.z() - n.centre.y()) / n.scale);
}

Eigen::Vector3d Policy::NormalisedToSurface(const Eigen::Vector3d& u) const noexcept {
  const Normalisation& n = model_.normalisation;
  return Eigen::Vector3d(n.centre.x() + n.scale * u.x(), n.scale * u.y(),
                         n.centre.y() + n.scale * u.z());
}

}  // namespace sddt
