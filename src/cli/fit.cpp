// sddt fit SKETCH [--solver ...] [--blocks K --width W --depth D] [--seed S] [--max-time SEC]
//                 [--samples N] [--threads N] -o MODEL.json
// Validates first (an inadmissible sketch is refused with the validate report, exit 3), fits with
// progress on a terminal, writes the model only on success, prints the brief summary (--json: the
// full summary).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "sddt/atomic_file.hpp"
#include "command.hpp"
#include "sketch_input.hpp"
#include "sddt/admissibility.hpp"
#include "sddt/fit.hpp"
#include "sddt/inn.hpp"
#include "sddt/polyline_distance.hpp"
#include "sddt/sketch.hpp"

namespace sddt::cli {
namespace {

struct FitCliOptions {
  std::string sketch, output, summary_path, depth_mode = "plane", solver = "default";
  FitOptions fit;
  double max_gap = 0.05;
  StrokeRepairOptions repair;
  bool json = false, quiet = false, no_phases = false, no_coarse_to_fine = false, strict = false,
       no_correspondence = false, no_fallback = false;
  CLI::Option* blocks_option = nullptr;
  int threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
};

Command SetupFit(CLI::App& app) {
  auto o = std::make_shared<FitCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "fit", "Fit an orbitally stable policy whose limit cycle traces the sketch");
  Input(sub->add_option("SKETCH", o->sketch,
                        "Sketch (CSV x,y or JSON points), scene JSON (projected first) or "
                        "silhouette image (outlined first)")
            ->required());
  Output(sub->add_option("-o,--output", o->output, "Model file to write (only on success)")
             ->required());
  sub->add_option("--solver", o->solver, "One of: " + AvailableSolverNames())
      ->capture_default_str();
  o->blocks_option =
      sub->add_option("--blocks", o->fit.architecture.blocks,
                      "Coupling blocks (default: 8, more for intricate sketches, up to 16)")
          ->transform(IntegerIn(1, 256));
  sub->add_option("--width", o->fit.architecture.width, "Hidden units per subnet layer")
      ->transform(IntegerIn(1, 4096))
      ->capture_default_str();
  sub->add_option("--depth", o->fit.architecture.depth, "Hidden layers per subnet")
      ->transform(IntegerIn(1, 16))
      ->capture_default_str();
  sub->add_option("--fourier", o->fit.architecture.fourier_frequencies,
                  "Fourier frequencies of the subnet inputs")
      ->transform(IntegerIn(0, 64))
      ->capture_default_str();
  sub->add_option("--seed", o->fit.seed, "Seed of the initial weights")
      ->transform(AnyInteger<std::uint64_t>())
      ->capture_default_str();
  sub->add_option("--max-time", o->fit.max_time_in_seconds,
                  "Wall-time budget in seconds, from the command's start: reading and "
                  "validating the sketch (not interrupted; about 1.5 s per million points), then "
                  "the fit, which starts no evaluation the rest of the budget cannot hold; the "
                  "learned cycle's exact evaluation and the model's writing follow it (a "
                  "fraction of a second: sketches of more than " +
                      std::to_string(kDenseSketchVertices) +
                      " points are first simplified to a millionth of their diagonal)")
      ->transform(PositiveNumber())
      ->capture_default_str();
  sub->add_option("--threads", o->threads,
                  "Threads of the network's batched passes (default: all cores); the fit is "
                  "identical for any count")
      ->transform(IntegerIn(1, 1024))
      ->capture_default_str();
  sub->add_option("--max-iterations", o->fit.max_iterations,
                  "Evaluation budget of the whole staged fit; 0: the solver's default")
      ->transform(IntegerIn(0, std::numeric_limits<int>::max()))
      ->capture_default_str();
  sub->add_option("--samples", o->fit.sketch_samples,
                  "Sketch samples n (arc-length resampling; default: 100 per bbox diagonal of "
                  "perimeter, 256 to 2048)")
      ->transform(IntegerIn(8, 100000));
  sub->add_option("--cycle-samples", o->fit.cycle_samples, "Base-cycle samples m (default: n)")
      ->transform(IntegerIn(8, 100000));
  sub->add_option("--regularization", o->fit.regularization, "Weight of the identity regulariser")
      ->transform(NonNegativeNumber())
      ->capture_default_str();
  sub->add_flag("--no-coarse-to-fine", o->no_coarse_to_fine,
                "Fit the sketch itself from the start (no blurred first stages)");
  sub->add_flag("--no-correspondence", o->no_correspondence,
                "Skip the first stages that fit F by least squares to the sketch in arc-length "
                "order (they keep narrow channels and thin lobes from folding)");
  sub->add_flag("--no-fallback", o->no_fallback,
                "After a poor verdict, do not rerun the fit with the fallback schedules (a longer "
                "finish, correspondence targets spaced along the blurred curves, a finer "
                "continuation on a larger network, then that with more least-squares evaluations "
                "and respaced cycle samples, then that on wider subnets, twice)");
  sub->add_flag("--no-phases", o->no_phases,
                "Re-assign sketch phases to the nearest cycle sample instead of optimising them");
  sub->add_option("--max-gap", o->max_gap, "Largest closing gap, as a fraction of the perimeter")
      ->transform(NumberIn(0.0, 1.0))
      ->capture_default_str();
  AddRepairOptions(sub, &o->repair);
  sub->add_option("--depth-mode", o->depth_mode, "Scene input: plane | z | range")
      ->capture_default_str();
  sub->add_option("--tolerance", o->fit.verdict.max_hausdorff_normalised,
                  "Largest H, as a fraction of the bounding-box diagonal, of a good fit")
      ->transform(NumberIn(1e-9, 1.0))
      ->capture_default_str();
  sub->add_flag("--strict", o->strict,
                "A poor fit (H above --tolerance, a cycle more than 10 % longer or shorter than "
                "the sketch, or a folded map) exits 4 and writes no model");
  Output(sub->add_option("--summary", o->summary_path,
                         "Also write the full summary as JSON to this file"));
  sub->add_flag("--json", o->json, "Print the full summary as JSON");
  sub->add_flag("-q,--quiet", o->quiet, "No progress output");
  return {sub, [o]() {
            const auto command_start = std::chrono::steady_clock::now();
            SetDefaultInnThreads(o->threads);
            const SketchInput input = LoadSketchInput(o->sketch, ParseDepthMode(o->depth_mode));
            AdmissibilityOptions admissibility;
            admissibility.max_gap_fraction = o->max_gap;
            admissibility.repair = o->repair;
            const AdmissibilityReport report =
                CheckAdmissibility(input.points, admissibility, input.stroke_starts);
            if (!report.admissible) {
              std::cerr << "sddt fit: " << o->sketch << " is not an admissible sketch:\n"
                        << report.ToText();
              return static_cast<int>(kExitInadmissible);
            }
            // The one validation: the fit takes this sketch as validated here.
            const SurfaceSketch surface_sketch =
                SurfaceSketch::FromReport(report, input.X_WS, admissibility);
            FitOptions options = o->fit;
            if (!StringToSolver(o->solver, &options.solver)) {
              std::cerr << "sddt fit: unknown solver '" << o->solver
                        << "': expected one of " << AvailableSolverNames() << "\n";
              return static_cast<int>(kExitUsage);
            }
            options.phase_variables = !o->no_phases;
            if (o->no_coarse_to_fine) options.coarse_to_fine.clear();
            if (o->no_correspondence) options.correspondence_blur.clear();
            if (o->no_fallback) options.fallback = false;
            // An explicit block count is used as given.
            if (o->blocks_option->count() > 0) options.grow_with_complexity = false;
            std::string why;
            if (!options.IsValid(&why)) {
              std::cerr << "sddt fit: " << why << "\n";
              return static_cast<int>(kExitUsage);
            }
            const Eigen::Matrix2Xd& sketch = report.cleaned;
            const double scale = NormaliseSketch(sketch).scale;
            const double diagonal = BoundingBoxDiagonal(sketch);
            const bool tty = isatty(fileno(stderr)) != 0;
            if (!o->quiet) {
              for (const auto& note : input.notes) std::cerr << "sddt fit: " << note << "\n";
              for (const auto& w : report.warnings) std::cerr << "sddt fit: warning: " << w << "\n";
              const FitSize size = ChooseFitSize(sketch, options);
              std::cerr << "sddt fit: " << sketch.cols() << " points (complexity "
                        << size.complexity << "), solver " << ToString(options.solver) << ", "
                        << size.architecture.Describe() << ", n = " << size.sketch_samples
                        << ", m = " << size.cycle_samples << "\n";
              double last_print = -1.0;
              options.progress = [=](const FitIteration& row) mutable {
                // On a terminal: one line rewritten in place; in a log: a line per second.
                if (!tty && row.time_in_seconds - last_print < 1.0) {
                  return CallbackReturn::kContinue;
                }
                last_print = row.time_in_seconds;
                char line[200];
                std::snprintf(line, sizeof line,
                              "iter %5d  %-22s  max distance %.4g (%.4f of bbox)  %6.2f s",
                              row.iteration, row.stage.c_str(), row.max_distance * scale,
                              row.max_distance * scale / diagonal, row.time_in_seconds);
                std::cerr << (tty ? "\r" : "") << line << (tty ? "\033[K" : "\n") << std::flush;
                return CallbackReturn::kContinue;
              };
            }
            // --max-time counts from the start of the command: reading and validating a large
            // sketch come out of the fit's budget.
            const double spent = std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                                               command_start)
                                     .count();
            options.max_time_in_seconds = std::max(1e-3, o->fit.max_time_in_seconds - spent);
            FitSummary summary;
            Model model = Fit(surface_sketch, options, &summary);
            if (!o->quiet && tty) std::cerr << "\n";
            if (!o->summary_path.empty())
              WriteFileAtomically(o->summary_path, summary.ToJson() + "\n");
            if (!summary.IsSolutionUsable()) {
              std::cerr << summary.FullReport();
              std::cerr << "sddt fit: the fit failed; no model was written\n";
              return static_cast<int>(kExitFailure);
            }
            if (summary.verdict == FitVerdict::kPoor) {
              for (const std::string& reason : summary.verdict_reasons) {
                std::cerr << "sddt fit: warning: poor fit: " << reason << "\n";
              }
              if (o->strict) {
                std::cerr << "sddt fit: --strict: the fit is poor; no model was written\n";
                if (o->json) std::cout << summary.ToJson() << "\n";
                return static_cast<int>(kExitPoorFit);
              }
            }
            nlohmann::json provenance;
            provenance["sketch"] = o->sketch;
            provenance["input_kind"] = input.kind;
            provenance["summary"] = nlohmann::json::parse(summary.ToJson());
            provenance["summary"].erase("log");
            model.provenance_json = provenance.dump();
            SaveModel(model, o->output);
            if (o->json) {
              std::cout << summary.ToJson() << "\n";
            } else {
              std::cout << summary.BriefReport() << "\n";
            }
            return static_cast<int>(kExitOk);
          }};
}

}  // namespace
SDDT_REGISTER_COMMAND(fit, SetupFit);
}  // namespace sddt::cli
