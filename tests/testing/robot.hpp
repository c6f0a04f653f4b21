#pragma once
// Models placed for an arm: a circle (Model::Identity, an exact cycle) on a horizontal table in
// front of a Panda at the world origin, the surface normal y_S pointing up, so the tool (pointing
// into the surface, along -y_S) points down.
#include <Eigen/Geometry>

#include "sddt/model.hpp"

namespace sddt::testing {

// X_WS: x_S = x_W, y_S = z_W (up), z_S = -y_W; the origin at `origin_W`.
inline Eigen::Isometry3d TableFrame(const Eigen::Vector3d& origin_W) {
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  X_WS.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  X_WS.translation() = origin_W;
  return X_WS;
}

// A circle of `radius` m centred on the table at `centre_W` (default: 0.5 m in front of the base,
// 0.3 m up): 0.4 m across for radius 0.2.
inline Model TableCircle(double radius = 0.2,
                         const Eigen::Vector3d& centre_W = Eigen::Vector3d(0.5, 0.0, 0.3)) {
  Model model = Model::Identity(radius);
  model.X_WS = TableFrame(centre_W);
  return model;
}

}  // namespace sddt::testing
