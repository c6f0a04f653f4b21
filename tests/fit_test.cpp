// Fit: every backend on simple shapes, scale/translation/mirror invariance, refusals and failures
// through the library and the CLI.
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

#include "sddt/error.hpp"
#include "sddt/sketch.hpp"
#include "testing/cli.hpp"
#include "testing/shapes.hpp"

namespace sddt {
namespace {

using testing::Ellipse;
using testing::RoundedSquare;

// Small networks and budgets: the tests check that each backend works, the benchmarks how well.
FitOptions SmallOptions(const std::string& solver) {
  FitOptions o;
  o.solver = solver;
  o.architecture.blocks = 3;
  o.architecture.width = 8;
  o.architecture.depth = 1;
  o.architecture.fourier_frequencies = 2;
  o.sketch_samples = 64;
  o.cycle_samples = 64;
  o.regularization_samples = 16;
  o.max_time_in_seconds = 60.0;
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
    const Model model = Fit(sketch, o, &summary);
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
  Fit(unit, o, &a);
  const Eigen::Matrix2Xd moved = (unit * 1e-3).colwise() + Eigen::Vector2d(10.0, -3.0);
  Fit(moved, o, &b);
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
  Fit(pixels, o, &px);
  Fit(metres, o, &m);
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
  const Model ma = Fit(sketch, o, &a), mb = Fit(sketch, o, &b);
  EXPECT_EQ(ma.parameters, mb.parameters);
}

TEST(Fit, RefusesInadmissibleSketchesAndBadOptions) {
  FitOptions o = SmallOptions("lbfgs-smooth");
  FitSummary summary;
  EXPECT_THROW(Fit(testing::FigureEight(100), o, &summary), InadmissibleSketch);
  EXPECT_EQ(summary.iterations, -1);  // no solver ran
  o.solver = "gradient-descent";
  EXPECT_THROW(Fit(Ellipse(2.0, 1.0, 50), o, &summary), InputError);
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("unknown solver"), std::string::npos);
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
  Fit(Ellipse(2.0, 1.0, 200), small, &summary);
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

// The coarse-to-fine start and the plain one both fit a smooth shape; the blurred targets are
// gone at the end (the reported H is against the sketch itself, as an independent evaluation
// confirms in ReachSmallHausdorffDistances).
TEST(Fit, CoarseToFineStartFitsAsWellAsThePlainOne) {
  const Eigen::Matrix2Xd sketch = RoundedSquare(1.0, 0.3, 200);
  for (const bool coarse : {true, false}) {
    FitOptions o = SmallOptions("lbfgs-smooth");
    if (!coarse) o.coarse_to_fine.clear();
    FitSummary summary;
    const Model model = Fit(sketch, o, &summary);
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

}  // namespace
}  // namespace sddt
