#pragma once
// The runs of `sddt bench`: every (shape, method, seed) is a Task; a shard keeps every k-th of
// them; each task is one fit (or baseline) and its evaluation, on a pool of threads.
#include <string>
#include <vector>

#include "dataset.hpp"
#include "results.hpp"

namespace sddt::bench {

// The baselines' method names (with --baselines), beside the Fit solvers.
inline constexpr const char* kBaseSystem = "base-system";
inline constexpr const char* kNeuralOde = "neural-ode";

struct Task {
  const Shape* shape = nullptr;
  std::string method;
  int seed = 0;
};

struct RunSettings {
  double max_time = 120.0;  // wall-time budget of each fit (and of the Neural ODE's training), s
  std::string models_dir;   // non-empty: every fitted model is saved there
  bool contact = true;      // evaluate by rollouts (the contact H columns)
};

// --shard i/k: the 1-based part i of k.
struct Shard {
  int index = 1, count = 1;
};
// Parses "i/k" with 1 <= i <= k; throws sddt::InputError quoting the text otherwise.
Shard ParseShard(const std::string& text);

// The tasks of a shard of the enumeration shape-major, then method, then seed 0..repeat-1: those
// whose 0-based index is index - 1 modulo count.
std::vector<Task> MakeTasks(const std::vector<Shape>& shapes,
                            const std::vector<std::string>& methods, int repeat, Shard shard);

// One fit and its evaluation. Never throws for a failed run: its row says ERROR (or
// INADMISSIBLE) with the message.
ResultRow RunTask(const Task& task, const RunSettings& settings);

// Runs the tasks on `jobs` threads (each fit is single-threaded), with a progress line on stderr
// per finished run unless quiet; the rows are in the tasks' order.
std::vector<ResultRow> RunTasks(const std::vector<Task>& tasks, const RunSettings& settings,
                                int jobs, bool quiet);

}  // namespace sddt::bench
