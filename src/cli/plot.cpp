// sddt plot MODEL [--sketch S] [--kind cycles|field|transport|circles|trajectories|all] -o OUT.png
//                 [--width W --height H]: the paper's figures of a model, rendered with OpenCV.
#include <iostream>
#include <memory>

#include "command.hpp"
#include "sketch_input.hpp"
#include "sddt/admissibility.hpp"
#include "sddt/plot.hpp"

namespace sddt::cli {
namespace {

Command SetupPlot(CLI::App& app) {
  struct Options {
    std::string model, sketch, output, kind = "cycles", depth_mode = "plane", title;
    int width = 0, height = 0;
    PlotOptions plot;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("plot", "Render the paper's figures of a model as a PNG");
  Input(sub->add_option("MODEL", o->model, "Model file")->required());
  Input(sub->add_option("--sketch", o->sketch, "Target sketch, scene JSON or silhouette image"));
  sub->add_option("--kind", o->kind, "cycles | field | transport | circles | trajectories | all")
      ->check(CLI::IsMember({"cycles", "field", "transport", "circles", "trajectories", "all"}))
      ->capture_default_str();
  Output(sub->add_option("-o,--output", o->output, "Image to write (PNG)")->required());
  sub->add_option("--width", o->width, "Width in pixels (default 900, 1800 for all)")
      ->transform(IntegerIn(200, 20000));
  sub->add_option("--height", o->height, "Height in pixels (default 900, 1200 for all)")
      ->transform(IntegerIn(200, 20000));
  sub->add_option("--title", o->title, "Title of the `all` contact sheet");
  sub->add_option("--seed", o->plot.seed, "Seed of the trajectory starts")
      ->transform(AnyInteger<std::uint64_t>())
      ->capture_default_str();
  sub->add_option("--depth-mode", o->depth_mode, "Scene input: plane | z | range")
      ->capture_default_str();
  return {sub, [o]() {
            PlotOptions options = o->plot;
            options.kind = PlotKindFromString(o->kind);
            const bool sheet = options.kind == PlotKind::kAll;
            options.width = o->width > 0 ? o->width : sheet ? 1800 : 900;
            options.height = o->height > 0 ? o->height : sheet ? 1200 : 900;
            options.title = o->title;
            const Model model = LoadModel(o->model);
            Eigen::Matrix2Xd sketch(2, 0);
            if (!o->sketch.empty()) {
              const SketchInput input = LoadSketchInput(o->sketch, ParseDepthMode(o->depth_mode));
              // The same clean-up as fit and eval (closing a small gap, dropping duplicates).
              const AdmissibilityReport report =
                  CheckAdmissibility(input.points, {}, input.stroke_starts);
              sketch = report.admissible ? report.cleaned : input.points;
            }
            const Plot plot = RenderPlot(model, sketch, options);
            WriteImage(plot.image, o->output);
            std::cout << "wrote " << o->output << " (" << o->kind << ", " << plot.image.width << "x"
                      << plot.image.height << ")\n";
            return static_cast<int>(kExitOk);
          }};
}

}  // namespace
SDDT_REGISTER_COMMAND(plot, SetupPlot);
}  // namespace sddt::cli
