#include "epigraph.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <sstream>
#include <utility>

#include "sddt/constants.hpp"
#include "sddt/polyline_distance.hpp"

namespace sddt::solvers {
namespace {


// Merit of a full point: max over all terms + alpha reg (the problem's true objective).
double Evaluate(const HausdorffProblem& problem, const Eigen::VectorXd& x, Eigen::VectorXd* terms,
                double* regularization) {
  problem.Terms(x, terms);
  *regularization = problem.Regularization(x, nullptr);
  return terms->maxCoeff() + *regularization;
}

bool AllFinite(const Eigen::VectorXd& v) { return v.allFinite(); }

}  // namespace

double EpigraphTracker::Offer(const Eigen::VectorXd& x, double max_term, double regularization) {
  last_max_term = max_term;
  last_regularization = regularization;
  const double merit = max_term + regularization;
  if (std::isfinite(merit) && AllFinite(x) && (best_x.size() == 0 || merit < best_merit)) {
    best_x = x;
    best_merit = merit;
    best_max_term = max_term;
  }
  return merit;
}

// ---------------------------------------------------------------------------------------------
// EpigraphSubproblem

EpigraphSubproblem::EpigraphSubproblem(BackendContext& context, EpigraphTracker& tracker,
                                       Eigen::VectorXd x_base, std::vector<int> live,
                                       double t_scale)
    : context_(context),
      tracker_(tracker),
      x_base_(std::move(x_base)),
      live_(std::move(live)),
      t_scale_(t_scale > 0.0 ? t_scale : 1.0) {
  const HausdorffProblem& problem = context_.problem();
  num_parameters_ = problem.num_parameters();
  const bool phases = problem.num_phases() > 0;
  phase_of_row_.assign(live_.size(), -1);
  int next = num_parameters_;
  for (std::size_t r = 0; r < live_.size(); ++r) {
    if (phases && live_[r] < problem.num_sketch_terms()) phase_of_row_[r] = next++;
  }
  num_live_phases_ = next - num_parameters_;
  num_variables_ = next + 1;
}

Eigen::VectorXd EpigraphSubproblem::StartPoint() const {
  const HausdorffProblem& problem = context_.problem();
  Eigen::VectorXd z(num_variables_);
  z.head(num_parameters_) = x_base_.head(num_parameters_);
  for (std::size_t r = 0; r < live_.size(); ++r) {
    if (phase_of_row_[r] >= 0) z[phase_of_row_[r]] = x_base_[num_parameters_ + live_[r]];
  }
  Eigen::VectorXd terms;
  problem.Terms(x_base_, &terms);
  double max_live = 0.0;
  for (int k : live_) max_live = std::max(max_live, terms[k]);
  z[tau_index()] = max_live / t_scale_;
  return z;
}

void EpigraphSubproblem::Bounds(double* lower, double* upper) const {
  for (int j = 0; j < num_parameters_; ++j) {
    lower[j] = x_base_[j] - theta_radius_;
    upper[j] = x_base_[j] + theta_radius_;
  }
  for (std::size_t r = 0; r < live_.size(); ++r) {
    if (phase_of_row_[r] < 0) continue;
    const double phi = x_base_[num_parameters_ + live_[r]];
    lower[phase_of_row_[r]] = phi - phase_radius_;
    upper[phase_of_row_[r]] = phi + phase_radius_;
  }
  lower[tau_index()] = 0.0;
  upper[tau_index()] = HUGE_VAL;
}

Eigen::VectorXd EpigraphSubproblem::FullVariables(const double* z) const {
  Eigen::VectorXd x = x_base_;
  x.head(num_parameters_) = Eigen::Map<const Eigen::VectorXd>(z, num_parameters_);
  for (std::size_t r = 0; r < live_.size(); ++r) {
    if (phase_of_row_[r] >= 0) x[num_parameters_ + live_[r]] = z[phase_of_row_[r]];
  }
  return x;
}

bool EpigraphSubproblem::Same(const double* z, const Eigen::VectorXd& cached) const {
  return cached.size() == num_variables_ &&
         std::memcmp(z, cached.data(), sizeof(double) * num_variables_) == 0;
}

void EpigraphSubproblem::EvaluateValues(const double* z) {
  if (Same(z, values_z_)) return;
  const HausdorffProblem& problem = context_.problem();
  const Eigen::VectorXd x = FullVariables(z);
  problem.Terms(x, &all_terms_);
  reg_ = problem.Regularization(x, &reg_gradient_);
  values_z_ = Eigen::Map<const Eigen::VectorXd>(z, num_variables_);
  ++tracker_.function_evaluations;
  tracker_.Offer(x, all_terms_.maxCoeff(), reg_);
}

void EpigraphSubproblem::EvaluateJacobian(const double* z) {
  if (Same(z, jacobian_z_)) return;
  const Eigen::VectorXd x = FullVariables(z);
  context_.problem().TermJacobian(x, live_, &live_terms_, &d_theta_, &d_phase_);
  jacobian_z_ = Eigen::Map<const Eigen::VectorXd>(z, num_variables_);
  ++tracker_.jacobian_evaluations;
}

double EpigraphSubproblem::Objective(const double* z) {
  EvaluateValues(z);
  return z[tau_index()] + reg_ / t_scale_;
}

void EpigraphSubproblem::ObjectiveGradient(const double* z, double* grad) {
  EvaluateValues(z);
  Eigen::Map<Eigen::VectorXd> g(grad, num_variables_);
  g.setZero();
  g.head(num_parameters_) = reg_gradient_ / t_scale_;
  g[tau_index()] = 1.0;
}

void EpigraphSubproblem::Constraints(const double* z, double* c) {
  EvaluateValues(z);
  const double tau = z[tau_index()];
  for (std::size_t r = 0; r < live_.size(); ++r) c[r] = all_terms_[live_[r]] / t_scale_ - tau;
}

int EpigraphSubproblem::JacobianNonZeros() const {
  return num_constraints() * num_parameters_ + num_live_phases_ + num_constraints();
}

void EpigraphSubproblem::JacobianStructure(int* rows, int* cols) const {
  const int m = num_constraints();
  int e = 0;
  for (int j = 0; j < num_parameters_; ++j) {
    for (int r = 0; r < m; ++r, ++e) {
      rows[e] = r;
      cols[e] = j;
    }
  }
  for (int r = 0; r < m; ++r) {
    if (phase_of_row_[r] < 0) continue;
    rows[e] = r;
    cols[e] = phase_of_row_[r];
    ++e;
  }
  for (int r = 0; r < m; ++r, ++e) {
    rows[e] = r;
    cols[e] = tau_index();
  }
}

void EpigraphSubproblem::JacobianValues(const double* z, double* values) {
  EvaluateJacobian(z);
  const int m = num_constraints();
  const Eigen::Index dense = static_cast<Eigen::Index>(m) * num_parameters_;
  // d_theta_ is column-major |live| x P: the declared order, one copy and a scale.
  Eigen::Map<Eigen::VectorXd>(values, dense) =
      Eigen::Map<const Eigen::VectorXd>(d_theta_.data(), dense) / t_scale_;
  Eigen::Index e = dense;
  for (int r = 0; r < m; ++r) {
    if (phase_of_row_[r] >= 0) values[e++] = d_phase_[r] / t_scale_;
  }
  for (int r = 0; r < m; ++r) values[e++] = -1.0;
}

void EpigraphSubproblem::DenseJacobianRowMajor(const double* z, double* grad) {
  EvaluateJacobian(z);
  const int m = num_constraints();
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Eigen::Map<RowMajor> J(grad, m, num_variables_);
  J.setZero();
  J.leftCols(num_parameters_) = d_theta_ / t_scale_;
  for (int r = 0; r < m; ++r) {
    if (phase_of_row_[r] >= 0) J(r, phase_of_row_[r]) = d_phase_[r] / t_scale_;
    J(r, tau_index()) = -1.0;
  }
}

// ---------------------------------------------------------------------------------------------
// Driver

int RefreshPhases(const HausdorffProblem& problem, Eigen::VectorXd* x, int samples) {
  if (problem.num_phases() == 0) return 0;
  const Eigen::Matrix2Xd cycle = problem.LearnedCycle(*x, samples);
  if (!cycle.allFinite()) return 0;
  PointSetNearest nearest(cycle);
  Eigen::VectorXd distance, terms;
  Eigen::VectorXi index;
  nearest.Query(problem.setup().sketch_samples, &distance, &index);
  problem.Terms(*x, &terms);
  const int P = problem.num_parameters();
  int changed = 0;
  for (int k = 0; k < problem.num_sketch_terms(); ++k) {
    if (distance[k] * distance[k] < terms[k]) {
      (*x)[P + k] = kTwoPi * index[k] / samples;
      ++changed;
    }
  }
  return changed;
}

std::vector<int> ChooseLiveTerms(const Eigen::VectorXd& terms, const std::vector<int>& previous,
                                 const EpigraphDriverOptions& options) {
  const int total = static_cast<int>(terms.size());
  std::vector<int> order(total);
  std::iota(order.begin(), order.end(), 0);
  // Largest first; ties by index so that the choice is deterministic.
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return terms[a] > terms[b]; });
  const double max_term = total > 0 ? terms[order[0]] : 0.0;
  const int K = std::max(1, options.active_constraints);
  std::vector<char> wanted(total, 0);
  for (int i = 0; i < std::min(K, total); ++i) wanted[order[i]] = 1;
  for (int k = 0; k < total; ++k) {
    if (terms[k] >= (1.0 - options.near_max_margin) * max_term) wanted[k] = 1;
  }
  for (int k : previous) {
    if (k >= 0 && k < total && terms[k] >= options.keep_fraction * max_term) wanted[k] = 1;
  }
  const int cap = std::max(K, options.max_live_factor * K);
  std::vector<int> live;
  for (int k : order) {
    if (wanted[k] && static_cast<int>(live.size()) < cap) live.push_back(k);
  }
  std::sort(live.begin(), live.end());
  return live;
}

EpigraphDriverOptions DriverOptionsFrom(const FitOptions& options) {
  EpigraphDriverOptions driver;
  driver.active_constraints = std::max(1, options.active_constraints);
  driver.max_iterations = std::max(0, options.max_iterations);
  if (options.tolerance > 0.0) driver.tolerance = options.tolerance;
  return driver;
}

BackendResult SolveEpigraph(BackendContext& context, const Eigen::VectorXd& x0,
                            EpigraphRoundSolver& solver, const EpigraphDriverOptions& options) {
  HausdorffProblem& problem = context.problem();
  BackendResult result;
  result.x = x0;
  EpigraphTracker tracker;
  Eigen::VectorXd terms;
  double reg = 0.0;
  const double merit0 = Evaluate(problem, x0, &terms, &reg);
  const double max_term0 = terms.maxCoeff();
  tracker.Offer(x0, max_term0, reg);
  if (!std::isfinite(merit0)) {
    result.termination = FitTermination::kFailure;
    result.backend_status = "invalid start";
    result.message = "the starting point gives non-finite distances";
    return result;
  }

  const bool phase_variables = problem.num_phases() > 0;
  Eigen::VectorXd x = x0;
  if (phase_variables && RefreshPhases(problem, &x) > 0) {
    Evaluate(problem, x, &terms, &reg);
    tracker.Offer(x, terms.maxCoeff(), reg);
  }

  const int round_iterations =
      options.round_iterations > 0 ? options.round_iterations : solver.default_round_iterations();
  std::vector<int> live;
  double radius = options.trust_radius;
  double phase_radius = options.phase_trust_radius;
  int round = 0, stalled = 0, failed_rounds = 0;
  bool converged = false, fatal = false;
  std::string stop_reason = "time limit";
  std::string last_status = "not run";
  FitTermination last_termination = FitTermination::kNoConvergence;
  while (true) {
    if (context.TimeUp()) {
      stop_reason = "time limit";
      break;
    }
    int budget = round_iterations;
    if (options.max_iterations > 0) {
      const int left = options.max_iterations - tracker.iterations;
      if (left <= 0) {
        stop_reason = "iteration limit";
        break;
      }
      budget = std::min(budget, left);
    }
    if (!phase_variables) {
      // Phases are data: re-assign them to the current cycle; the tracked best must be re-scored.
      const Eigen::VectorXd best = tracker.best_x;
      problem.ReassignPhases(x);
      tracker.best_x.resize(0);
      tracker.best_merit = std::numeric_limits<double>::infinity();
      Evaluate(problem, best, &terms, &reg);
      tracker.Offer(best, terms.maxCoeff(), reg);
    }
    const double merit_start = Evaluate(problem, x, &terms, &reg);
    tracker.Offer(x, terms.maxCoeff(), reg);
    const double max_term = terms.maxCoeff();
    if (!(max_term > 0.0)) {
      converged = true;
      stop_reason = "exact fit";
      break;
    }
    live = ChooseLiveTerms(terms, live, options);
    ++round;
    std::ostringstream stage;
    stage << solver.name() << " round " << round << " (" << live.size() << " live)";
    EpigraphSubproblem sub(context, tracker, x, live, max_term);
    if (radius > 0.0) sub.SetTrustRadii(radius, phase_radius);
    EpigraphRoundOutcome outcome =
        solver.Solve(sub, budget, std::max(0.0, context.RemainingSeconds()), stage.str());
    tracker.iterations += outcome.iterations;
    last_status = outcome.status;
    last_termination = outcome.termination;
    if (outcome.fatal) {
      fatal = true;
      stop_reason = outcome.message.empty() ? outcome.status : outcome.message;
      break;
    }

    // The round's point, scored over all terms, its phases refreshed.
    Eigen::VectorXd x_next =
        outcome.z.size() == sub.num_variables() ? sub.FullVariables(outcome.z.data()) : x;
    double merit_next = Evaluate(problem, x_next, &terms, &reg);
    tracker.Offer(x_next, terms.maxCoeff(), reg);
    if (phase_variables && std::isfinite(merit_next) && RefreshPhases(problem, &x_next) > 0) {
      merit_next = Evaluate(problem, x_next, &terms, &reg);
      tracker.Offer(x_next, terms.maxCoeff(), reg);
    }
    const double level = outcome.z.size() == sub.num_variables()
                             ? outcome.z[sub.tau_index()] * sub.t_scale()
                             : std::numeric_limits<double>::infinity();
    const bool feasible =
        std::isfinite(merit_next) && terms.maxCoeff() <= level * (1.0 + options.tolerance) + 1e-15;

    if (outcome.termination == FitTermination::kFailure || !std::isfinite(merit_next) ||
        merit_next > merit_start) {
      // A failed or worsening round: restart from the best point in a smaller trust region;
      // give up after several in a row.
      ++failed_rounds;
      x = tracker.best_x;
      if (radius > 0.0) {
        radius *= 0.25;
        phase_radius = std::max(0.05, phase_radius * 0.5);
      }
      if (failed_rounds >= (radius > 0.0 ? 4 : 2)) {
        stop_reason = "repeated failed rounds (" + outcome.status + ")";
        break;
      }
      continue;
    }
    failed_rounds = 0;
    x = x_next;
    if (outcome.termination == FitTermination::kConvergence && feasible) {
      converged = true;
      stop_reason = "converged: every term within tolerance of the epigraph level";
      break;
    }
    const double improvement = (merit_start - merit_next) / std::max(merit_start, 1e-300);
    stalled = improvement < options.stall_tolerance ? stalled + 1 : 0;
    if (radius > 0.0) {
      // Grow after real progress; shrink after a round that barely moved (near a good fit the
      // first steps of a wide box are rejected and the round ends where it started).
      const double factor = stalled > 0 ? 0.25 : 2.0;
      radius = std::min(options.max_trust_radius, factor * radius);
      phase_radius = std::clamp(phase_radius * (stalled > 0 ? 0.5 : 1.5), 0.02, 1.5);
    }
    if (stalled >= options.stall_rounds) {
      // No progress for several rounds: converged only if the backend says so and no term
      // outside the live set exceeds the level.
      converged = feasible && outcome.termination == FitTermination::kConvergence;
      stop_reason =
          converged ? "converged: progress stalled with every term feasible" : "progress stalled";
      break;
    }
  }

  result.x = tracker.best_x.size() > 0 ? tracker.best_x : x0;
  result.iterations = tracker.iterations;
  result.function_evaluations = tracker.function_evaluations;
  result.jacobian_evaluations = tracker.jacobian_evaluations;
  result.backend_status = last_status;
  const bool improved = tracker.best_merit < merit0;
  if (fatal) {
    result.termination = FitTermination::kFailure;
  } else if (converged) {
    result.termination = FitTermination::kConvergence;
  } else if (last_termination == FitTermination::kFailure && !improved) {
    result.termination = FitTermination::kFailure;
  } else {
    result.termination = FitTermination::kNoConvergence;
  }
  std::ostringstream message;
  message << solver.name() << ": " << stop_reason << " after " << round << " rounds, "
          << result.iterations << " inner iterations; max distance "
          << std::sqrt(std::max(0.0, tracker.best_max_term)) << " (start "
          << std::sqrt(std::max(0.0, max_term0)) << ")";
  result.message = message.str();
  return result;
}

}  // namespace sddt::solvers
