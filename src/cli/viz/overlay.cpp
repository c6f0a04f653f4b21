// sddt overlay MODEL --scene SCENE -o OUT.png [--image IMG]: the learned cycle and a rollout
// projected into the scene's camera image (cv::projectPoints, distortion included) over the
// user's sketch, so the user sees what the robot will do from the view they drew on.
#include <iostream>
#include <memory>

#include "command.hpp"
#include "helper_programs.hpp"
#include "robot_input.hpp"
#include "sddt/plot.hpp"

namespace sddt::cli {
namespace {

Command SetupOverlay(CLI::App& app) {
  struct Options {
    std::string model, scene, output, image, camera, execution;
    OverlayOptions overlay;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("overlay", HelperDescription("overlay"));
  Input(sub->add_option("MODEL", o->model, "Model file (its X_WS places the cycle in the world)")
            ->required());
  Input(sub->add_option("--scene", o->scene, "Scene JSON (camera, plane, the sketch's pixels)")
            ->required());
  Output(sub->add_option("-o,--output", o->output, "Image to write (PNG)")->required());
  Input(sub->add_option("--image", o->image, "Camera image to draw on (the camera's size)"));
  Input(sub->add_option("--camera", o->camera, "Camera file replacing the scene's intrinsics"));
  sub->add_option("--rollout-periods", o->overlay.rollout_periods,
                  "Duration of the rollout in periods (0: none)")
      ->transform(NonNegativeNumber())
      ->capture_default_str();
  Input(sub->add_option("--execution", o->execution,
                        "A run of `sddt execute` (its JSON): its tool path is drawn instead of "
                        "the rollout"));
  return {sub, [o]() {
            const Model model = LoadModel(o->model);
            if (!o->execution.empty()) {
              o->overlay.tool_path_W = ReadExecutionFile(o->execution).tool_path_W;
            }
            const Scene scene =
                o->camera.empty() ? ReadScene(o->scene) : ReadScene(o->scene, o->camera);
            std::optional<Image> background;
            if (!o->image.empty()) background = ReadImage(o->image);
            const Image image = RenderOverlay(model, scene, background, o->overlay);
            WriteImage(image, o->output);
            std::cout << "wrote " << o->output << " (" << image.width << "x" << image.height
                      << ")\n";
            return static_cast<int>(kExitOk);
          }};
}

}  // namespace
SDDT_REGISTER_COMMAND(overlay, SetupOverlay);
}  // namespace sddt::cli
