#pragma once
// What the admissibility check shares with the stroke repair. Internal to sddt::geometry.
#include <vector>

#include <Eigen/Core>

namespace sddt::internal {

// Throws sddt::InputError unless every stroke start lies in (the previous start, n): increasing,
// after point 0, before the end, no empty stroke.
void CheckStrokeStarts(const std::vector<int>& stroke_starts, Eigen::Index n);

}  // namespace sddt::internal
