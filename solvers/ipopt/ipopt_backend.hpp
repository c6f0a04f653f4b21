#pragma once
// The Ipopt epigraph backend (RunIpopt in backend.hpp) and hooks that let tests and benchmarks
// reach its TNLP without Ipopt's headers.
#include <string>

#include <Eigen/Core>

#include "epigraph.hpp"

namespace sddt::solvers {

struct IpoptSettings {
  double trust_radius = -1.0;  // initial trust radius on theta (< 0: the driver's default)
  int round_iterations = 0;    // inner Ipopt iterations per active-set round (0: the default)
  bool warm_start = true;      // warm_start_init_point with the previous round's multipliers
  int lbfgs_memory = 6;        // limited_memory_max_history
  double mu_init = 1e-3;       // initial barrier parameter
  bool adaptive_mu = true;     // mu_strategy adaptive (else monotone)
  // MUMPS factorises the KKT matrix with the dense |live| x P block at a cost that grows like
  // P |live|^2 (each parameter's pivot passes a |live|^2 contribution block on): measured
  // 0.2 s per iteration at P = 4128 with 40 rows, 1.2-2 s with 160 (bench/epigraph_bench.cpp).
  // So Ipopt keeps at most this many live rows, whatever FitOptions::active_constraints says.
  int max_live_rows = 64;
  int mumps_pivot_order = -1;  // MUMPS ICNTL(7) (-1: Ipopt's default, 7 = automatic)
};

// RunIpopt with explicit settings (RunIpopt uses the defaults).
BackendResult RunIpoptWithSettings(BackendContext& context, const Eigen::VectorXd& x0,
                                   const IpoptSettings& settings);

// Ipopt's name for an ApplicationReturnStatus value, e.g. "Solve_Succeeded".
std::string IpoptStatusName(int application_return_status);
// Its FitTermination: succeeded / acceptable -> kConvergence; iteration, time, user stop and
// too-small search direction -> kNoConvergence (the iterate is usable); errors -> kFailure.
FitTermination IpoptTermination(int application_return_status);

// For tests: the constraint values and the dense constraint Jacobian of the round's TNLP at z,
// exactly as Ipopt receives them (get_nlp_info, eval_g and eval_jac_g in both modes).
void EvaluateIpoptProgram(EpigraphSubproblem& sub, const Eigen::VectorXd& z, Eigen::VectorXd* g,
                          Eigen::MatrixXd* jacobian);

}  // namespace sddt::solvers
