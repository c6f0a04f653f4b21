// Fit: every backend on simple shapes, scale/translation/mirror invariance, refusals and failures
// through the library and the CLI.
#include "sddt/evaluation.hpp"
#include "sddt/fit.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sddt/error.hpp"
#include "sddt/sketch.hpp"
#include "testing/cli.hpp"
#include "testing/shapes.hpp"

namespace sddt {
namespace {

using testing::Ellipse;
using testing::RoundedSquare;

// The fit of a sketch validated with the default admissibility options.
Model FitPoints(const Eigen::Matrix2Xd& points, const FitOptions& options, FitSummary* summary) {
  return Fit(SurfaceSketch::Prepare(points), options, summary);
}

Solver SolverNamed(const std::string& name) {
  Solver solver = Solver::kDefault;
  EXPECT_TRUE(StringToSolver(name, &solver)) << name;
  return solver;
}

// Small networks and budgets: the tests check that each backend works, the benchmarks how well.
FitOptions SmallOptions(const std::string& solver) {
  FitOptions o;
  o.solver = SolverNamed(solver);
  o.architecture.blocks = 3;
  o.architecture.width = 8;
  o.architecture.depth = 1;
  o.architecture.fourier_frequencies = 2;
  o.sketch_samples = 64;
  o.cycle_samples = 64;
  o.regularization_samples = 16;
  o.max_time_in_seconds = 600.0;  // bounded by iterations, not by this machine's speed
  o.grow_with_complexity = false;
  return o;
}

struct BackendCase {
  const char* solver;
  int max_iterations;
  double target;  // H / bbox diagonal to reach on the ellipse and the rounded square
};

class FitBackends : public ::testing::TestWithParam<BackendCase> {};

TEST_P(FitBackends, ReachSmallHausdorffDistances) {
  const BackendCase c = GetParam();
  for (const auto& [name, sketch] :
       {std::pair{"ellipse", Ellipse(2.0, 1.0, 200)},
        std::pair{"rounded square", RoundedSquare(1.0, 0.3, 200)}}) {
    FitOptions o = SmallOptions(c.solver);
    o.max_iterations = c.max_iterations;
    FitSummary summary;
    const Model model = FitPoints(sketch, o, &summary);
    ASSERT_TRUE(summary.IsSolutionUsable()) << name << ": " << summary.FullReport();
    EXPECT_LT(summary.hausdorff_normalised, c.target) << name << ": " << summary.FullReport();
    // The summary's value is the independent evaluation's.
    const CycleEvaluation e = EvaluateCycle(model, sketch);
    EXPECT_NEAR(e.hausdorff, summary.hausdorff, 2e-5 * e.bbox_diagonal) << name;
    EXPECT_GT(summary.iterations, 0);
    EXPECT_FALSE(summary.log.empty());
  }
}

// The base circle is at about 0.1 of the bbox diagonal from these shapes.
INSTANTIATE_TEST_SUITE_P(
    Solvers, FitBackends,
    ::testing::Values(BackendCase{"lbfgs-smooth", 300, 0.02}, BackendCase{"default", 300, 0.02},
                      BackendCase{"ipopt", 60, 0.03}, BackendCase{"nlopt-mma", 150, 0.03},
                      BackendCase{"nlopt-ccsaq", 150, 0.03}, BackendCase{"nlopt-slsqp", 60, 0.04},
                      BackendCase{"nlopt-auglag", 300, 0.04}, BackendCase{"adam", 1500, 0.06}),
    [](const ::testing::TestParamInfo<BackendCase>& param_info) {
      std::string name = param_info.param.solver;
      for (char& ch : name) ch = ch == '-' ? '_' : ch;
      return name;
    });

TEST(Fit, ScaleAndTranslationDoNotChangeTheResult) {
  const Eigen::Matrix2Xd unit = RoundedSquare(1.0, 0.3, 150);
  FitOptions o = SmallOptions("lbfgs-smooth");
  o.max_iterations = 150;
  FitSummary a, b;
  FitPoints(unit, o, &a);
  const Eigen::Matrix2Xd moved = (unit * 1e-3).colwise() + Eigen::Vector2d(10.0, -3.0);
  FitPoints(moved, o, &b);
  // Both runs solve the same normalised problem up to rounding of the input (1e-16 relative);
  // 150 LBFGS iterations on a non-convex problem amplify that, so equal to a few percent, not bits.
  EXPECT_NEAR(a.hausdorff_normalised, b.hausdorff_normalised, 0.05 * a.hausdorff_normalised);
  EXPECT_NEAR(b.hausdorff, a.hausdorff * 1e-3, 0.05 * a.hausdorff * 1e-3);
}

TEST(Fit, PixelsAndMetresReachTheSameNormalisedAccuracy) {
  // One drawing in pixels (y down, 500 px wide) and in metres (0.4 m wide, shifted by (10, -3)).
  const Eigen::Matrix2Xd shape = Ellipse(1.0, 0.6, 180);
  Eigen::Matrix2Xd pixels = shape * 250.0;
  pixels.row(1) = 400.0 - pixels.row(1).array();
  pixels.row(0) = pixels.row(0).array() + 250.0;
  const Eigen::Matrix2Xd metres = (shape * 0.2).colwise() + Eigen::Vector2d(10.0, -3.0);
  FitOptions o = SmallOptions("lbfgs-smooth");
  o.max_iterations = 300;
  FitSummary px, m;
  FitPoints(pixels, o, &px);
  FitPoints(metres, o, &m);
  EXPECT_LT(px.hausdorff_normalised, 0.01);
  EXPECT_LT(m.hausdorff_normalised, 0.01);
  // Mirrored input is a different (mirror-image) problem for the network: close, not identical.
  EXPECT_NEAR(px.hausdorff_normalised, m.hausdorff_normalised,
              0.5 * std::max(px.hausdorff_normalised, m.hausdorff_normalised));
}

TEST(Fit, DeterministicForASeed) {
  FitOptions o = SmallOptions("lbfgs-smooth");
  o.max_iterations = 60;
  const Eigen::Matrix2Xd sketch = Ellipse(2.0, 1.0, 100);
  FitSummary a, b;
  const Model ma = FitPoints(sketch, o, &a), mb = FitPoints(sketch, o, &b);
  EXPECT_EQ(ma.parameters, mb.parameters);
}

// The fallback after a poor verdict (FitOptions::fallback): a good fit runs no fallback (no log
// row, no note, the same fit as without it); a poor one (here: a tolerance no fit can meet) runs
// the fallback schedules, keeps a result no worse than the first attempt's and says so. Every
// budget is deterministic (work units and iterations; the time limit is far away), so equal
// runs are equal bit for bit on any machine and under any load.
TEST(Fit, TheFallbackRunsOnlyAfterAPoorVerdictAndNeverMakesTheFitWorse) {
  FitOptions o = SmallOptions("default");
  o.max_iterations = 0;  // an explicit budget covers one attempt: no fallback
  // Bounded by evaluations, not by this machine's speed: a fallback cut by the time limit would
  // end the others (and is not kept), in a sanitizer build too.
  o.max_time_in_seconds = 3600.0;
  const Eigen::Matrix2Xd sketch = Ellipse(2.0, 1.0, 100);
  auto fallback_rows = [](const FitSummary& s) {
    int rows = 0;
    for (const FitIteration& row : s.log) rows += row.stage.rfind("fallback ", 0) == 0 ? 1 : 0;
    return rows;
  };
  FitSummary good, good_without;
  const Model good_model = FitPoints(sketch, o, &good);
  ASSERT_EQ(good.verdict, FitVerdict::kGood) << good.FullReport();
  EXPECT_EQ(fallback_rows(good), 0);
  EXPECT_EQ(good.message.find("fallback"), std::string::npos) << good.message;
  FitOptions off = o;
  off.fallback = false;
  EXPECT_EQ(FitPoints(sketch, off, &good_without).parameters, good_model.parameters);
  EXPECT_EQ(good_without.hausdorff_normalised, good.hausdorff_normalised);
  EXPECT_EQ(fallback_rows(good_without), 0);

  o.verdict.max_hausdorff_normalised = 1e-9;  // poor whatever the fit
  off.verdict.max_hausdorff_normalised = 1e-9;
  FitSummary first, poor, again;
  FitPoints(sketch, off, &first);
  ASSERT_EQ(first.verdict, FitVerdict::kPoor);
  EXPECT_EQ(fallback_rows(first), 0);
  const Model poor_model = FitPoints(sketch, o, &poor);
  EXPECT_EQ(poor.verdict, FitVerdict::kPoor);
  EXPECT_GT(fallback_rows(poor), 0);
  EXPECT_NE(poor.message.find("poor verdict, fallbacks: longer finish"), std::string::npos)
      << poor.message;
  EXPECT_NE(poor.message.find("fine continuation"), std::string::npos) << poor.message;
  EXPECT_NE(poor.message.find("thorough continuation"), std::string::npos) << poor.message;
  EXPECT_NE(poor.message.find("wide continuation"), std::string::npos) << poor.message;
  EXPECT_NE(poor.message.find("wider continuation"), std::string::npos) << poor.message;
  EXPECT_LE(poor.hausdorff_normalised, first.hausdorff_normalised);
  EXPECT_EQ(FitPoints(sketch, o, &again).parameters, poor_model.parameters);
  EXPECT_EQ(again.hausdorff_normalised, poor.hausdorff_normalised);
}

TEST(Fit, RefusesInadmissibleSketchesAndBadOptions) {
  FitOptions o = SmallOptions("lbfgs-smooth");
  FitSummary summary;
  EXPECT_THROW(FitPoints(testing::FigureEight(100), o, &summary), InadmissibleSketch);
  EXPECT_EQ(summary.iterations, -1);  // no solver ran
  Solver solver = Solver::kAdam;
  EXPECT_FALSE(StringToSolver("gradient-descent", &solver));
  EXPECT_EQ(solver, Solver::kAdam);  // untouched
  o.architecture.blocks = 0;
  EXPECT_THROW(FitPoints(Ellipse(2.0, 1.0, 50), o, &summary), InputError);
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("architecture"), std::string::npos);
  for (double bound : {-0.1, std::nan(""), HUGE_VAL}) {
    FitOptions first_step;
    first_step.correspondence_first_step = bound;
    EXPECT_FALSE(first_step.IsValid(&why)) << bound;
    EXPECT_NE(why.find("correspondence_first_step"), std::string::npos) << why;
  }
}

// rho = perimeter / bbox diagonal: pi / sqrt(2) for a circle, so the least samples and the default
// blocks; a star with deep, narrow spikes has a long perimeter for its box and gets more of both.
TEST(Fit, SizeGrowsWithTheSketchsComplexityAndNotWithItsScale) {
  FitOptions o;
  const FitSize circle = ChooseFitSize(Ellipse(1.0, 1.0, 400), o);
  EXPECT_NEAR(circle.complexity, 3.14159265358979 / std::sqrt(2.0), 1e-3);
  EXPECT_EQ(circle.sketch_samples, 256);
  EXPECT_EQ(circle.cycle_samples, 256);
  EXPECT_EQ(circle.architecture.blocks, FitOptions::DefaultArchitecture().blocks);

  // 12 spikes from radius 0.15 to 1: each edge about 0.86 long, 24 of them, diagonal about 2.8.
  const Eigen::Matrix2Xd star = testing::Star(12, 1.0, 0.15);
  const FitSize spiky = ChooseFitSize(star, o);
  EXPECT_GT(spiky.complexity, 6.0);
  EXPECT_GE(spiky.sketch_samples, 640);
  EXPECT_EQ(spiky.sketch_samples % 64, 0);
  EXPECT_EQ(spiky.architecture.blocks, static_cast<int>(std::lround(1.6 * spiky.complexity)));
  const FitSize scaled = ChooseFitSize(1e4 * star, o);
  EXPECT_NEAR(scaled.complexity, spiky.complexity, 1e-9 * spiky.complexity);
  EXPECT_EQ(scaled.sketch_samples, spiky.sketch_samples);

  // Explicit counts and a fixed architecture are used as given.
  o.sketch_samples = 100;
  o.cycle_samples = 50;
  o.grow_with_complexity = false;
  const FitSize fixed = ChooseFitSize(star, o);
  EXPECT_EQ(fixed.sketch_samples, 100);
  EXPECT_EQ(fixed.cycle_samples, 50);
  EXPECT_EQ(fixed.architecture.blocks, o.architecture.blocks);

  FitSummary summary;
  FitOptions small = SmallOptions("lbfgs-smooth");
  small.sketch_samples = 0;
  small.cycle_samples = 0;
  small.max_iterations = 20;
  FitPoints(Ellipse(2.0, 1.0, 200), small, &summary);
  EXPECT_EQ(summary.sketch_samples, 256);
  EXPECT_EQ(summary.cycle_samples, 256);
  EXPECT_GT(summary.complexity, 2.0);
}

TEST(Fit, RejectsCoarseToFineBlursOutsideTheirRange) {
  FitOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.coarse_to_fine = {0.02, -0.01};
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("coarse_to_fine"), std::string::npos);
  o.coarse_to_fine = {0.5};
  EXPECT_FALSE(o.IsValid(&why));
}

// The base system's rates are checked against what a model file holds before any fit runs.
TEST(Fit, RejectsBaseRatesAModelCannotHold) {
  FitOptions o;
  std::string why;
  o.mu = 1e4;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("mu and alpha must be in [0.001, 1000]"), std::string::npos) << why;
  o.mu = 1.0;
  o.alpha = 1e-4;
  EXPECT_FALSE(o.IsValid(&why));
  o.alpha = 1e3;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  FitSummary summary;
  o.alpha = std::nan("");
  EXPECT_THROW(FitPoints(Ellipse(2.0, 1.0, 50), o, &summary), InputError);
}

// The coarse-to-fine start and the plain one both fit a smooth shape; the blurred targets are
// gone at the end (the reported H is against the sketch itself, as an independent evaluation
// confirms in ReachSmallHausdorffDistances).
TEST(Fit, CoarseToFineStartFitsAsWellAsThePlainOne) {
  const Eigen::Matrix2Xd sketch = RoundedSquare(1.0, 0.3, 200);
  for (const bool coarse : {true, false}) {
    FitOptions o = SmallOptions("lbfgs-smooth");
    if (!coarse) o.coarse_to_fine.clear();
    FitSummary summary;
    const Model model = FitPoints(sketch, o, &summary);
    ASSERT_TRUE(summary.IsSolutionUsable()) << summary.FullReport();
    EXPECT_LT(summary.hausdorff_normalised, 0.02) << (coarse ? "coarse" : "plain");
    // The summary's value is exact to about 1e-5 of the sketch's mean radius, the evaluation's to
    // 1e-6 of the diagonal.
    EXPECT_NEAR(EvaluateCycle(model, sketch).hausdorff, summary.hausdorff,
                2e-5 * BoundingBoxDiagonal(sketch));
  }
}

TEST(Fit, SummaryStartsOutAsNotSolved) {
  const FitSummary s;
  EXPECT_FALSE(s.IsSolutionUsable());
  EXPECT_EQ(s.message, "Fit was not called");
}

// The CLI: exit codes and files.
class FitCli : public testing::CliTest {
 protected:
  // The exit status; Read("stdout") / Read("stderr") give the last run's streams, Read(name) a
  // file of the scratch directory.
  int Run(const std::string& args) {
    last_ = CliTest::Run(args);
    return last_.code;
  }
  std::string Read(const std::string& name) const {
    if (name == "stdout") return last_.out;
    if (name == "stderr") return last_.err;
    return testing::ReadFile(Path(name));
  }
  testing::CliResult last_;
};

TEST_F(FitCli, FitsWritesAModelAndEvaluatesIt) {
  WriteSketchCsv(Ellipse(3.0, 2.0, 120), Path("ellipse.csv"));
  ASSERT_EQ(Run("fit " + Path("ellipse.csv") +
                " --solver lbfgs-smooth --blocks 3 --width 8 --depth 1 --fourier 2 --samples 64 "
                "--cycle-samples 64 --max-iterations 150 -o " + Path("model.json") +
                " --summary " + Path("summary.json")),
            0)
      << Read("stderr");
  EXPECT_TRUE(std::filesystem::exists(Path("model.json")));
  EXPECT_NE(Read("stdout").find("sddt fit: lbfgs-smooth"), std::string::npos);
  EXPECT_NE(Read("summary.json").find("\"hausdorff_normalised\""), std::string::npos);
  ASSERT_EQ(Run("eval " + Path("model.json") + " " + Path("ellipse.csv") + " --json"), 0)
      << Read("stderr");
  EXPECT_NE(Read("stdout").find("\"witness_cycle\""), std::string::npos);
}

TEST_F(FitCli, RefusesAnInadmissibleSketchWithExitThree) {
  WriteSketchCsv(testing::FigureEight(100), Path("eight.csv"));
  EXPECT_EQ(Run("fit " + Path("eight.csv") + " -o " + Path("model.json")), 3);
  EXPECT_FALSE(std::filesystem::exists(Path("model.json")));
  EXPECT_NE(Read("stderr").find("not simple"), std::string::npos) << Read("stderr");
}

TEST_F(FitCli, AFailedSolverLeavesNoModel) {
  WriteSketchCsv(Ellipse(3.0, 2.0, 120), Path("ellipse.csv"));
  // SLSQP's dense quasi-Newton matrix is refused for a network this size.
  EXPECT_EQ(Run("fit " + Path("ellipse.csv") +
                " --solver nlopt-slsqp --blocks 16 --width 64 --depth 2 -o " + Path("model.json")),
            1)
      << Read("stderr");
  EXPECT_FALSE(std::filesystem::exists(Path("model.json")));
  EXPECT_NE(Read("stderr").find("limited to 800 variables"), std::string::npos) << Read("stderr");
}

TEST_F(FitCli, UsageErrorsExitTwo) {
  EXPECT_EQ(Run("fit"), 2);
  EXPECT_EQ(Run("fit x.csv -o m.json --blocks 0"), 2);
}

// One validation: `sddt fit` refuses exactly what `sddt validate` refuses, for every --max-gap,
// on an open stroke (a 15 % gap) and on a polygon closed explicitly (its first point repeated).
TEST_F(FitCli, FitAndValidateAgreeForEveryMaxGap) {
  const Eigen::Matrix2Xd ellipse = Ellipse(3.0, 2.0, 200);
  const Eigen::Matrix2Xd open = ellipse.leftCols(170);  // 30 of 200 sides missing: a 15 % gap
  Eigen::Matrix2Xd closed(2, 41);
  closed.leftCols(40) = Ellipse(3.0, 2.0, 40);
  closed.col(40) = closed.col(0);
  WriteSketchCsv(open, Path("open.csv"));
  WriteSketchCsv(closed, Path("closed.csv"));
  const std::string small_fit =
      " --solver lbfgs-smooth --blocks 2 --width 4 --depth 1 --fourier 1 --samples 32 "
      "--cycle-samples 32 --max-iterations 3 -q -o " + Path("model.json");
  int accepted = 0, refused = 0;
  for (const char* sketch : {"open.csv", "closed.csv"}) {
    for (const char* gap : {"0.01", "0.05", "0.1", "0.2", "0.3", "0.5"}) {
      const std::string args = Path(sketch) + " --max-gap " + gap;
      const int validate = Run("validate " + args);
      ASSERT_TRUE(validate == 0 || validate == 3) << Read("stderr");
      std::filesystem::remove(Path("model.json"));
      const int fit = Run("fit " + args + small_fit);
      EXPECT_EQ(fit, validate) << sketch << " --max-gap " << gap << ": " << Read("stderr");
      EXPECT_EQ(std::filesystem::exists(Path("model.json")), validate == 0) << sketch << " " << gap;
      (validate == 0 ? accepted : refused) += 1;
    }
  }
  // The cases cover both verdicts (the open stroke is refused below a 15 % gap).
  EXPECT_GT(accepted, 0);
  EXPECT_GT(refused, 0);
}

TEST(Fit, TheModelCarriesTheSketchsSurfaceFrame) {
  Eigen::Isometry3d X_WS = Eigen::Isometry3d::Identity();
  X_WS.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  X_WS.translation() << 0.5, -1.0, 2.0;
  FitOptions o = SmallOptions("lbfgs-smooth");
  o.max_iterations = 5;
  FitSummary summary;
  const Model model = Fit(SurfaceSketch::Prepare(Ellipse(2.0, 1.0, 80), X_WS), o, &summary);
  EXPECT_TRUE(model.X_WS.isApprox(X_WS, 1e-15));
}

TEST(Fit, TheProgressCallbackStopsTheFit) {
  FitOptions o = SmallOptions("lbfgs-smooth");
  o.max_iterations = 1000;
  int calls = 0;
  o.progress = [&calls](const FitIteration&) {
    return ++calls >= 3 ? CallbackReturn::kStop : CallbackReturn::kContinue;
  };
  FitSummary summary;
  const Model model = FitPoints(Ellipse(2.0, 1.0, 80), o, &summary);
  EXPECT_EQ(summary.termination, FitTermination::kUserStopped) << summary.FullReport();
  EXPECT_TRUE(summary.IsSolutionUsable());
  EXPECT_TRUE(model.parameters.allFinite());
  // Stopped at the next check: a few more rows at most, far from the 1000 allowed.
  EXPECT_LT(summary.log.size(), 20u);
  EXPECT_GT(summary.hausdorff, 0.0);
}

TEST(Fit, EverySolverNameRoundTripsAndEveryAvailableSolverRuns) {
  for (Solver solver : AllSolvers()) {
    Solver parsed = Solver::kDefault;
    ASSERT_TRUE(StringToSolver(ToString(solver), &parsed)) << ToString(solver);
    EXPECT_EQ(parsed, solver);
    if (!IsAvailable(solver)) continue;
    FitOptions o = SmallOptions(ToString(solver));
    o.max_iterations = 4;
    o.active_constraints = 16;
    FitSummary summary;
    FitPoints(Ellipse(2.0, 1.0, 60), o, &summary);
    EXPECT_TRUE(summary.IsSolutionUsable()) << ToString(solver) << ": " << summary.FullReport();
    EXPECT_EQ(summary.solver, ToString(solver));
  }
  EXPECT_NE(AvailableSolverNames().find("smooth+mma"), std::string::npos);
}

// A fit stopped after 5 evaluations of the smooth stages, without the minimax finish (which
// makes even this start good), is still near the base circle: poor, with its reasons; a
// warning without --strict (the model is written), exit 4 and no model with it.
TEST_F(FitCli, ATruncatedFitIsPoorAndStrictRefusesIt) {
  WriteSketchCsv(RoundedSquare(1.0, 0.1, 200), Path("square.csv"));
  const std::string args = "fit " + Path("square.csv") +
                           " --solver lbfgs-smooth --blocks 2 --width 4 --depth 1 --fourier 1"
                           " --max-iterations 5 -q"
                           " --summary " + Path("summary.json") + " -o " + Path("model.json");
  ASSERT_EQ(Run(args), 0) << Read("stderr");
  EXPECT_TRUE(std::filesystem::exists(Path("model.json")));
  EXPECT_NE(Read("stderr").find("warning: poor fit"), std::string::npos) << Read("stderr");
  const nlohmann::json summary = nlohmann::json::parse(Read("summary.json"));
  EXPECT_EQ(summary["verdict"], "poor");
  EXPECT_FALSE(summary["verdict_reasons"].empty());
  EXPECT_GT(summary["hausdorff_normalised"].get<double>(), 0.01);
  // eval agrees with the summary.
  ASSERT_EQ(Run("eval " + Path("model.json") + " " + Path("square.csv") + " --json"), 0);
  EXPECT_EQ(nlohmann::json::parse(Read("stdout"))["verdict"], "poor");
  std::filesystem::remove(Path("model.json"));
  EXPECT_EQ(Run(args + " --strict"), 4) << Read("stderr");
  EXPECT_FALSE(std::filesystem::exists(Path("model.json")));
  // A loose enough tolerance is met by the same fit's H, but not its other criteria necessarily:
  // the verdict follows --tolerance for H.
  ASSERT_EQ(Run(args + " --tolerance 0.9"), 0);
  const nlohmann::json loose = nlohmann::json::parse(Read("summary.json"));
  for (const auto& reason : loose["verdict_reasons"]) {
    EXPECT_EQ(reason.get<std::string>().find("above the tolerance"), std::string::npos) << reason;
  }
}

TEST(Verdict, EachCriterionFailsOnItsOwn) {
  CycleEvaluation e;
  e.hausdorff_normalised = 0.005;
  e.length_ratio = 1.02;
  e.max_condition = 10.0;
  EXPECT_EQ(JudgeCycle(e).verdict, FitVerdict::kGood);
  EXPECT_TRUE(JudgeCycle(e).reasons.empty());
  CycleEvaluation far = e, long_cycle = e, short_cycle = e, folded = e, nan = e;
  far.hausdorff_normalised = 0.02;
  long_cycle.length_ratio = 1.3;
  short_cycle.length_ratio = 0.85;
  folded.max_condition = 1e6;
  nan.hausdorff_normalised = std::nan("");
  for (const CycleEvaluation& bad : {far, long_cycle, short_cycle, folded, nan}) {
    const Verdict v = JudgeCycle(bad);
    EXPECT_EQ(v.verdict, FitVerdict::kPoor);
    EXPECT_EQ(v.reasons.size(), 1u);
  }
}

}  // namespace
}  // namespace sddt
