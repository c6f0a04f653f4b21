// sddt bench DATASET_DIR --solvers a,b [--jobs N] [--shard i/k] [--repeat R] [--max-time SEC]
//            [--shapes s1,s2] [--baselines] [--models DIR] [--no-contact] -o results.csv
//
// Every (shape, method, seed) of a silhouette dataset (dataset.hpp) is fitted and evaluated: the
// learned cycle's exact Hausdorff distance (EvaluateCycle) and the paper's contact evaluation by
// rollout (EvaluateContact). Runs go to a pool of --jobs threads (runner.hpp); rows are written
// sorted by (shape, method, seed), so a run split with --shard and merged again equals the
// unsharded one (timings aside). A Markdown summary is written next to the CSV (same name, .md).
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "command.hpp"
#include "dataset.hpp"
#include "helper_programs.hpp"
#include "results.hpp"
#include "runner.hpp"
#include "sddt/atomic_file.hpp"
#include "sddt/error.hpp"
#include "sddt/fit.hpp"

namespace sddt::bench {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct BenchOptions {
  std::string dataset, output, shard;
  std::vector<std::string> solvers, shapes;
  int jobs = 1, repeat = 1;
  double max_time = 120.0;
  bool baselines = false, quiet = false, no_contact = false;
  std::string models_dir;
};

int RunBench(const BenchOptions& o) {
  for (const auto& solver : o.solvers) {
    FitOptions probe;
    if (!StringToSolver(solver, &probe.solver)) {
      throw InputError("--solvers: unknown solver '" + solver + "': expected one of " +
                       AvailableSolverNames());
    }
    std::string why;
    if (!probe.IsValid(&why)) throw InputError("--solvers: " + why);
  }
  if (o.solvers.empty() && !o.baselines)
    throw InputError("nothing to run: give --solvers and/or --baselines");
  Shard shard;
  if (!o.shard.empty()) shard = ParseShard(o.shard);
  const std::vector<Shape> shapes = ReadDataset(o.dataset, o.shapes);
  // Fail before hours of work, not after: the output directory must exist and be writable.
  CreateParentDirectory(o.output);
  WriteFileAtomically(o.output, CsvText({}));
  RunSettings settings;
  settings.max_time = o.max_time;
  settings.contact = !o.no_contact;
  settings.models_dir = o.models_dir;
  if (!o.models_dir.empty()) {
    std::error_code error;
    fs::create_directories(o.models_dir, error);
    if (error || !fs::is_directory(o.models_dir))
      throw InputError("--models " + o.models_dir + ": cannot create the directory");
  }

  std::vector<std::string> methods = o.solvers;
  if (o.baselines) {
    methods.push_back(kBaseSystem);
    methods.push_back(kNeuralOde);
  }
  const std::vector<Task> tasks = MakeTasks(shapes, methods, o.repeat, shard);
  const auto start = Clock::now();
  const std::vector<ResultRow> rows = RunTasks(tasks, settings, o.jobs, o.quiet);
  std::ostringstream title;
  title << "sddt bench " << fs::path(o.dataset).filename().string();
  if (shard.count > 1) title << " (shard " << shard.index << "/" << shard.count << ")";
  WriteResults(rows, o.output, title.str());
  if (!o.quiet) {
    std::cerr << "sddt bench: " << tasks.size() << " runs in "
              << Number(std::chrono::duration<double>(Clock::now() - start).count()) << " s; wrote "
              << o.output << " and " << MarkdownPath(o.output) << "\n";
  }
  return cli::kExitOk;
}

cli::Command SetupBench(CLI::App& app) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* sub = app.add_subcommand("bench", cli::HelperDescription("bench"));
  sub->add_option("DATASET_DIR", o->dataset,
                  "Directory with manifest.csv and <name>.csv outlines, or a plain folder of "
                  "outline files (*.csv, *.json; shapes named by the file names)")
      ->required();
  sub->add_option("--solvers", o->solvers, "Comma-separated Fit solvers (see sddt fit --help)")
      ->delimiter(',');
  sub->add_flag("--baselines", o->baselines,
                "Also run the base-system and neural-ode baselines (the paper's Table 1)");
  sub->add_option("--shapes", o->shapes, "Only these shapes (comma-separated manifest names)")
      ->delimiter(',');
  sub->add_option("-j,--jobs", o->jobs, "Worker threads (each fit is single-threaded)")
      ->transform(cli::IntegerIn(1, 256))
      ->capture_default_str();
  sub->add_option("--repeat", o->repeat, "Seeds 0..R-1 per (shape, method)")
      ->transform(cli::IntegerIn(1, 1000))
      ->capture_default_str();
  sub->add_option("--max-time", o->max_time, "Wall-time budget per fit, seconds")
      ->transform(cli::PositiveNumber())
      ->capture_default_str();
  sub->add_option("--shard", o->shard,
                  "Run only the pairs whose 0-based index in (shape, method, seed) order is "
                  "i-1 modulo k (1-based i, e.g. a Slurm array's $SLURM_ARRAY_TASK_ID/k)");
  cli::Output(
      sub->add_option("-o,--output", o->output, "CSV to write (the summary goes next to it as .md)")
          ->required());
  sub->add_option("--models", o->models_dir,
                  "Also save every fitted model as DIR/<shape>.<method>.<seed>.model.json");
  sub->add_flag("--no-contact", o->no_contact,
                "Skip the rollout (contact) evaluation: contact columns are -1");
  sub->add_flag("-q,--quiet", o->quiet, "No progress output");
  return {sub, [o]() { return RunBench(*o); }};
}

}  // namespace
}  // namespace sddt::bench

SDDT_REGISTER_COMMAND(bench, sddt::bench::SetupBench);
