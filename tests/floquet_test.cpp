// The stability certificate: the numerically computed Floquet multipliers of a learned cycle
// equal the base system's analytic ones, for the identity and for random-weight INNs. With the
// policy's exact Jacobian in the variational equation only RK4's error is left (~1e-11 at the
// default 4000 steps); central differences of the velocity left ~1e-9, which these bounds refuse.
#include "sddt/floquet.hpp"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "sddt/error.hpp"
#include "sddt/model.hpp"
#include "sddt/policy.hpp"

namespace sddt {
namespace {

Model RandomModel(std::uint64_t seed, const InnArchitecture& arch, double output_scale) {
  Model model = Model::Identity(2.5, Eigen::Vector2d(-1.0, 3.0), arch);
  CouplingInn inn(arch);
  inn.Initialise(seed, output_scale);
  model.parameters = inn.parameters();
  return model;
}

InnArchitecture Architecture(int blocks, int width, int fourier) {
  InnArchitecture a;
  a.blocks = blocks;
  a.width = width;
  a.fourier_frequencies = fourier;
  return a;
}

TEST(Floquet, IdentityModelHasTheBaseMultipliers) {
  const Policy policy(Model::Identity(2.0, Eigen::Vector2d(1.0, 1.0)));
  const FloquetReport report = ComputeFloquet(policy);
  EXPECT_TRUE(report.consistent) << report.ToText();
  EXPECT_NEAR(report.period, 2.0 * M_PI, 1e-15);
  EXPECT_NEAR(report.numerical[0], 1.0, 1e-12);
  EXPECT_NEAR(report.numerical[1], std::exp(-2.0 * M_PI), 1e-12);  // alpha = 1
  EXPECT_NEAR(report.numerical[2], std::exp(-4.0 * M_PI), 1e-12);  // mu = 1
  EXPECT_LT(report.max_exponent_error, 1e-12);
  EXPECT_LT(report.closure_error, 1e-9);
  EXPECT_NE(report.ToText().find("verdict: consistent"), std::string::npos);
}

struct FloquetCase {
  std::uint64_t seed;
  InnArchitecture architecture;
  double output_scale;
  double mu, alpha, angular_speed;
  int direction;
};

class FloquetRandom : public ::testing::TestWithParam<FloquetCase> {};

TEST_P(FloquetRandom, RandomWeightModelMatchesTheAnalyticMultipliers) {
  const FloquetCase& c = GetParam();
  Model model = RandomModel(c.seed, c.architecture, c.output_scale);
  model.base.mu = c.mu;
  model.base.alpha = c.alpha;
  model.base.angular_speed = c.angular_speed;
  model.base.direction = c.direction;
  const Policy policy(model);
  // The INN really bends the cycle: it is no longer a circle.
  const Eigen::Matrix2Xd cycle = policy.LimitCycle(64);
  const Eigen::VectorXd radii = (cycle.colwise() - model.normalisation.centre).colwise().norm();
  ASSERT_GT(radii.maxCoeff() - radii.minCoeff(), 0.1 * model.normalisation.scale);

  const FloquetReport report = ComputeFloquet(policy, 1e-4);
  EXPECT_TRUE(report.consistent) << report.ToText();
  EXPECT_LT(report.max_abs_error, 2e-10) << report.ToText();
  EXPECT_LT(report.max_exponent_error, 2e-10) << report.ToText();
  EXPECT_LT(report.closure_error, 1e-6);
  const double T = 2.0 * M_PI / c.angular_speed;
  EXPECT_NEAR(report.period, T, 1e-14);
  // The analytic column is the base system's, sorted descending.
  Eigen::Vector3d analytic(1.0, std::exp(-2.0 * c.mu * T), std::exp(-c.alpha * T));
  std::sort(analytic.data(), analytic.data() + 3, std::greater<double>());
  EXPECT_LT((report.analytic - analytic).cwiseAbs().maxCoeff(), 1e-15);
}

INSTANTIATE_TEST_SUITE_P(
    Models, FloquetRandom,
    ::testing::Values(FloquetCase{1, Architecture(4, 16, 0), 0.3, 1.0, 1.0, 1.0, 1},
                      FloquetCase{2, Architecture(4, 16, 0), 0.3, 0.5, 2.0, 1.5, -1},
                      FloquetCase{3, Architecture(8, 32, 0), 0.3, 1.0, 1.0, 1.0, 1}));

TEST(Floquet, FlagsMultipliersThatDisagree) {
  const Policy policy(RandomModel(4, Architecture(4, 16, 0), 0.3));
  // A tolerance below the integration error: the same numbers now count as disagreeing.
  const FloquetReport strict = ComputeFloquet(policy, 1e-15);
  EXPECT_FALSE(strict.consistent) << strict.ToText();
  EXPECT_NE(strict.ToText().find("INCONSISTENT"), std::string::npos);
  // Ten RK4 steps per period cannot resolve the contraction: flagged, or refused as non-finite.
  FloquetOptions coarse;
  coarse.steps_per_period = 10;
  try {
    const FloquetReport report = ComputeFloquet(policy, 1e-4, coarse);
    EXPECT_FALSE(report.consistent) << report.ToText();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
  }
  // A default report is not a pass.
  EXPECT_FALSE(FloquetReport().consistent);
}

TEST(Floquet, RejectsBadOptions) {
  const Policy policy(Model::Identity(1.0));
  EXPECT_THROW(ComputeFloquet(policy, 0.0), InputError);
  FloquetOptions options;
  options.steps_per_period = 2;
  EXPECT_THROW(ComputeFloquet(policy, 1e-4, options), InputError);
}

// A fuzzed model whose variational equation stays finite over one coarse period while the
// eigenvalues of its monodromy matrix overflow: before, the report held NaN multipliers; now it
// is an error that says what overflowed.
// A fuzzer's model whose monodromy matrix reaches about 1e20 or overflows, depending on the last
// bits of the arithmetic (the instruction set the kernels run, their exp polynomial): whichever it
// does, never NaN. Either an sddt::Error naming the overflow (of the multipliers, or of the
// variational equation on the way), or a report whose every number is finite and which is not
// consistent. Scaled up, the same network's flow overflows whatever the
// rounding: an error, never a report.
TEST(Floquet, OverflowingMultipliersAreAnErrorNotNaN) {
  Model model = LoadModel(std::string(SDDT_SOURCE_DIR) +
                          "/tests/fuzz/regressions/model/"
                          "floquet-monodromy-overflows-to-nan-eigenvalues.json");
  FloquetOptions options;
  options.steps_per_period = 64;
  try {
    const FloquetReport report = ComputeFloquet(Policy(model), 1e-4, options);
    EXPECT_TRUE(report.numerical.allFinite()) << report.ToText();
    EXPECT_TRUE(report.numerical_exponents.allFinite()) << report.ToText();
    EXPECT_TRUE(std::isfinite(report.max_abs_error) && std::isfinite(report.max_exponent_error) &&
                std::isfinite(report.closure_error))
        << report.ToText();
    EXPECT_FALSE(report.consistent) << report.ToText();
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_TRUE(what.find("Floquet: the multipliers overflow") != std::string::npos ||
                what.find("Floquet: the variational equation became non-finite") !=
                    std::string::npos)
        << what;
  }
  const Eigen::VectorXd fuzzed = model.parameters;
  for (double scale : {1.25, 2.0}) {
    model.parameters = scale * fuzzed;
    try {
      const FloquetReport report = ComputeFloquet(Policy(model), 1e-4, options);
      ADD_FAILURE() << "scale " << scale << ": expected sddt::Error, got\n" << report.ToText();
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace sddt
