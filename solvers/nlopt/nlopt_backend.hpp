#pragma once
// The NLopt epigraph backends (RunNlopt in backend.hpp) with their tunable settings.
#include <string>

#include <Eigen/Core>

#include "epigraph.hpp"

namespace sddt::solvers {

struct NloptSettings {
  int round_evaluations = 0;           // evaluations per active-set round (0: the default)
  double initial_step = 0.05;          // first trust radius of MMA / CCSA-Q (unbounded variables)
  double constraint_tolerance = 1e-9;  // on the scaled constraints (t ~ 1)
  // SLSQP keeps dense (variables x variables) BFGS and least-squares matrices: refused above
  // this many variables (measured in bench/epigraph_bench.cpp, see solvers/README.md).
  int slsqp_max_variables = 1500;
};

// RunNlopt with explicit settings. Throws sddt::InputError for an unknown algorithm and for
// SLSQP above settings.slsqp_max_variables.
BackendResult RunNloptWithSettings(BackendContext& context, const Eigen::VectorXd& x0,
                                   const std::string& algorithm, const NloptSettings& settings);

// NLopt's name for an nlopt_result value, e.g. "ROUNDOFF_LIMITED".
std::string NloptStatusName(int nlopt_result);
// Its FitTermination: success / ftol / xtol / stopval -> kConvergence; maxeval, maxtime, our
// forced stop and ROUNDOFF_LIMITED -> kNoConvergence (a usable point); errors -> kFailure.
FitTermination NloptTermination(int nlopt_result);
// The largest variable count an epigraph round can have for this problem (P + phases + 1).
int NloptVariableCount(const HausdorffProblem& problem);

}  // namespace sddt::solvers
