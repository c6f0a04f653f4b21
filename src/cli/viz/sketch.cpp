// sddt sketch --scene SCENE [--image IMG] [-o DIR]: the interactive sketch window. Draw a closed
// stroke on the camera image; Enter projects it onto the scene's plane, validates and fits it
// (a short fit), and overlays the learned cycle; `s` saves DIR/sketch.csv (surface units),
// DIR/model.json and DIR/overlay.png; `r` restarts; Esc quits.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command.hpp"
#include "helper_programs.hpp"
#include "sddt/camera.hpp"
#include "sddt/error.hpp"
#include "sddt/input_file.hpp"
#include "sddt/plot.hpp"

namespace sddt::cli {
namespace {

// A scene for drawing needs only the camera and the plane: the scene reader insists on pixels,
// so a scene without them gets one placeholder pixel (the window replaces them by the stroke).
Scene ReadDrawingScene(const std::string& path, const std::string& camera_path) {
  const std::string text = ReadInputFile(path, InputFileKind::kScene);
  // dump() recurses once per level: deeper values are dropped while parsing, and the scene reader
  // then refuses the original text for its nesting.
  bool deep = false;
  nlohmann::json j = nlohmann::json::parse(
      text,
      [&deep](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
        deep = deep || depth > 100;
        return !deep;
      },
      false);
  if (j.is_object() && (!j.contains("pixels") || (j["pixels"].is_array() && j["pixels"].empty())))
    j["pixels"] = nlohmann::json::array({nlohmann::json::array({0.0, 0.0})});
  const std::string fixed = j.is_discarded() || deep ? text : j.dump();
  std::optional<PinholeCamera> intrinsics;
  if (!camera_path.empty()) intrinsics = ReadCameraFile(camera_path);
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return ReadSceneText(fixed, path, dir.empty() ? "." : dir, intrinsics);
}

Command SetupSketch(CLI::App& app) {
  struct Options {
    std::string scene, image, output = ".", camera, solver = "default";
    SketchWindowOptions window;
    bool quiet = false;
  };
  auto o = std::make_shared<Options>();
  // Short by default: the user waits in front of the window.
  o->window.fit.max_time_in_seconds = 20.0;
  o->window.fit.architecture.blocks = 6;
  o->window.fit.architecture.width = 24;
  CLI::App* sub = app.add_subcommand("sketch", HelperDescription("sketch"));
  Input(sub->add_option("--scene", o->scene, "Scene JSON (camera and plane; its pixels are ignored)")
            ->required());
  Input(sub->add_option("--image", o->image, "Camera image to draw on (the camera's size)"));
  Input(sub->add_option("--camera", o->camera, "Camera file replacing the scene's intrinsics"));
  OutputDirectory(
      sub->add_option("-o,--output", o->output, "Directory for sketch.csv, model.json, overlay.png")
          ->capture_default_str(),
      {"sketch.csv", "model.json", "overlay.png"});
  sub->add_option("--max-time", o->window.fit.max_time_in_seconds, "Fit time budget, seconds")
      ->transform(PositiveNumber())
      ->capture_default_str();
  sub->add_option("--solver", o->solver, "Fit solver, one of: " + AvailableSolverNames())
      ->capture_default_str();
  sub->add_option("--blocks", o->window.fit.architecture.blocks, "Coupling blocks")
      ->transform(IntegerIn(1, 256))
      ->capture_default_str();
  sub->add_option("--width", o->window.fit.architecture.width, "Hidden units per subnet layer")
      ->transform(IntegerIn(1, 4096))
      ->capture_default_str();
  sub->add_option("--seed", o->window.fit.seed, "Seed of the initial weights")
      ->transform(AnyInteger<std::uint64_t>())
      ->capture_default_str();
  sub->add_flag("-q,--quiet", o->quiet, "No status lines on stdout");
  return {sub, [o]() {
            SketchWindowOptions window = o->window;
            if (!StringToSolver(o->solver, &window.fit.solver)) {
              std::cerr << "sddt sketch: unknown solver '" << o->solver << "': expected one of "
                        << AvailableSolverNames() << "\n";
              return static_cast<int>(kExitUsage);
            }
            window.scene = ReadDrawingScene(o->scene, o->camera);
            if (!o->image.empty()) window.image = ReadImage(o->image);
            window.output_dir = o->output;
            window.verbose = !o->quiet;
            return RunSketchWindow(window);
          }};
}

}  // namespace
SDDT_REGISTER_COMMAND(sketch, SetupSketch);
}  // namespace sddt::cli
