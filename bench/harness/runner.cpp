#include "runner.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "sddt/baselines.hpp"
#include "sddt/error.hpp"
#include "sddt/evaluation.hpp"
#include "sddt/fit.hpp"
#include "sddt/sketch.hpp"

namespace sddt::bench {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// MUMPS (Ipopt's linear solver here, Debian's sequential build under Ipopt 3.11) keeps global
// state and is not thread-safe (Ipopt 3.14 added a mutex around it); fits that may call Ipopt
// take turns.
std::mutex& IpoptMutex() {
  static std::mutex mutex;
  return mutex;
}

// The verdict of `sddt fit` / `sddt eval` on a learned cycle, and the numbers behind it.
void FillVerdict(const CycleEvaluation& cycle, const VerdictOptions& options, ResultRow* row) {
  row->length_ratio = Number(cycle.length_ratio);
  row->max_condition = Number(cycle.max_condition);
  row->verdict = ToString(JudgeCycle(cycle, options).verdict);
}

}  // namespace

Shard ParseShard(const std::string& text) {
  const std::string bad = "--shard: expected i/k with 1 <= i <= k (e.g. 2/8), got '" + text + "'";
  const auto slash = text.find('/');
  if (slash == std::string::npos) throw InputError(bad);
  try {
    std::size_t used_i = 0, used_k = 0;
    const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
    const int i = std::stoi(a, &used_i), k = std::stoi(b, &used_k);
    if (used_i != a.size() || used_k != b.size() || k < 1 || i < 1 || i > k) throw InputError(bad);
    return {i, k};
  } catch (const std::logic_error&) {
    throw InputError(bad);
  }
}

std::vector<Task> MakeTasks(const std::vector<Shape>& shapes,
                            const std::vector<std::string>& methods, int repeat, Shard shard) {
  std::vector<Task> tasks;
  std::size_t index = 0;
  for (const Shape& shape : shapes) {
    for (const auto& method : methods) {
      for (int seed = 0; seed < repeat; ++seed, ++index) {
        if (static_cast<int>(index % static_cast<std::size_t>(shard.count)) == shard.index - 1)
          tasks.push_back({&shape, method, seed});
      }
    }
  }
  return tasks;
}

ResultRow RunTask(const Task& task, const RunSettings& settings) {
  const double max_time = settings.max_time;
  ResultRow row;
  row.shape = task.shape->name;
  row.method = task.method;
  row.seed = std::to_string(task.seed);
  row.oas = (task.method == kNeuralOde) ? "no" : "yes";
  if (!task.shape->problem.empty()) {
    row.status = "INADMISSIBLE";
    row.message = task.shape->problem;
    return row;
  }
  const Eigen::Matrix2Xd& sketch = task.shape->surface->points();
  const double diagonal = BoundingBoxDiagonal(sketch);
  auto fill_contact = [&](const auto& evaluate) {
    if (!settings.contact) return;
    const ContactEvaluation c = evaluate();
    row.contact_points = std::to_string(c.contact_points);
    if (c.contact_points > 0) {
      row.contact_h = Number(c.hausdorff_normalised);
      row.contact_h_abs = Number(c.hausdorff);
    }
    if (!c.message.empty()) row.message += (row.message.empty() ? "" : "; ") + c.message;
  };
  // With --models: DIR/<shape>.<method>.<seed>.model.json.
  auto keep_model = [&](const Model& model) {
    if (settings.models_dir.empty()) return;
    SaveModel(model, (fs::path(settings.models_dir) / (task.shape->name + "." + task.method + "." +
                                                       std::to_string(task.seed) + ".model.json"))
                         .string());
  };
  try {
    if (task.method == kBaseSystem) {
      const BaseCircleResult circle = FitBaseCircle(sketch);
      const auto t0 = Clock::now();
      const Model model = BaseSystemModel(circle);
      const CycleEvaluation cycle = EvaluateCycle(model, sketch);
      FillVerdict(cycle, VerdictOptions(), &row);
      row.status = "CONVERGENCE";
      row.time = Number(circle.total_time_in_seconds);
      row.iterations = std::to_string(circle.evaluations);
      row.h = Number(cycle.hausdorff_normalised);
      row.h_normalised = Number(cycle.hausdorff_normalised);
      row.h_abs = Number(cycle.hausdorff);
      row.params = "3";
      fill_contact([&] { return EvaluateContact(model, sketch); });
      row.eval_time = Number(Seconds(t0));
      keep_model(model);
    } else if (task.method == kNeuralOde) {
      NeuralOdeOptions options;
      options.seed = static_cast<std::uint64_t>(task.seed);
      options.max_time_in_seconds = max_time;
      NeuralOdeSummary summary;
      const NeuralOde ode = FitNeuralOde(sketch, options, &summary);
      const auto t0 = Clock::now();
      const VectorField field = [&ode](const Eigen::Vector3d& p) { return ode.Velocity(p); };
      // Its "cycle": laps 2 and 3 from the first sketch point (lap 1 is what it was trained on).
      const double h =
          TrajectoryHausdorff(field, NeuralOde::kPeriod, sketch.col(0), sketch, 1.0, 3.0);
      row.status = summary.converged ? "CONVERGENCE" : "NO_CONVERGENCE";
      row.time = Number(summary.total_time_in_seconds);
      row.iterations = std::to_string(summary.iterations);
      if (h >= 0.0) {
        row.h = Number(h / diagonal);
        row.h_normalised = Number(h / diagonal);
        row.h_abs = Number(h);
      } else {
        row.message = "the trajectory from the first sketch point diverged";
      }
      row.params = std::to_string(summary.num_parameters);
      fill_contact([&] { return EvaluateContact(field, NeuralOde::kPeriod, sketch); });
      row.eval_time = Number(Seconds(t0));
    } else {
      FitOptions options;
      if (!StringToSolver(task.method, &options.solver)) {
        throw InputError("unknown solver '" + task.method + "'");
      }
      options.seed = static_cast<std::uint64_t>(task.seed);
      options.max_time_in_seconds = max_time;
      FitSummary summary;
      Model model;
      {
        std::unique_lock<std::mutex> lock(IpoptMutex(), std::defer_lock);
        // Ipopt 3.11 with MUMPS is not thread-safe: one Ipopt solve at a time.
        if (task.method.find("ipopt") != std::string::npos) lock.lock();
        const auto fit_start = Clock::now();
        model = Fit(*task.shape->surface, options, &summary);
        row.time = Number(Seconds(fit_start));
      }
      row.status = ToString(summary.termination);
      row.iterations = std::to_string(summary.iterations);
      row.params = std::to_string(summary.num_parameters);
      if (!summary.IsSolutionUsable()) {
        row.message = summary.message;
        return row;
      }
      const auto t0 = Clock::now();
      const CycleEvaluation cycle = EvaluateCycle(model, sketch);
      row.h = Number(cycle.hausdorff_normalised);
      row.h_normalised = Number(cycle.hausdorff_normalised);
      row.h_abs = Number(cycle.hausdorff);
      FillVerdict(cycle, options.verdict, &row);
      fill_contact([&] { return EvaluateContact(model, sketch); });
      row.eval_time = Number(Seconds(t0));
      keep_model(model);
    }
  } catch (const std::exception& e) {
    row.status = "ERROR";
    row.message = e.what();
  }
  return row;
}

std::vector<ResultRow> RunTasks(const std::vector<Task>& tasks, const RunSettings& settings,
                                int jobs, bool quiet) {
  std::vector<ResultRow> rows(tasks.size());
  std::atomic<std::size_t> next{0};
  std::atomic<int> done{0};
  std::mutex print_mutex;
  auto worker = [&]() {
    for (std::size_t i = next++; i < tasks.size(); i = next++) {
      rows[i] = RunTask(tasks[i], settings);
      const int finished = ++done;
      if (quiet) continue;
      const ResultRow& r = rows[i];
      std::lock_guard<std::mutex> lock(print_mutex);
      std::cerr << "[" << finished << "/" << tasks.size() << "] " << r.shape << " " << r.method
                << " seed " << r.seed << " "
                << (r.h_normalised == kNotAvailable ? r.status : r.h_normalised) << " " << r.time
                << " s";
      if (r.status == "ERROR" || r.status == "INADMISSIBLE" || r.status == "FAILURE")
        std::cerr << " " << r.message;
      std::cerr << std::endl;
    }
  };
  const int threads = std::max(1, std::min<int>(jobs, static_cast<int>(tasks.size())));
  std::vector<std::thread> pool;
  for (int j = 1; j < threads; ++j) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  return rows;
}

}  // namespace sddt::bench
