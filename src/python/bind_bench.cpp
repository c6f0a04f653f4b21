// The bench harness's work for bench/dask_bench.py: the dataset's shapes as arrays (shipped to
// workers, which need no file system), one (shape, method, seed) run, and the results writer, all
// the same code as `sddt bench`, so a cluster writes the same CSV.
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "dataset.hpp"
#include "results.hpp"
#include "runner.hpp"
#include "sddt/error.hpp"
#include "sddt/sketch.hpp"

namespace sddt::python {
namespace {

py::list BenchShapes(const std::string& dir, const std::vector<std::string>& only) {
  py::list shapes;
  for (const bench::DatasetFile& file : bench::ListDataset(dir, only)) {
    const Sketch sketch = ReadSketch(file.path);
    py::dict shape;
    shape["name"] = file.name;
    shape["path"] = file.path;
    shape["points"] = RowsArray(sketch.points);
    shape["stroke_starts"] = sketch.stroke_starts;
    shapes.append(shape);
  }
  return shapes;
}

py::dict BenchRun(const std::string& name, const py::object& points, const std::string& method,
                  int seed, double max_time, bool contact, const std::string& models_dir,
                  const std::vector<int>& stroke_starts) {
  Sketch sketch;
  sketch.points = PointsArgument(points, "points", 2);
  sketch.stroke_starts = stroke_starts;
  sketch.source = name;
  if (!(max_time > 0)) throw InputError("max_time: expected a positive number of seconds");
  if (seed < 0) throw InputError("seed: expected a non-negative integer");
  bench::RunSettings settings;
  settings.max_time = max_time;
  settings.contact = contact;
  settings.models_dir = models_dir;
  bench::ResultRow row;
  {
    py::gil_scoped_release release;
    const bench::Shape shape = bench::MakeShape(name, sketch);
    bench::Task task;
    task.shape = &shape;
    task.method = method;
    task.seed = seed;
    row = bench::RunTask(task, settings);
  }
  py::dict out;
  const std::vector<std::string> fields = bench::RowFields(row);
  for (std::size_t i = 0; i < fields.size(); ++i) out[py::str(bench::ResultColumns()[i])] = fields[i];
  return out;
}

void BenchWrite(const py::list& rows, const std::string& output, const std::string& title) {
  std::vector<bench::ResultRow> parsed;
  const std::vector<std::string>& columns = bench::ResultColumns();
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (!py::isinstance<py::dict>(rows[r]))
      throw InputError("rows[" + std::to_string(r) + "]: expected a dict of bench_run");
    const py::dict row = rows[r].cast<py::dict>();
    std::vector<std::string> fields;
    for (const std::string& column : columns) {
      if (!row.contains(column.c_str())) {
        throw InputError("rows[" + std::to_string(r) + "]: no '" + column + "' column");
      }
      fields.push_back(py::str(row[column.c_str()]).cast<std::string>());
    }
    parsed.push_back(bench::RowFromFields(std::move(fields)));
  }
  py::gil_scoped_release release;
  bench::CreateParentDirectory(output);
  bench::WriteResults(std::move(parsed), output, title);
}

}  // namespace

void RegisterBench(py::module_& m) {
  m.def("bench_columns", []() { return bench::ResultColumns(); },
        "The columns of `sddt bench`'s results CSV, in order.");
  m.def("bench_shapes", &BenchShapes, py::arg("dataset_dir"),
        py::arg("shapes") = std::vector<std::string>{},
        "The dataset's shapes, as `sddt bench DATASET_DIR [--shapes ...]` reads them (manifest.csv "
        "or, without one, every *.csv / *.json outline): a list of dicts {\"name\", \"path\", "
        "\"points\" (N, 2) as read, \"stroke_starts\"}.");
  m.def("bench_run", &BenchRun, py::arg("name"), py::arg("points"), py::arg("method"),
        py::arg("seed"), py::kw_only(), py::arg("max_time") = 120.0, py::arg("contact") = true,
        py::arg("models_dir") = "", py::arg("stroke_starts") = std::vector<int>{},
        "One run of `sddt bench`: validate the shape's points, fit (or run the baseline) with "
        "this seed and evaluate. Returns the results row as a dict {column: text}; a failed run "
        "is a row whose status is ERROR or INADMISSIBLE, not an exception.");
  m.def("bench_write", &BenchWrite, py::arg("rows"), py::arg("output"),
        py::arg("title") = "sddt bench",
        "Writes rows of bench_run as `sddt bench` does: sorted by (shape, solver, seed), the CSV "
        "and its Markdown summary beside it (.md), each atomically.");
}

}  // namespace sddt::python
