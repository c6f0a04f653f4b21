#pragma once
// The internal interface every solver backend implements (solvers/<name>/). A backend receives
// the problem and a starting point, runs within the context's time budget, reports each
// iteration through the context, and returns its final variables with its own status word mapped
// onto FitTermination. It adds no logic that belongs to the problem.
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hausdorff_problem.hpp"
#include "sddt/fit.hpp"

namespace sddt::solvers {

class BackendContext {
 public:
  using Clock = std::chrono::steady_clock;
  BackendContext(const FitOptions& options, HausdorffProblem& problem, Clock::time_point start,
                 double time_budget_in_seconds, std::vector<FitIteration>* log)
      : options_(options),
        problem_(problem),
        start_(start),
        deadline_(start + std::chrono::duration_cast<Clock::duration>(
                              std::chrono::duration<double>(time_budget_in_seconds))),
        log_(log),
        stopped_by_user_(std::make_shared<bool>(false)),
        reserve_seconds_(std::make_shared<double>(0.0)) {}
  // The same budget, log and stop flag under other options: what one stage of the staged driver
  // gives its backend (e.g. that stage's iteration budget).
  BackendContext(const BackendContext& parent, const FitOptions& options)
      : options_(options),
        problem_(parent.problem_),
        start_(parent.start_),
        deadline_(parent.deadline_),
        log_(parent.log_),
        stage_prefix_(parent.stage_prefix_),
        stopped_by_user_(parent.stopped_by_user_),
        reserve_seconds_(parent.reserve_seconds_) {}

  const FitOptions& options() const { return options_; }
  HausdorffProblem& problem() { return problem_; }
  double ElapsedSeconds() const {
    return std::chrono::duration<double>(Clock::now() - start_).count();
  }
  double RemainingSeconds() const {
    return std::chrono::duration<double>(deadline_ - Clock::now()).count();
  }
  // Every backend polls this: the progress callback asked to stop, or the time budget has run
  // out, or has less left than the last evaluation took (NoteEvaluationSeconds): --max-time is
  // then kept by not starting an evaluation that could not finish inside it (about a second at
  // n = 100 000), not only by stopping after it.
  bool TimeUp() const {
    return *stopped_by_user_ ||
           Clock::now() + std::chrono::duration_cast<Clock::duration>(
                              std::chrono::duration<double>(*reserve_seconds_)) >=
               deadline_;
  }
  // How long a full evaluation took, the reserve TimeUp keeps (shared with the stages' contexts).
  void NoteEvaluationSeconds(double seconds) {
    if (seconds >= 0.0 && std::isfinite(seconds)) *reserve_seconds_ = seconds;
  }
  bool StoppedByUser() const { return *stopped_by_user_; }
  // The staged driver's name for the current stage, put before every log row's own stage word
  // (e.g. "stage 3/10 blur 2%: ipopt round 4 (160 live)").
  void SetStagePrefix(std::string prefix) { stage_prefix_ = std::move(prefix); }
  // Appends a row to the log (stamping the iteration count and time) and calls the progress hook.
  void Report(const std::string& stage, double objective, double max_sq_distance) {
    FitIteration row;
    row.iteration = static_cast<int>(log_->size()) + 1;
    row.time_in_seconds = ElapsedSeconds();
    row.stage = stage_prefix_.empty() ? stage : stage_prefix_ + ": " + stage;
    row.objective = objective;
    row.max_distance = max_sq_distance > 0.0 ? std::sqrt(max_sq_distance) : 0.0;
    log_->push_back(row);
    if (options_.progress && options_.progress(row) == CallbackReturn::kStop) {
      *stopped_by_user_ = true;
    }
  }

 private:
  const FitOptions& options_;
  HausdorffProblem& problem_;
  Clock::time_point start_, deadline_;
  std::vector<FitIteration>* log_;
  std::string stage_prefix_;
  std::shared_ptr<bool> stopped_by_user_;  // shared with the stages' contexts
  std::shared_ptr<double> reserve_seconds_;  // likewise
};

struct BackendResult {
  Eigen::VectorXd x;  // final variables (never left empty: at worst the starting point)
  FitTermination termination = FitTermination::kFailure;
  std::string backend_status = "not run";
  std::string message;
  int iterations = 0, function_evaluations = 0, jacobian_evaluations = 0;
};

// Each function below runs ONE stage's problem as the staged driver (staged_driver.hpp) set it up
// (targets, phases, cycle samples) within the context's options and budget.
//
// Epigraph backends: min t + alpha reg s.t. term_k <= t, with an active set of the largest terms
// (solvers/epigraph.cpp drives them). algorithm: "mma", "ccsaq", "slsqp", "auglag".
BackendResult RunIpopt(BackendContext& context, const Eigen::VectorXd& x0);
BackendResult RunNlopt(BackendContext& context, const Eigen::VectorXd& x0,
                       const std::string& algorithm);
// Log-sum-exp surrogate of the max at temperature tau = tau_ratio * (the largest term at x0),
// unconstrained, NLopt LBFGS for at most `evaluations` evaluations.
BackendResult RunSmoothStage(BackendContext& context, const Eigen::VectorXd& x0, double tau_ratio,
                             int evaluations);
// Least squares on the sketch terms alone with the phases held (the driver's correspondence
// stages): min mean_k |F(c(phi_k)) - target_k|^2 + alpha reg, by NLopt's LBFGS, for at most
// `evaluations` evaluations. (Without NLopt the driver runs Adam on the same objective.)
BackendResult RunCorrespondenceLbfgs(BackendContext& context, const Eigen::VectorXd& x0,
                                     int evaluations);
// The paper's method: Adam on the discrete Hausdorff loss between cycle and sketch samples.
BackendResult RunAdam(BackendContext& context, const Eigen::VectorXd& x0);

}  // namespace sddt::solvers
