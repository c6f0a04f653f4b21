// MinimizeDerivativeFree: one nlopt::opt (LN_SBPLX or LN_NELDERMEAD) over a std::function.
#include "nlopt/derivative_free.hpp"

#include <nlopt.hpp>

#include <stdexcept>
#include <string>

#include "sddt/error.hpp"

namespace sddt::solvers {

double MinimizeDerivativeFree(const DerivativeFreeObjective& f, std::vector<double>& x,
                              const DerivativeFreeOptions& options) {
  const auto n = static_cast<unsigned>(x.size());
  nlopt::opt opt(options.method == DerivativeFreeMethod::kSubplex ? nlopt::LN_SBPLX
                                                                  : nlopt::LN_NELDERMEAD,
                 n);
  if (!options.lower_bounds.empty()) opt.set_lower_bounds(options.lower_bounds);
  if (!options.upper_bounds.empty()) opt.set_upper_bounds(options.upper_bounds);
  if (!options.initial_step.empty()) opt.set_initial_step(options.initial_step);
  opt.set_xtol_rel(options.xtol_rel);
  opt.set_maxeval(options.max_evaluations);
  opt.set_min_objective(
      [](unsigned size, const double* xs, double*, void* data) {
        return (*static_cast<const DerivativeFreeObjective*>(data))(
            std::vector<double>(xs, xs + size));
      },
      const_cast<DerivativeFreeObjective*>(&f));  // NLopt's void*; only read through
  double value = 0.0;
  try {
    opt.optimize(x, value);
  } catch (const nlopt::roundoff_limited&) {
    value = f(x);
  } catch (const std::runtime_error& e) {
    throw Error(std::string("NLopt failed: ") + e.what());
  }
  return value;
}

}  // namespace sddt::solvers
