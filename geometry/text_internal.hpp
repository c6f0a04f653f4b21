#pragma once
// Numbers and points in the messages of sddt::geometry's checks and repairs.
#include <cstdio>
#include <string>

#include <Eigen/Core>

namespace sddt::internal {

// `digits` significant digits (%g).
inline std::string Num(double v, int digits = 6) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}
inline std::string Pt(const Eigen::Vector2d& p, int digits = 6) {
  return "(" + Num(p.x(), digits) + ", " + Num(p.y(), digits) + ")";
}
inline std::string Percent(double fraction) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g%%", 100.0 * fraction);
  return buf;
}

}  // namespace sddt::internal
