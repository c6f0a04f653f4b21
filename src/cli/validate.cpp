// sddt validate SKETCH [--json] [--max-gap FRACTION] [--no-repair]: is the sketch a simple closed
// curve the fit can reach, once the hand-drawing noise is repaired? Exit 0 admissible (possibly
// after the reported clean-up and repairs), 3 inadmissible, 1 unreadable.
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "command.hpp"
#include "sketch_input.hpp"
#include "sddt/admissibility.hpp"
#include "sddt/error.hpp"

namespace sddt::cli {
namespace {

Command SetupValidate(CLI::App& app) {
  struct Options {
    std::string sketch;
    bool json = false;
    AdmissibilityOptions admissibility;
  };
  auto options = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "validate",
      "Check that a sketch (CSV x,y or JSON {\"points\": ...}) is a simple closed curve");
  Input(sub->add_option("SKETCH", options->sketch,
                        "Sketch file (CSV or JSON points), scene JSON or silhouette image")
            ->required());
  sub->add_flag("--json", options->json, "Print the report as JSON");
  sub->add_option("--max-gap", options->admissibility.max_gap_fraction,
                  "Largest gap between the last and first point closed automatically, as a "
                  "fraction of the perimeter")
      ->capture_default_str()
      ->transform(NumberIn(0.0, 0.999));
  sub->add_option("--corner-angle", options->admissibility.corner_angle_deg,
                  "Turning angle (degrees) above which a corner is reported as sharp")
      ->capture_default_str()
      ->transform(NumberIn(1e-9, 180.0));
  sub->add_option("--neck", options->admissibility.neck_fraction,
                  "Report a narrow neck where the curve comes within this fraction of its size "
                  "of itself")
      ->capture_default_str()
      ->transform(NumberIn(0.0, 0.49));
  AddRepairOptions(sub, &options->admissibility.repair);
  sub->footer(
      "A hand-drawn stroke is repaired first (an overshoot trimmed at its closing crossing, "
      "negligible jitter loops cut off, hesitations merged, spikes removed, strokes joined); "
      "each repair is reported (\"repairs\" in --json) and --no-repair turns them off.\n"
      "Exit status: 0 admissible (possibly after the reported clean-up), 3 inadmissible, "
      "1 unreadable file.");
  return {sub, [options]() {
            const SketchInput input = LoadSketchInput(options->sketch);
            AdmissibilityReport report =
                CheckAdmissibility(input.points, options->admissibility, input.stroke_starts);
            // What the reader did (duplicates removed, outline extracted, pixels projected).
            report.warnings.insert(report.warnings.begin(), input.notes.begin(), input.notes.end());
            if (options->json) {
              nlohmann::ordered_json j = nlohmann::ordered_json::parse(report.ToJson());
              j["source"] = options->sketch;
              j["input"] = input.kind;
              std::cout << j.dump(2) << "\n";
            } else {
              std::cout << options->sketch << " (" << input.kind << ")\n" << report.ToText();
            }
            return report.admissible ? kExitOk : kExitInadmissible;
          }};
}

}  // namespace
SDDT_REGISTER_COMMAND(validate, SetupValidate);
}  // namespace sddt::cli
