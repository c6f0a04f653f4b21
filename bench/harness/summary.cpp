#include "summary.hpp"

#include <algorithm>
#include <map>
#include <sstream>

namespace sddt::bench {
namespace {

// A numeric cell's value; -1 (not available) when it is not a number.
double Value(const std::string& cell) {
  try {
    return std::stod(cell);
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

}  // namespace

std::string SummaryMarkdown(const std::vector<ResultRow>& rows, const std::string& title) {
  std::vector<std::string> methods, shapes;
  for (const ResultRow& r : rows) {
    if (std::find(methods.begin(), methods.end(), r.method) == methods.end())
      methods.push_back(r.method);
    if (std::find(shapes.begin(), shapes.end(), r.shape) == shapes.end())
      shapes.push_back(r.shape);
  }
  auto usable = [](const ResultRow& r) { return Value(r.h_normalised) >= 0.0; };
  std::ostringstream md;
  md << "# " << title << "\n\n"
     << rows.size() << " runs, " << shapes.size() << " shapes, " << methods.size()
     << " methods. H = exact Hausdorff distance of the learned cycle to the sketch; contact H = "
        "the paper's rollout evaluation (three starts, points with |y| < 1e-4 mean radii); both "
        "divided by the sketch's bounding-box diagonal. Failed runs are counted, not in the "
        "medians.\n\n"
     << "| method | O.A.S. | runs | failed | median H | worst H | median contact H | worst "
        "contact H | median time (s) | good verdicts |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& m : methods) {
    std::vector<double> h, c, t;
    int runs = 0, failed = 0, good = 0, judged = 0;
    std::string oas = "?";
    for (const ResultRow& r : rows) {
      if (r.method != m) continue;
      ++runs;
      oas = r.oas;
      if (!r.verdict.empty()) ++judged;
      if (r.verdict == "good") ++good;
      if (!usable(r)) {
        ++failed;
        continue;
      }
      h.push_back(Value(r.h_normalised));
      if (Value(r.contact_h) >= 0.0) c.push_back(Value(r.contact_h));
      t.push_back(Value(r.time));
    }
    md << "| " << m << " | " << oas << " | " << runs << " | " << failed << " | " << Cell(Median(h))
       << " | " << Cell(h.empty() ? -1.0 : *std::max_element(h.begin(), h.end())) << " | "
       << Cell(Median(c)) << " | " << Cell(c.empty() ? -1.0 : *std::max_element(c.begin(), c.end()))
       << " | " << Cell(Median(t)) << " | "
       << (judged > 0 ? std::to_string(good) + " / " + std::to_string(judged) : "-") << " |\n";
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
      for (const ResultRow& r : rows)
        if (r.shape == s && r.method == m && usable(r)) h.push_back(Value(r.h_normalised));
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
        for (const ResultRow& r : rows) {
          if (r.method != m) continue;
          oas = r.oas;
          if (r.shape == s && Value(r.contact_h) >= 0.0) c.push_back(Value(r.contact_h));
        }
        cells << " " << Cell(Median(c)) << " |";
      }
      md << " " << oas << " |" << cells.str() << "\n";
    }
  }
  int errors = 0;
  for (const ResultRow& r : rows)
    if (r.status == "ERROR" || r.status == "INADMISSIBLE") ++errors;
  if (errors) md << "\n" << errors << " runs ended with an error; see the message column.\n";
  return md.str();
}

}  // namespace sddt::bench
