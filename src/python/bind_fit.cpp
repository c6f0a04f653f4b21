// sddt.fit: validate, then Fit with the GIL released; the progress callable and Ctrl-C are served
// from the fit's own progress callback, which takes the GIL for the moment it needs it.
#include <algorithm>
#include <chrono>
#include <optional>

#include <nlohmann/json.hpp>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "sddt/error.hpp"
#include "sddt/fit.hpp"
#include "sddt/inn.hpp"

namespace sddt::python {
namespace {

py::dict IterationDict(const FitIteration& row) {
  py::dict d;
  d["iteration"] = row.iteration;
  d["time"] = row.time_in_seconds;
  d["stage"] = row.stage;
  d["objective"] = row.objective;
  d["max_distance"] = row.max_distance;
  d["hausdorff_normalised"] = row.hausdorff_normalised;
  return d;
}

template <typename T>
void SetIfGiven(const py::object& value, T* field, const char* name) {
  if (value.is_none()) return;
  try {
    *field = value.cast<T>();
  } catch (const py::cast_error&) {
    throw InputError(std::string(name) + ": expected a number, got " +
                     py::str(py::type::handle_of(value).attr("__name__")).cast<std::string>());
  }
}

py::tuple FitSketch(const py::object& sketch_value, const std::string& solver, std::uint64_t seed,
                    double max_time, const py::object& progress, const py::object& blocks,
                    const py::object& width, const py::object& depth, const py::object& fourier,
                    const py::object& samples, const py::object& cycle_samples,
                    int max_iterations, const py::object& regularization, double tolerance,
                    bool phases, bool coarse_to_fine, bool correspondence, bool fallback,
                    const py::object& threads, double max_gap, const py::object& repair) {
  const auto start = std::chrono::steady_clock::now();
  const SketchArgument sketch = ToSketchArgument(sketch_value);
  const AdmissibilityOptions admissibility = AdmissibilityArgument(max_gap, repair);
  FitOptions options;
  if (!StringToSolver(solver, &options.solver))
    throw InputError("solver: unknown solver '" + solver + "': expected one of " +
                     AvailableSolverNames());
  options.seed = seed;
  SetIfGiven(blocks, &options.architecture.blocks, "blocks");
  // An explicit block count is used as given (as `sddt fit --blocks`).
  if (!blocks.is_none()) options.grow_with_complexity = false;
  SetIfGiven(width, &options.architecture.width, "width");
  SetIfGiven(depth, &options.architecture.depth, "depth");
  SetIfGiven(fourier, &options.architecture.fourier_frequencies, "fourier");
  SetIfGiven(samples, &options.sketch_samples, "samples");
  SetIfGiven(cycle_samples, &options.cycle_samples, "cycle_samples");
  SetIfGiven(regularization, &options.regularization, "regularization");
  options.max_iterations = max_iterations;
  options.verdict.max_hausdorff_normalised = tolerance;
  options.phase_variables = phases;
  if (!coarse_to_fine) options.coarse_to_fine.clear();
  if (!correspondence) options.correspondence_blur.clear();
  options.fallback = fallback;
  if (!(max_time > 0)) throw InputError("max_time: expected a positive number of seconds");
  if (!threads.is_none()) {
    int n = 0;
    SetIfGiven(threads, &n, "threads");
    if (n < 1 || n > 1024) throw InputError("threads: expected 1 to 1024");
    SetDefaultInnThreads(n);
  }
  std::string why;
  if (!options.IsValid(&why)) throw InputError("fit options: " + why);

  AdmissibilityReport report;
  {
    py::gil_scoped_release release;
    report = CheckAdmissibility(sketch.input.points, admissibility, sketch.input.stroke_starts);
  }
  if (!report.admissible) {
    RaiseInadmissible(sketch.source + " is not an admissible sketch:\n" + report.ToText(),
                      ReportToPython(report, sketch));
  }
  const SurfaceSketch surface = SurfaceSketch::FromReport(report, sketch.input.X_WS, admissibility);

  // The callback runs on the fitting thread without the GIL; it takes it to check for Ctrl-C
  // (Python runs signal handlers only on the main thread: elsewhere this is a no-op) and to call
  // the user's progress. An exception there stops the fit and is raised after it.
  std::optional<py::error_already_set> pending;
  options.progress = [&](const FitIteration& row) {
    py::gil_scoped_acquire acquire;
    if (pending) return CallbackReturn::kStop;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (!progress.is_none()) {
        const py::object answer = progress(IterationDict(row));
        if (!answer.is_none() && !answer.cast<bool>()) return CallbackReturn::kStop;
      }
    } catch (py::error_already_set& e) {
      pending.emplace(std::move(e));
      return CallbackReturn::kStop;
    }
    return CallbackReturn::kContinue;
  };
  // max_time counts from the call, as `sddt fit --max-time` counts from the command's start.
  const double spent =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  options.max_time_in_seconds = std::max(1e-3, max_time - spent);
  FitSummary summary;
  Model model;
  {
    py::gil_scoped_release release;
    model = Fit(surface, options, &summary);
  }
  options.progress = nullptr;  // it refers to this frame's locals
  if (pending) {
    pending->restore();
    throw py::error_already_set();
  }
  if (!summary.IsSolutionUsable()) {
    throw Error("the fit failed; no model:\n" + summary.FullReport());
  }
  const std::string summary_text = summary.ToJson();
  nlohmann::json provenance;
  provenance["sketch"] = sketch.source;
  provenance["input_kind"] = sketch.input.kind;
  provenance["summary"] = nlohmann::json::parse(summary_text);
  provenance["summary"].erase("log");
  model.provenance_json = provenance.dump();
  if (summary.verdict == FitVerdict::kPoor) {
    std::string reasons;
    for (const std::string& reason : summary.verdict_reasons)
      reasons += (reasons.empty() ? "" : "; ") + reason;
    if (PyErr_WarnEx(Errors().poor_fit_warning.ptr(), ("poor fit: " + reasons).c_str(), 1) != 0)
      throw py::error_already_set();  // warnings turned into errors
  }
  return py::make_tuple(model, JsonToPython(summary_text));
}

}  // namespace

void RegisterFit(py::module_& m) {
  m.def("fit", &FitSketch, py::arg("sketch"), py::kw_only(), py::arg("solver") = "default",
        py::arg("seed") = 0, py::arg("max_time") = 120.0, py::arg("progress") = py::none(),
        py::arg("blocks") = py::none(), py::arg("width") = py::none(),
        py::arg("depth") = py::none(), py::arg("fourier") = py::none(),
        py::arg("samples") = py::none(), py::arg("cycle_samples") = py::none(),
        py::arg("max_iterations") = 0, py::arg("regularization") = py::none(),
        py::arg("tolerance") = 0.01, py::arg("phases") = true, py::arg("coarse_to_fine") = true,
        py::arg("correspondence") = true, py::arg("fallback") = true,
        py::arg("threads") = py::none(), py::arg("max_gap") = 0.05, py::arg("repair") = true,
        R"(Validates a sketch, then fits an orbitally stable policy whose limit cycle traces it.

The same fit as `sddt fit` (the same options give the same model, bit for bit, for the same
seed). The GIL is released while solving, so fits in several Python threads run in parallel;
Ctrl-C (on the main thread) stops the fit and raises KeyboardInterrupt.

Args:
    sketch: a Sketch (read_sketch), an (N, 2) array or a list of (N_i, 2) strokes.
    solver: "default", "ipopt", "nlopt-mma", "nlopt-ccsaq", "nlopt-slsqp", "nlopt-auglag",
        "lbfgs-smooth", "adam", "smooth+ipopt" or "smooth+mma" (those this build has).
    seed: seed of the initial weights.
    max_time: wall-time budget in seconds, from the call.
    progress: called after every iteration with a dict {"iteration", "time", "stage",
        "objective", "max_distance", "hausdorff_normalised" (-1 when not computed)};
        returning False stops the fit (the best model so far is returned).
    blocks, width, depth, fourier: the network (default 8 blocks, more for intricate
        sketches; an explicit blocks is used as given).
    samples, cycle_samples: sketch samples n and base-cycle samples m (default from the
        sketch's complexity).
    max_iterations: evaluation budget of the staged fit (0: the solver's default).
    regularization: weight of the identity regulariser.
    tolerance: largest H / bounding-box diagonal of a good fit.
    phases, coarse_to_fine, correspondence, fallback: the stages of the default schedule
        (False: as --no-phases, --no-coarse-to-fine, --no-correspondence, --no-fallback).
    threads: threads of the network's batched passes, for this and later fits in the process
        (default: all cores); the result is identical for any count.
    max_gap, repair: as sddt.validate.

Returns:
    (model, summary): an sddt.Model and the summary dict of `sddt fit --json` ("termination",
    "hausdorff_normalised", "verdict", "verdict_reasons", "log", ...).

Raises:
    sddt.InadmissibleSketch (its .report is the validate report) for a sketch that is not a
    simple closed curve; sddt.InputError for bad arguments; sddt.Error when the fit fails.
    A poor verdict is a PoorFitWarning, with the model still returned.)");
}

}  // namespace sddt::python
