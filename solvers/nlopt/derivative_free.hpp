#pragma once
// Derivative-free local minimisation with NLopt's simplex methods, for code outside this folder
// (the base-circle baseline), so that NLopt is included only in solvers/nlopt and solvers/smooth.
// Part of the nlopt component: defined only when sddt is built with SDDT_WITH_NLOPT.
#include <functional>
#include <vector>

namespace sddt::solvers {

enum class DerivativeFreeMethod {
  kSubplex,     // NLopt LN_SBPLX
  kNelderMead,  // NLopt LN_NELDERMEAD
};

struct DerivativeFreeOptions {
  DerivativeFreeMethod method = DerivativeFreeMethod::kSubplex;
  std::vector<double> lower_bounds, upper_bounds;  // empty: unbounded
  std::vector<double> initial_step;                // empty: NLopt's heuristic
  double xtol_rel = 1e-6;
  int max_evaluations = 1000;
};

using DerivativeFreeObjective = std::function<double(const std::vector<double>& x)>;

// Minimises f locally from x; x becomes the best point found and the return value is f there.
// ROUNDOFF_LIMITED (the simplex collapsed, e.g. on a kink of a nonsmooth objective) is a usable
// end: x is kept and f is evaluated there once more for the value. NLopt's other run-time
// failures throw sddt::Error("NLopt failed: ..."); invalid settings throw std::invalid_argument.
double MinimizeDerivativeFree(const DerivativeFreeObjective& f, std::vector<double>& x,
                              const DerivativeFreeOptions& options);

}  // namespace sddt::solvers
