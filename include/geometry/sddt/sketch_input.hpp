#pragma once
// Any input that holds a sketch, read into surface-frame points: a sketch file (CSV or JSON
// points, or JSON strokes), a scene JSON (camera + plane + pixels, projected onto its surface
// first) or a silhouette image (outlined first). What `sddt fit`, `validate`, `eval` and `plot`
// accept, and what the Python module's read_sketch returns.
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sddt/projector.hpp"

namespace sddt {

struct SketchInput {
  Eigen::Matrix2Xd points;                                 // sketch units
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();  // surface frame (scenes)
  std::string kind;                                        // "sketch", "scene" or "image"
  std::vector<std::string> notes;  // what the reader did (duplicates, outline, projection)
  std::vector<int> stroke_starts;  // a sketch in several strokes (Sketch::stroke_starts)
};

// Chooses the reader from the path (an image extension: ExtractSilhouette) and the contents (a
// JSON object with "pixels" and "camera" or "camera_file": a scene, projected with `depth`; else
// ReadSketchText). Throws sddt::InputError naming the file.
SketchInput LoadSketchInput(const std::string& path, DepthMode depth = DepthMode::kPlane);

}  // namespace sddt
