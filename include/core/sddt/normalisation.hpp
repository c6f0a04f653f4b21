#pragma once
// The similarity that maps a sketch's units onto the normalised coordinates the INN and the base
// system work in: u = (p - centre) / scale. Shared by the model (core) and the sketch preparation
// (geometry), so it depends on nothing but Eigen.
#include <Eigen/Core>

namespace sddt {

struct Normalisation {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double scale = 1.0;  // > 0
  Eigen::Vector2d ToNormalised(const Eigen::Vector2d& p) const { return (p - centre) / scale; }
  Eigen::Vector2d FromNormalised(const Eigen::Vector2d& u) const { return centre + scale * u; }
};

}  // namespace sddt
