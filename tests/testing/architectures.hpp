#pragma once
// A network architecture in one expression, for the tests that sweep several.
#include "sddt/inn.hpp"

namespace sddt::testing {

inline InnArchitecture Arch(int blocks, int width, int depth, int fourier, Activation act) {
  InnArchitecture a;
  a.blocks = blocks;
  a.width = width;
  a.depth = depth;
  a.fourier_frequencies = fourier;
  a.activation = act;
  return a;
}

}  // namespace sddt::testing
