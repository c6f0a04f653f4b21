// The info panel of the `all` sheet (figures.hpp): the model, its fit to the sketch, its
// provenance and the colours, as word-wrapped text.
#include <algorithm>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "figures.hpp"
#include "plot_internal.hpp"

namespace sddt::plot_internal {
namespace {

// The "Provenance" lines of the panel from the model's provenance JSON (written by `sddt fit` or
// the sketch window): the sketch file and the solver's summary; none when it is absent or not an
// object, since a model from elsewhere may carry anything there.
std::vector<std::string> ProvenanceLines(const std::string& provenance_json) {
  std::vector<std::string> lines;
  char buf[256];
  if (!provenance_json.empty()) {
    const nlohmann::json p = nlohmann::json::parse(provenance_json, nullptr, false);
    if (p.is_object()) {
      lines.push_back("Provenance");
      if (p.contains("sketch") && p["sketch"].is_string())
        lines.push_back("  sketch file: " + p["sketch"].get<std::string>());
      if (p.contains("summary") && p["summary"].is_object()) {
        const auto& sm = p["summary"];
        if (sm.contains("solver") && sm["solver"].is_string())
          lines.push_back("  solver: " + sm["solver"].get<std::string>());
        if (sm.contains("total_time_in_seconds") && sm["total_time_in_seconds"].is_number()) {
          std::snprintf(buf, sizeof buf, "  fit time: %.1f s",
                        sm["total_time_in_seconds"].get<double>());
          lines.push_back(buf);
        }
        if (sm.contains("termination") && sm["termination"].is_string())
          lines.push_back("  termination: " + sm["termination"].get<std::string>());
      }
    }
  }
  return lines;
}

}  // namespace

void DrawInfo(const Scene2& s, const PlotOptions& o, cv::Mat& image, const cv::Rect& cell) {
  cv::rectangle(image, cell, cv::Scalar(255, 255, 255), cv::FILLED);
  std::vector<std::string> lines;
  lines.push_back("Model");
  lines.push_back("  INN: " + s.model.architecture.Describe());
  char buf[256];
  const BaseSystemParams& b = s.model.base;
  std::snprintf(buf, sizeof buf, "  base: R = %.3g, mu = %.3g, alpha = %.3g, period %.4g", b.radius,
                b.mu, b.alpha, s.policy.Period());
  lines.push_back(buf);
  std::snprintf(buf, sizeof buf, "  normalisation: centre (%.4g, %.4g), scale %.4g",
                s.model.normalisation.centre.x(), s.model.normalisation.centre.y(),
                s.model.normalisation.scale);
  lines.push_back(buf);
  if (s.evaluation) {
    const CycleEvaluation& e = *s.evaluation;
    lines.push_back("Fit to the sketch");
    std::snprintf(buf, sizeof buf, "  sketch: %d points", static_cast<int>(s.sketch.cols()));
    lines.push_back(buf);
    std::snprintf(buf, sizeof buf, "  Hausdorff %.4g = %.2f%% of the bbox diagonal", e.hausdorff,
                  100 * e.hausdorff_normalised);
    lines.push_back(buf);
    std::snprintf(buf, sizeof buf, "  sketch->cycle %.4g, cycle->sketch %.4g", e.sketch_to_cycle,
                  e.cycle_to_sketch);
    lines.push_back(buf);
  }
  const std::vector<std::string> provenance = ProvenanceLines(s.model.provenance_json);
  lines.insert(lines.end(), provenance.begin(), provenance.end());
  lines.push_back("Colours");
  lines.push_back("  blue: base cycle, green: sketch, red: learned cycle");
  (void)o;
  const double font = std::clamp(cell.width / 1000.0, 0.4, 0.7);
  int base = 0;
  const int th = cv::getTextSize("Ag", plot_internal::kFontFace(), font, 1, &base).height + 10;
  int y = cell.y + 2 * th;
  const int max_width = cell.width - 40;
  for (const auto& line : lines) {
    const bool header = line.rfind("  ", 0) != 0;
    // Word-wrap to the cell; continuation lines are indented further.
    std::istringstream words(line);
    std::string word, current = header ? "" : " ";
    auto emit = [&](const std::string& text) {
      cv::putText(image, text, {cell.x + 20, y}, plot_internal::kFontFace(), font,
                  cv::Scalar(40, 40, 40), header ? 2 : 1, cv::LINE_AA);
      y += header ? th + 4 : th;
    };
    while (words >> word) {
      const std::string candidate = current + (current.empty() || current == " " ? "" : " ") + word;
      const int width =
          cv::getTextSize(" " + candidate, plot_internal::kFontFace(), font, 1, &base).width;
      if (width > max_width && current.size() > 1) {
        emit(" " + current);
        current = "     " + word;
      } else {
        current = candidate;
      }
    }
    emit(" " + current);
  }
}

}  // namespace sddt::plot_internal
