// sddt eval MODEL SKETCH [--json]: the Hausdorff distance between the model's learned cycle
// (densely sampled) and the sketch polyline, both directed parts, the value normalised by the
// sketch's bounding-box diagonal, and the two witness points that realise it.
#include <iomanip>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "command.hpp"
#include "sketch_input.hpp"
#include "sddt/admissibility.hpp"
#include "sddt/evaluation.hpp"

namespace sddt::cli {
namespace {

Command SetupEval(CLI::App& app) {
  struct Options {
    std::string model, sketch, depth_mode = "plane";
    bool json = false;
    VerdictOptions verdict;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub =
      app.add_subcommand("eval", "Hausdorff distance between a model's learned cycle and a sketch");
  Input(sub->add_option("MODEL", o->model, "Model file")->required());
  Input(sub->add_option("SKETCH", o->sketch, "Sketch, scene JSON or silhouette image")->required());
  sub->add_option("--depth-mode", o->depth_mode, "Scene input: plane | z | range")
      ->capture_default_str();
  sub->add_option("--tolerance", o->verdict.max_hausdorff_normalised,
                  "Largest H, as a fraction of the bounding-box diagonal, of a good fit")
      ->transform(NumberIn(1e-9, 1.0))
      ->capture_default_str();
  sub->add_flag("--json", o->json, "Print JSON");
  return {sub, [o]() {
            const Model model = LoadModel(o->model);
            const SketchInput input = LoadSketchInput(o->sketch, ParseDepthMode(o->depth_mode));
            // The same clean-up as fit (closing a small gap, dropping duplicates) when it applies.
            const AdmissibilityReport report =
                CheckAdmissibility(input.points, {}, input.stroke_starts);
            const Eigen::Matrix2Xd& sketch = report.admissible ? report.cleaned : input.points;
            const CycleEvaluation e = EvaluateCycle(model, sketch);
            const Verdict verdict = JudgeCycle(e, o->verdict);
            if (o->json) {
              std::cout << nlohmann::json::parse(EvaluationJson(e, verdict, report.admissible))
                               .dump(2)
                        << "\n";
            } else {
              std::cout << std::setprecision(6) << "Hausdorff distance  " << e.hausdorff << " ("
                        << e.hausdorff_normalised << " of the bbox diagonal " << e.bbox_diagonal
                        << ")\n"
                        << "  sketch -> cycle   " << e.sketch_to_cycle << "\n"
                        << "  cycle -> sketch   " << e.cycle_to_sketch << "\n"
                        << "  witnesses         sketch (" << e.witness_sketch.x() << ", "
                        << e.witness_sketch.y() << "), cycle (" << e.witness_cycle.x() << ", "
                        << e.witness_cycle.y() << ")\n"
                        << "  cycle samples     " << e.cycle_samples << "\n"
                        << "  length ratio      " << e.length_ratio << " (cycle " << e.cycle_length
                        << ", sketch " << e.sketch_length << ")\n"
                        << "  max condition     " << e.max_condition << " (of J_F on the cycle)\n"
                        << "  verdict           " << ToString(verdict.verdict) << "\n";
              for (const std::string& reason : verdict.reasons)
                std::cout << "    " << reason << "\n";
              if (!report.admissible)
                std::cout << "  note: the sketch is not admissible (see sddt validate)\n";
            }
            return static_cast<int>(kExitOk);
          }};
}

}  // namespace
SDDT_REGISTER_COMMAND(eval, SetupEval);
}  // namespace sddt::cli
