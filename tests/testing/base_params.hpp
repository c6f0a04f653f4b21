#pragma once
// Base-system parameters shared by the rollout tests.
#include "sddt/base_system.hpp"

namespace sddt::testing {

// Every parameter away from its default (clockwise, off-centre, unequal rates), so a formula that
// drops or swaps one is caught.
inline BaseSystemParams SkewedBaseParams() {
  BaseSystemParams p;
  p.mu = 0.6;
  p.alpha = 1.7;
  p.radius = 1.4;
  p.centre = Eigen::Vector2d(0.2, -0.3);
  p.angular_speed = 1.2;
  p.direction = -1;
  return p;
}

}  // namespace sddt::testing
