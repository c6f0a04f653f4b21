#pragma once
// The results table of `sddt bench`: one ResultRow per (shape, method, seed), as CSV. The column
// names and their order are a contract (bench/run_benchmarks.sh, bench/fit_study.py,
// tests/bench_cli_test.cpp): ResultColumns() is their one definition.
#include <string>
#include <vector>

namespace sddt::bench {

// A numeric cell's "not available" (failed run, no contact points).
inline constexpr const char* kNotAvailable = "-1";

// One run. The cells hold the CSV text: a number is formatted (Number) once, when the runner sets
// it, so the summary of a run and that of its merged shards see the same values, and bench-merge
// writes back exactly what it read.
struct ResultRow {
  std::string shape;
  std::string method;  // column "solver": a Fit solver or a baseline
  std::string seed;
  std::string status;  // FitTermination's name, or ERROR / INADMISSIBLE
  std::string time = kNotAvailable;  // fit (training) wall time, s
  std::string iterations = kNotAvailable;
  std::string h = kNotAvailable;             // "H": / bounding-box diagonal
  std::string h_normalised = kNotAvailable;  // the same number
  std::string contact_h = kNotAvailable;     // / bounding-box diagonal
  std::string h_abs = kNotAvailable;         // sketch units
  std::string contact_h_abs = kNotAvailable;
  std::string contact_points = kNotAvailable;
  std::string eval_time = kNotAvailable;  // the evaluation's wall time, s
  std::string params = kNotAvailable;
  std::string oas;  // "yes" / "no": orbitally asymptotically stable by construction
  std::string message;
  // Appended columns (a file without them, from before, still reads: they stay unknown).
  std::string length_ratio = kNotAvailable;  // learned cycle length / sketch length
  std::string max_condition = kNotAvailable;  // of J_F along the base cycle
  std::string verdict;  // FitVerdict's name ("good" / "poor"); empty when not judged
};

// The header, in column order.
const std::vector<std::string>& ResultColumns();

// A row's cells in column order, and back (sddt::InputError for another field count).
std::vector<std::string> RowFields(const ResultRow& row);
ResultRow RowFromFields(std::vector<std::string> fields);

// A number as written in the table and the summary: 6 significant digits.
std::string Number(double v);

// The CSV text: the header, then one line per row in the given order.
std::string CsvText(const std::vector<ResultRow>& rows);

// Reads a CSV written by sddt bench (also one from before the appended columns). Throws
// sddt::InputError naming the file (and line) for another header, a wrong field count or a seed that is not an integer.
std::vector<ResultRow> ReadResults(const std::string& path);

// The rows of every file; throws sddt::InputError when a (shape, method, seed) is in two files
// (overlapping shards).
std::vector<ResultRow> MergeResults(const std::vector<std::string>& paths);

// The summary's path: the CSV's with the extension .md.
std::string MarkdownPath(const std::string& csv);

// Creates the output's directory; throws sddt::InputError when it cannot.
void CreateParentDirectory(const std::string& output);

// Sorts the rows by (shape, method, seed) and writes the CSV and its Markdown summary
// (SummaryMarkdown with this title), each atomically.
void WriteResults(std::vector<ResultRow> rows, const std::string& output,
                  const std::string& title);

}  // namespace sddt::bench
