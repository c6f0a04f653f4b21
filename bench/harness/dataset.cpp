#include "dataset.hpp"

#include <algorithm>
#include <filesystem>
#include <set>
#include <sstream>

#include "csv.hpp"
#include "sddt/error.hpp"
#include "sddt/input_file.hpp"
#include "sddt/sketch.hpp"

namespace sddt::bench {

namespace fs = std::filesystem;

std::vector<Shape> ReadDataset(const std::string& dir, const std::vector<std::string>& only) {
  const std::string manifest = (fs::path(dir) / "manifest.csv").string();
  // The one bounded reader (256 MiB, directories and devices named as such).
  std::istringstream in(ReadInputFile(manifest, InputFileKind::kTable));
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
      shape.surface = SurfaceSketch::FromReport(report, Eigen::Isometry3d::Identity(), {});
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

}  // namespace sddt::bench
