#pragma once
// The sketch input of the fit, validate, eval and plot commands: LoadSketchInput
// (sddt/sketch_input.hpp) and the stroke repair's options.
#include "sddt/sketch_input.hpp"
#include "sddt/stroke_repair.hpp"

namespace CLI {
class App;
}

namespace sddt::cli {

// --no-repair and the repair thresholds (--repair-loop-span, --repair-loop-area, --repair-spike,
// --repair-hesitation, --repair-closing, --repair-stroke-gap), shared by validate and fit so they
// clean a stroke alike. `repair` must outlive the parse.
void AddRepairOptions(CLI::App* sub, StrokeRepairOptions* repair);

}  // namespace sddt::cli
