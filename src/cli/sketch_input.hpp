#pragma once
// What the fit, eval and plot commands accept as a sketch: a sketch file (CSV or JSON points), a
// scene JSON (camera + plane + pixels, projected onto its surface first) or a silhouette image
// (outlined first).
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sddt/projector.hpp"
#include "sddt/stroke_repair.hpp"

namespace CLI {
class App;
}

namespace sddt::cli {

struct SketchInput {
  Eigen::Matrix2Xd points;                                 // sketch units
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();  // surface frame (scenes)
  std::string kind;                                        // "sketch", "scene" or "image"
  std::vector<std::string> notes;
  std::vector<int> stroke_starts;  // a sketch in several strokes (Sketch::stroke_starts)
};

SketchInput LoadSketchInput(const std::string& path, DepthMode depth = DepthMode::kPlane);

// --no-repair and the repair thresholds (--repair-loop-span, --repair-loop-area, --repair-spike,
// --repair-hesitation, --repair-closing, --repair-stroke-gap), shared by validate and fit so they
// clean a stroke alike. `repair` must outlive the parse.
void AddRepairOptions(CLI::App* sub, StrokeRepairOptions* repair);

}  // namespace sddt::cli
