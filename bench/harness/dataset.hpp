#pragma once
// A silhouette dataset: DATASET_DIR/manifest.csv (column `name` required) lists the shapes, each
// read from DATASET_DIR/<name>.csv and cleaned by CheckAdmissibility. Without a manifest, every
// outline file of the folder (*.csv, *.json, sorted by file name) is a shape named by its stem.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sddt/admissibility.hpp"
#include "sddt/sketch.hpp"

namespace sddt::bench {

struct Shape {
  std::string name;
  // Validated with the default options (its points are the cleaned sketch); empty when
  // inadmissible.
  std::optional<SurfaceSketch> surface;
  std::string problem;                   // why the shape cannot be fitted
};

// An outline file of the dataset and its shape's name.
struct DatasetFile {
  std::string name, path;
};

// The manifest's shapes in its order (or the folder's outline files), only those named in `only`
// when it is not empty. Throws sddt::InputError for a malformed manifest (naming the line), an
// invalid or duplicate name, a name of `only` that is not in the dataset, a folder that does not
// exist or holds no outline, or no shapes at all.
std::vector<DatasetFile> ListDataset(const std::string& dir, const std::vector<std::string>& only);

// A shape from its outline as read: validated with the default options, kept with its problem
// when inadmissible.
Shape MakeShape(const std::string& name, const Sketch& sketch);

// ListDataset's files read (ReadSketch: an unreadable outline throws sddt::InputError naming the
// file and line) and made into shapes.
std::vector<Shape> ReadDataset(const std::string& dir, const std::vector<std::string>& only);

}  // namespace sddt::bench
