#pragma once
// The bodies of the libFuzzer targets, shared with the corpus replay test (camera_io_test.cpp), so
// every corpus file (and every crash kept as a regression) also runs in the ordinary test suite.
// Contract checked: a reader either returns a valid, finite result or throws sddt::Error; any other
// exception escapes and is reported as a crash; so are a NaN or an invalid camera.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "sddt/camera.hpp"
#include "sddt/error.hpp"
#include "sddt/projector.hpp"
#if __has_include("sddt/sketch.hpp")
#include "sddt/sketch.hpp"
#define SDDT_FUZZ_HAVE_SKETCH 1
#endif

namespace sddt::fuzz {

inline void Check(bool condition) {
  if (!condition) std::abort();
}

// Scene JSON, then every depth mode on what was read.
inline void FuzzScene(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  Scene scene;
  try {
    scene = ReadSceneText(text, "fuzz.json");  // no base_dir: never opens a camera_file
  } catch (const Error&) {
    return;
  }
  std::string why;
  Check(scene.camera.IsValid(&why));
  Check(scene.pixels.cols() > 0 && scene.pixels.allFinite());
  for (DepthMode mode : {DepthMode::kPlane, DepthMode::kZ, DepthMode::kRange}) {
    try {
      const Projection p = ProjectPixels(scene, mode);
      Check(p.p_W.allFinite() && p.surface_points.allFinite() && p.X_WS.matrix().allFinite());
      Check(p.surface_points.cols() == scene.pixels.cols());
    } catch (const Error&) {
    }
  }
}

// Camera files; the first byte picks the format (and the name used for detection).
inline void FuzzCamera(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return;
  static const char* const kNames[] = {"fuzz.yaml", "fuzz.yml", "fuzz.xml", "fuzz.json", "fuzz"};
  static const CameraFileFormat kFormats[] = {
      CameraFileFormat::kRosYaml, CameraFileFormat::kOpenCvYaml, CameraFileFormat::kOpenCvXml,
      CameraFileFormat::kSceneJson, CameraFileFormat::kAuto};
  const int which = data[0] % 5;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    const PinholeCamera camera = ReadCameraText(text, kNames[which], kFormats[which]);
    std::string why;
    Check(camera.IsValid(&why));
  } catch (const Error&) {
  }
}

#ifdef SDDT_FUZZ_HAVE_SKETCH
// Sketch CSV (first byte even) or JSON (odd); a first byte of 3 mod 4 sniffs the format as
// ReadSketch and the command line do (ReadSketchText).
inline void FuzzSketch(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  std::istringstream in(text);
  try {
    const Sketch sketch = data[0] % 4 == 3    ? ReadSketchText(text, "fuzz")
                          : data[0] % 2 == 0 ? ReadSketchCsv(in, "fuzz.csv")
                                             : ReadSketchJson(in, "fuzz.json");
    Check(sketch.points.cols() > 0 && sketch.points.allFinite());
  } catch (const Error&) {
  }
}
#endif

}  // namespace sddt::fuzz
