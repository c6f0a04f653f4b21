#include "sketch_input.hpp"

#include "command.hpp"

namespace sddt::cli {

void AddRepairOptions(CLI::App* sub, StrokeRepairOptions* repair) {
  sub->add_flag_callback(
      "--no-repair", [repair]() { repair->enabled = false; },
      "No stroke repair: refuse every crossing and pen lift exactly as drawn (an overshoot, a "
      "jitter loop, a spike, a hesitation are then errors or left in)");
  sub->add_option("--repair-loop-span", repair->loop_span,
                  "Cut off a self-crossing's loop that spans at most this fraction of the stroke")
      ->capture_default_str()
      ->transform(NumberIn(0.0, 0.25));
  sub->add_option("--repair-loop-area", repair->loop_area,
                  "... or encloses at most this fraction of the squared bounding-box diagonal")
      ->capture_default_str()
      ->transform(NumberIn(0.0, 0.01));
  sub->add_option("--repair-spike", repair->spike_length,
                  "Remove back-tracking spikes up to this fraction of the diagonal long")
      ->capture_default_str()
      ->transform(NumberIn(0.0, 0.1));
  sub->add_option("--repair-hesitation", repair->hesitation_radius,
                  "Merge hesitation clusters (10+ points dithering in place) within this fraction "
                  "of the diagonal")
      ->capture_default_str()
      ->transform(NumberIn(0.0, 0.05));
  sub->add_option("--repair-closing", repair->closing_fraction,
                  "Search an overshoot's closing crossing in this first and last fraction of the "
                  "stroke")
      ->capture_default_str()
      ->transform(NumberIn(1e-6, 0.25));
  sub->add_option("--repair-stroke-gap", repair->stroke_gap,
                  "Join strokes (JSON \"strokes\") across gaps up to this fraction of the stroke's "
                  "length")
      ->capture_default_str()
      ->transform(NumberIn(0.0, 0.5));
  sub->add_flag_callback(
      "--no-smooth-jitter", [repair]() { repair->smooth_jitter = false; },
      "Leave a stroke's jitter as drawn (the other repairs still run)");
  sub->add_option("--repair-jitter-quanta", repair->jitter_quanta,
                  "Smooth jitter only above this many steps of the grid the points lie on (a "
                  "pixel outline's staircase is not jitter)")
      ->capture_default_str()
      ->transform(NumberIn(0.0, 100.0));
  sub->add_option("--repair-jitter-min", repair->jitter_min,
                  "... and above this fraction of the diagonal")
      ->capture_default_str()
      ->transform(NumberIn(0.0, 0.05));
}

}  // namespace sddt::cli
