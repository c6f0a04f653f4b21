// sddt bench DATASET_DIR --solvers a,b [--jobs N] [--shard i/k] [--repeat R] [--max-time SEC]
//            [--shapes s1,s2] [--baselines] -o results.csv
// sddt bench-merge a.csv b.csv ... -o all.csv
//
// Every (shape, method, seed) of a silhouette dataset (DATASET_DIR/manifest.csv, one
// DATASET_DIR/<name>.csv per shape) is fitted and evaluated: the learned cycle's exact Hausdorff
// distance (EvaluateCycle) and the paper's contact evaluation by rollout (EvaluateContact). Runs
// go to a pool of --jobs threads; rows are written sorted by (shape, method, seed), so a run split
// with --shard and merged again equals the unsharded one (timings aside). A Markdown summary is
// written next to the CSV (same name, .md).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "sddt/atomic_file.hpp"
#include "command.hpp"
#include "sddt/admissibility.hpp"
#include "sddt/baselines.hpp"
#include "sddt/error.hpp"
#include "sddt/evaluation.hpp"
#include "sddt/fit.hpp"
#include "sddt/sketch.hpp"

namespace sddt::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// The fixed leading columns (tests and scripts rely on them), then extras.
const std::vector<std::string> kHeader = {
    "shape",     "solver",       "seed",      "status", "time",          "iterations",
    "H",         "H_normalised", "contact_H", "H_abs",  "contact_H_abs", "contact_points",
    "eval_time", "params",       "oas",       "message"};
constexpr const char* kBaseSystem = "base-system";
constexpr const char* kNeuralOde = "neural-ode";

// ---- CSV ------------------------------------------------------------------------------------

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

// Splits one CSV line (RFC 4180 quoting, no embedded newlines).
std::vector<std::string> CsvSplit(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else if (c != '\r') {
      fields.back() += c;
    }
  }
  return fields;
}

std::string Number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

using Row = std::vector<std::string>;  // one field per kHeader column

bool RowLess(const Row& a, const Row& b) {
  if (a[0] != b[0]) return a[0] < b[0];
  if (a[1] != b[1]) return a[1] < b[1];
  return std::stoll(a[2]) < std::stoll(b[2]);
}

std::string CsvText(const std::vector<Row>& rows) {
  std::string text;
  for (std::size_t i = 0; i < kHeader.size(); ++i) text += (i ? "," : "") + kHeader[i];
  text += "\n";
  for (const Row& row : rows) {
    for (std::size_t i = 0; i < row.size(); ++i) text += (i ? "," : "") + CsvField(row[i]);
    text += "\n";
  }
  return text;
}

std::vector<Row> ReadResults(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the results file");
  std::string line;
  if (!std::getline(in, line)) throw InputError(path + ":1: empty file, expected a header");
  const std::vector<std::string> header = CsvSplit(line);
  if (header != kHeader) {
    std::string expected;
    for (const auto& h : kHeader) expected += (expected.empty() ? "" : ",") + h;
    throw InputError(path + ":1: header does not match; expected '" + expected + "'");
  }
  std::vector<Row> rows;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    Row row = CsvSplit(line);
    if (row.size() != kHeader.size()) {
      throw InputError(path + ":" + std::to_string(number) + ": expected " +
                       std::to_string(kHeader.size()) + " fields, found " +
                       std::to_string(row.size()));
    }
    try {
      (void)std::stoll(row[2]);
    } catch (const std::exception&) {
      throw InputError(path + ":" + std::to_string(number) + ": field 'seed' is not an integer: '" +
                       row[2] + "'");
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

// ---- Markdown summary -------------------------------------------------------------------------

double Field(const Row& row, std::size_t column) {
  try {
    return std::stod(row[column]);
  } catch (const std::exception&) {
    return -1.0;
  }
}

double Median(std::vector<double> v) {
  if (v.empty()) return -1.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string Cell(double v) { return v < 0.0 ? "n/a" : Number(v); }

std::string SummaryMarkdown(const std::vector<Row>& rows, const std::string& title) {
  constexpr std::size_t kStatus = 3, kTime = 4, kHn = 7, kContact = 8, kOas = 14;
  std::vector<std::string> methods, shapes;
  for (const Row& r : rows) {
    if (std::find(methods.begin(), methods.end(), r[1]) == methods.end()) methods.push_back(r[1]);
    if (std::find(shapes.begin(), shapes.end(), r[0]) == shapes.end()) shapes.push_back(r[0]);
  }
  auto usable = [](const Row& r) { return Field(r, kHn) >= 0.0; };
  std::ostringstream md;
  md << "# " << title << "\n\n"
     << rows.size() << " runs, " << shapes.size() << " shapes, " << methods.size()
     << " methods. H = exact Hausdorff distance of the learned cycle to the sketch; contact H = "
        "the paper's rollout evaluation (three starts, points with |y| < 1e-4 mean radii); both "
        "divided by the sketch's bounding-box diagonal. Failed runs are counted, not in the "
        "medians.\n\n"
     << "| method | O.A.S. | runs | failed | median H | worst H | median contact H | worst "
        "contact H | median time (s) |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& m : methods) {
    std::vector<double> h, c, t;
    int runs = 0, failed = 0;
    std::string oas = "?";
    for (const Row& r : rows) {
      if (r[1] != m) continue;
      ++runs;
      oas = r[kOas];
      if (!usable(r)) {
        ++failed;
        continue;
      }
      h.push_back(Field(r, kHn));
      if (Field(r, kContact) >= 0.0) c.push_back(Field(r, kContact));
      t.push_back(Field(r, kTime));
    }
    md << "| " << m << " | " << oas << " | " << runs << " | " << failed << " | " << Cell(Median(h))
       << " | " << Cell(h.empty() ? -1.0 : *std::max_element(h.begin(), h.end())) << " | "
       << Cell(Median(c)) << " | " << Cell(c.empty() ? -1.0 : *std::max_element(c.begin(), c.end()))
       << " | " << Cell(Median(t)) << " |\n";
  }

  // Per shape: median H over seeds of each method, and the winner (lowest median H).
  std::map<std::string, int> wins;
  std::ostringstream table;
  table << "| shape |";
  for (const auto& m : methods) table << " " << m << " |";
  table << " best |\n|---|";
  for (std::size_t i = 0; i <= methods.size(); ++i) table << "---|";
  table << "\n";
  for (const auto& s : shapes) {
    table << "| " << s << " |";
    double best = -1.0;
    std::string winner = "none";
    for (const auto& m : methods) {
      std::vector<double> h;
      for (const Row& r : rows)
        if (r[0] == s && r[1] == m && usable(r)) h.push_back(Field(r, kHn));
      const double med = Median(h);
      table << " " << Cell(med) << " |";
      if (med >= 0.0 && (best < 0.0 || med < best)) {
        best = med;
        winner = m;
      }
    }
    if (winner != "none") ++wins[winner];
    table << " " << winner << " |\n";
  }
  md << "\n## Wins per shape (lowest median H)\n\n| method | wins |\n|---|---|\n";
  for (const auto& m : methods) md << "| " << m << " | " << wins[m] << " |\n";
  md << "\n## Median H per shape\n\n" << table.str();

  // The paper's Table 1 layout when its shapes are present: median contact H.
  const std::vector<std::string> table1 = {"star", "knight", "arrow"};
  if (std::any_of(table1.begin(), table1.end(), [&](const std::string& s) {
        return std::find(shapes.begin(), shapes.end(), s) != shapes.end();
      })) {
    md << "\n## Table 1 layout (median contact H, normalised)\n\n| method | O.A.S. |";
    for (const auto& s : table1) md << " " << s << " |";
    md << "\n|---|---|---|---|---|\n";
    for (const auto& m : methods) {
      std::string oas = "?";
      md << "| " << m << " |";
      std::ostringstream cells;
      for (const auto& s : table1) {
        std::vector<double> c;
        for (const Row& r : rows) {
          if (r[1] != m) continue;
          oas = r[kOas];
          if (r[0] == s && Field(r, kContact) >= 0.0) c.push_back(Field(r, kContact));
        }
        cells << " " << Cell(Median(c)) << " |";
      }
      md << " " << oas << " |" << cells.str() << "\n";
    }
  }
  int errors = 0;
  for (const Row& r : rows)
    if (r[kStatus] == "ERROR" || r[kStatus] == "INADMISSIBLE") ++errors;
  if (errors) md << "\n" << errors << " runs ended with an error; see the message column.\n";
  return md.str();
}

std::string MarkdownPath(const std::string& csv) {
  fs::path p(csv);
  p.replace_extension(".md");
  return p.string();
}

void CreateParentDirectory(const std::string& output) {
  const fs::path parent = fs::absolute(fs::path(output)).parent_path();
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw InputError(output + ": cannot create the directory " + parent.string());
}

void WriteOutputs(std::vector<Row> rows, const std::string& output, const std::string& title) {
  CreateParentDirectory(output);
  std::sort(rows.begin(), rows.end(), RowLess);
  WriteFileAtomically(output, CsvText(rows));
  WriteFileAtomically(MarkdownPath(output), SummaryMarkdown(rows, title));
}

// ---- Dataset and runs -------------------------------------------------------------------------

struct Shape {
  std::string name;
  Eigen::Matrix2Xd sketch;  // cleaned by CheckAdmissibility; empty when inadmissible
  std::string problem;      // why the shape cannot be fitted
};

std::vector<Shape> ReadDataset(const std::string& dir, const std::vector<std::string>& only) {
  const std::string manifest = (fs::path(dir) / "manifest.csv").string();
  std::ifstream in(manifest);
  if (!in) throw InputError(manifest + ": cannot open the dataset manifest");
  std::string line;
  if (!std::getline(in, line)) throw InputError(manifest + ":1: empty manifest");
  const std::vector<std::string> header = CsvSplit(line);
  const auto name_it = std::find(header.begin(), header.end(), "name");
  if (name_it == header.end()) throw InputError(manifest + ":1: no 'name' column in the header");
  const auto name_column = static_cast<std::size_t>(name_it - header.begin());
  std::vector<Shape> shapes;
  std::set<std::string> seen;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> fields = CsvSplit(line);
    if (fields.size() != header.size()) {
      throw InputError(manifest + ":" + std::to_string(number) + ": expected " +
                       std::to_string(header.size()) + " fields, found " +
                       std::to_string(fields.size()));
    }
    const std::string& name = fields[name_column];
    if (name.empty() || name.find('/') != std::string::npos)
      throw InputError(manifest + ":" + std::to_string(number) + ": invalid name '" + name + "'");
    if (!seen.insert(name).second)
      throw InputError(manifest + ":" + std::to_string(number) + ": duplicate name '" + name + "'");
    if (!only.empty() && std::find(only.begin(), only.end(), name) == only.end()) continue;
    Shape shape;
    shape.name = name;
    const Sketch sketch = ReadSketch((fs::path(dir) / (name + ".csv")).string());
    const AdmissibilityReport report = CheckAdmissibility(sketch.points);
    if (report.admissible) {
      shape.sketch = report.cleaned;
    } else {
      shape.problem = "inadmissible sketch (see sddt validate)";
    }
    shapes.push_back(std::move(shape));
  }
  for (const auto& name : only) {
    if (!seen.count(name)) throw InputError("--shapes: '" + name + "' is not in " + manifest);
  }
  if (shapes.empty()) throw InputError(manifest + ": no shapes to run");
  return shapes;
}

struct Task {
  const Shape* shape = nullptr;
  std::string method;
  int seed = 0;
};

// MUMPS (Ipopt's linear solver here, Debian's sequential build under Ipopt 3.11) keeps global
// state and is not thread-safe (Ipopt 3.14 added a mutex around it); fits that may call Ipopt
// take turns.
std::mutex& IpoptMutex() {
  static std::mutex mutex;
  return mutex;
}

struct RunSettings {
  double max_time = 120.0;
  std::string models_dir;  // non-empty: every fitted model is saved there
  bool contact = true;     // evaluate by rollouts (the contact H columns)
};

Row RunTask(const Task& task, const RunSettings& settings) {
  const double max_time = settings.max_time;
  Row row(kHeader.size());
  row[0] = task.shape->name;
  row[1] = task.method;
  row[2] = std::to_string(task.seed);
  for (std::size_t i = 4; i < row.size(); ++i) row[i] = "-1";
  row[14] = (task.method == kNeuralOde) ? "no" : "yes";
  row[15] = "";
  if (!task.shape->problem.empty()) {
    row[3] = "INADMISSIBLE";
    row[15] = task.shape->problem;
    return row;
  }
  const Eigen::Matrix2Xd& sketch = task.shape->sketch;
  const double diagonal = BoundingBoxDiagonal(sketch);
  auto fill_contact = [&](const auto& evaluate) {
    if (!settings.contact) return;
    const ContactEvaluation c = evaluate();
    row[11] = std::to_string(c.contact_points);
    if (c.contact_points > 0) {
      row[8] = Number(c.hausdorff_normalised);
      row[10] = Number(c.hausdorff);
    }
    if (!c.message.empty()) row[15] += (row[15].empty() ? "" : "; ") + c.message;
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
      row[3] = "CONVERGENCE";
      row[4] = Number(circle.total_time_in_seconds);
      row[5] = std::to_string(circle.evaluations);
      row[6] = Number(cycle.hausdorff_normalised);
      row[7] = Number(cycle.hausdorff_normalised);
      row[9] = Number(cycle.hausdorff);
      row[13] = "3";
      fill_contact([&] { return EvaluateContact(model, sketch); });
      row[12] = Number(std::chrono::duration<double>(Clock::now() - t0).count());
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
      row[3] = summary.converged ? "CONVERGENCE" : "NO_CONVERGENCE";
      row[4] = Number(summary.total_time_in_seconds);
      row[5] = std::to_string(summary.iterations);
      if (h >= 0.0) {
        row[6] = Number(h / diagonal);
        row[7] = Number(h / diagonal);
        row[9] = Number(h);
      } else {
        row[15] = "the trajectory from the first sketch point diverged";
      }
      row[13] = std::to_string(summary.num_parameters);
      fill_contact([&] { return EvaluateContact(field, NeuralOde::kPeriod, sketch); });
      row[12] = Number(std::chrono::duration<double>(Clock::now() - t0).count());
    } else {
      FitOptions options;
      options.solver = task.method;
      options.seed = static_cast<std::uint64_t>(task.seed);
      options.max_time_in_seconds = max_time;
      FitSummary summary;
      Model model;
      {
        std::unique_lock<std::mutex> lock(IpoptMutex(), std::defer_lock);
        // Ipopt 3.11 with MUMPS is not thread-safe: one Ipopt solve at a time.
        if (task.method.find("ipopt") != std::string::npos) lock.lock();
        const auto fit_start = Clock::now();
        model = Fit(sketch, options, &summary);
        row[4] = Number(std::chrono::duration<double>(Clock::now() - fit_start).count());
      }
      row[3] = ToString(summary.termination);
      row[5] = std::to_string(summary.iterations);
      row[13] = std::to_string(summary.num_parameters);
      if (!summary.IsSolutionUsable()) {
        row[15] = summary.message;
        return row;
      }
      const auto t0 = Clock::now();
      const CycleEvaluation cycle = EvaluateCycle(model, sketch);
      row[6] = Number(cycle.hausdorff_normalised);
      row[7] = Number(cycle.hausdorff_normalised);
      row[9] = Number(cycle.hausdorff);
      fill_contact([&] { return EvaluateContact(model, sketch); });
      row[12] = Number(std::chrono::duration<double>(Clock::now() - t0).count());
      keep_model(model);
    }
  } catch (const std::exception& e) {
    row[3] = "ERROR";
    row[15] = e.what();
  }
  return row;
}

// "i/k" with 1 <= i <= k.
std::pair<int, int> ParseShard(const std::string& text) {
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
    probe.solver = solver;
    std::string why;
    if (!probe.IsValid(&why)) throw InputError("--solvers: " + why);
  }
  if (o.solvers.empty() && !o.baselines)
    throw InputError("nothing to run: give --solvers and/or --baselines");
  int shard_index = 1, shard_count = 1;
  if (!o.shard.empty()) std::tie(shard_index, shard_count) = ParseShard(o.shard);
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
  // Global enumeration: shape-major, then method, then seed; shard i/k keeps index % k == i - 1.
  std::vector<Task> tasks;
  std::size_t index = 0;
  for (const Shape& shape : shapes) {
    for (const auto& method : methods) {
      for (int seed = 0; seed < o.repeat; ++seed, ++index) {
        if (static_cast<int>(index % static_cast<std::size_t>(shard_count)) == shard_index - 1)
          tasks.push_back({&shape, method, seed});
      }
    }
  }
  std::vector<Row> rows(tasks.size());
  std::atomic<std::size_t> next{0};
  std::atomic<int> done{0};
  std::mutex print_mutex;
  const auto start = Clock::now();
  auto worker = [&]() {
    for (std::size_t i = next++; i < tasks.size(); i = next++) {
      rows[i] = RunTask(tasks[i], settings);
      const int finished = ++done;
      if (o.quiet) continue;
      const Row& r = rows[i];
      std::lock_guard<std::mutex> lock(print_mutex);
      std::cerr << "[" << finished << "/" << tasks.size() << "] " << r[0] << " " << r[1] << " seed "
                << r[2] << " " << (r[7] == "-1" ? r[3] : r[7]) << " " << r[4] << " s";
      if (r[3] == "ERROR" || r[3] == "INADMISSIBLE" || r[3] == "FAILURE") std::cerr << " " << r[15];
      std::cerr << std::endl;
    }
  };
  const int jobs = std::max(1, std::min<int>(o.jobs, static_cast<int>(tasks.size())));
  std::vector<std::thread> pool;
  for (int j = 1; j < jobs; ++j) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  std::ostringstream title;
  title << "sddt bench " << fs::path(o.dataset).filename().string();
  if (shard_count > 1) title << " (shard " << shard_index << "/" << shard_count << ")";
  WriteOutputs(rows, o.output, title.str());
  if (!o.quiet) {
    std::cerr << "sddt bench: " << tasks.size() << " runs in "
              << Number(std::chrono::duration<double>(Clock::now() - start).count()) << " s; wrote "
              << o.output << " and " << MarkdownPath(o.output) << "\n";
  }
  return kExitOk;
}

Command SetupBench(CLI::App& app) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* sub = app.add_subcommand(
      "bench", "Fit and evaluate every (shape, solver, seed) of a silhouette dataset");
  sub->add_option("DATASET_DIR", o->dataset, "Directory with manifest.csv and <name>.csv outlines")
      ->required();
  sub->add_option("--solvers", o->solvers, "Comma-separated Fit solvers (see sddt fit --help)")
      ->delimiter(',');
  sub->add_flag("--baselines", o->baselines,
                "Also run the base-system and neural-ode baselines (the paper's Table 1)");
  sub->add_option("--shapes", o->shapes, "Only these shapes (comma-separated manifest names)")
      ->delimiter(',');
  sub->add_option("-j,--jobs", o->jobs, "Worker threads (each fit is single-threaded)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  sub->add_option("--repeat", o->repeat, "Seeds 0..R-1 per (shape, method)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  sub->add_option("--max-time", o->max_time, "Wall-time budget per fit, seconds")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_option("--shard", o->shard,
                  "Run only the pairs whose 0-based index in (shape, method, seed) order is "
                  "i-1 modulo k (1-based i, e.g. a Slurm array's $SLURM_ARRAY_TASK_ID/k)");
  sub->add_option("-o,--output", o->output, "CSV to write (the summary goes next to it as .md)")
      ->required();
  sub->add_option("--models", o->models_dir,
                  "Also save every fitted model as DIR/<shape>.<method>.<seed>.model.json");
  sub->add_flag("--no-contact", o->no_contact,
                "Skip the rollout (contact) evaluation: contact columns are -1");
  sub->add_flag("-q,--quiet", o->quiet, "No progress output");
  return {sub, [o]() { return RunBench(*o); }};
}

Command SetupBenchMerge(CLI::App& app) {
  struct Options {
    std::vector<std::string> inputs;
    std::string output;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "bench-merge", "Join the CSVs of sharded sddt bench runs and rewrite the summary");
  sub->add_option("INPUTS", o->inputs, "Shard CSVs written by sddt bench")->required();
  sub->add_option("-o,--output", o->output, "Merged CSV (the summary goes next to it as .md)")
      ->required();
  return {sub, [o]() {
            std::vector<Row> rows;
            std::map<std::string, std::string> origin;
            for (const auto& path : o->inputs) {
              for (Row& row : ReadResults(path)) {
                const std::string key = row[0] + "," + row[1] + "," + row[2];
                const auto [it, fresh] = origin.emplace(key, path);
                if (!fresh) {
                  throw InputError(path + ": run (" + key + ") is also in " + it->second +
                                   " (overlapping shards?)");
                }
                rows.push_back(std::move(row));
              }
            }
            WriteOutputs(rows, o->output,
                         "sddt bench (merged from " + std::to_string(o->inputs.size()) + " files)");
            std::cerr << "sddt bench-merge: " << rows.size() << " runs; wrote " << o->output
                      << " and " << MarkdownPath(o->output) << "\n";
            return static_cast<int>(kExitOk);
          }};
}

}  // namespace
SDDT_REGISTER_COMMAND(bench, SetupBench);
SDDT_REGISTER_COMMAND(bench_merge, SetupBenchMerge);
}  // namespace sddt::cli
