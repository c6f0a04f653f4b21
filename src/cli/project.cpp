// sddt project --scene SCENE [--camera FILE] --depth plane|z|range -o OUT.json|OUT.csv: pixels of a
// sketch drawn on a camera image -> points on the physical surface and sketch coordinates in the
// surface frame (see include/sddt/projector.hpp).
#include <cctype>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "sddt/atomic_file.hpp"
#include "command.hpp"
#include "sddt/error.hpp"
#include "sddt/projector.hpp"

namespace sddt::cli {
namespace {

std::string LowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

Command SetupProject(CLI::App& app) {
  struct Options {
    std::string scene;
    std::string camera;
    std::string depth = "plane";
    std::string output;
  };
  auto options = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "project",
      "Project the pixels of a scene onto the surface (ray-plane, z-depth or range) and write the "
      "sketch in the surface frame");
  Input(sub->add_option("--scene", options->scene,
                        "Scene JSON: camera (or camera_file), plane, pixels, depth_z, range")
            ->required());
  Input(sub->add_option("--camera", options->camera,
                        "Camera intrinsics file replacing the scene's (scene JSON, ROS camera_info "
                        "YAML, OpenCV calibration YAML/XML); the pose stays in the scene"));
  sub->add_option("--depth", options->depth,
                  "plane: intersect rays with the scene's plane; z: per-pixel z-depth (depth_z); "
                  "range: per-pixel distance along the ray (range)")
      ->check(CLI::IsMember({"plane", "z", "range"}))
      ->capture_default_str();
  Output(sub->add_option("-o,--output", options->output,
                         "OUT.json ({world_points, surface_points, points, T_world_surface, ...}) "
                         "or OUT.csv (sketch x,y)")
             ->required());
  return {
      sub, [options]() {
        const std::string ext = LowerExtension(options->output);
        if (ext != ".json" && ext != ".csv") {
          throw InputError(options->output + ": expected an output file ending in .json or .csv");
        }
        const Scene scene = ReadScene(
            options->scene,
            options->camera.empty() ? std::nullopt : std::optional<std::string>(options->camera));
        const DepthMode mode = ParseDepthMode(options->depth);
        Projection projection;
        try {
          projection = ProjectPixels(scene, mode);
        } catch (const InputError& e) {
          throw InputError(options->scene + ": " + e.what());
        }
        WriteFileAtomically(options->output, ext == ".csv"
                                                 ? ProjectionToCsv(projection)
                                                 : ProjectionToJson(projection, scene, mode));
        std::cout << "wrote " << options->output << ": " << projection.p_W.cols()
                  << " points, depth " << DepthModeName(mode) << ", plane "
                  << (projection.plane_was_fitted ? "fitted" : "from the scene")
                  << ", max distance to the plane " << projection.max_distance_to_plane << "\n";
        return kExitOk;
      }};
}

}  // namespace
SDDT_REGISTER_COMMAND(project, SetupProject);
}  // namespace sddt::cli
