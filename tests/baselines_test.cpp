// Baselines (base circle, Neural ODE), the Adam they share with the paper's fit, and the contact
// evaluation: analytic answers, gradients against finite differences, and the evaluation of
// systems whose contact set is known.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "adam/adam.hpp"
#include "sddt/baselines.hpp"
#include "sddt/constants.hpp"
#include "sddt/error.hpp"
#include "sddt/evaluation.hpp"
#include "sddt/fit.hpp"
#include "sddt/polyline_distance.hpp"
#include "sddt/sketch.hpp"
#include "testing/shapes.hpp"

namespace sddt {
namespace {

// The base circle's simplex search is NLopt's: a build without it (SDDT_WITH_NLOPT=OFF) says so.
bool HaveNlopt() { return IsAvailable(Solver::kLbfgsSmooth); }

TEST(BaseCircle, NeedsNlopt) {
  const Eigen::Matrix2Xd sketch = testing::Circle(1.0, 20);
  if (HaveNlopt()) {
    EXPECT_NO_THROW(FitBaseCircle(sketch));
    return;
  }
  try {
    FitBaseCircle(sketch);
    ADD_FAILURE() << "FitBaseCircle ran without NLopt";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("SDDT_WITH_NLOPT=OFF"), std::string::npos) << e.what();
  }
}

TEST(BaseCircle, RecoversACircle) {
  if (!HaveNlopt()) GTEST_SKIP() << "built without NLopt";
  const Eigen::Vector2d centre(30.0, -20.0);
  const Eigen::Matrix2Xd sketch = testing::Circle(5.0, 400, 0.3, centre);
  const BaseCircleResult r = FitBaseCircle(sketch);
  EXPECT_NEAR(r.centre.x(), centre.x(), 1e-3);
  EXPECT_NEAR(r.centre.y(), centre.y(), 1e-3);
  // The polygon's vertices lie on r = 5 and its edges dip to 5 cos(pi / 400) inside.
  EXPECT_NEAR(r.radius, 5.0, 1e-3);
  EXPECT_LT(r.hausdorff, 1e-3);
  EXPECT_GT(r.evaluations, 0);
}

TEST(BaseCircle, EllipseOptimumBeatsTheStartAndMatchesTheAnalyticAnswer) {
  if (!HaveNlopt()) GTEST_SKIP() << "built without NLopt";
  // Concentric circles give H = max(a - r, r - b), minimised at r = (a + b) / 2 with H = (a - b)
  // / 2.
  const Eigen::Matrix2Xd sketch = testing::Ellipse(2.0, 1.0, 2000, 0.0, Eigen::Vector2d(1.0, 2.0));
  const BaseCircleResult r = FitBaseCircle(sketch);
  EXPECT_LT(r.hausdorff, r.initial_hausdorff - 1e-3);
  EXPECT_NEAR(r.hausdorff, 0.5, 2e-3);
  EXPECT_NEAR(r.radius, 1.5, 5e-3);
  EXPECT_NEAR((r.centre - Eigen::Vector2d(1.0, 2.0)).norm(), 0.0, 5e-3);
  // The model is the base system around that circle: its cycle has the same H.
  const CycleEvaluation e = EvaluateCycle(BaseSystemModel(r), sketch);
  EXPECT_NEAR(e.hausdorff, r.hausdorff, 1e-4);
}

// A sketch of more than kDenseSketchVertices points is simplified before the exact H, within the
// evaluation's tolerance: concentric circle r = 1.5 and ellipse 2 x 1 are 0.5 apart both ways.
TEST(EvaluateCycle, DenseSketchKeepsTheExactAnswer) {
  const Eigen::Vector2d centre(1.0, 2.0);
  const Eigen::Matrix2Xd dense = testing::Ellipse(2.0, 1.0, 200000, 0.0, centre);
  ASSERT_GT(dense.cols(), kDenseSketchVertices);
  BaseCircleResult circle;
  circle.centre = centre;
  circle.radius = 1.5;
  const CycleEvaluation e = EvaluateCycle(BaseSystemModel(circle), dense);
  const double tolerance = 1e-6 * e.bbox_diagonal;
  EXPECT_NEAR(e.hausdorff, 0.5, tolerance);
  EXPECT_NEAR(e.sketch_to_cycle, 0.5, tolerance);
  EXPECT_NEAR(e.cycle_to_sketch, 0.5, tolerance);
  // The ellipse's perimeter is 9.6884482205477 (the complete elliptic integral).
  EXPECT_NEAR(e.length_ratio, kTwoPi * 1.5 / 9.6884482205477, 1e-4);
}

TEST(BaseCircle, ScaleInvariant) {
  if (!HaveNlopt()) GTEST_SKIP() << "built without NLopt";
  const Eigen::Matrix2Xd sketch = testing::Star(5, 1.0, 0.45, 6);
  const BaseCircleResult a = FitBaseCircle(sketch);
  const BaseCircleResult b = FitBaseCircle(testing::Transformed(sketch, 250.0, {40.0, -7.0}));
  EXPECT_NEAR(a.hausdorff_normalised, b.hausdorff_normalised, 1e-5);
  EXPECT_NEAR(b.radius, 250.0 * a.radius, 1e-3 * b.radius);
}

TEST(BaseCircle, RejectsBadInput) {
  EXPECT_THROW(FitBaseCircle(Eigen::Matrix2Xd::Zero(2, 2)), InputError);
  BaseCircleOptions options;
  options.algorithm = "cobyla";
  EXPECT_THROW(FitBaseCircle(testing::Circle(1.0, 20), options), InputError);
}

// With bias correction the first step is lr g / (|g| + eps) in each coordinate, whichever order
// the learning rate is applied in.
TEST(Adam, FirstStepIsTheLearningRateAlongTheGradientsSign) {
  const Eigen::VectorXd g = (Eigen::VectorXd(3) << 2.0, -1e-3, 50.0).finished();
  for (const auto order : {solvers::AdamRateOrder::kAfterDivision,
                           solvers::AdamRateOrder::kBeforeDivision}) {
    solvers::AdamOptions options;
    options.rate_order = order;
    solvers::Adam adam(3, options);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(3);
    adam.Step(x, g, 0.01);
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(x[i], -0.01 * g[i] / (std::abs(g[i]) + 1e-8), 1e-15) << i;
  }
}

// A gradient longer than max_gradient_norm enters the moments scaled down to that norm.
TEST(Adam, ClipsLongGradients) {
  solvers::AdamOptions clipped;
  clipped.max_gradient_norm = 1.0;
  solvers::Adam a(2, clipped), b(2), c(2);
  Eigen::VectorXd xa = Eigen::VectorXd::Zero(2), xb = xa, xc = xa;
  const Eigen::VectorXd g1 = (Eigen::VectorXd(2) << 300.0, 400.0).finished();
  const Eigen::VectorXd g2 = (Eigen::VectorXd(2) << 0.6, -0.8).finished();
  a.Step(xa, g1, 0.1);
  b.Step(xb, g1 / 500.0, 0.1);  // the clipped gradient, given directly
  c.Step(xc, g1, 0.1);
  a.Step(xa, g2, 0.1);
  b.Step(xb, g2, 0.1);
  c.Step(xc, g2, 0.1);
  EXPECT_NEAR((xa - xb).norm(), 0.0, 1e-12);
  EXPECT_GT((xa - xc).norm(), 1e-3);  // unclipped, the first gradient dominates the moments
}

NeuralOde SmallOde(std::uint64_t seed) {
  Normalisation n;
  n.centre = Eigen::Vector2d(1.0, -1.0);
  n.scale = 2.0;
  return NeuralOde::Random(6, n, 1.0, seed);
}

TEST(NeuralOde, VjpMatchesFiniteDifferences) {
  NeuralOde ode = SmallOde(3);
  const Eigen::Vector2d u(0.3, -0.7), g(0.8, -1.3);
  Eigen::Vector2d g_u;
  Eigen::VectorXd g_theta = Eigen::VectorXd::Zero(NeuralOde::NumParameters(ode.width()));
  ode.VelocityVjp(u, g, &g_u, &g_theta);
  const double eps = 1e-6;
  for (int i = 0; i < 2; ++i) {
    Eigen::Vector2d d = Eigen::Vector2d::Zero();
    d[i] = eps;
    const double fd =
        g.dot(ode.NormalisedVelocity(u + d) - ode.NormalisedVelocity(u - d)) / (2 * eps);
    EXPECT_NEAR(g_u[i], fd, 1e-7);
  }
  const Eigen::VectorXd theta = ode.parameters();
  for (int i = 0; i < theta.size(); ++i) {
    Eigen::VectorXd p = theta;
    p[i] += eps;
    ode.set_parameters(p);
    const Eigen::Vector2d plus = ode.NormalisedVelocity(u);
    p[i] -= 2 * eps;
    ode.set_parameters(p);
    const Eigen::Vector2d minus = ode.NormalisedVelocity(u);
    EXPECT_NEAR(g_theta[i], g.dot(plus - minus) / (2 * eps), 1e-7) << "parameter " << i;
  }
}

TEST(NeuralOde, RolloutGradientMatchesFiniteDifferences) {
  NeuralOde ode = SmallOde(7);
  const Eigen::Matrix2Xd targets = testing::Ellipse(1.3, 0.8, 16, 0.2);
  Eigen::VectorXd gradient;
  const double loss = NeuralOdeRolloutLoss(ode, targets, 2, &gradient);
  ASSERT_TRUE(std::isfinite(loss));
  EXPECT_DOUBLE_EQ(loss, NeuralOdeRolloutLoss(ode, targets, 2, nullptr));
  const Eigen::VectorXd theta = ode.parameters();
  const double eps = 1e-6;
  double max_error = 0.0;
  for (int i = 0; i < theta.size(); ++i) {
    Eigen::VectorXd p = theta;
    p[i] += eps;
    ode.set_parameters(p);
    const double plus = NeuralOdeRolloutLoss(ode, targets, 2, nullptr);
    p[i] -= 2 * eps;
    ode.set_parameters(p);
    const double minus = NeuralOdeRolloutLoss(ode, targets, 2, nullptr);
    const double fd = (plus - minus) / (2 * eps);
    max_error = std::max(max_error, std::abs(gradient[i] - fd) / std::max(1.0, std::abs(fd)));
  }
  EXPECT_LT(max_error, 1e-6);
  EXPECT_GT(gradient.norm(), 1e-3);  // a real signal, not a zero vector passing trivially
}

TEST(NeuralOde, VelocityIsTheMlpInSketchUnitsWithTheSurfaceAttractor) {
  const NeuralOde ode = SmallOde(1);
  const Eigen::Vector3d p(3.0, 0.5, 2.0);
  const Eigen::Vector2d u = ode.normalisation().ToNormalised(Eigen::Vector2d(3.0, 2.0));
  const Eigen::Vector2d v = 2.0 * ode.NormalisedVelocity(u);
  const Eigen::Vector3d f = ode.Velocity(p);
  EXPECT_NEAR(f.x(), v.x(), 1e-12);
  EXPECT_NEAR(f.z(), v.y(), 1e-12);
  EXPECT_NEAR(f.y(), -0.5, 1e-12);
}

TEST(NeuralOde, LearnsACircleInAShortRun) {
  const Eigen::Matrix2Xd sketch = testing::Circle(40.0, 300, 0.0, Eigen::Vector2d(100.0, 50.0));
  NeuralOdeOptions options;
  options.width = 16;
  options.samples = 64;
  options.pretrain_iterations = 300;
  options.iterations = 300;
  NeuralOdeSummary summary;
  const NeuralOde ode = FitNeuralOde(sketch, options, &summary);
  EXPECT_LT(summary.final_loss, summary.initial_loss);
  EXPECT_EQ(summary.iterations, 300);
  const VectorField field = [&ode](const Eigen::Vector3d& p) { return ode.Velocity(p); };
  const double diagonal = 80.0 * std::sqrt(2.0);
  const double first_lap =
      TrajectoryHausdorff(field, NeuralOde::kPeriod, sketch.col(0), sketch, 0.0, 1.0);
  EXPECT_GE(first_lap, 0.0);
  EXPECT_LT(first_lap / diagonal, 0.01);
}

TEST(NeuralOde, DeterministicForASeed) {
  const Eigen::Matrix2Xd sketch = testing::Ellipse(2.0, 1.0, 100);
  NeuralOdeOptions options;
  options.width = 8;
  options.samples = 32;
  options.pretrain_iterations = 20;
  options.iterations = 20;
  NeuralOdeSummary s1, s2;
  const NeuralOde a = FitNeuralOde(sketch, options, &s1), b = FitNeuralOde(sketch, options, &s2);
  EXPECT_EQ(a.parameters(), b.parameters());
  options.seed = 1;
  EXPECT_NE(FitNeuralOde(sketch, options, nullptr).parameters(), a.parameters());
}

TEST(ContactEvaluation, BaseSystemOnItsOwnCircleIsNearZero) {
  const Eigen::Vector2d centre(200.0, 120.0);
  const double radius = 60.0;
  const Eigen::Matrix2Xd sketch = testing::Circle(radius, 2000, 0.0, centre);
  const ContactEvaluation e = EvaluateContact(Model::Identity(radius, centre), sketch);
  ASSERT_TRUE(e.ok) << e.message;
  EXPECT_GT(e.contact_points, 3 * 4000);  // about 4.5 of the 6 periods of every start in contact
  // Bounded by half the sample spacing along the cycle: pi r / 4000 / diagonal ~ 2.8e-4.
  EXPECT_LT(e.hausdorff_normalised, 5e-4);
  for (int j = 0; j < 3; ++j) EXPECT_LT(e.per_start_normalised[j], 5e-4);
  EXPECT_NEAR(e.bbox_diagonal, 2.0 * std::sqrt(2.0) * radius, 1e-3);
}

TEST(ContactEvaluation, WrongCircleGivesItsRadiusError) {
  // The base system around a circle 10 % too large: contact H = 0.1 r.
  const Eigen::Matrix2Xd sketch = testing::Circle(10.0, 1000);
  const ContactEvaluation e = EvaluateContact(Model::Identity(11.0), sketch);
  ASSERT_TRUE(e.ok) << e.message;
  EXPECT_NEAR(e.hausdorff, 1.0, 1e-3);
}

TEST(ContactEvaluation, NoContactIsReportedNotThrown) {
  const Eigen::Matrix2Xd sketch = testing::Circle(1.0, 100);
  const VectorField hover = [](const Eigen::Vector3d&) { return Eigen::Vector3d::Zero(); };
  const ContactEvaluation e = EvaluateContact(hover, 1.0, sketch);
  EXPECT_FALSE(e.ok);
  EXPECT_EQ(e.contact_points, 0);
  EXPECT_FALSE(e.message.empty());
  // A field that blows up in finite time is caught per start, never NaN.
  const VectorField blow = [](const Eigen::Vector3d& p) {
    return Eigen::Vector3d(p.x() * p.x() * 1e3, -p.y(), 0.0);
  };
  const ContactEvaluation b = EvaluateContact(blow, 6.28, sketch);
  EXPECT_FALSE(b.ok);
}

TEST(ContactEvaluation, StartsAreOffTheSurfaceAndDocumented) {
  const Eigen::Matrix2Xd sketch = testing::Ellipse(4.0, 2.0, 200);
  const Eigen::Matrix3Xd s = ContactEvaluationStarts(sketch);
  const double d = std::sqrt(8.0 * 8.0 + 4.0 * 4.0);
  EXPECT_NEAR(s(1, 0), 0.5 * d, 1e-9);
  EXPECT_NEAR(s(1, 1), 0.25 * d, 1e-9);
  EXPECT_NEAR(s(1, 2), 0.75 * d, 1e-9);
  EXPECT_NEAR(s(0, 1), 4.0 + 0.25 * 8.0, 1e-9);
}

}  // namespace
}  // namespace sddt
