#include "sddt/sketch_input.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "sddt/input_file.hpp"
#include "sddt/silhouette.hpp"
#include "sddt/sketch.hpp"

namespace sddt {
namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool HasImageExtension(const std::string& path) {
  const std::string p = Lower(path);
  // The formats the image reader decodes (sddt/silhouette.hpp), PNM included.
  for (const char* ext : {".png", ".jpg", ".jpeg", ".bmp", ".gif", ".tif", ".tiff", ".webp", ".pbm",
                          ".pgm", ".ppm", ".pnm"}) {
    const std::string e(ext);
    if (p.size() >= e.size() && p.compare(p.size() - e.size(), e.size(), e) == 0) return true;
  }
  return false;
}

// A scene JSON names a camera and pixels; a sketch JSON has "points".
bool LooksLikeScene(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos || text[first] != '{') return false;
  return text.find("\"pixels\"") != std::string::npos &&
         (text.find("\"camera\"") != std::string::npos ||
          text.find("\"camera_file\"") != std::string::npos);
}

}  // namespace

SketchInput LoadSketchInput(const std::string& path, DepthMode depth) {
  SketchInput input;
  if (HasImageExtension(path)) {
    const Outline outline = ExtractSilhouette(path);
    input.points = outline.points;
    input.kind = "image";
    input.notes.push_back("outlined " + std::to_string(outline.points.cols()) + " points from " +
                          path + " (" + outline.mask_source + " mask)");
    if (outline.holes > 0) {
      input.notes.push_back("ignored " + std::to_string(outline.holes) + " hole(s) in the shape");
    }
    return input;
  }
  // Read once, with the input bound (a FIFO or /dev/stdin can be read only once).
  const std::string text = ReadInputFile(path, InputFileKind::kSketch);
  if (LooksLikeScene(text)) {
    const std::string dir = std::filesystem::path(path).parent_path().string();
    const Scene scene = ReadSceneText(text, path, dir.empty() ? std::string(".") : dir);
    const Projection projection = ProjectPixels(scene, depth);
    input.points = projection.surface_points;
    input.X_WS = projection.X_WS;
    input.kind = "scene";
    input.notes.push_back("projected " + std::to_string(scene.pixels.cols()) + " pixels of " +
                          path + " onto the surface (" + DepthModeName(depth) + " depth)");
    return input;
  }
  Sketch sketch = ReadSketchText(text, path);
  input.points = sketch.points;
  input.kind = "sketch";
  input.notes = sketch.notes;
  input.stroke_starts = sketch.stroke_starts;
  if (!sketch.stroke_starts.empty()) {
    input.notes.push_back("read " + std::to_string(sketch.stroke_starts.size() + 1) +
                          " strokes from " + path);
  }
  return input;
}

}  // namespace sddt
