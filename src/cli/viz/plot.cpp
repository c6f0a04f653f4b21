// sddt plot MODEL [--sketch S] [--kind cycles|field|transport|circles|trajectories|all] -o OUT.png
//                 [--width W --height H]: the paper's figures of a model, rendered with OpenCV;
// --kind robot --execution RUN.json --robot panda|URDF [--base ...]: an arm's run of `sddt execute`.
#include <iostream>
#include <memory>

#include "command.hpp"
#include "helper_programs.hpp"
#include "robot_input.hpp"
#include "sketch_input.hpp"
#include "sddt/admissibility.hpp"
#include "sddt/error.hpp"
#include "sddt/plot.hpp"

namespace sddt::cli {
namespace {

struct Options {
  std::string model, sketch, output, kind = "cycles", depth_mode = "plane", title;
  int width = 0, height = 0;
  PlotOptions plot;
  std::string execution;
  ArmArguments arm;
};

Eigen::Matrix2Xd LoadCleanSketch(const Options& o) {
  Eigen::Matrix2Xd sketch(2, 0);
  if (!o.sketch.empty()) {
    const SketchInput input = LoadSketchInput(o.sketch, ParseDepthMode(o.depth_mode));
    // The same clean-up as fit and eval (closing a small gap, dropping duplicates).
    const AdmissibilityReport report = CheckAdmissibility(input.points, {}, input.stroke_starts);
    sketch = report.admissible ? report.cleaned : input.points;
  }
  return sketch;
}

// --kind robot: the run, the arm drawn at five instants through its forward kinematics.
int PlotRobot(const Options& o) {
  if (o.execution.empty() || o.arm.robot.empty()) {
    throw InputError("--kind robot needs --execution RUN.json and --robot (the arm of the run)");
  }
  const Model model = LoadModel(o.model);
  const ExecutionFile file = ReadExecutionFile(o.execution);
  const Arm arm = MakeArm(o.arm);
  if (file.joint_names != arm.joint_names()) {
    throw InputError(o.execution + ": its joints are not those of " + arm.name() +
                     " (run `sddt plot` with the --robot of `sddt execute`)");
  }
  if (file.time_s.size() < 2) throw InputError(o.execution + ": the run has fewer than 2 points");
  RobotRun run;
  run.joint_names = file.joint_names;
  run.time_s = file.time_s;
  run.positions = file.positions;
  run.tool_path_W = file.tool_path_W;
  run.q_min = arm.limits().q_min;
  run.q_max = arm.limits().q_max;
  ArmWorkspace ws = arm.MakeWorkspace();
  const Eigen::Index last = file.time_s.size() - 1;
  for (int i = 0; i < 5; ++i) {
    const Eigen::Index k = last * i / 4;
    run.arm_W.push_back(arm.FrameOrigins(file.positions.col(k), ws));
    run.arm_times_s.push_back(file.time_s[k]);
  }
  PlotOptions options = o.plot;
  options.width = o.width > 0 ? o.width : 1200;
  options.height = o.height > 0 ? o.height : 1000;
  const Plot plot = RenderRobotPlot(model, LoadCleanSketch(o), run, options);
  WriteImage(plot.image, o.output);
  std::cout << "wrote " << o.output << " (robot, " << plot.image.width << "x" << plot.image.height
            << ")\n";
  return kExitOk;
}

Command SetupPlot(CLI::App& app) {
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("plot", HelperDescription("plot"));
  Input(sub->add_option("MODEL", o->model, "Model file")->required());
  Input(sub->add_option("--sketch", o->sketch, "Target sketch, scene JSON or silhouette image"));
  sub->add_option("--kind", o->kind,
                  "cycles | field | transport | circles | trajectories | all | robot (a run of "
                  "`sddt execute`: --execution and the arm's options)")
      ->check(CLI::IsMember({"cycles", "field", "transport", "circles", "trajectories", "all",
                             "robot"}))
      ->capture_default_str();
  Input(sub->add_option("--execution", o->execution,
                        "--kind robot: the JSON `sddt execute` wrote (run with the same arm "
                        "options)"));
  AddArmOptions(sub, &o->arm, false);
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
            if (o->kind == "robot") return PlotRobot(*o);
            PlotOptions options = o->plot;
            options.kind = PlotKindFromString(o->kind);
            const bool sheet = options.kind == PlotKind::kAll;
            options.width = o->width > 0 ? o->width : sheet ? 1800 : 900;
            options.height = o->height > 0 ? o->height : sheet ? 1200 : 900;
            options.title = o->title;
            const Model model = LoadModel(o->model);
            const Eigen::Matrix2Xd sketch = LoadCleanSketch(*o);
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
