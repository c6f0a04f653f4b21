#include "results.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <utility>

#include "csv.hpp"
#include "sddt/atomic_file.hpp"
#include "sddt/error.hpp"
#include "sddt/input_file.hpp"
#include "summary.hpp"

namespace sddt::bench {
namespace {

namespace fs = std::filesystem;

// The one mapping between the CSV's columns and ResultRow's fields: the fixed leading columns
// (tests and scripts rely on them), then the extras.
using Column = std::pair<const char*, std::string ResultRow::*>;
const std::array<Column, 19> kColumns = {{
    {"shape", &ResultRow::shape},
    {"solver", &ResultRow::method},
    {"seed", &ResultRow::seed},
    {"status", &ResultRow::status},
    {"time", &ResultRow::time},
    {"iterations", &ResultRow::iterations},
    {"H", &ResultRow::h},
    {"H_normalised", &ResultRow::h_normalised},
    {"contact_H", &ResultRow::contact_h},
    {"H_abs", &ResultRow::h_abs},
    {"contact_H_abs", &ResultRow::contact_h_abs},
    {"contact_points", &ResultRow::contact_points},
    {"eval_time", &ResultRow::eval_time},
    {"params", &ResultRow::params},
    {"oas", &ResultRow::oas},
    {"message", &ResultRow::message},
    {"length_ratio", &ResultRow::length_ratio},
    {"max_condition", &ResultRow::max_condition},
    {"verdict", &ResultRow::verdict},
}};
// Files written before the verdict columns were appended have only the first 16.
constexpr std::size_t kColumnsBeforeVerdict = 16;

ResultRow FromFields(std::vector<std::string> fields) {
  ResultRow row;
  for (std::size_t i = 0; i < fields.size(); ++i) row.*kColumns[i].second = std::move(fields[i]);
  return row;
}

bool RowLess(const ResultRow& a, const ResultRow& b) {
  if (a.shape != b.shape) return a.shape < b.shape;
  if (a.method != b.method) return a.method < b.method;
  return std::stoll(a.seed) < std::stoll(b.seed);
}

}  // namespace

const std::vector<std::string>& ResultColumns() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Column& c : kColumns) n.emplace_back(c.first);
    return n;
  }();
  return names;
}

std::vector<std::string> RowFields(const ResultRow& row) {
  std::vector<std::string> fields;
  for (const Column& c : kColumns) fields.push_back(row.*c.second);
  return fields;
}

ResultRow RowFromFields(std::vector<std::string> fields) {
  if (fields.size() != kColumns.size()) {
    throw InputError("a results row has " + std::to_string(fields.size()) + " fields; expected " +
                     std::to_string(kColumns.size()));
  }
  return FromFields(std::move(fields));
}

std::string Number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

std::string CsvText(const std::vector<ResultRow>& rows) {
  std::string text;
  for (std::size_t i = 0; i < kColumns.size(); ++i) text += (i ? "," : "") + ResultColumns()[i];
  text += "\n";
  for (const ResultRow& row : rows) {
    for (std::size_t i = 0; i < kColumns.size(); ++i)
      text += (i ? "," : "") + CsvField(row.*kColumns[i].second);
    text += "\n";
  }
  return text;
}

std::vector<ResultRow> ReadResults(const std::string& path) {
  const std::vector<std::string>& columns = ResultColumns();
  // The one bounded reader (256 MiB, directories and devices named as such).
  std::istringstream in(ReadInputFile(path, InputFileKind::kTable));
  std::string line;
  if (!std::getline(in, line)) throw InputError(path + ":1: empty file, expected a header");
  const std::vector<std::string> header = CsvSplit(line);
  const std::vector<std::string> older(columns.begin(), columns.begin() + kColumnsBeforeVerdict);
  if (header != columns && header != older) {
    std::string expected;
    for (const auto& h : columns) expected += (expected.empty() ? "" : ",") + h;
    throw InputError(path + ":1: header does not match; expected '" + expected + "'");
  }
  std::vector<ResultRow> rows;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    std::vector<std::string> fields = CsvSplit(line);
    if (fields.size() != header.size()) {
      throw InputError(path + ":" + std::to_string(number) + ": expected " +
                       std::to_string(header.size()) + " fields, found " +
                       std::to_string(fields.size()));
    }
    ResultRow row = FromFields(std::move(fields));
    try {
      (void)std::stoll(row.seed);
    } catch (const std::exception&) {
      throw InputError(path + ":" + std::to_string(number) + ": field 'seed' is not an integer: '" +
                       row.seed + "'");
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

std::vector<ResultRow> MergeResults(const std::vector<std::string>& paths) {
  std::vector<ResultRow> rows;
  std::map<std::string, std::string> origin;  // run key -> the file it came from
  for (const auto& path : paths) {
    for (ResultRow& row : ReadResults(path)) {
      const std::string key = row.shape + "," + row.method + "," + row.seed;
      const auto [it, fresh] = origin.emplace(key, path);
      if (!fresh) {
        throw InputError(path + ": run (" + key + ") is also in " + it->second +
                         " (overlapping shards?)");
      }
      rows.push_back(std::move(row));
    }
  }
  return rows;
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

void WriteResults(std::vector<ResultRow> rows, const std::string& output,
                  const std::string& title) {
  CreateParentDirectory(output);
  std::sort(rows.begin(), rows.end(), RowLess);
  WriteFileAtomically(output, CsvText(rows));
  WriteFileAtomically(MarkdownPath(output), SummaryMarkdown(rows, title));
}

}  // namespace sddt::bench
