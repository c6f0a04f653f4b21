// `sddt-viz`: the figures and the interactive sketch window (gallery.cpp, overlay.cpp, plot.cpp,
// sketch.cpp), run by `sddt gallery|overlay|plot|sketch` (helper_programs.hpp) or directly.
#include "command.hpp"

int main(int argc, char** argv) {
  return sddt::cli::RunProgram(argc, argv, "sddt-viz: the figures and the sketch window of sddt",
                               "sddt-viz 0.1.0");
}
