#pragma once
// A learned policy's complete description and its versioned JSON file.
//
// Coordinates: the sketch lives in 2D sketch units (a, b). The surface frame S has the surface as
// its x,z-plane at y = 0, with a sketch point (a, b) at (x = a, y = 0, z = b). The INN and the base
// system act on normalised coordinates u = (p - normalisation.centre) / normalisation.scale of the
// plane's (x, z); the distance from the surface y is normalised by the same scale.
#include <cstdint>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sddt/base_system.hpp"
#include "sddt/inn.hpp"
#include "sddt/normalisation.hpp"

namespace sddt {

struct Model {
  static constexpr int kFormatVersion = 1;
  // Ranges IsValid() and the reader enforce, in sketch units: with them (and the base system's
  // and the INN's own limits) every point a model produces stays far inside double precision, so
  // that exact geometry on it neither overflows nor slows down.
  static constexpr double kMinScale = 1e-12, kMaxScale = 1e12;  // normalisation.scale
  // |normalisation.centre| and the X_WS translation, per coordinate.
  static constexpr double kMaxCoordinate = 1e12;
  // A model file larger than this is refused before it is parsed (kMaxParameters weights
  // written out take at most ~210 MB).
  static constexpr std::uintmax_t kMaxFileBytes = std::uintmax_t{256} << 20;
  InnArchitecture architecture;
  Eigen::VectorXd parameters;  // size architecture.NumParameters()
  BaseSystemParams base;
  Normalisation normalisation;
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();  // pose of the surface frame in world
  // Free-form provenance (sketch file, solver, summary) as the text of a JSON object; empty when
  // there is none. Kept verbatim through load and save.
  std::string provenance_json;

  // The identity INN of the given architecture around a circle of `radius` sketch units centred
  // at `centre` (the normalisation maps that circle onto the unit circle).
  static Model Identity(double radius, const Eigen::Vector2d& centre = Eigen::Vector2d::Zero(),
                        const InnArchitecture& architecture = InnArchitecture());
  // Checks sizes, the ranges above (and BaseSystemParams', InnArchitecture's), finiteness and
  // that X_WS is rigid (to 1e-9).
  bool IsValid(std::string* why) const;
};

// Writes the model as JSON through a temporary file renamed into place. Throws sddt::InputError.
void SaveModel(const Model& model, const std::string& path);
// Reads and validates a model file, including that its network maps the base cycle to usable
// points (as sddt::Policy checks); the error names the file and the offending field. A path
// that is not a regular file (a FIFO, /dev/stdin) is read up to Model::kMaxFileBytes.
Model LoadModel(const std::string& path);
std::string ModelToJsonString(const Model& model);
Model ModelFromJsonString(const std::string& text, const std::string& source_name);

}  // namespace sddt
