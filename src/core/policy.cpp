// The learned policy f(x) = J_F(F^-1(x)) g(F^-1(x)). The INN and g act on normalised coordinates
// u = (p - centre) / scale; a velocity in sketch units per time is scale times the normalised one.
#include "sddt/policy.hpp"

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
}

PolicyWorkspace Policy::MakeWorkspace() const { return PolicyWorkspace{inn_.MakeWorkspace()}; }

Eigen::Vector3d Policy::NormalisedVelocity(const Eigen::Vector3d& u,
                                           PolicyWorkspace& ws) const noexcept {
  Eigen::Vector2d y;
  Eigen::Matrix2d J_x_y;
  inn_.InverseWithJacobian(Eigen::Vector2d(u.x(), u.z()), &y, &J_x_y, ws.inn);
  const Eigen::Vector2d v = J_x_y * base_.PlanarVelocity(y);
  return Eigen::Vector3d(v.x(), -base_.params().alpha * u.y(), v.y());
}

Eigen::Vector3d Policy::Velocity(const Eigen::Vector3d& p_S, PolicyWorkspace& ws) const noexcept {
  return model_.normalisation.scale * NormalisedVelocity(SurfaceToNormalised(p_S), ws);
}

Eigen::Vector3d Policy::VelocityWorld(const Eigen::Vector3d& p_W,
                                      PolicyWorkspace& ws) const noexcept {
  const Eigen::Matrix3d& R_WS = model_.X_WS.linear();
  const Eigen::Vector3d p_S = R_WS.transpose() * (p_W - model_.X_WS.translation());
  return R_WS * Velocity(p_S, ws);
}

Eigen::Matrix3Xd Policy::Velocity(const Eigen::Ref<const Eigen::Matrix3Xd>& p_S) const {
  const Normalisation& n = model_.normalisation;
  const Eigen::Index m = p_S.cols();
  Eigen::Matrix2Xd u(2, m);
  u.row(0) = (p_S.row(0).array() - n.centre.x()) / n.scale;
  u.row(1) = (p_S.row(2).array() - n.centre.y()) / n.scale;
  Jacobians2 J_x_y;
  const Eigen::Matrix2Xd y = inn_.Inverse(u, &J_x_y);
  Eigen::Matrix3Xd v(3, m);
  for (Eigen::Index k = 0; k < m; ++k) {
    const Eigen::Map<const Eigen::Matrix2d> J(J_x_y.col(k).data());
    const Eigen::Vector2d planar = n.scale * (J * base_.PlanarVelocity(y.col(k)));
    v(0, k) = planar.x();
    v(2, k) = planar.y();
  }
  // The scale cancels in the normal direction: y' = -alpha y in any units.
  v.row(1) = -base_.params().alpha * p_S.row(1);
  return v;
}

Eigen::Matrix2Xd Policy::LimitCycle(int n) const {
  const Eigen::Matrix2Xd u = inn_.Forward(base_.SampleCycle(n));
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
