#pragma once
// The epigraph program min t + alpha reg(theta) s.t. term_k(x) <= t, shared by the Ipopt and NLopt
// backends, and the active-set driver that solves it with any of them.
//
// The full program has n + m constraints (~512) whose Jacobian rows are dense in the P network
// parameters (thousands), so each round keeps only the largest terms live (EpigraphSubproblem)
// and a backend (EpigraphRoundSolver) runs a few inner iterations on that restriction. Between
// rounds the driver recomputes all terms, re-assigns stale phases and rebuilds the live set.
//
// Scaling: a round divides terms and t by s = the largest term at its start, so t starts at 1
// whatever the sketch's fit quality (Ipopt's tolerances and MMA's step control are absolute).
// The Lagrange multipliers of the scaled program are those of the unscaled one (the objective and
// every constraint are divided by the same s), so they carry over from round to round.
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "backend.hpp"

namespace sddt::solvers {

// Shared bookkeeping of one epigraph solve: the best full point seen (by the true objective
// max_k term_k + alpha reg over ALL terms), counters and the latest values for progress rows.
struct EpigraphTracker {
  Eigen::VectorXd best_x;
  double best_merit = std::numeric_limits<double>::infinity();
  double best_max_term = std::numeric_limits<double>::infinity();
  double last_max_term = std::numeric_limits<double>::infinity();  // over all terms, unscaled
  double last_regularization = 0.0;                                // alpha reg, unscaled
  int function_evaluations = 0, jacobian_evaluations = 0, iterations = 0;
  // Records a full point: returns its merit and keeps it when it is the best so far.
  double Offer(const Eigen::VectorXd& x, double max_term, double regularization);
};

// One round's program in scaled form. Variables z = [theta (P), phi_r of the live sketch terms
// (q, only with phase variables), tau]; objective tau + alpha reg(theta) / s; constraints
// c_r(z) = term_{k_r}(x(z)) / s - tau <= 0 for the live terms k_r, tau >= 0. Phases of terms
// that are not live stay at their values in x_base. Evaluations are cached per z: values (every
// term, so that each trial point also updates the tracker) and the live Jacobian separately.
class EpigraphSubproblem {
 public:
  EpigraphSubproblem(BackendContext& context, EpigraphTracker& tracker, Eigen::VectorXd x_base,
                     std::vector<int> live, double t_scale);

  int num_parameters() const { return num_parameters_; }
  int num_live_phases() const { return num_live_phases_; }
  int num_variables() const { return num_variables_; }
  int num_constraints() const { return static_cast<int>(live_.size()); }
  int tau_index() const { return num_variables_ - 1; }
  double t_scale() const { return t_scale_; }
  const std::vector<int>& live() const { return live_; }
  HausdorffProblem& problem() { return context_.problem(); }
  BackendContext& context() { return context_; }
  EpigraphTracker& tracker() { return tracker_; }

  // z at x_base with tau = the largest live term / s (feasible).
  Eigen::VectorXd StartPoint() const;
  // Box of the round (a trust region around x_base: theta and the live phases within the radii,
  // tau >= 0); infinite radii give an unbounded round. HUGE_VAL marks a missing bound.
  void SetTrustRadii(double theta_radius, double phase_radius) {
    theta_radius_ = theta_radius;
    phase_radius_ = phase_radius;
  }
  void Bounds(double* lower, double* upper) const;
  // The full problem variables x for z (x_base with theta and the live phases replaced).
  Eigen::VectorXd FullVariables(const double* z) const;

  double Objective(const double* z);
  void ObjectiveGradient(const double* z, double* grad);  // size num_variables()
  void Constraints(const double* z, double* c);           // size num_constraints()
  // Jacobian in a sparse layout (the Ipopt TNLP's): first the dense theta block, column by column
  // (entry j * rows + r is d c_r / d theta_j), then one entry per live sketch term with a phase
  // variable, then the tau column (-1 in every row).
  int JacobianNonZeros() const;
  void JacobianStructure(int* rows, int* cols) const;
  void JacobianValues(const double* z, double* values);
  // The same Jacobian dense and row-major (NLopt's m x n layout, grad[r * n + j]).
  void DenseJacobianRowMajor(const double* z, double* grad);
  // The unscaled epigraph objective t + alpha reg for a scaled objective value.
  double Unscaled(double scaled_objective) const { return scaled_objective * t_scale_; }
  // One progress row: the unscaled objective and the max over all terms at the latest point.
  void ReportIteration(const std::string& stage, double scaled_objective) {
    context_.Report(stage, Unscaled(scaled_objective), tracker_.last_max_term);
  }

 private:
  bool Same(const double* z, const Eigen::VectorXd& cached) const;
  void EvaluateValues(const double* z);
  void EvaluateJacobian(const double* z);

  BackendContext& context_;
  EpigraphTracker& tracker_;
  Eigen::VectorXd x_base_;
  std::vector<int> live_;
  double t_scale_;
  double theta_radius_ = HUGE_VAL, phase_radius_ = HUGE_VAL;
  int num_parameters_ = 0, num_variables_ = 0, num_live_phases_ = 0;
  std::vector<int> phase_of_row_;  // per live row: its phase's index in z, or -1

  // Value cache: every term at x(z), alpha reg and its theta gradient.
  Eigen::VectorXd values_z_;
  Eigen::VectorXd all_terms_, reg_gradient_;
  double reg_ = 0.0;
  // Jacobian cache: live rows, d/dtheta (column-major |live| x P) and d/dphi.
  Eigen::VectorXd jacobian_z_;
  Eigen::VectorXd live_terms_, d_phase_;
  Eigen::MatrixXd d_theta_;
};

// What a backend returns for one round.
struct EpigraphRoundOutcome {
  Eigen::VectorXd z;  // final round variables (empty: use the best tracked point)
  FitTermination termination = FitTermination::kFailure;
  std::string status = "not run";  // the backend's own status word
  std::string message;
  int iterations = 0;
  bool fatal = false;  // stop the whole solve (invalid problem, refused size...)
};

// The solver of one round, implemented by each epigraph backend.
class EpigraphRoundSolver {
 public:
  virtual ~EpigraphRoundSolver() = default;
  // For the stage column of the log, e.g. "ipopt".
  virtual std::string name() const = 0;
  // Inner iterations per round when FitOptions does not decide.
  virtual int default_round_iterations() const = 0;
  // Runs at most max_iterations inner iterations within time_in_seconds (wall clock) from
  // sub.StartPoint(). `stage` names the round for the backend's context.Report() calls.
  virtual EpigraphRoundOutcome Solve(EpigraphSubproblem& sub, int max_iterations,
                                     double time_in_seconds, const std::string& stage) = 0;
};

struct EpigraphDriverOptions {
  int active_constraints = 160;   // K: the largest terms kept live
  double near_max_margin = 0.02;  // also live: every term >= (1 - margin) * max term
  double keep_fraction = 0.5;     // previously live terms stay live while >= this * max term
  int max_live_factor = 3;        // at most this * K live terms
  int round_iterations = 0;       // 0: the backend's default
  int max_iterations = 0;         // total inner iterations; 0: unlimited (time bound)
  double tolerance = 1e-6;        // relative feasibility of the non-live terms
  double stall_tolerance = 1e-4;  // relative improvement per round below which progress stalls
  int stall_rounds = 4;           // consecutive stalled rounds that end the solve
  // Trust region on theta (max-norm) and on the live phases, per round. Without it the terms
  // that are not live drift freely (the network has far more parameters than live rows): the
  // radius doubles after a round that lowers the true objective and shrinks after one that does
  // not. <= 0: no trust region.
  double trust_radius = 0.1;
  double phase_trust_radius = 0.5;
  double max_trust_radius = 2.0;
};

// Re-assigns each sketch term's phase to the nearest of `samples` points of the learned cycle
// when that lowers the term (a term's phase enters only its own term). Returns how many changed.
int RefreshPhases(const HausdorffProblem& problem, Eigen::VectorXd* x, int samples = 2048);

// Chooses the live set from all terms: the K largest, every term within the margin of the max,
// and the previously live ones that are still large; at most max_live_factor * K, largest first.
std::vector<int> ChooseLiveTerms(const Eigen::VectorXd& terms, const std::vector<int>& previous,
                                 const EpigraphDriverOptions& options);

// The active-set driver: rounds until every term is within tolerance of the epigraph level and
// progress stalls, or the context's time or the iteration budget runs out. Returns the best
// point seen (never worse than x0 by max term + alpha reg).
BackendResult SolveEpigraph(BackendContext& context, const Eigen::VectorXd& x0,
                            EpigraphRoundSolver& solver,
                            const EpigraphDriverOptions& driver_options);
// Driver options from FitOptions (active_constraints, max_iterations, tolerance).
EpigraphDriverOptions DriverOptionsFrom(const FitOptions& options);

}  // namespace sddt::solvers
