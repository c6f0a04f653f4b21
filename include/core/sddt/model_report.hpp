#pragma once
// A model and its stability certificate as JSON: what `sddt info --json` prints and the Python
// module's Model.info() / Model.floquet() return, written once.
#include <string>

#include "sddt/floquet.hpp"
#include "sddt/model.hpp"

namespace sddt {

// {"architecture": {"blocks", "width", "depth", "fourier_frequencies", "clamp", "activation",
// "description"}, "parameter_count", "base": {"mu", "alpha", "radius", "centre", "angular_speed",
// "direction", "period"}, "normalisation": {"centre", "scale"}, "T_world_surface" (4 x 4 rows),
// "provenance" (when the model has one)}, in that order, compact.
std::string ModelInfoJson(const Model& model);
// {"period", "numerical", "analytic", "numerical_exponents", "analytic_exponents",
// "max_abs_error", "max_exponent_error", "closure_error", "tolerance", "exponent_tolerance",
// "consistent"}, compact.
std::string FloquetJson(const FloquetReport& report);

}  // namespace sddt
