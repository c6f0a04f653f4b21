#pragma once
// The Markdown summary written next to the results CSV: per method median and worst H, median
// contact H and time, failures; wins per shape; the per-shape table; the paper's Table 1 layout
// when star / knight / arrow are present.
#include <string>
#include <vector>

#include "results.hpp"

namespace sddt::bench {

std::string SummaryMarkdown(const std::vector<ResultRow>& rows, const std::string& title);

}  // namespace sddt::bench
