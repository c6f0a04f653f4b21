#pragma once
// What the fit, eval and plot commands accept as a sketch: a sketch file (CSV or JSON points), a
// scene JSON (camera + plane + pixels, projected onto its surface first) or a silhouette image
// (outlined first).
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sddt/projector.hpp"

namespace sddt::cli {

struct SketchInput {
  Eigen::Matrix2Xd points;                                 // sketch units
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();  // surface frame (scenes)
  std::string kind;                                        // "sketch", "scene" or "image"
  std::vector<std::string> notes;
};

SketchInput LoadSketchInput(const std::string& path, DepthMode depth = DepthMode::kPlane);

}  // namespace sddt::cli
