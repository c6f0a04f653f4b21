#pragma once
// The NLopt epigraph backends (RunNlopt in backend.hpp) with their tunable settings.
#include <string>

#include <Eigen/Core>

#include "epigraph.hpp"

namespace sddt::solvers {

struct NloptSettings {
  double trust_radius = -1.0;          // initial trust radius on theta (< 0: the driver's default)
  int round_evaluations = 0;           // evaluations per active-set round (0: the default)
  double initial_step = 0.05;          // first trust radius of MMA / CCSA-Q (unbounded variables)
  double constraint_tolerance = 1e-9;  // on the scaled constraints (t ~ 1)
  // MMA / CCSA-Q solve a dual problem in the m multipliers at each inner iteration, every dual
  // evaluation O(m n); NLopt's defaults (ftol 1e-14, 100000 evaluations) make that dual cost
  // dominate by far (365 ms per evaluation at P = 828, 64 rows), so it is solved loosely:
  // 10 dual evaluations cost 62 ms per MMA evaluation at P = 4128, 160 rows, 50 cost 265 ms,
  // with the same progress over 40 evaluations.
  double dual_ftol_rel = 1e-5;
  int dual_maxeval = 10;
  // SLSQP keeps dense (variables x variables) BFGS and least-squares matrices and its
  // iteration costs ~n^3: measured 50 ms per iteration at ~400 variables (P = 368 plus live
  // phases), so ~0.5-1 s at 800 and more beyond: refused above this many variables.
  int slsqp_max_variables = 800;
};

// Throws sddt::InputError when the algorithm refuses a problem this size (SLSQP's dense matrix),
// before any work is done.
void CheckNloptProblemSize(const HausdorffProblem& problem, const std::string& algorithm,
                           const NloptSettings& settings = NloptSettings());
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
