#pragma once
// The minimax finish: after the smooth surrogate's stages, prox-linear (SQP-style) steps on the
// true objective max_k term_k(x) + alpha reg(theta), whose subproblem holds only the live terms
// and is solved in its dual, a QP in the |live| multipliers (solvers/README.md has the numbers).
//
// The finish measures what the exact Hausdorff distance measures: its own problem has one sketch
// term (with its phase variable) per vertex of the sketch polyline, not per arc-length sample,
// and twice as many base-cycle samples. (On the star, the smooth fit's sample max
// is a third of its exact H: the polyline's vertices between the samples and the cycle between
// its samples decide H, and a finish on the fit's own samples cannot lower it.)
//
// At x, with the live terms L (the largest, near the max) and s = the largest term, each live
// term and the regulariser are linearised (q_k + g_k.d, rho + r.d, scaled by 1/s) and the step d
// solves
//   min_{d, t >= 0}  t + r.d + (lambda / 2) |d|^2_W   s.t.  q_k + g_k.d <= t  (k in L),
// W = diag(1 on theta, phase_weight on the live phases). t >= 0 is no restriction (every term is
// a squared distance). Its dual is
//   max_{mu >= 0, sum mu <= 1}  mu.q - (1 / 2 lambda) |G^T mu + r|^2_{W^-1},
// i.e. min 1/2 mu^T H mu - b.mu with H = G W^-1 G^T / lambda and b = q - G W^-1 r / lambda, and
// d = -W^-1 (G^T mu + r) / lambda. H is |L| x |L|: forming it costs |L|^2 P once per iterate, and
// the dual's solver never sees the P parameters (the primal's KKT matrix, factorised by Ipopt's
// MUMPS, costs about P |L|^2 per iteration). lambda is a trust-region parameter: a step is taken
// when the exact max over ALL terms falls by a fair share of what the linear model predicted,
// and lambda shrinks or grows with that ratio.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "backend.hpp"

namespace sddt::solvers {

// min_mu 1/2 mu^T H mu - b.mu  s.t.  mu >= 0, sum mu <= 1 (H symmetric positive semidefinite).
struct SimplexQp {
  Eigen::MatrixXd hessian;  // H (both triangles filled)
  Eigen::VectorXd linear;   // b
  double Objective(const Eigen::VectorXd& mu) const {
    return 0.5 * mu.dot(hessian * mu) - linear.dot(mu);
  }
};

struct SimplexQpOutcome {
  Eigen::VectorXd mu;  // feasible (projected onto the constraints by the caller's solver)
  FitTermination termination = FitTermination::kFailure;
  std::string status = "not run";  // the solver's own status word
  int iterations = 0;
};

// A solver of the finish's dual (simplex_qp_active_set.cpp, solvers/ipopt/, solvers/nlopt/).
class SimplexQpSolver {
 public:
  virtual ~SimplexQpSolver() = default;
  virtual std::string name() const = 0;
  // From mu0 (feasible); the result is feasible whatever the solver's status.
  virtual SimplexQpOutcome Solve(const SimplexQp& qp, const Eigen::VectorXd& mu0) = 0;
};

// The exact primal active-set solver of the dual (simplex_qp_active_set.cpp), in every build;
// the Ipopt and NLopt solvers, in the builds that have them (SDDT_WITH_IPOPT, SDDT_WITH_NLOPT).
// algorithm: "mma", "ccsaq" or "slsqp" (sddt::InputError otherwise).
std::unique_ptr<SimplexQpSolver> MakeActiveSetSimplexQpSolver();
std::unique_ptr<SimplexQpSolver> MakeIpoptSimplexQpSolver();
std::unique_ptr<SimplexQpSolver> MakeNloptSimplexQpSolver(const std::string& algorithm);

// mu clipped to [0, 1] and scaled onto sum mu <= 1.
Eigen::VectorXd ProjectOntoSimplexQpConstraints(const Eigen::VectorXd& mu);

// The primal of one subproblem, for the finish and its tests: G (|L| x N), q, r (N), the metric's
// diagonal w (N) and lambda.
struct ProxLinearProblem {
  Eigen::MatrixXd G;
  Eigen::VectorXd q, r, w;
  double lambda = 1.0;
  // G W^-1 G^T and G W^-1 r, which every lambda shares: Prepare() computes them once for the
  // current G, r, w (the |L|^2 N part of the cost); Dual() without them computes them itself.
  Eigen::MatrixXd gram;
  Eigen::VectorXd gram_r;
  void Prepare();
  // Its dual.
  SimplexQp Dual() const;
  // The primal step of a dual point: d = -W^-1 (G^T mu + r) / lambda.
  Eigen::VectorXd Step(const Eigen::VectorXd& mu) const;
  // max(0, max_k q_k + g_k.d) + r.d: the linear model of the (scaled) merit at d, minus its
  // value at 0 for the predicted decrease.
  double Model(const Eigen::VectorXd& d) const;
};

struct MinimaxFinishOptions {
  int max_sketch_points = 8192;   // polylines with more vertices: that many arc-length samples
  int min_cycle_samples = 2048;   // base-cycle samples: twice the sketch terms within these
  int max_cycle_samples = 8192;
  int max_iterations = 40;        // prox-linear iterations (each one Jacobian of the live rows)
  // The deterministic budget: work units of P x (points evaluated), the set-up counted as 5 P N
  // and each iteration as P (N + max_live^2 / 4) for the N points of the finish's problem
  // (measured on this machine at about 4e8 units per CPU second, solvers/README.md); 0: none.
  // No cap on CPU time besides: any makes the result depend on the machine and its load (a 3 s
  // cap, three times what this budget costs here, bound on a CI machine 3.4 times slower and gave
  // the same seed H differing by 2.3 %; one at 0.9 s by up to 4 % under load). The fit's
  // wall-clock limit (FitOptions::max_time_in_seconds) still bounds the finish.
  double work_units = 4e8;
  int max_live = 128;             // at most this many live terms (the largest)
  double live_margin = 0.5;       // live: terms >= (1 - margin) * the largest
  double phase_weight = 1.0;      // W on the live phases (theta: 1)
  double accept_ratio = 0.1;      // actual / predicted decrease needed to take a step
  // Exchange steps (HausdorffProblem::AddWorstCyclePoints) before the first iteration and every
  // so many accepted steps (0: never). Off: on a spiky cycle (the eagle) one costs 0.6 s, and the
  // dense cycle samples see what they would add.
  bool initial_exchange = false;
  int exchange_every = 0;
  // The start's and the end's H are compared with the cycle sampled to this fraction of the
  // samples' max distance; the end is kept when better by twice that.
  double comparison_tolerance = 0.01;
  double min_lambda = 1e-8, max_lambda = 1e12;
};

// The finish from x0 (normally the smooth stages' result) on the context's problem's sketch and
// network: never returns a point whose Hausdorff distance is larger than x0's (compared within
// comparison_tolerance, see above; the
// network's parameters change, the phases are refreshed for the context's problem). Log rows
// "<dual solver> iteration k (|L| live, lambda ..., ratio ...)" under the context's prefix.
BackendResult RunMinimaxFinish(BackendContext& context, const Eigen::VectorXd& x0,
                               SimplexQpSolver& dual, const MinimaxFinishOptions& options = {});

}  // namespace sddt::solvers
