// The epigraph program, its active-set driver and the Ipopt / NLopt backends.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "backend.hpp"
#include "epigraph.hpp"
#include "hausdorff_problem.hpp"
#include "ipopt/ipopt_backend.hpp"
#include "nlopt/nlopt_backend.hpp"
#include "sddt/constants.hpp"
#include "sddt/error.hpp"
#include "sddt/fit.hpp"
#include "sddt/inn.hpp"
#include "sddt/sketch.hpp"
#include "testing/shapes.hpp"

namespace sddt::solvers {
namespace {


InnArchitecture SmallArchitecture(int blocks = 3, int width = 8) {
  InnArchitecture a;
  a.blocks = blocks;
  a.width = width;
  a.depth = 2;
  a.fourier_frequencies = 2;
  return a;
}

// The setup Fit() would make: n samples by arc length, normalised to centroid 0 and mean radius
// 1, phases from arc length starting at the first sample's angle, a grid of regulariser samples.
ProblemSetup MakeSetup(const Eigen::Matrix2Xd& shape, int n, int m, double alpha = 1e-5,
                       bool phase_variables = true) {
  const Normalisation normalisation = NormaliseSketch(shape);
  ProblemSetup setup;
  setup.sketch_polyline = ToNormalised(normalisation, ResampleByArcLength(shape, 4 * n));
  setup.sketch_samples = ToNormalised(normalisation, ResampleByArcLength(shape, n));
  const double phase0 = std::atan2(setup.sketch_samples(1, 0), setup.sketch_samples(0, 0));
  setup.initial_phases = phase0 + kTwoPi * ArcLengthParameter(setup.sketch_samples).array();
  setup.cycle_samples = m;
  setup.phase_variables = phase_variables;
  setup.regularization = alpha;
  setup.regularization_samples.resize(2, 64);
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 8; ++j) {
      setup.regularization_samples.col(8 * i + j) << -1.75 + 0.5 * i, -1.75 + 0.5 * j;
    }
  }
  return setup;
}

Eigen::Matrix2Xd TestEllipse() { return testing::Ellipse(3.0, 1.6, 400, 0.3, {2.0, -1.0}); }
Eigen::Matrix2Xd TestRoundedSquare() { return testing::RoundedSquare(1.0, 0.3, 400); }

double MaxTerm(const HausdorffProblem& problem, const Eigen::VectorXd& x) {
  Eigen::VectorXd terms;
  problem.Terms(x, &terms);
  return terms.maxCoeff();
}

double Merit(const HausdorffProblem& problem, const Eigen::VectorXd& x) {
  return MaxTerm(problem, x) + problem.Regularization(x, nullptr);
}

// One backend run on a fresh problem from the identity start.
struct BackendRun {
  BackendResult result;
  double start_max = 0.0, final_max = 0.0, start_merit = 0.0, final_merit = 0.0;
  double seconds = 0.0;
  std::vector<FitIteration> log;
};

template <typename F>
BackendRun RunBackend(const Eigen::Matrix2Xd& shape, const InnArchitecture& architecture,
                      double budget, F&& backend, int max_iterations = 80) {
  HausdorffProblem problem(MakeSetup(shape, 64, 64), architecture);
  const Eigen::VectorXd x0 = problem.InitialVariables(CouplingInn(architecture, 1).parameters());
  FitOptions options;
  options.architecture = architecture;
  options.active_constraints = 32;
  options.max_iterations = max_iterations;
  options.max_time_in_seconds = budget;
  BackendRun run;
  const auto start = BackendContext::Clock::now();
  BackendContext context(options, problem, start, budget, &run.log);
  run.result = backend(context, x0);
  run.seconds = context.ElapsedSeconds();
  run.start_max = MaxTerm(problem, x0);
  run.start_merit = Merit(problem, x0);
  EXPECT_EQ(run.result.x.size(), x0.size());
  if (run.result.x.size() == x0.size()) {
    run.final_max = MaxTerm(problem, run.result.x);
    run.final_merit = Merit(problem, run.result.x);
  }
  return run;
}

void ExpectGoodFit(const BackendRun& run, const std::string& name, double fraction = 0.3) {
  SCOPED_TRACE(name + ": " + run.result.message + " [" + run.result.backend_status + "]");
  EXPECT_NE(run.result.termination, FitTermination::kFailure);
  EXPECT_LE(run.final_merit, run.start_merit);  // never worse than x0
  EXPECT_LT(run.final_max, fraction * run.start_max);
  EXPECT_GT(run.result.iterations, 0);
  EXPECT_GT(run.result.function_evaluations, 0);
  EXPECT_GT(run.result.jacobian_evaluations, 0);
  EXPECT_FALSE(run.log.empty());
}

// --- The subproblem's derivatives -------------------------------------------------------------

class EpigraphDerivatives : public ::testing::TestWithParam<bool> {};

TEST_P(EpigraphDerivatives, IpoptJacobianAndGradientMatchFiniteDifferences) {
  const bool phase_variables = GetParam();
  const InnArchitecture architecture = SmallArchitecture(2, 6);
  HausdorffProblem problem(MakeSetup(TestRoundedSquare(), 40, 40, 1e-2, phase_variables),
                           architecture);
  CouplingInn inn(architecture, 3);
  inn.Initialise(3, 0.2);  // a non-identity map, so every parameter has a derivative
  const Eigen::VectorXd x = problem.InitialVariables(inn.parameters());
  FitOptions options;
  std::vector<FitIteration> log;
  BackendContext context(options, problem, BackendContext::Clock::now(), 10.0, &log);
  EpigraphTracker tracker;
  // Sketch terms and cycle terms, not in order.
  const std::vector<int> live = {45, 3, 17, 60, 0, 39, 79};
  EpigraphSubproblem sub(context, tracker, x, live, 0.37);
  ASSERT_EQ(sub.num_live_phases(), phase_variables ? 4 : 0);
  Eigen::VectorXd z = sub.StartPoint();
  z[sub.tau_index()] = 0.8;

  Eigen::VectorXd g;
  Eigen::MatrixXd J;
  EvaluateIpoptProgram(sub, z, &g, &J);
  ASSERT_EQ(J.rows(), 7);
  ASSERT_EQ(J.cols(), sub.num_variables());
  // The values are the scaled terms minus tau.
  Eigen::VectorXd terms;
  problem.Terms(x, &terms);
  for (int r = 0; r < 7; ++r) EXPECT_NEAR(g[r], terms[live[r]] / 0.37 - 0.8, 1e-12);

  const double h = 1e-6;
  Eigen::MatrixXd J_fd(J.rows(), J.cols());
  Eigen::VectorXd grad_fd(sub.num_variables());
  for (int j = 0; j < sub.num_variables(); ++j) {
    Eigen::VectorXd zp = z, zm = z, gp, gm;
    zp[j] += h;
    zm[j] -= h;
    Eigen::MatrixXd unused;
    EvaluateIpoptProgram(sub, zp, &gp, &unused);
    EvaluateIpoptProgram(sub, zm, &gm, &unused);
    J_fd.col(j) = (gp - gm) / (2 * h);
    grad_fd[j] = (sub.Objective(zp.data()) - sub.Objective(zm.data())) / (2 * h);
  }
  EXPECT_LT((J - J_fd).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, J.cwiseAbs().maxCoeff()));
  EXPECT_GT(J.leftCols(sub.num_parameters()).cwiseAbs().maxCoeff(), 1e-3);
  if (phase_variables) {
    EXPECT_GT(J.middleCols(sub.num_parameters(), 4).cwiseAbs().maxCoeff(), 1e-3);
  }
  Eigen::VectorXd grad(sub.num_variables());
  sub.ObjectiveGradient(z.data(), grad.data());
  EXPECT_LT((grad - grad_fd).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_GT(grad.head(sub.num_parameters()).cwiseAbs().maxCoeff(), 1e-6);  // reg is active

  // NLopt's dense row-major layout is the same matrix.
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> dense(7,
                                                                               sub.num_variables());
  sub.DenseJacobianRowMajor(z.data(), dense.data());
  EXPECT_LT((Eigen::MatrixXd(dense) - J).cwiseAbs().maxCoeff(), 1e-14);
}

INSTANTIATE_TEST_SUITE_P(PhaseVariables, EpigraphDerivatives, ::testing::Values(true, false));

// --- The driver's pieces ----------------------------------------------------------------------

TEST(EpigraphLiveSet, KeepsLargestNearMaxAndLargePreviousTerms) {
  Eigen::VectorXd terms(10);
  terms << 0.1, 1.0, 0.2, 0.995, 0.3, 0.99, 0.6, 0.05, 0.55, 0.01;
  EpigraphDriverOptions options;
  options.active_constraints = 2;
  options.near_max_margin = 0.02;
  options.keep_fraction = 0.5;
  // Top 2 = {1, 3}, within 2 % of the max: 5; previously live and >= 0.5: 8 (not 0, 7).
  EXPECT_EQ(ChooseLiveTerms(terms, {0, 7, 8}, options), (std::vector<int>{1, 3, 5, 8}));
  options.max_live_factor = 1;  // cap at K: the two largest
  EXPECT_EQ(ChooseLiveTerms(terms, {0, 7, 8}, options), (std::vector<int>{1, 3}));
}

TEST(EpigraphPhases, RefreshNeverRaisesATermAndFixesWrongPhases) {
  const InnArchitecture architecture = SmallArchitecture();
  HausdorffProblem problem(MakeSetup(TestEllipse(), 64, 64), architecture);
  Eigen::VectorXd x = problem.InitialVariables(CouplingInn(architecture, 1).parameters());
  const int P = problem.num_parameters();
  for (int k = 0; k < 64; k += 4) x[P + k] += 2.0;  // badly wrong phases
  Eigen::VectorXd before, after;
  problem.Terms(x, &before);
  EXPECT_GE(RefreshPhases(problem, &x), 16);
  problem.Terms(x, &after);
  EXPECT_TRUE((after.array() <= before.array() + 1e-15).all());
  EXPECT_LT(after.head(64).maxCoeff(), 0.5 * before.head(64).maxCoeff());
}

// The exchange step finds what the fixed cycle samples miss: with 12 samples of a strongly bent
// cycle, the added points lie farther from the sketch than every sample did, the largest cycle
// term approaches the exact directed distance, and the extra samples stop at m.
TEST(HausdorffProblemExchange, AddsTheWorstUnseenCyclePointsUpToACap) {
  const InnArchitecture architecture = SmallArchitecture();
  const int m = 12;
  HausdorffProblem problem(MakeSetup(TestEllipse(), 64, m), architecture);
  CouplingInn inn(architecture, 1);
  inn.Initialise(3, 0.4);
  const Eigen::VectorXd x = problem.InitialVariables(inn.parameters());
  const int n = problem.num_sketch_terms();
  Eigen::VectorXd before;
  problem.Terms(x, &before);
  const double seen = std::sqrt(before.tail(m).maxCoeff());  // terms are squared distances
  const double exact = problem.ExactHausdorff(x).b_to_a;  // cycle -> sketch, normalised
  ASSERT_GT(exact, seen * (1.0 + 1e-3)) << "the test needs a cycle the samples under-estimate";

  const int added = problem.AddWorstCyclePoints(x, 4);
  ASSERT_GT(added, 0);
  EXPECT_LE(added, 4);
  EXPECT_EQ(problem.num_cycle_terms(), m + added);
  Eigen::VectorXd after;
  problem.Terms(x, &after);
  ASSERT_EQ(after.size(), n + m + added);
  EXPECT_EQ(after.head(n + m), before);  // the old terms are untouched
  for (int i = 0; i < added; ++i) EXPECT_GT(std::sqrt(after[n + m + i]), seen);
  EXPECT_NEAR(std::sqrt(after.tail(added).maxCoeff()), exact, 1e-3 * exact);

  while (problem.AddWorstCyclePoints(x, 4) > 0) {
  }
  EXPECT_LE(problem.num_cycle_terms(), 2 * m);
}

// The cycle's distance queries are split over the INN's threads (HausdorffProblem::
// CycleDistances): terms and gradients are the same bits for any thread count.
TEST(HausdorffProblemThreads, TermsAndGradientsAreTheSameForAnyThreadCount) {
  const int saved = DefaultInnThreads();
  const InnArchitecture architecture = SmallArchitecture();
  Eigen::VectorXd theta = CouplingInn(architecture, 1).parameters();
  for (Eigen::Index i = 0; i < theta.size(); ++i) theta[i] += 0.05 * std::sin(1.7 * i + 0.3);
  std::vector<Eigen::VectorXd> terms, grads;
  std::vector<double> values;
  for (int threads : {1, 2, 3}) {
    SetDefaultInnThreads(threads);
    // 400 cycle terms: 3 threads get shares of 133 and 134 queries.
    HausdorffProblem problem(MakeSetup(TestRoundedSquare(), 64, 400), architecture);
    const Eigen::VectorXd x = problem.InitialVariables(theta);
    Eigen::VectorXd sq, grad;
    problem.Terms(x, &sq);
    terms.push_back(sq);
    const Eigen::VectorXd w = Eigen::VectorXd::LinSpaced(problem.num_terms(), 0.5, 1.5);
    values.push_back(problem.WeightedGradient(x, w, &sq, &grad));
    grads.push_back(grad);
    EXPECT_EQ(sq, terms.front()) << threads << " threads";
  }
  SetDefaultInnThreads(saved);
  // The cycle terms moved off the identity: the queries answered something non-trivial.
  EXPECT_GT(terms[0].tail(400).maxCoeff(), 1e-6);
  for (std::size_t k = 1; k < terms.size(); ++k) {
    EXPECT_EQ(terms[k], terms[0]) << k + 1 << " threads";
    EXPECT_EQ(grads[k], grads[0]) << k + 1 << " threads";
    EXPECT_EQ(values[k], values[0]) << k + 1 << " threads";
  }
}

TEST(EpigraphStatus, IpoptStatusMapping) {
  EXPECT_EQ(IpoptStatusName(0), "Solve_Succeeded");
  EXPECT_EQ(IpoptTermination(0), FitTermination::kConvergence);     // Solve_Succeeded
  EXPECT_EQ(IpoptTermination(1), FitTermination::kConvergence);     // Solved_To_Acceptable_Level
  EXPECT_EQ(IpoptTermination(-1), FitTermination::kNoConvergence);  // Maximum_Iterations
  EXPECT_EQ(IpoptStatusName(-4), "Maximum_CpuTime_Exceeded");
  EXPECT_EQ(IpoptTermination(-4), FitTermination::kNoConvergence);
  EXPECT_EQ(IpoptTermination(5), FitTermination::kNoConvergence);  // User_Requested_Stop
  EXPECT_EQ(IpoptTermination(-2), FitTermination::kFailure);       // Restoration_Failed
  EXPECT_EQ(IpoptTermination(-13), FitTermination::kFailure);      // Invalid_Number_Detected
  EXPECT_EQ(IpoptTermination(-199), FitTermination::kFailure);     // Internal_Error
}

TEST(EpigraphStatus, NloptStatusMapping) {
  EXPECT_EQ(NloptStatusName(-4), "ROUNDOFF_LIMITED");
  EXPECT_EQ(NloptTermination(-4), FitTermination::kNoConvergence);  // usable
  EXPECT_EQ(NloptTermination(1), FitTermination::kConvergence);     // SUCCESS
  EXPECT_EQ(NloptTermination(3), FitTermination::kConvergence);     // FTOL_REACHED
  EXPECT_EQ(NloptTermination(4), FitTermination::kConvergence);     // XTOL_REACHED
  EXPECT_EQ(NloptTermination(5), FitTermination::kNoConvergence);   // MAXEVAL_REACHED
  EXPECT_EQ(NloptTermination(6), FitTermination::kNoConvergence);   // MAXTIME_REACHED
  EXPECT_EQ(NloptTermination(-1), FitTermination::kFailure);        // FAILURE
  EXPECT_EQ(NloptTermination(-2), FitTermination::kFailure);        // INVALID_ARGS
}

// --- Backends ---------------------------------------------------------------------------------

TEST(EpigraphBackends, IpoptFitsEllipseAndRoundedSquare) {
  for (const auto& [name, shape] :
       {std::pair{"ellipse", TestEllipse()}, std::pair{"rounded square", TestRoundedSquare()}}) {
    const BackendRun run =
        RunBackend(shape, SmallArchitecture(), 600.0,
                   [](BackendContext& c, const Eigen::VectorXd& x0) { return RunIpopt(c, x0); });
    // The rounded square starts closer to the unit circle (max distance 0.15 against 0.34).
    ExpectGoodFit(run, std::string("ipopt ") + name, name == std::string("ellipse") ? 0.3 : 0.45);
    EXPECT_NE(run.log.front().stage.find("ipopt round 1"), std::string::npos);
  }
}

class NloptBackends : public ::testing::TestWithParam<std::string> {};

TEST_P(NloptBackends, FitsEllipse) {
  const std::string algorithm = GetParam();
  // SLSQP is for tiny networks only (its iteration costs ~variables^3); AUGLAG evaluations are
  // cheap but many. Both are much weaker on this minimax problem than MMA / CCSA-Q / Ipopt.
  const bool slsqp = algorithm == "slsqp", auglag = algorithm == "auglag";
  const InnArchitecture architecture = slsqp ? SmallArchitecture(1, 6) : SmallArchitecture();
  const BackendRun run = RunBackend(
      TestEllipse(), architecture, 600.0,
      [&](BackendContext& c, const Eigen::VectorXd& x0) { return RunNlopt(c, x0, algorithm); },
      auglag ? 1500 : 80);
  ExpectGoodFit(run, "nlopt-" + algorithm, slsqp || auglag ? 0.5 : 0.3);
}

INSTANTIATE_TEST_SUITE_P(Algorithms, NloptBackends,
                         ::testing::Values("mma", "ccsaq", "slsqp", "auglag"));

TEST(EpigraphBackends, MmaFitsRoundedSquare) {
  const BackendRun run = RunBackend(
      TestRoundedSquare(), SmallArchitecture(), 600.0,
      [](BackendContext& c, const Eigen::VectorXd& x0) { return RunNlopt(c, x0, "mma"); });
  ExpectGoodFit(run, "nlopt-mma rounded square", 0.45);
}

TEST(EpigraphBackends, TimeBudgetIsRespected) {
  for (const std::string solver : {"ipopt", "mma"}) {
    const double budget = 0.6;
    const BackendRun run = RunBackend(
        TestRoundedSquare(), SmallArchitecture(), budget,
        [&](BackendContext& c, const Eigen::VectorXd& x0) {
          return solver == "ipopt" ? RunIpopt(c, x0) : RunNlopt(c, x0, solver);
        },
        /*max_iterations=*/0);
    SCOPED_TRACE(solver + ": " + run.result.message);
    // One inner iteration of slack past the deadline (generous: the machine is shared).
    EXPECT_LT(run.seconds, budget + 0.5);
    EXPECT_LE(run.final_merit, run.start_merit);
    EXPECT_NE(run.result.termination, FitTermination::kFailure);
  }
}

TEST(EpigraphBackends, IterationBudgetGivesUsableNoConvergence) {
  const BackendRun run = RunBackend(
      TestEllipse(), SmallArchitecture(), 600.0,
      [](BackendContext& c, const Eigen::VectorXd& x0) { return RunIpopt(c, x0); },
      /*max_iterations=*/4);
  EXPECT_EQ(run.result.termination, FitTermination::kNoConvergence) << run.result.message;
  EXPECT_LE(run.result.iterations, 4);
  EXPECT_LE(run.final_merit, run.start_merit);
}

TEST(EpigraphBackends, SlsqpRefusesLargeNetworksAndUnknownAlgorithmsAreErrors) {
  const InnArchitecture big = SmallArchitecture(8, 32);
  HausdorffProblem problem(MakeSetup(TestEllipse(), 64, 64), big);
  const Eigen::VectorXd x0 = problem.InitialVariables(CouplingInn(big, 1).parameters());
  FitOptions options;
  std::vector<FitIteration> log;
  BackendContext context(options, problem, BackendContext::Clock::now(), 5.0, &log);
  try {
    RunNlopt(context, x0, "slsqp");
    FAIL() << "SLSQP accepted " << NloptVariableCount(problem) << " variables";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("slsqp"), std::string::npos) << e.what();
  }
  EXPECT_THROW(RunNlopt(context, x0, "cobyla"), InputError);
  EXPECT_TRUE(log.empty());  // refused before any evaluation
}

// --- Through Fit(): the dispatch in solvers/fit.cpp ------------------------------------------

class EpigraphFit : public ::testing::TestWithParam<std::string> {};

TEST_P(EpigraphFit, FitDispatchesAndImprovesOnTheIdentity) {
  const Eigen::Matrix2Xd sketch = TestEllipse();
  FitOptions options;
  ASSERT_TRUE(StringToSolver(GetParam(), &options.solver));
  options.architecture = SmallArchitecture();
  options.sketch_samples = 64;
  options.cycle_samples = 64;
  options.active_constraints = 32;
  options.max_iterations = 80;
  options.max_time_in_seconds = 600.0;  // bounded by iterations, not by this machine's speed
  FitSummary summary;
  Fit(SurfaceSketch::Prepare(sketch), options, &summary);
  SCOPED_TRACE(summary.BriefReport() + " | " + summary.message);
  EXPECT_TRUE(summary.IsSolutionUsable());
  EXPECT_EQ(summary.solver, GetParam());
  EXPECT_FALSE(summary.backend_status.empty());
  EXPECT_GT(summary.iterations, 0);
  EXPECT_FALSE(summary.log.empty());
  // The backend's own rows, under the driver's stage names.
  const std::string own = GetParam() == "ipopt" ? ": ipopt" : ": nlopt-";
  EXPECT_TRUE(std::any_of(summary.log.begin(), summary.log.end(), [&](const FitIteration& row) {
    return row.stage.find(own) != std::string::npos;
  }));
  // The identity map leaves H / diagonal ~ 0.11 on this ellipse.
  EXPECT_LT(summary.hausdorff_normalised, 0.06);
  EXPECT_GT(summary.hausdorff_normalised, 0.0);
}

std::string SolverTestName(const ::testing::TestParamInfo<std::string>& param) {
  return param.param == "ipopt" ? "ipopt" : "nlopt_mma";
}

INSTANTIATE_TEST_SUITE_P(Solvers, EpigraphFit, ::testing::Values("ipopt", "nlopt-mma"),
                         SolverTestName);

}  // namespace
}  // namespace sddt::solvers
