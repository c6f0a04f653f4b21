// The staged driver: its schedule, that every backend runs through its stages, that the
// correspondence stages hold the phases and fit the sketch in order, and that sketches with a
// narrow channel or thin lobes, which a Hausdorff objective alone folds over, fit well.
#include "staged_driver.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hausdorff_problem.hpp"
#include "sddt/admissibility.hpp"
#include "sddt/constants.hpp"
#include "sddt/fit.hpp"
#include "sddt/sketch.hpp"
#include "testing/shapes.hpp"

namespace sddt::solvers {
namespace {

using sddt::testing::Comb;
using sddt::testing::Ellipse;
using sddt::testing::NarrowChannelC;

TEST(StagedDriver, ScheduleRunsCorrespondenceThenHausdorffStagesCoarseToFine) {
  FitOptions options;
  const StageBackend smooth = MakeStageBackend(Solver::kLbfgsSmooth);
  const std::vector<FitStage> stages = MakeSchedule(options, smooth);
  const std::size_t levels = options.correspondence_blur.size();
  ASSERT_EQ(stages.size(), levels + std::max<std::size_t>(5, options.coarse_to_fine.size() + 1));
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const bool correspondence = i < levels;
    EXPECT_EQ(stages[i].kind == FitStage::Kind::kCorrespondence, correspondence) << i;
    const double blur = correspondence ? options.correspondence_blur[i]
                        : i - levels < options.coarse_to_fine.size()
                            ? options.coarse_to_fine[i - levels]
                            : 0.0;
    EXPECT_EQ(stages[i].blur, blur) << i;
    if (i > 0 && stages[i].kind == stages[i - 1].kind) {
      EXPECT_LE(stages[i].blur, stages[i - 1].blur) << "coarse to fine, stage " << i;
    }
  }
  // The temperature falls from about the mean to about the max.
  EXPECT_DOUBLE_EQ(stages[levels].tau_ratio, 1.0);
  EXPECT_DOUBLE_EQ(stages.back().tau_ratio, 0.01);
  EXPECT_EQ(stages.back().blur, 0.0);

  // An explicit budget covers the whole schedule.
  options.max_iterations = 200;
  int total = 0;
  for (const FitStage& stage : MakeSchedule(options, smooth)) total += stage.evaluations;
  EXPECT_LE(total, 200);
  EXPECT_GE(total, 150);

  // Without a temperature: one Hausdorff stage per blur and one on the sketch; none blurred
  // and no correspondence when both lists are empty.
  StageBackend plain = smooth;
  plain.uses_temperature = false;
  plain.default_evaluations = 0;
  options.max_iterations = 0;
  EXPECT_EQ(MakeSchedule(options, plain).size(), levels + options.coarse_to_fine.size() + 1);
  options.correspondence_blur.clear();
  options.coarse_to_fine.clear();
  const std::vector<FitStage> bare = MakeSchedule(options, plain);
  ASSERT_EQ(bare.size(), 1u);
  EXPECT_EQ(bare[0].kind, FitStage::Kind::kHausdorff);
  EXPECT_EQ(bare[0].blur, 0.0);
  EXPECT_EQ(bare[0].evaluations, 0);  // the solver's own stopping rules
}

TEST(StagedDriver, EveryBackendsLogShowsTheDriversStages) {
  for (Solver solver : AllSolvers()) {
    if (!IsAvailable(solver)) continue;
    FitOptions o;
    o.solver = solver;
    o.architecture.blocks = 2;
    o.architecture.width = 6;
    o.architecture.fourier_frequencies = 1;
    o.grow_with_complexity = false;
    o.sketch_samples = o.cycle_samples = 48;
    o.regularization_samples = 8;
    o.active_constraints = 16;
    o.max_iterations = 60;
    FitSummary summary;
    Fit(SurfaceSketch::Prepare(Ellipse(2.0, 1.0, 80)), o, &summary);
    ASSERT_TRUE(summary.IsSolutionUsable()) << ToString(solver) << summary.FullReport();
    const StageBackend backend = MakeStageBackend(
        solver == Solver::kSmoothIpopt || solver == Solver::kSmoothMma ? Solver::kLbfgsSmooth
                                                                       : solver);
    const int count = static_cast<int>(MakeSchedule(o, backend).size());
    // Each stage leaves at least its closing row, in order.
    int next = 1;
    for (const FitIteration& row : summary.log) {
      const std::string expected = "stage " + std::to_string(next) + "/" + std::to_string(count);
      if (row.stage.rfind(expected, 0) == 0 && row.stage.find(": done") != std::string::npos) {
        ++next;
      }
    }
    EXPECT_EQ(next, count + 1) << ToString(solver) << ": stages seen in the log " << next - 1;
    EXPECT_NE(summary.log.front().stage.find("correspondence blur 8%"), std::string::npos)
        << ToString(solver) << ": " << summary.log.front().stage;
    if (solver == Solver::kSmoothIpopt || solver == Solver::kSmoothMma) {
      EXPECT_EQ(summary.log.back().stage.rfind("finish: ", 0), 0u) << summary.log.back().stage;
    }
  }
}

// Blurring cos(2 pi u) along the arc length by a Gaussian of standard deviation sigma (a
// fraction of the period) scales it by exp(-2 pi^2 sigma^2): a circle shrinks by that factor,
// at every sample count, and the samples keep their arc-length positions.
TEST(StagedDriver, BlurredSketchOfACircleIsTheKnownSmallerCircle) {
  const Eigen::Matrix2Xd circle = sddt::testing::Circle(2.0, 500);
  for (const double sigma : {0.002, 0.02, 0.08}) {
    for (const int n : {64, 100000}) {
      Eigen::Matrix2Xd samples, dense;
      BlurredSketch(circle, n, sigma, &samples, &dense);
      ASSERT_EQ(samples.cols(), n);
      const double expected = 2.0 * std::exp(-2.0 * kPi * kPi * sigma * sigma);
      // The kernel is cut at 3 sigma: a few percent of the shrinkage.
      const double tolerance = 0.03 * (2.0 - expected) + 1e-4;
      const Eigen::VectorXd radii = samples.colwise().norm().transpose();
      EXPECT_NEAR(radii.mean(), expected, tolerance) << sigma << " " << n;
      EXPECT_LT(radii.maxCoeff() - radii.minCoeff(), 2e-5) << sigma << " " << n;
      EXPECT_NEAR(std::atan2(samples(1, n / 4), samples(0, n / 4)), kPi / 2, 1e-3);
      EXPECT_NEAR(dense.colwise().norm().mean(), expected, tolerance);
    }
  }
}

// With the blurred curve's own spacing the samples are equally spaced along it (a comb's teeth
// blur into short stubs that keep all their samples at the sketch's spacing) and start at the
// same point; the blurred polyline is the same either way.
TEST(StagedDriver, BlurredSketchOwnSpacingIsEqualAlongTheBlurredCurve) {
  const Eigen::Matrix2Xd comb = Comb(4, 0.08, 0.6);
  const int n = 256;
  Eigen::Matrix2Xd own, own_dense, sketch, sketch_dense;
  BlurredSketch(comb, n, 0.04, &own, &own_dense, BlurSpacing::kOwnArcLength);
  BlurredSketch(comb, n, 0.04, &sketch, &sketch_dense, BlurSpacing::kSketchArcLength);
  ASSERT_EQ(own.cols(), n);
  EXPECT_EQ(own_dense, sketch_dense);
  EXPECT_LT((own.col(0) - sketch.col(0)).norm(), 1e-12);
  auto steps = [](const Eigen::Matrix2Xd& p) {
    Eigen::VectorXd d(p.cols());
    for (Eigen::Index k = 0; k < p.cols(); ++k) d[k] = (p.col((k + 1) % p.cols()) - p.col(k)).norm();
    return d;
  };
  const Eigen::VectorXd d_own = steps(own), d_sketch = steps(sketch);
  EXPECT_LT(d_own.maxCoeff(), 1.02 * d_own.mean());
  EXPECT_GT(d_own.minCoeff(), 0.9 * d_own.mean());
  // At the sketch's spacing the teeth's stubs crowd their samples: steps differ several fold.
  EXPECT_GT(d_sketch.maxCoeff(), 4.0 * d_sketch.minCoeff());
  // Every sample lies on the blurred polyline.
  const PolylineDistance on_dense(own_dense);
  for (Eigen::Index k = 0; k < n; k += 7) EXPECT_LT(on_dense.Distance(own.col(k)), 1e-9) << k;
}

// A stage that leaves F non-invertible in double precision on the cycle (what a degenerate,
// folded map does; no model file could hold it) is rejected: the driver keeps where it was.
// A 1.4 x 0.7 ellipse of 64 samples with uniform phases, 32 cycle samples.
ProblemSetup SmallEllipseSetup() {
  const Eigen::Matrix2Xd sketch = Ellipse(1.4, 0.7, 64);
  ProblemSetup setup;
  setup.sketch_samples = sketch;
  setup.initial_phases.resize(64);
  for (int k = 0; k < 64; ++k) setup.initial_phases[k] = kTwoPi * k / 64;
  setup.sketch_polyline = sketch;
  setup.cycle_samples = 32;
  return setup;
}

TEST(StagedDriver, AStageThatBreaksInvertibilityIsRejected) {
  const InnArchitecture architecture = FitOptions::DefaultArchitecture();
  HausdorffProblem problem(SmallEllipseSetup(), architecture);
  const Eigen::VectorXd x0 = problem.InitialVariables(CouplingInn(architecture, 0).parameters());
  std::string why;
  ASSERT_TRUE(problem.CycleIsInvertible(x0, 1024, &why)) << why;
  StageBackend wild;
  wild.name = "wild";
  wild.run = [&](BackendContext&, const FitStage&, const Eigen::VectorXd& x) {
    BackendResult r;
    r.x = x;
    r.x.head(problem.num_parameters()).setConstant(40.0);  // every scale saturated
    r.termination = FitTermination::kConvergence;
    return r;
  };
  FitOptions options;
  options.correspondence_blur.clear();
  std::vector<FitIteration> log;
  BackendContext context(options, problem, BackendContext::Clock::now(), 60.0, &log);
  ASSERT_FALSE(problem.CycleIsInvertible(wild.run(context, FitStage(), x0).x, 1024, &why));
  const BackendResult result = RunStaged(context, x0, wild);
  EXPECT_EQ(result.x, x0);
  EXPECT_EQ(result.termination, FitTermination::kFailure);
  EXPECT_NE(result.message.find("rejected"), std::string::npos) << result.message;
}

// The guard keeps a margin inside the model file's round-trip bound: between a fresh network and
// a saturated one, scaled weights give one that CheckImages accepts at the checked phases and the
// guard still refuses.
TEST(StagedDriver, TheInvertibilityGuardKeepsAMarginInsideTheModelsBound) {
  const InnArchitecture architecture = FitOptions::DefaultArchitecture();
  HausdorffProblem problem(SmallEllipseSetup(), architecture);
  CouplingInn inn(architecture, 0);
  inn.Initialise(0, 0.05);
  const Eigen::VectorXd base = inn.parameters();
  Eigen::Matrix2Xd y(2, 1024);
  for (int j = 0; j < 1024; ++j) y.col(j) << std::cos(kTwoPi * j / 1024), std::sin(kTwoPi * j / 1024);
  bool found = false;
  for (double factor = 1.0; factor < 1e4 && !found; factor *= 1.05) {
    const Eigen::VectorXd theta = factor * base;
    inn.set_parameters(theta);
    const Eigen::Matrix2Xd images = inn.Forward(y);
    if (!CheckImages(inn, y, images).ok()) {
      ADD_FAILURE() << "past the model's bound at factor " << factor << " before the margin";
      break;
    }
    const Eigen::Matrix2Xd back = inn.Inverse(images);
    double worst = 0.0;
    for (int j = 0; j < 1024; ++j)
      worst = std::max(worst, (back.col(j) - y.col(j)).norm() /
                                  std::max({1.0, images.col(j).norm(), y.col(j).norm()}));
    std::string why;
    const bool accepted = problem.CycleIsInvertible(problem.InitialVariables(theta), 1024, &why);
    if (worst <= HausdorffProblem::kRoundTripMargin) {
      EXPECT_TRUE(accepted) << why;
      continue;
    }
    EXPECT_FALSE(accepted) << "round trip " << worst;
    EXPECT_NE(why.find("round trip"), std::string::npos) << why;
    found = true;
  }
  EXPECT_TRUE(found) << "no scaled network between the margin and the model's bound";
}

// Respaced cycle samples sit at equal arc length along the learned cycle, where equal phases do
// not: F stretches some arcs of the base cycle. On the identity they are the equal phases.
TEST(StagedDriver, RespacedCycleSamplesAreEquallySpacedAlongTheLearnedCycle) {
  // A smooth map (few blocks, one frequency) that still stretches parts of the circle.
  InnArchitecture architecture = FitOptions::DefaultArchitecture();
  architecture.blocks = 2;
  architecture.fourier_frequencies = 1;
  ProblemSetup setup = SmallEllipseSetup();
  setup.cycle_samples = 256;
  HausdorffProblem problem(setup, architecture);
  const int m = problem.setup().cycle_samples;
  CouplingInn inn(architecture, 3);
  inn.Initialise(3, 0.5);
  const Eigen::VectorXd x = problem.InitialVariables(inn.parameters());
  // Arc lengths of the learned cycle between consecutive cycle samples (64 chords each), relative
  // to their mean.
  auto arcs_between_samples = [&](const Eigen::VectorXd& at) {
    inn.set_parameters(problem.Theta(at));
    const Eigen::Matrix2Xd& c = problem.cycle_points();
    Eigen::VectorXd arcs(m);
    for (int j = 0; j < m; ++j) {
      const double from = std::atan2(c(1, j), c(0, j));
      double to = std::atan2(c(1, (j + 1) % m), c(0, (j + 1) % m));
      while (to <= from) to += kTwoPi;
      Eigen::Matrix2Xd y(2, 65);
      for (int k = 0; k <= 64; ++k) {
        const double phi = from + (to - from) * k / 64;
        y.col(k) << std::cos(phi), std::sin(phi);
      }
      const Eigen::Matrix2Xd images = inn.Forward(y);
      arcs[j] = 0.0;
      for (int k = 0; k < 64; ++k) arcs[j] += (images.col(k + 1) - images.col(k)).norm();
    }
    return Eigen::VectorXd(arcs / arcs.mean());
  };
  const Eigen::VectorXd before = arcs_between_samples(x);
  ASSERT_GT(before.maxCoeff() / before.minCoeff(), 1.5) << "the test network barely stretches";
  ASSERT_GT(problem.AddWorstCyclePoints(x, 8), 0);  // extras are dropped by the respacing
  ASSERT_TRUE(problem.RespaceCycleSamples(x));
  EXPECT_EQ(problem.num_cycle_terms(), m);
  const Eigen::VectorXd after = arcs_between_samples(x);
  EXPECT_LT(after.maxCoeff(), 1.02);  // 16 m dense phases, linear between them
  EXPECT_GT(after.minCoeff(), 0.98);
  for (int j = 0; j < m; ++j) EXPECT_NEAR(problem.cycle_points().col(j).norm(), 1.0, 1e-12);

  // The driver respaces before each Hausdorff stage when asked, and only then.
  for (bool respace : {false, true}) {
    HausdorffProblem staged(setup, architecture);
    FitOptions options;
    options.correspondence_blur.clear();
    options.coarse_to_fine.clear();
    options.exchange_cycle_samples = false;
    options.respace_cycle_samples = respace;
    StageBackend probe;
    probe.name = "probe";
    Eigen::Matrix2Xd seen;
    probe.run = [&](BackendContext&, const FitStage&, const Eigen::VectorXd& at) {
      seen = staged.cycle_points();
      BackendResult r;
      r.x = at;
      r.termination = FitTermination::kConvergence;
      return r;
    };
    std::vector<FitIteration> log;
    BackendContext context(options, staged, BackendContext::Clock::now(), 60.0, &log);
    RunStaged(context, x, probe);
    ASSERT_EQ(seen.cols(), m);
    double worst = 0.0;  // distance from the equal phases
    for (int j = 0; j < m; ++j) {
      const Eigen::Vector2d equal(std::cos(kTwoPi * j / m), std::sin(kTwoPi * j / m));
      worst = std::max(worst, (seen.col(j) - equal).norm());
    }
    if (respace) {
      EXPECT_GT(worst, 0.01);
      EXPECT_LT((seen - problem.cycle_points()).cwiseAbs().maxCoeff(), 1e-12);
    } else {
      EXPECT_LT(worst, 1e-12);
    }
  }

  const Eigen::VectorXd identity =
      problem.InitialVariables(Eigen::VectorXd::Zero(problem.num_parameters()));
  ASSERT_TRUE(problem.RespaceCycleSamples(identity));
  for (int j = 0; j < m; ++j) {
    const Eigen::Vector2d equal(std::cos(kTwoPi * j / m), std::sin(kTwoPi * j / m));
    EXPECT_LT((problem.cycle_points().col(j) - equal).norm(), 1e-9) << j;
  }
}

// A budget spent before the first stage leaves the start (the identity's circle): usable, not
// converged, poor.
TEST(StagedDriver, ABudgetSpentBeforeTheFirstStageReturnsTheStart) {
  FitOptions o;
  o.max_time_in_seconds = 1e-9;
  FitSummary summary;
  const Model model = Fit(SurfaceSketch::Prepare(Ellipse(2.0, 1.0, 80)), o, &summary);
  EXPECT_EQ(summary.termination, FitTermination::kNoConvergence) << summary.FullReport();
  EXPECT_TRUE(summary.IsSolutionUsable());
  EXPECT_EQ(summary.verdict, FitVerdict::kPoor);
  EXPECT_TRUE(model.parameters.allFinite());
  EXPECT_NE(summary.message.find("before the first stage"), std::string::npos) << summary.message;
}

// --max-time is kept by not starting an evaluation the remaining budget cannot hold: with the
// last evaluation noted as longer than the whole budget, no stage starts.
TEST(StagedDriver, NoStageStartsAnEvaluationTheBudgetCannotHold) {
  const InnArchitecture architecture = FitOptions::DefaultArchitecture();
  HausdorffProblem problem(SmallEllipseSetup(), architecture);
  const Eigen::VectorXd x0 = problem.InitialVariables(CouplingInn(architecture, 0).parameters());
  FitOptions options;
  std::vector<FitIteration> log;
  BackendContext context(options, problem, BackendContext::Clock::now(), 3600.0, &log);
  EXPECT_FALSE(context.TimeUp());
  BackendContext stage(context, options);
  stage.NoteEvaluationSeconds(3601.0);  // shared with the parent, like the stop flag
  EXPECT_TRUE(context.TimeUp());
  const BackendResult result = RunStaged(context, x0, MakeStageBackend(Solver::kDefault));
  EXPECT_EQ(result.x, x0);
  EXPECT_EQ(result.termination, FitTermination::kNoConvergence);
  EXPECT_TRUE(log.empty());
  stage.NoteEvaluationSeconds(0.0);
  EXPECT_FALSE(context.TimeUp());
  // Each evaluation notes its own time: a short stage leaves a reserve far below the budget.
  options.correspondence_blur.clear();
  options.coarse_to_fine.clear();
  options.max_iterations = 8;
  BackendContext fresh(options, problem, BackendContext::Clock::now(), 3600.0, &log);
  const BackendResult ran = RunStaged(fresh, x0, MakeStageBackend(Solver::kDefault));
  EXPECT_NE(ran.termination, FitTermination::kFailure) << ran.message;
  EXPECT_GT(ran.function_evaluations, 0);
  EXPECT_FALSE(fresh.TimeUp());
}

// A normalised 1.6 x 0.6 ellipse resampled to 128 points, each with the phase of its own arc-length
// position (the correspondence stages' targets on the sketch itself).
ProblemSetup OrderedEllipseSetup() {
  const Eigen::Matrix2Xd ellipse = Ellipse(1.6, 0.6, 400);
  const Eigen::Matrix2Xd sketch = ToNormalised(NormaliseSketch(ellipse), ellipse);
  ProblemSetup setup;
  setup.sketch_samples = ResampleByArcLength(sketch, 128);
  setup.initial_phases.resize(128);
  for (int k = 0; k < 128; ++k) setup.initial_phases[k] = kTwoPi * k / 128;
  setup.sketch_polyline = sketch;
  setup.cycle_samples = 128;
  return setup;
}

// The correspondence least squares moves only theta, and carries each base-cycle phase onto its
// own sketch sample: on an ellipse drawn from the phases' start, close to exactly.
TEST(StagedDriver, CorrespondenceStageHoldsThePhasesAndFitsInOrder) {
  InnArchitecture architecture = FitOptions::DefaultArchitecture();
  architecture.blocks = 4;
  HausdorffProblem problem(OrderedEllipseSetup(), architecture);
  const Eigen::VectorXd x0 =
      problem.InitialVariables(CouplingInn(architecture, 0).parameters());
  FitOptions options;
  std::vector<FitIteration> log;
  BackendContext context(options, problem, BackendContext::Clock::now(), 60.0, &log);
  const BackendResult result = RunCorrespondenceLbfgs(context, x0, 300);
  ASSERT_NE(result.termination, FitTermination::kFailure) << result.message;
  const int p = problem.num_parameters();
  EXPECT_EQ(result.x.tail(result.x.size() - p), x0.tail(x0.size() - p));
  EXPECT_NE(result.x.head(p), x0.head(p));
  Eigen::VectorXd before, after;
  problem.Terms(x0, &before);
  problem.Terms(result.x, &after);
  EXPECT_LT(after.head(128).mean(), 1e-2 * before.head(128).mean()) << result.backend_status;
  // Each sample is matched by its own phase, not merely near the curve.
  EXPECT_LT(after.head(128).maxCoeff(), 1e-3);
}

// FitOptions::correspondence_first_step: LBFGS's first trial point is a unit step along minus the
// gradient, here 1.19 long, which overshoots; bounded to 0.02, the stage's first line search (a
// budget of two evaluations: the start, that trial and one more here, measured) ends within 10
// times the bound, where the unbounded one ends 0.46 away. A bound above the gradient's length
// changes nothing, and a bounded stage still converges.
TEST(StagedDriver, CorrespondenceFirstStepIsBounded) {
  InnArchitecture architecture = FitOptions::DefaultArchitecture();
  architecture.blocks = 4;
  HausdorffProblem problem(OrderedEllipseSetup(), architecture);
  const Eigen::VectorXd x0 = problem.InitialVariables(CouplingInn(architecture, 0).parameters());
  const int p = problem.num_parameters();
  Eigen::VectorXd sq, gradient;
  problem.CorrespondenceGradient(x0, &sq, &gradient);
  const double length = gradient.norm();
  ASSERT_GT(length, 0.05);
  auto run = [&](double bound, int evaluations) {
    FitOptions options;
    options.correspondence_first_step = bound;
    std::vector<FitIteration> log;
    BackendContext context(options, problem, BackendContext::Clock::now(), 600.0, &log);
    const BackendResult result = RunCorrespondenceLbfgs(context, x0, evaluations);
    EXPECT_NE(result.termination, FitTermination::kFailure) << result.message;
    return result.x;
  };
  // Two evaluations' budget: LBFGS evaluates the start, its first trial and one line-search point.
  const Eigen::VectorXd unbounded = run(0.0, 2), bounded = run(0.02, 2);
  const double unbounded_move = (unbounded.head(p) - x0.head(p)).norm();
  const double bounded_move = (bounded.head(p) - x0.head(p)).norm();
  EXPECT_GT(unbounded_move, 0.2) << "the unbounded first line search is not long here";
  EXPECT_GT(bounded_move, 0.0);
  EXPECT_LE(bounded_move, 0.2);
  Eigen::VectorXd start_terms, bounded_terms;
  problem.Terms(x0, &start_terms);
  problem.Terms(bounded, &bounded_terms);
  EXPECT_LT(bounded_terms.head(128).mean(), start_terms.head(128).mean());
  EXPECT_EQ(run(2.0 * length, 40), run(0.0, 40));
  // Bounded, the stage converges as the unbounded one does (CorrespondenceStageHoldsThePhases...).
  const Eigen::VectorXd converged = run(0.02, 300);
  Eigen::VectorXd before, after;
  problem.Terms(x0, &before);
  problem.Terms(converged, &after);
  EXPECT_LT(after.head(128).mean(), 1e-2 * before.head(128).mean());
}

// The correspondence objective is the weighted objective with weights 1/n on the sketch terms,
// and its theta gradient matches central differences.
TEST(StagedDriver, CorrespondenceGradientMatchesFiniteDifferences) {
  const Eigen::Matrix2Xd sketch = Ellipse(1.4, 0.7, 64);
  ProblemSetup setup;
  setup.sketch_samples = sketch;
  setup.initial_phases.resize(64);
  for (int k = 0; k < 64; ++k) setup.initial_phases[k] = kTwoPi * k / 64 + 0.1;
  setup.sketch_polyline = sketch;
  setup.cycle_samples = 32;
  setup.regularization_samples = Ellipse(0.5, 0.5, 9);
  setup.regularization = 0.3;
  InnArchitecture architecture = FitOptions::DefaultArchitecture();
  architecture.blocks = 2;
  architecture.width = 5;
  architecture.fourier_frequencies = 2;
  HausdorffProblem problem(setup, architecture);
  Eigen::VectorXd x = problem.InitialVariables(CouplingInn(architecture, 3).parameters());
  const int p = problem.num_parameters();
  for (int j = 0; j < p; ++j) x[j] += 0.05 * std::sin(1.7 * j + 0.3);  // away from the identity
  Eigen::VectorXd sq, grad;
  const double value = problem.CorrespondenceGradient(x, &sq, &grad);
  ASSERT_EQ(grad.size(), p);
  Eigen::VectorXd w = Eigen::VectorXd::Zero(problem.num_terms()), all_sq, all_grad;
  w.head(64).setConstant(1.0 / 64);
  EXPECT_NEAR(value, problem.WeightedGradient(x, w, &all_sq, &all_grad), 1e-12);
  EXPECT_LT((grad - all_grad.head(p)).norm(), 1e-10 * (1.0 + grad.norm()));
  const double h = 1e-6;
  for (int j = 0; j < p; j += std::max(1, p / 40)) {
    Eigen::VectorXd up = x, down = x, unused_sq, unused_grad;
    up[j] += h;
    down[j] -= h;
    const double fd = (problem.CorrespondenceGradient(up, &unused_sq, &unused_grad) -
                       problem.CorrespondenceGradient(down, &unused_sq, &unused_grad)) /
                      (2 * h);
    EXPECT_NEAR(grad[j], fd, 1e-6 * (1.0 + std::abs(fd))) << "parameter " << j;
  }
}

// The class of tangled fits: a channel 3 % of the diagonal wide into a C's hole, and a
// comb of thin teeth. The default pipeline fits both with H <= 0.01 of the diagonal, a cycle as
// long as the sketch (within 10 %) and a well-conditioned F: verdict good.
TEST(StagedDriver, NarrowChannelAndThinLobesFitWithoutFolding) {
  for (const auto& [name, sketch] : {std::pair{"narrow channel", NarrowChannelC(0.03)},
                                     std::pair{"comb", Comb(4, 0.08, 0.6)}}) {
    FitOptions options;
    options.max_time_in_seconds = 3600.0;  // bounded by evaluations, not by this machine's speed
    FitSummary summary;
    Fit(SurfaceSketch::Prepare(sketch), options, &summary);
    EXPECT_EQ(summary.verdict, FitVerdict::kGood) << name << "\n" << summary.FullReport();
    EXPECT_LE(summary.hausdorff_normalised, 0.01) << name;
    EXPECT_NEAR(summary.length_ratio, 1.0, 0.1) << name;
  }
}

// The class the fallback is for (FitOptions::fallback): the dataset's fluffy-cloud, a double
// spiral of thin arms. The default schedule folds it (the cycle 2.3 times the sketch's length,
// H 0.09 of the diagonal at seed 0); after that poor verdict the fallbacks run, and the finer
// continuation on the larger network follows the arms: good, as long as the sketch within 10 %.
TEST(StagedDriver, AFoldedSpiralIsRescuedByTheFallback) {
  const Sketch sketch =
      ReadSketch(std::string(SDDT_SOURCE_DIR) + "/datasets/silhouettes/fluffy-cloud.csv");
  FitOptions options;
  options.max_time_in_seconds = 3600.0;  // bounded by evaluations, not by this machine's speed
  FitSummary summary;
  Fit(SurfaceSketch::Prepare(sketch.points), options, &summary);
  EXPECT_NE(summary.message.find("poor verdict, fallbacks: longer finish"), std::string::npos)
      << summary.message;
  EXPECT_NE(summary.message.find("fine continuation"), std::string::npos) << summary.message;
  EXPECT_EQ(summary.verdict, FitVerdict::kGood) << summary.FullReport();
  EXPECT_LE(summary.hausdorff_normalised, 0.01);
  EXPECT_NEAR(summary.length_ratio, 1.0, 0.1);
}

}  // namespace
}  // namespace sddt::solvers
