// The minimax finish: its dual subproblem against a direct solve of the primal, its solvers, and
// that a finish never returns a worse exact Hausdorff distance than its start.
#include "minimax_finish.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "hausdorff_problem.hpp"
#include "sddt/admissibility.hpp"
#include "sddt/constants.hpp"
#include "sddt/error.hpp"
#include "sddt/fit.hpp"
#include "sddt/sketch.hpp"
#include "staged_driver.hpp"
#include "testing/shapes.hpp"

namespace sddt::solvers {
namespace {

// A small random subproblem: L live rows in N variables, terms in [0.6, 1] (scaled: the largest
// is about 1), a small regulariser gradient, a non-uniform metric.
ProxLinearProblem RandomProblem(int L, int N, unsigned seed, double lambda) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ProxLinearProblem p;
  p.G = Eigen::MatrixXd::NullaryExpr(L, N, [&] { return u(rng); });
  p.q = Eigen::VectorXd::NullaryExpr(L, [&] { return 0.8 + 0.2 * u(rng); });
  p.r = Eigen::VectorXd::NullaryExpr(N, [&] { return 0.05 * u(rng); });
  p.w = Eigen::VectorXd::NullaryExpr(N, [&] { return 1.5 + u(rng); });
  p.lambda = lambda;
  return p;
}

double PrimalObjective(const ProxLinearProblem& p, const Eigen::VectorXd& d) {
  return p.Model(d) + 0.5 * p.lambda * d.dot(p.w.cwiseProduct(d));
}

// The primal min_{d, t} t + r.d + lambda/2 |d|^2_W s.t. q + G d <= t, solved directly: every
// set S of active rows gives a linear KKT system (d = -W^-1 (G_S^T mu + r) / lambda,
// q_S + G_S d = t, sum mu = 1); the solution is the one with mu >= 0 and every other row
// satisfied. (t > 0 here: the bound t >= 0 is not active.)
Eigen::VectorXd DirectSolve(const ProxLinearProblem& p) {
  const int L = static_cast<int>(p.q.size());
  const Eigen::VectorXd w_inv = p.w.cwiseInverse();
  Eigen::VectorXd best;
  double best_value = std::numeric_limits<double>::infinity();
  for (int mask = 1; mask < (1 << L); ++mask) {
    std::vector<int> S;
    for (int k = 0; k < L; ++k) {
      if (mask & (1 << k)) S.push_back(k);
    }
    const int s = static_cast<int>(S.size());
    Eigen::MatrixXd GS(s, p.G.cols());
    for (int i = 0; i < s; ++i) GS.row(i) = p.G.row(S[i]);
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(s + 1, s + 1);
    Eigen::VectorXd rhs(s + 1);
    A.topLeftCorner(s, s) = GS * w_inv.asDiagonal() * GS.transpose() / p.lambda;
    A.topRightCorner(s, 1).setOnes();
    A.bottomLeftCorner(1, s).setOnes();
    for (int i = 0; i < s; ++i) rhs[i] = p.q[S[i]];
    rhs.head(s) -= GS * w_inv.asDiagonal() * p.r / p.lambda;
    rhs[s] = 1.0;
    const Eigen::VectorXd sol = A.fullPivLu().solve(rhs);
    if (!((A * sol - rhs).norm() < 1e-9)) continue;
    if (sol.head(s).minCoeff() < -1e-12) continue;
    const Eigen::VectorXd d = -w_inv.cwiseProduct(GS.transpose() * sol.head(s) + p.r) / p.lambda;
    if ((p.q + p.G * d).maxCoeff() > sol[s] + 1e-9) continue;
    const double value = PrimalObjective(p, d);
    if (value < best_value) {
      best_value = value;
      best = d;
    }
  }
  return best;
}

std::vector<std::string> DualSolvers() {
  std::vector<std::string> names = {"active-set"};
  if (IsAvailable(Solver::kSmoothIpopt)) names.push_back("ipopt");
  for (const char* algorithm : {"mma", "ccsaq", "slsqp"}) names.push_back(algorithm);
  return names;
}

std::unique_ptr<SimplexQpSolver> MakeDual(const std::string& name) {
  if (name == "active-set") return MakeActiveSetSimplexQpSolver();
  if (name == "ipopt") return MakeIpoptSimplexQpSolver();
  return MakeNloptSimplexQpSolver(name);
}

TEST(MinimaxFinishDual, SolutionSatisfiesThePrimalKktConditionsAndAgreesWithADirectSolve) {
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const ProxLinearProblem p = RandomProblem(6, 9, seed, 0.5 + seed);
    const Eigen::VectorXd direct = DirectSolve(p);
    ASSERT_EQ(direct.size(), 9) << "seed " << seed;
    for (const std::string& name : DualSolvers()) {
      SCOPED_TRACE(name + ", seed " + std::to_string(seed));
      // The active-set method, Ipopt and SLSQP solve the dual to round-off; MMA and CCSA-Q,
      // conservative first-order methods, to about 1e-5 of the objective (enough for a step the
      // trust region checks).
      const bool first_order = name == "mma" || name == "ccsaq";
      const double tol_objective = first_order ? 1e-4 : 1e-7;
      const double tol_step = first_order ? 3e-2 : 1e-4;
      const std::unique_ptr<SimplexQpSolver> solver = MakeDual(name);
      const SimplexQp qp = p.Dual();
      const SimplexQpOutcome outcome =
          solver->Solve(qp, Eigen::VectorXd::Constant(6, 1.0 / 6.0));
      EXPECT_NE(outcome.termination, FitTermination::kFailure) << outcome.status;
      const Eigen::VectorXd& mu = outcome.mu;
      ASSERT_EQ(mu.size(), 6);
      // Dual feasibility, and sum mu = 1 (the bound t >= 0 is inactive).
      EXPECT_GE(mu.minCoeff(), 0.0);
      EXPECT_NEAR(mu.sum(), 1.0, 1e-6);
      // Stationarity holds by construction of the step; primal feasibility and complementarity.
      const Eigen::VectorXd d = p.Step(mu);
      const Eigen::VectorXd rows = p.q + p.G * d;
      const double t = rows.maxCoeff();
      for (int k = 0; k < 6; ++k) EXPECT_LT(mu[k] * (t - rows[k]), tol_objective) << "row " << k;
      // The same step as the direct solve, the same optimal value.
      EXPECT_LT((d - direct).cwiseAbs().maxCoeff(), tol_step);
      EXPECT_NEAR(PrimalObjective(p, d), PrimalObjective(p, direct), tol_objective);
      // Strong duality: the dual's optimum is the primal's.
      const double dual_value = -qp.Objective(mu) - 0.5 * p.r.dot(p.r.cwiseQuotient(p.w)) / p.lambda;
      EXPECT_NEAR(dual_value, PrimalObjective(p, direct), std::max(1e-6, tol_objective));
    }
  }
}

// The optimality certificate of the dual (a convex QP): with g = H mu - b and the sum's
// multiplier nu = max(0, -min g), every bound's multiplier g_i + nu is >= 0, zero where mu_i > 0,
// and nu is zero when sum mu < 1.
void ExpectDualOptimal(const SimplexQp& qp, const Eigen::VectorXd& mu, double tol) {
  EXPECT_GE(mu.minCoeff(), 0.0);
  EXPECT_LE(mu.sum(), 1.0 + 1e-12);
  const Eigen::VectorXd g = qp.hessian * mu - qp.linear;
  const double nu = std::max(0.0, -g.minCoeff());
  for (int i = 0; i < mu.size(); ++i) {
    EXPECT_GE(g[i] + nu, -tol) << "bound " << i;
    if (mu[i] > 1e-9) {
      EXPECT_LT(std::abs(g[i] + nu), tol) << "bound " << i << ", mu " << mu[i];
    }
  }
  if (mu.sum() < 1.0 - 1e-9) {
    EXPECT_LT(nu, tol) << "sum " << mu.sum();
  }
}

// A linear dual (H = 0) has a vertex for its optimum: the largest positive b_i, or mu = 0 when
// no b_i is positive.
TEST(MinimaxFinishDual, ActiveSetFindsTheVertexOfALinearDual) {
  const std::unique_ptr<SimplexQpSolver> solver = MakeActiveSetSimplexQpSolver();
  SimplexQp qp;
  qp.hessian = Eigen::MatrixXd::Zero(4, 4);
  qp.linear = Eigen::Vector4d(0.2, 0.7, -0.1, 0.5);
  const SimplexQpOutcome best = solver->Solve(qp, Eigen::VectorXd::Constant(4, 0.25));
  EXPECT_EQ(best.termination, FitTermination::kConvergence) << best.status;
  EXPECT_LT((best.mu - Eigen::Vector4d(0, 1, 0, 0)).cwiseAbs().maxCoeff(), 1e-9)
      << best.mu.transpose();
  qp.linear = -qp.linear.cwiseAbs();
  const SimplexQpOutcome none = solver->Solve(qp, Eigen::VectorXd::Constant(4, 0.25));
  EXPECT_EQ(none.termination, FitTermination::kConvergence) << none.status;
  EXPECT_LT(none.mu.cwiseAbs().maxCoeff(), 1e-9) << none.mu.transpose();
  // No b_i positive and H positive semidefinite: the objective is >= 0 = its value at mu = 0.
  Eigen::MatrixXd A(4, 3);
  for (int k = 0; k < A.size(); ++k) A.data()[k] = std::sin(k + 1.0);
  qp.hessian = A * A.transpose();
  const SimplexQpOutcome curved = solver->Solve(qp, Eigen::VectorXd::Constant(4, 0.25));
  EXPECT_EQ(curved.termination, FitTermination::kConvergence) << curved.status;
  EXPECT_LT(curved.mu.cwiseAbs().maxCoeff(), 1e-9) << curved.mu.transpose();
}

// The warm start is used (a start at the optimum is confirmed in one or two iterations, where a
// uniform start needs many); a start with NaN or summing above 1 is projected first; a
// non-finite problem is reported, with a feasible mu.
TEST(MinimaxFinishDual, ActiveSetUsesItsWarmStartAndReportsBadInput) {
  const ProxLinearProblem p = RandomProblem(128, 60, 7, 2.0);
  const SimplexQp qp = p.Dual();
  const std::unique_ptr<SimplexQpSolver> solver = MakeActiveSetSimplexQpSolver();
  const SimplexQpOutcome cold = solver->Solve(qp, Eigen::VectorXd::Constant(128, 1.0 / 128));
  ASSERT_EQ(cold.termination, FitTermination::kConvergence) << cold.status;
  const SimplexQpOutcome warm = solver->Solve(qp, cold.mu);
  EXPECT_EQ(warm.termination, FitTermination::kConvergence) << warm.status;
  EXPECT_LE(warm.iterations, 2);
  EXPECT_GT(cold.iterations, 10);
  EXPECT_NEAR(qp.Objective(warm.mu), qp.Objective(cold.mu), 1e-12);

  Eigen::VectorXd bad_start = Eigen::VectorXd::Constant(128, 0.5);
  bad_start[3] = std::numeric_limits<double>::quiet_NaN();
  bad_start[4] = -1.0;
  const SimplexQpOutcome projected = solver->Solve(qp, bad_start);
  EXPECT_EQ(projected.termination, FitTermination::kConvergence) << projected.status;
  EXPECT_NEAR(qp.Objective(projected.mu), qp.Objective(cold.mu), 1e-11);

  SimplexQp broken = qp;
  broken.hessian(5, 6) = std::numeric_limits<double>::infinity();
  const SimplexQpOutcome refused = solver->Solve(broken, bad_start);
  EXPECT_EQ(refused.termination, FitTermination::kFailure);
  EXPECT_EQ(refused.status, "NON_FINITE_PROBLEM");
  EXPECT_TRUE(refused.mu.allFinite());
  EXPECT_GE(refused.mu.minCoeff(), 0.0);
  EXPECT_LE(refused.mu.sum(), 1.0 + 1e-12);
}

// Duals shaped like the finish's: up to 128 live rows, more rows than variables (H singular) or
// fewer, two rows identical (two live terms at one point). The active-set solution meets the
// optimality certificate to round-off, is the same from any start, and is no worse than Ipopt's.
TEST(MinimaxFinishDual, ActiveSetSolvesSingularAndDegenerateDualsExactly) {
  struct Case {
    int L, N;
    unsigned seed;
  };
  for (const Case c : {Case{40, 12, 1}, Case{128, 60, 2}, Case{128, 400, 3}, Case{20, 20, 4}}) {
    SCOPED_TRACE("L " + std::to_string(c.L) + ", N " + std::to_string(c.N));
    ProxLinearProblem p = RandomProblem(c.L, c.N, c.seed, 2.0);
    p.G.row(1) = p.G.row(0);
    p.q[1] = p.q[0];
    const SimplexQp qp = p.Dual();
    const double scale = qp.hessian.diagonal().maxCoeff() + qp.linear.cwiseAbs().maxCoeff();
    const std::unique_ptr<SimplexQpSolver> solver = MakeActiveSetSimplexQpSolver();
    std::mt19937 rng(c.seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const Eigen::VectorXd random_start =
        Eigen::VectorXd::NullaryExpr(c.L, [&] { return u(rng); }) / c.L;
    const std::vector<Eigen::VectorXd> starts = {Eigen::VectorXd::Constant(c.L, 1.0 / c.L),
                                                 Eigen::VectorXd::Zero(c.L), random_start};
    std::vector<double> values;
    for (const Eigen::VectorXd& start : starts) {
      const SimplexQpOutcome outcome = solver->Solve(qp, start);
      ASSERT_EQ(outcome.termination, FitTermination::kConvergence) << outcome.status;
      ExpectDualOptimal(qp, outcome.mu, 1e-9 * scale);
      values.push_back(qp.Objective(outcome.mu));
      EXPECT_NEAR(values.back(), values.front(), 1e-11 * scale) << "start " << values.size();
    }
    if (IsAvailable(Solver::kSmoothIpopt)) {
      const SimplexQpOutcome ipopt =
          MakeIpoptSimplexQpSolver()->Solve(qp, Eigen::VectorXd::Constant(c.L, 1.0 / c.L));
      EXPECT_LE(values.front(), qp.Objective(ipopt.mu) + 1e-10 * scale);
    }
  }
}

TEST(MinimaxFinishDual, UnknownNloptAlgorithmIsAnError) {
  EXPECT_THROW(MakeNloptSimplexQpSolver("cobyla"), InputError);
  EXPECT_THROW(MakeMinimaxFinish("lbfgs"), InputError);
}

InnArchitecture SmallArchitecture() {
  InnArchitecture a;
  a.blocks = 3;
  a.width = 8;
  a.depth = 1;
  a.fourier_frequencies = 2;
  return a;
}

// The finish from a point the smooth surrogate left early (one stage at a high temperature):
// with the active-set, the Ipopt and the MMA dual, a lower exact H, and never a worse one.
TEST(MinimaxFinish, LowersTheExactHausdorffDistanceOfAnEarlySmoothResult) {
  const Eigen::Matrix2Xd shape = testing::Star(5, 1.0, 0.6, 12);
  FitOptions options;
  options.architecture = SmallArchitecture();
  std::vector<std::string> solvers = {"active-set", "mma"};
  if (IsAvailable(Solver::kSmoothIpopt)) solvers.push_back("ipopt");
  for (const std::string& name : solvers) {
    SCOPED_TRACE(name);
    const Normalisation normalisation = NormaliseSketch(shape);
    ProblemSetup setup;
    setup.sketch_polyline = ToNormalised(normalisation, shape);
    setup.sketch_samples = ToNormalised(normalisation, ResampleByArcLength(shape, 96));
    const double phase0 = std::atan2(setup.sketch_samples(1, 0), setup.sketch_samples(0, 0));
    setup.initial_phases = phase0 + kTwoPi * ArcLengthParameter(setup.sketch_samples).array();
    setup.cycle_samples = 96;
    HausdorffProblem problem(setup, options.architecture);
    std::vector<FitIteration> log;
    BackendContext context(options, problem, BackendContext::Clock::now(), 60.0, &log);
    const Eigen::VectorXd identity =
        problem.InitialVariables(CouplingInn(options.architecture, 0).parameters());
    const Eigen::VectorXd x0 = RunSmoothStage(context, identity, 0.1, 60).x;
    const double h0 = problem.ExactHausdorff(x0).value;
    const std::unique_ptr<SimplexQpSolver> dual = MakeDual(name);
    MinimaxFinishOptions finish;
    const BackendResult result = RunMinimaxFinish(context, x0, *dual, finish);
    SCOPED_TRACE(result.message);
    EXPECT_NE(result.termination, FitTermination::kFailure);
    const double h = problem.ExactHausdorff(result.x).value;
    EXPECT_LE(h, h0);
    EXPECT_LT(h, 0.9 * h0);
    EXPECT_GT(result.jacobian_evaluations, 0);
    EXPECT_TRUE(std::any_of(log.begin(), log.end(), [&](const FitIteration& row) {
      return row.stage.find(dual->name() + " iteration") != std::string::npos;
    }));
  }
}

// A start the linear model misleads (a tangled, far-from-identity network): whatever the
// finish does, the exact H it returns is not larger than the start's.
TEST(MinimaxFinish, NeverReturnsAWorseExactHausdorffDistance) {
  const Eigen::Matrix2Xd shape = testing::Ellipse(2.0, 1.0, 200);
  FitOptions options;
  options.architecture = SmallArchitecture();
  const Normalisation normalisation = NormaliseSketch(shape);
  ProblemSetup setup;
  setup.sketch_polyline = ToNormalised(normalisation, shape);
  setup.sketch_samples = ToNormalised(normalisation, ResampleByArcLength(shape, 64));
  setup.initial_phases = kTwoPi * ArcLengthParameter(setup.sketch_samples).array();
  setup.cycle_samples = 64;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    HausdorffProblem problem(setup, options.architecture);
    CouplingInn inn(options.architecture, seed);
    inn.Initialise(seed, 0.6);
    const Eigen::VectorXd x0 = problem.InitialVariables(inn.parameters());
    std::string why;
    if (!problem.CycleIsInvertible(x0, 1024, &why)) continue;
    std::vector<FitIteration> log;
    BackendContext context(options, problem, BackendContext::Clock::now(), 60.0, &log);
    const std::unique_ptr<SimplexQpSolver> dual = MakeNloptSimplexQpSolver("mma");
    MinimaxFinishOptions finish;
    finish.max_iterations = 6;
    const BackendResult result = RunMinimaxFinish(context, x0, *dual, finish);
    EXPECT_LE(problem.ExactHausdorff(result.x).value, problem.ExactHausdorff(x0).value)
        << "seed " << seed << ": " << result.message;
  }
}

// Through Fit(): smooth+ipopt, smooth+mma and default (its dual by the active-set method) are the
// smooth fit followed by the finish (rows "finish: ..."), never worse than the smooth fit alone,
// from the same stages.
TEST(MinimaxFinish, SmoothPlusFinishIsNeverWorseThanTheSmoothFitAndLogsItsRows) {
  FitOptions o;
  o.architecture = SmallArchitecture();
  o.grow_with_complexity = false;
  o.sketch_samples = o.cycle_samples = 96;
  o.max_iterations = 300;
  const SurfaceSketch sketch = SurfaceSketch::Prepare(testing::Star(5, 1.0, 0.6, 12));
  FitSummary smooth;
  o.solver = Solver::kLbfgsSmooth;
  Fit(sketch, o, &smooth);
  ASSERT_TRUE(smooth.IsSolutionUsable()) << smooth.FullReport();
  for (Solver solver : {Solver::kSmoothIpopt, Solver::kSmoothMma, Solver::kDefault}) {
    if (!IsAvailable(solver)) continue;
    o.solver = solver;
    FitSummary finished;
    Fit(sketch, o, &finished);
    SCOPED_TRACE(std::string(ToString(solver)) + ": " + finished.message);
    ASSERT_TRUE(finished.IsSolutionUsable());
    EXPECT_LE(finished.hausdorff, smooth.hausdorff * (1.0 + 1e-9));
    EXPECT_EQ(finished.log.back().stage, "finish: done");
    const std::string own = solver == Solver::kSmoothIpopt ? "finish: ipopt iteration 1 "
                            : solver == Solver::kSmoothMma ? "finish: nlopt-mma iteration 1 "
                                                           : "finish: active-set iteration 1 ";
    EXPECT_TRUE(std::any_of(finished.log.begin(), finished.log.end(), [&](const FitIteration& row) {
      return row.stage.rfind(own, 0) == 0;
    }));
  }
}

}  // namespace
}  // namespace sddt::solvers
