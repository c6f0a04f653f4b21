#include "minimax_finish.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <exception>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>

#include "epigraph.hpp"
#include "sddt/constants.hpp"
#include "sddt/polyline_distance.hpp"
#include "sddt/sketch.hpp"

namespace sddt::solvers {
namespace {

double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Every term, alpha reg and its theta gradient at x; returns max term + alpha reg (the merit).
double Evaluate(const HausdorffProblem& problem, const Eigen::VectorXd& x, Eigen::VectorXd* terms,
                Eigen::VectorXd* reg_gradient) {
  problem.Terms(x, terms);
  const double reg = problem.Regularization(x, reg_gradient);
  const double merit = terms->maxCoeff() + reg;
  return std::isfinite(merit) ? merit : std::numeric_limits<double>::infinity();
}

// The Hausdorff distance (normalised units) within about `tolerance` of the exact one, +inf when
// the cycle is degenerate.
double ExactH(const HausdorffProblem& problem, const Eigen::VectorXd& x, double tolerance) {
  if (!x.allFinite()) return std::numeric_limits<double>::infinity();
  try {
    const double h = problem.ExactHausdorff(x, tolerance).value;
    return std::isfinite(h) ? h : std::numeric_limits<double>::infinity();
  } catch (const std::exception&) {
    return std::numeric_limits<double>::infinity();
  }
}

// The largest terms, at most max_live, down to (1 - margin) of the largest; largest first, ties
// by index (deterministic).
std::vector<int> LiveTerms(const Eigen::VectorXd& terms, const MinimaxFinishOptions& options) {
  std::vector<int> order(terms.size());
  std::iota(order.begin(), order.end(), 0);
  const int count = std::min<int>(std::max(1, options.max_live), static_cast<int>(terms.size()));
  std::partial_sort(order.begin(), order.begin() + count, order.end(),
                    [&](int a, int b) { return terms[a] > terms[b] || (terms[a] == terms[b] && a < b); });
  const double floor = (1.0 - options.live_margin) * terms[order[0]];
  std::vector<int> live;
  for (int i = 0; i < count && (i == 0 || terms[order[i]] >= floor); ++i) live.push_back(order[i]);
  return live;
}

}  // namespace

Eigen::VectorXd ProjectOntoSimplexQpConstraints(const Eigen::VectorXd& mu) {
  Eigen::VectorXd p = mu.unaryExpr([](double v) { return std::isfinite(v) ? v : 0.0; });
  p = p.cwiseMax(0.0).cwiseMin(1.0);
  const double total = p.sum();
  if (total > 1.0) p /= total;
  return p;
}

void ProxLinearProblem::Prepare() {
  const Eigen::MatrixXd G_scaled = G * w.cwiseInverse().cwiseSqrt().asDiagonal();
  gram.setZero(G.rows(), G.rows());
  gram.selfadjointView<Eigen::Lower>().rankUpdate(G_scaled);
  gram = gram.selfadjointView<Eigen::Lower>();
  gram_r = G * r.cwiseQuotient(w);
}

SimplexQp ProxLinearProblem::Dual() const {
  SimplexQp qp;
  if (gram.rows() == G.rows() && gram_r.size() == G.rows()) {
    qp.hessian = gram / lambda;
    qp.linear = q - gram_r / lambda;
  } else {
    ProxLinearProblem prepared = *this;
    prepared.Prepare();
    return prepared.Dual();
  }
  return qp;
}

Eigen::VectorXd ProxLinearProblem::Step(const Eigen::VectorXd& mu) const {
  return -(G.transpose() * mu + r).cwiseQuotient(w) / lambda;
}

double ProxLinearProblem::Model(const Eigen::VectorXd& d) const {
  const double top = q.size() > 0 ? (q + G * d).maxCoeff() : 0.0;
  return std::max(0.0, top) + r.dot(d);
}

// The finish's own problem: the coarse one's network, regulariser and sketch, with one sketch
// term per polyline vertex (phases at the nearest point of the cycle at x) and a dense cycle.
ProblemSetup DenseSetup(const HausdorffProblem& coarse, const Eigen::VectorXd& x,
                        const MinimaxFinishOptions& options) {
  ProblemSetup setup = coarse.setup();
  const Eigen::Matrix2Xd& polyline = setup.sketch_polyline;
  setup.sketch_samples = polyline.cols() <= options.max_sketch_points
                             ? polyline
                             : ResampleByArcLength(polyline, options.max_sketch_points);
  const int n = static_cast<int>(setup.sketch_samples.cols());
  setup.cycle_samples = std::clamp(2 * n, options.min_cycle_samples, options.max_cycle_samples);
  const int phases = 4 * setup.cycle_samples;
  const PointSetNearest nearest(coarse.LearnedCycle(x, phases));
  Eigen::VectorXd distance;
  Eigen::VectorXi index;
  nearest.Query(setup.sketch_samples, &distance, &index);
  setup.initial_phases.resize(n);
  for (int k = 0; k < n; ++k) setup.initial_phases[k] = kTwoPi * index[k] / phases;
  return setup;
}

BackendResult RunMinimaxFinish(BackendContext& context, const Eigen::VectorXd& x0,
                               SimplexQpSolver& dual, const MinimaxFinishOptions& options) {
  HausdorffProblem& coarse = context.problem();
  const double cpu_start = ThreadCpuSeconds();
  BackendResult result;
  result.x = x0;
  result.termination = FitTermination::kFailure;
  Eigen::VectorXd terms, reg_gradient;
  const double coarse_merit = Evaluate(coarse, x0, &terms, &reg_gradient);
  // H is compared to 1 % of the samples' max distance (a lower bound of H): a finish is kept
  // when it is better by more than twice that, so it is better whatever the sampling missed.
  const double tolerance =
      std::max(1e-6, options.comparison_tolerance * std::sqrt(std::max(0.0, terms.maxCoeff())));
  const double h0 = std::isfinite(coarse_merit) ? ExactH(coarse, x0, tolerance)
                                                : std::numeric_limits<double>::infinity();
  const double t_exact0 = ThreadCpuSeconds() - cpu_start;
  if (!std::isfinite(h0)) {
    result.backend_status = "invalid start";
    result.message = "the finish's start gives non-finite distances";
    return result;
  }
  HausdorffProblem problem(DenseSetup(coarse, x0, options), coarse.architecture());
  const int P = problem.num_parameters();
  // The live rows' Jacobian (|live| x P doubles) within 256 MiB whatever the network's size.
  const int max_live = static_cast<int>(std::clamp<std::int64_t>(
      (std::int64_t{256} << 20) / (std::int64_t{8} * std::max(1, P)), 1, std::max(1, options.max_live)));
  const int n = problem.num_sketch_terms();
  const bool phases = problem.num_phases() > 0;

  // The unseen worst cycle points join the samples.
  Eigen::VectorXd x = problem.InitialVariables(x0.head(P));
  const int exchange = std::max(1, problem.setup().cycle_samples / 8);
  const double t_problem = ThreadCpuSeconds() - cpu_start - t_exact0;
  if (options.initial_exchange) problem.AddWorstCyclePoints(x, exchange);
  const double t_exchange0 = ThreadCpuSeconds() - cpu_start - t_exact0 - t_problem;
  double merit = Evaluate(problem, x, &terms, &reg_gradient);
  const double start_max = terms.maxCoeff();
  // Where the CPU time goes (for the message).
  double t_setup = ThreadCpuSeconds() - cpu_start, t_eval = 0.0, t_jacobian = 0.0, t_sub = 0.0,
         t_dual = 0.0;
  auto lap = [](double* total, double since) {
    const double now = ThreadCpuSeconds();
    *total += now - since;
    return now;
  };

  std::map<int, double> warm;  // the last accepted multipliers, by term
  double lambda = -1.0;
  int iterations = 0, accepted = 0, dual_iterations = 0, jacobians = 0, evaluations = 0;
  std::string stop = "work budget", last_status = "not run";
  bool converged = false;
  const std::string name = dual.name();
  // The iterations the work budget allows (the same on every machine).
  int iteration_budget = options.max_iterations;
  if (options.work_units > 0.0) {
    const double points = problem.num_terms() + problem.setup().regularization_samples.cols();
    const double setup_units = 5.0 * P * points;
    const double iteration_units = P * (points + 0.25 * max_live * max_live);
    const double affordable = std::floor((options.work_units - setup_units) / iteration_units);
    iteration_budget = static_cast<int>(std::clamp(affordable, 0.0, static_cast<double>(iteration_budget)));
  }
  if (iteration_budget == 0) stop = "work budget (the set-up used it)";
  while (iterations < iteration_budget) {
    if (context.TimeUp()) {
      stop = context.StoppedByUser() ? "stopped" : "time limit";
      break;
    }
    ++iterations;
    const double s = terms.maxCoeff();
    if (!(s > 0.0)) {
      converged = true;
      stop = "exact fit";
      break;
    }
    MinimaxFinishOptions live_options = options;
    live_options.max_live = max_live;
    const std::vector<int> live = LiveTerms(terms, live_options);
    const int L = static_cast<int>(live.size());
    Eigen::VectorXd live_terms, d_phase;
    Eigen::MatrixXd d_theta;
    double since = ThreadCpuSeconds();
    problem.TermJacobian(x, live, &live_terms, &d_theta, &d_phase);
    since = lap(&t_jacobian, since);
    ++jacobians;
    // Columns: theta, then one per live sketch term with a phase variable.
    std::vector<int> phase_column(L, -1);
    int columns = P;
    for (int k = 0; k < L; ++k) {
      if (phases && live[k] < n) phase_column[k] = columns++;
    }
    ProxLinearProblem sub;
    sub.G.setZero(L, columns);
    sub.G.leftCols(P) = d_theta / s;
    for (int k = 0; k < L; ++k) {
      if (phase_column[k] >= 0) sub.G(k, phase_column[k]) = d_phase[k] / s;
    }
    sub.q = live_terms / s;
    sub.r.setZero(columns);
    sub.r.head(P) = reg_gradient / s;
    sub.w.setOnes(columns);
    sub.w.tail(columns - P).setConstant(options.phase_weight);
    sub.Prepare();
    since = lap(&t_sub, since);
    if (lambda < 0.0) {
      // A first step that would lower the largest term alone by about a tenth.
      lambda = 10.0 * sub.gram.diagonal().maxCoeff();
      lambda = std::clamp(lambda, options.min_lambda, options.max_lambda);
    }
    Eigen::VectorXd mu0(L);
    for (int k = 0; k < L; ++k) {
      const auto it = warm.find(live[k]);
      mu0[k] = it != warm.end() ? it->second : 1.0 / L;
    }
    mu0 = ProjectOntoSimplexQpConstraints(mu0);

    bool step_taken = false, finished = false;
    double ratio = 0.0;
    for (int attempt = 0; attempt < 8 && !context.TimeUp(); ++attempt) {
      sub.lambda = lambda;
      since = ThreadCpuSeconds();
      const SimplexQpOutcome outcome = dual.Solve(sub.Dual(), mu0);
      since = lap(&t_dual, since);
      dual_iterations += outcome.iterations;
      last_status = outcome.status;
      const Eigen::VectorXd mu = ProjectOntoSimplexQpConstraints(outcome.mu.size() == L ? outcome.mu : mu0);
      const Eigen::VectorXd d = sub.Step(mu);
      const double predicted = sub.Model(Eigen::VectorXd::Zero(columns)) - sub.Model(d);
      if (!d.allFinite()) {
        finished = true;
        stop = "non-finite step";
        break;
      }
      if (!(predicted > 1e-10)) {  // stationary for the model, to round-off
        finished = converged = true;
        stop = "converged: no predicted decrease";
        break;
      }
      Eigen::VectorXd x_try = x;
      x_try.head(P) += d.head(P);
      for (int k = 0; k < L; ++k) {
        if (phase_column[k] >= 0) x_try[P + live[k]] += d[phase_column[k]];
      }
      Eigen::VectorXd terms_try, reg_gradient_try;
      const double merit_try = Evaluate(problem, x_try, &terms_try, &reg_gradient_try);
      lap(&t_eval, since);
      ++evaluations;
      ratio = (merit - merit_try) / s / predicted;
      if (std::isfinite(merit_try) && ratio >= options.accept_ratio) {
        x = x_try;
        terms = terms_try;
        reg_gradient = reg_gradient_try;
        merit = merit_try;
        warm.clear();
        for (int k = 0; k < L; ++k) warm[live[k]] = mu[k];
        if (ratio > 0.75) lambda = std::max(options.min_lambda, lambda / 3.0);
        else if (ratio < 0.25) lambda = std::min(options.max_lambda, 2.0 * lambda);
        step_taken = true;
        break;
      }
      lambda = std::min(options.max_lambda, 4.0 * lambda);
      mu0 = mu;
    }
    if (finished) break;
    if (!step_taken) {
      stop = context.TimeUp() ? "time limit" : "no acceptable step";
      break;
    }
    ++accepted;
    if (options.exchange_every > 0 && accepted % options.exchange_every == 0) {
      if (phases) {
        RefreshPhases(problem, &x, 4 * problem.setup().cycle_samples);
      } else {
        problem.ReassignPhases(x, 4 * problem.setup().cycle_samples);
      }
      problem.AddWorstCyclePoints(x, exchange);
      merit = Evaluate(problem, x, &terms, &reg_gradient);
    }
    std::ostringstream row;
    row << name << " iteration " << iterations << " (" << L << " live, lambda " << lambda
        << ", ratio " << ratio << ")";
    context.Report(row.str(), merit, terms.maxCoeff());
  }

  // Kept only when the exact Hausdorff distance fell and the cycle stays invertible; in the
  // context's problem's variables, its phases refreshed for the new cycle.
  Eigen::VectorXd x_end = x0;
  x_end.head(P) = x.head(P);
  if (coarse.num_phases() > 0) RefreshPhases(coarse, &x_end);
  std::string degenerate;
  const bool invertible = coarse.CycleIsInvertible(x_end, 1024, &degenerate);
  const double h = invertible ? ExactH(coarse, x_end, tolerance)
                              : std::numeric_limits<double>::infinity();
  const bool better = h + 2.0 * tolerance < h0;
  result.x = better ? x_end : x0;
  result.iterations = iterations;
  result.function_evaluations = evaluations;
  result.jacobian_evaluations = jacobians;
  result.termination = converged ? FitTermination::kConvergence : FitTermination::kNoConvergence;
  std::ostringstream status;
  status << name << " dual: " << last_status << " (" << dual_iterations << " dual iterations)";
  result.backend_status = status.str();
  std::ostringstream message;
  message << "minimax finish (" << name << " dual): " << stop << " after " << iterations
          << " iterations, " << accepted << " steps; max distance "
          << std::sqrt(std::max(0.0, terms.maxCoeff())) << " (start " << std::sqrt(start_max)
          << "), exact H " << h << " (start " << h0 << "), CPU "
          << ThreadCpuSeconds() - cpu_start << " s (set-up " << t_setup << ": exact H " << t_exact0
          << ", problem " << t_problem << ", exchange " << t_exchange0 << "; evaluations "
          << t_eval << ", Jacobians " << t_jacobian << ", subproblems " << t_sub << ", duals "
          << t_dual << ")";
  if (!better) message << (invertible ? "; start kept" : "; start kept (" + degenerate + ")");
  message << "; H compared to " << tolerance;
  result.message = message.str();
  return result;
}

}  // namespace sddt::solvers
