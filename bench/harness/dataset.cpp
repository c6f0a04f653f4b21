#include "dataset.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <set>
#include <sstream>

#include "csv.hpp"
#include "sddt/error.hpp"
#include "sddt/input_file.hpp"
#include "sddt/sketch.hpp"

namespace sddt::bench {

namespace fs = std::filesystem;

namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// The manifest's shapes, in its order: <name>.csv beside it.
std::vector<DatasetFile> ManifestEntries(const std::string& dir, const std::string& manifest) {
  // The one bounded reader (256 MiB, directories and devices named as such).
  std::istringstream in(ReadInputFile(manifest, InputFileKind::kTable));
  std::string line;
  if (!std::getline(in, line)) throw InputError(manifest + ":1: empty manifest");
  const std::vector<std::string> header = CsvSplit(line);
  const auto name_it = std::find(header.begin(), header.end(), "name");
  if (name_it == header.end()) throw InputError(manifest + ":1: no 'name' column in the header");
  const auto name_column = static_cast<std::size_t>(name_it - header.begin());
  std::vector<DatasetFile> entries;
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
    entries.push_back({name, (fs::path(dir) / (name + ".csv")).string()});
  }
  return entries;
}

// Without a manifest: every outline file (*.csv, *.json) of the folder, by file name, named by
// its stem.
std::vector<DatasetFile> FolderEntries(const std::string& dir) {
  std::error_code error;
  if (!fs::is_directory(dir, error)) {
    throw InputError(dir + ": no such dataset directory (expected a directory with manifest.csv "
                     "or outline files <name>.csv / <name>.json)");
  }
  std::vector<DatasetFile> entries;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir, error)) {
    const fs::path& path = entry.path();
    const std::string extension = Lower(path.extension().string());
    if ((extension != ".csv" && extension != ".json") || path.filename().string()[0] == '.')
      continue;
    std::error_code file_error;
    if (!entry.is_regular_file(file_error)) continue;
    entries.push_back({path.stem().string(), path.string()});
  }
  if (error) throw InputError(dir + ": cannot list the directory: " + error.message());
  std::sort(entries.begin(), entries.end(),
            [](const DatasetFile& a, const DatasetFile& b) { return a.path < b.path; });
  for (std::size_t i = 1; i < entries.size(); ++i) {
    if (entries[i].name == entries[i - 1].name) {
      throw InputError(dir + ": two outline files are named '" + entries[i].name + "' (" +
                       entries[i - 1].path + ", " + entries[i].path +
                       "); keep one, or list the shapes in a manifest.csv");
    }
  }
  if (entries.empty()) {
    throw InputError(dir + ": no manifest.csv and no outline files (*.csv, *.json) in it");
  }
  return entries;
}

}  // namespace

Shape MakeShape(const std::string& name, const Sketch& sketch) {
  Shape shape;
  shape.name = name;
  const AdmissibilityReport report = CheckAdmissibility(sketch.points, {}, sketch.stroke_starts);
  if (report.admissible) {
    shape.surface = SurfaceSketch::FromReport(report, Eigen::Isometry3d::Identity(), {});
  } else {
    shape.problem = "inadmissible sketch (see sddt validate)";
  }
  return shape;
}

std::vector<DatasetFile> ListDataset(const std::string& dir, const std::vector<std::string>& only) {
  const std::string manifest = (fs::path(dir) / "manifest.csv").string();
  std::error_code error;
  const bool has_manifest = fs::exists(fs::symlink_status(manifest, error));
  const std::string listing = has_manifest ? manifest : dir + " (its outline files, no manifest)";
  const std::vector<DatasetFile> entries =
      has_manifest ? ManifestEntries(dir, manifest) : FolderEntries(dir);
  std::vector<DatasetFile> files;
  for (const DatasetFile& entry : entries) {
    if (only.empty() || std::find(only.begin(), only.end(), entry.name) != only.end())
      files.push_back(entry);
  }
  for (const auto& name : only) {
    const bool listed = std::any_of(entries.begin(), entries.end(), [&name](const DatasetFile& e) {
      return e.name == name;
    });
    if (!listed) throw InputError("--shapes: '" + name + "' is not in " + listing);
  }
  if (files.empty()) throw InputError(listing + ": no shapes to run");
  return files;
}

std::vector<Shape> ReadDataset(const std::string& dir, const std::vector<std::string>& only) {
  std::vector<Shape> shapes;
  for (const DatasetFile& file : ListDataset(dir, only))
    shapes.push_back(MakeShape(file.name, ReadSketch(file.path)));
  return shapes;
}

}  // namespace sddt::bench
