#pragma once
// A silhouette dataset: DATASET_DIR/manifest.csv (column `name` required) lists the shapes, each
// read from DATASET_DIR/<name>.csv and cleaned by CheckAdmissibility.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sddt/admissibility.hpp"

namespace sddt::bench {

struct Shape {
  std::string name;
  // Validated with the default options (its points are the cleaned sketch); empty when
  // inadmissible.
  std::optional<SurfaceSketch> surface;
  std::string problem;                   // why the shape cannot be fitted
};

// The manifest's shapes in its order, only those named in `only` when it is not empty. Throws
// sddt::InputError for a missing or malformed manifest (naming the line), an invalid or duplicate
// name, a name of `only` that is not in it, or no shapes at all; an inadmissible shape is kept
// with its problem.
std::vector<Shape> ReadDataset(const std::string& dir, const std::vector<std::string>& only);

}  // namespace sddt::bench
