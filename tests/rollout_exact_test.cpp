// The exact rollout (RolloutOptions::Method::kExact): the base system's closed-form flow against
// Dormand-Prince and a long-double reference at extreme radii and times, the learned flow
// F(phi_t(F^-1(x0))) against dopri5 and RK4 on random and fitted models, its limit, the fixed
// point, determinism, its guards, the contact evaluation with it, and `sddt rollout`'s default.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "sddt/error.hpp"
#include "sddt/evaluation.hpp"
#include "sddt/fit.hpp"
#include "sddt/rollout.hpp"
#include "sddt/sketch.hpp"
#include "testing/base_params.hpp"
#include "testing/cli.hpp"
#include "testing/shapes.hpp"

namespace sddt {
namespace {

namespace fs = std::filesystem;
using Method = RolloutOptions::Method;


VectorField FieldOf(const BaseSystem& g) {
  return [&g](const Eigen::Vector3d& x) { return g.Velocity(x); };
}

// A random network about a circle of radius 1.5 (as in rollout_test.cpp): far from the identity,
// and invertible in double precision everywhere the tests go.
Model RandomModel(std::uint64_t seed) {
  InnArchitecture a;
  a.blocks = 4;
  a.width = 16;
  Model model = Model::Identity(1.5, Eigen::Vector2d(0.5, -0.2), a);
  CouplingInn inn(model.architecture);
  inn.Initialise(seed, 0.3);
  model.parameters = inn.parameters();
  model.base.mu = 0.8;
  model.base.alpha = 1.2;
  model.base.angular_speed = 1.3;
  return model;
}

// The default pipeline's fit of a five-pointed star (radius 2 about (1, -0.5)), once per process.
const Model& FittedStar() {
  static const Model model = [] {
    FitOptions options;
    options.seed = 0;
    options.max_time_in_seconds = 600.0;  // bounded by the work budget, not by the machine
    const Eigen::Matrix2Xd star =
        testing::Transformed(testing::Star(5, 2.0, 1.0), 1.0, Eigen::Vector2d(1.0, -0.5));
    FitSummary summary;
    Model fitted = Fit(SurfaceSketch::Prepare(star), options, &summary);
    EXPECT_TRUE(summary.IsSolutionUsable()) << summary.message;
    return fitted;
  }();
  return model;
}

RolloutOptions Options(Method method, double duration, double dt, double tol = 1e-11) {
  RolloutOptions o;
  o.method = method;
  o.duration = duration;
  o.dt = dt;
  o.abs_tol = o.rel_tol = tol;
  return o;
}

double MaxDifference(const std::vector<Trajectory>& a, const std::vector<Trajectory>& b) {
  EXPECT_EQ(a.size(), b.size());
  double worst = 0.0;
  for (std::size_t j = 0; j < a.size() && j < b.size(); ++j) {
    EXPECT_EQ(a[j].t, b[j].t) << "trajectory " << j << ": the same time grid";
    if (a[j].x.cols() != b[j].x.cols()) return INFINITY;
    worst = std::max(worst, (a[j].x - b[j].x).cwiseAbs().maxCoeff());
  }
  return worst;
}

// Starts in sketch units: inside the learned cycle, outside it, off the surface on either side,
// near the (unstable) centre.
Eigen::Matrix3Xd StartsAround(const Policy& policy) {
  const Eigen::Matrix2Xd cycle = policy.LimitCycle(256);
  const Eigen::Vector2d c = 0.5 * (cycle.rowwise().minCoeff() + cycle.rowwise().maxCoeff());
  const double size = (cycle.rowwise().maxCoeff() - cycle.rowwise().minCoeff()).maxCoeff();
  Eigen::Matrix3Xd starts(3, 5);
  starts.col(0) << c.x() + 0.15 * size, 0.0, c.y() - 0.1 * size;         // inside, on the surface
  starts.col(1) << c.x() + 1.2 * size, 0.3 * size, c.y();                // outside, above
  starts.col(2) << c.x() - 0.9 * size, -0.6 * size, c.y() + 0.8 * size;  // outside, below
  starts.col(3) << c.x() + 0.05 * size, 1.0 * size, c.y() + 0.3 * size;  // inside, high above
  starts.col(4) << cycle(0, 0), 0.2 * size, cycle(1, 0);                 // above the cycle
  return starts;
}

// ---------------------------------------------------------------------------------------------
// The closed-form base flow.

TEST(BaseFlow, ClosedFormMatchesDormandPrince) {
  const BaseSystem g(testing::SkewedBaseParams());
  Eigen::Matrix3Xd starts(3, 5);
  starts << 0.25, 2.0, -1.0, 0.2 + 1e-4, 30.0,  //
      0.7, -0.4, 0.0, 0.3, 2.0,                 //
      -0.2, 1.5, -2.0, -0.3, -40.0;
  const std::vector<Trajectory> integrated =
      Rollout(FieldOf(g), starts, Options(Method::kDopri5, 8.0, 0.02, 1e-12));
  for (Eigen::Index j = 0; j < starts.cols(); ++j) {
    const Trajectory& tr = integrated[static_cast<std::size_t>(j)];
    double worst = 0.0;
    for (Eigen::Index k = 0; k < tr.t.size(); ++k) {
      worst = std::max(worst, (g.Flow(starts.col(j), tr.t[k]) - tr.x.col(k)).norm());
    }
    // Start 4 (r0 = 50 R) is stiff: its speed is ~1e5 at t = 0.
    EXPECT_LT(worst, 1e-8) << "start " << j;
    EXPECT_LT((g.Flow(starts.col(j), 0.0) - starts.col(j)).norm(), 1e-14 * starts.col(j).norm());
  }
}

// r(t) = R r0 / sqrt(R^2 e^(-2 mu t) + r0^2 (1 - e^(-2 mu t))) in long double where that is safe.
long double ReferenceRadius(long double r0, long double R, long double mu, long double t) {
  const long double E = std::exp(-2.0L * mu * t);
  return R * r0 / std::sqrt(R * R * E + r0 * r0 * -std::expm1(-2.0L * mu * t));
}

TEST(BaseFlow, RadiusIsAccurateForExtremeStartsAndTimes) {
  BaseSystemParams p;
  p.mu = 0.7;
  p.radius = 2.0;
  const BaseSystem g(p);
  for (double r0 : {1e-300, 1e-200, 1e-12, 1e-3, 0.5, 2.0 - 1e-12, 2.0, 2.0 + 1e-12, 7.0, 1e6,
                    1e100, 1e200, 1e300}) {
    double previous = r0;
    for (double t : {0.0, 1e-300, 1e-15, 1e-9, 1e-3, 0.3, 1.0, 10.0, 100.0, 1e3, 1e6, 1e12}) {
      const Eigen::Vector3d y = g.Flow(Eigen::Vector3d(r0, 0.0, 0.0), t);
      ASSERT_TRUE(y.allFinite()) << "r0 " << r0 << " t " << t;
      const double r = std::hypot(y.x(), y.z());  // turned by t (angular speed 1)
      // Monotone towards R, never past it.
      if (r0 <= 2.0) {
        EXPECT_GE(r, previous * (1 - 1e-15)) << "r0 " << r0 << " t " << t;
        EXPECT_LE(r, 2.0 * (1 + 1e-15));
      } else {
        EXPECT_LE(r, previous * (1 + 1e-15)) << "r0 " << r0 << " t " << t;
        EXPECT_GE(r, 2.0 * (1 - 1e-15));
      }
      previous = r;
      // Against long double where its squares do not overflow (|r0| < 1e2000 in long double).
      const long double reference = ReferenceRadius(r0, 2.0L, 0.7L, t);
      EXPECT_NEAR(r / static_cast<double>(reference), 1.0, 4e-15) << "r0 " << r0 << " t " << t;
    }
    EXPECT_NEAR(g.Flow(Eigen::Vector3d(r0, 0, 0), 0.0).x() / r0, 1.0, 1e-15);
    // Saturated on the cycle (from 1e-300 the growth e^(mu t) needs t ~ 1000 to reach R).
    const Eigen::Vector3d late = g.Flow(Eigen::Vector3d(r0, 0, 0), 1e4);
    EXPECT_NEAR(std::hypot(late.x(), late.z()), 2.0, 1e-15) << "r0 " << r0;
  }
}

TEST(BaseFlow, TheCentreIsAFixedPointAndTheNormalDecays) {
  const BaseSystemParams p = testing::SkewedBaseParams();
  const BaseSystem g(p);
  for (double t : {0.0, 1.0, 50.0, 1e4, 1e300}) {
    const Eigen::Vector3d y = g.Flow(Eigen::Vector3d(p.centre.x(), 0.8, p.centre.y()), t);
    ASSERT_TRUE(y.allFinite()) << t;
    EXPECT_EQ(y.x(), p.centre.x());
    EXPECT_EQ(y.z(), p.centre.y());
    EXPECT_DOUBLE_EQ(y.y(), 0.8 * std::exp(-p.alpha * t));
  }
  // The phase turns by direction * angular_speed * t on the cycle.
  const Eigen::Vector3d on = g.Flow(Eigen::Vector3d(p.centre.x() + p.radius, 0, p.centre.y()), 1.0);
  EXPECT_NEAR(std::atan2(on.z() - p.centre.y(), on.x() - p.centre.x()), -1.2, 1e-14);
  EXPECT_NEAR(std::hypot(on.z() - p.centre.y(), on.x() - p.centre.x()), p.radius, 1e-14);
}

// ---------------------------------------------------------------------------------------------
// The learned flow.

class ExactAgainstIntegrators : public ::testing::TestWithParam<int> {};

TEST_P(ExactAgainstIntegrators, AgreeToTheIntegratorsTolerance) {
  const Policy policy(RandomModel(static_cast<std::uint64_t>(GetParam())));
  const Eigen::Matrix3Xd starts = StartsAround(policy);
  const std::vector<Trajectory> exact = Rollout(policy, starts, Options(Method::kExact, 10, 0.05));
  const std::vector<Trajectory> dopri5 =
      Rollout(policy, starts, Options(Method::kDopri5, 10, 0.05, 1e-11));
  EXPECT_LT(MaxDifference(exact, dopri5), 1e-7);
  // RK4 at a small step from the starts inside, where it is stable (F^-1 takes the outer ones far
  // out, where the cubic base field makes it diverge at this step), on the same grid.
  Eigen::Matrix3Xd inside(3, 3);
  inside << starts.col(0), starts.col(3), starts.col(4);
  EXPECT_LT(MaxDifference(Rollout(policy, inside, Options(Method::kExact, 10, 0.002)),
                          Rollout(policy, inside, Options(Method::kRk4, 10, 0.002))),
            1e-7);
  // A looser dopri5 is further away: the comparison can tell them apart.
  const double loose =
      MaxDifference(exact, Rollout(policy, starts, Options(Method::kDopri5, 10, 0.05, 1e-4)));
  EXPECT_GT(loose, 1e-7) << "a tolerance of 1e-4 should show";
  for (const Trajectory& tr : exact) EXPECT_TRUE(tr.x.allFinite());
}

INSTANTIATE_TEST_SUITE_P(Seeds, ExactAgainstIntegrators, ::testing::Values(1, 2, 3));

TEST(ExactRollout, AgreesWithDormandPrinceOnAFittedStar) {
  const Policy policy(FittedStar());
  const Eigen::Matrix3Xd starts = StartsAround(policy);
  const double scale = policy.model().normalisation.scale;
  const std::vector<Trajectory> exact = Rollout(policy, starts, Options(Method::kExact, 12, 0.05));
  RolloutOptions tight = Options(Method::kDopri5, 12, 0.05, 1e-11);
  tight.abs_tol = 1e-11 * scale;
  EXPECT_LT(MaxDifference(exact, Rollout(policy, starts, tight)), 1e-7 * scale);
}

TEST(ExactRollout, IsTheImageOfTheBaseFlow) {
  // x0 = F(y0) for known base states y0: then x(t) = F(phi_t(y0)) with phi_t the polar closed form
  // (written independently of BaseSystem::Flow), through the normalisation.
  const Policy policy(RandomModel(4));
  const BaseSystemParams& p = policy.base().params();
  Eigen::Matrix3Xd y0(3, 3);
  y0 << 0.5 + 0.3, 0.5 - 2.5, 0.5 + 1e-3,  //
      0.4, -1.0, 0.0,                      //
      -0.2, -0.2 + 1.0, -0.2;
  Eigen::Matrix2Xd planar(2, 3);
  planar.row(0) = y0.row(0);
  planar.row(1) = y0.row(2);
  const Eigen::Matrix2Xd Fy0 = policy.inn().Forward(planar);
  Eigen::Matrix3Xd x0(3, 3);
  for (int j = 0; j < 3; ++j) {
    x0.col(j) = policy.NormalisedToSurface(Eigen::Vector3d(Fy0(0, j), y0(1, j), Fy0(1, j)));
  }
  const std::vector<Trajectory> exact = Rollout(policy, x0, Options(Method::kExact, 30, 0.25));
  for (int j = 0; j < 3; ++j) {
    const Trajectory& tr = exact[static_cast<std::size_t>(j)];
    const double dx = y0(0, j) - p.centre.x(), dz = y0(2, j) - p.centre.y();
    const double s0 = dx * dx + dz * dz, R2 = p.radius * p.radius;
    Eigen::Matrix2Xd base(2, tr.t.size());
    for (Eigen::Index k = 0; k < tr.t.size(); ++k) {
      const double r = std::sqrt(R2 / (1.0 + (R2 / s0 - 1.0) * std::exp(-2.0 * p.mu * tr.t[k])));
      const double w = std::atan2(dz, dx) + p.direction * p.angular_speed * tr.t[k];
      base.col(k) << p.centre.x() + r * std::cos(w), p.centre.y() + r * std::sin(w);
    }
    const Eigen::Matrix2Xd mapped = policy.inn().Forward(base);
    double worst = 0.0;
    for (Eigen::Index k = 0; k < tr.t.size(); ++k) {
      const Eigen::Vector3d expected = policy.NormalisedToSurface(
          Eigen::Vector3d(mapped(0, k), y0(1, j) * std::exp(-p.alpha * tr.t[k]), mapped(1, k)));
      worst = std::max(worst, (tr.x.col(k) - expected).norm());
    }
    EXPECT_LT(worst, 1e-12) << "trajectory " << j;
  }
}

TEST(ExactRollout, EndsOnTheLearnedCycleAndTheSurface) {
  const Policy policy(FittedStar());
  const Eigen::Matrix3Xd starts = StartsAround(policy);
  const std::vector<Trajectory> exact = Rollout(policy, starts, Options(Method::kExact, 40, 0.5));
  const Normalisation& n = policy.model().normalisation;
  const BaseSystemParams& p = policy.base().params();
  for (std::size_t j = 0; j < exact.size(); ++j) {
    const Eigen::Vector3d end = exact[j].x.col(exact[j].x.cols() - 1);
    // Back in the base system, the end lies on the circle r = R.
    const Eigen::Matrix2Xd y = policy.inn().Inverse(
        Eigen::Vector2d((end.x() - n.centre.x()) / n.scale, (end.z() - n.centre.y()) / n.scale));
    EXPECT_NEAR((y.col(0) - p.centre).norm(), p.radius, 1e-10) << "trajectory " << j;
    EXPECT_LT(std::abs(end.y()), 1e-12 * n.scale + std::abs(starts(1, j)) * 1e-17);
  }
}

TEST(ExactRollout, TheBaseCentreIsAFixedPoint) {
  // With the identity network F^-1 of the sketch's centre is exactly the base centre: r0 = 0.
  const Model model = Model::Identity(2.0, Eigen::Vector2d(1.0, -1.0));
  const Policy policy(model);
  const std::vector<Trajectory> tr = Rollout(
      policy, Eigen::Matrix3Xd(Eigen::Vector3d(1.0, 0.7, -1.0)), Options(Method::kExact, 1e4, 1));
  ASSERT_EQ(tr[0].x.cols(), 10001);
  ASSERT_TRUE(tr[0].x.allFinite());
  EXPECT_TRUE((tr[0].x.row(0).array() == 1.0).all());
  EXPECT_TRUE((tr[0].x.row(2).array() == -1.0).all());
  EXPECT_DOUBLE_EQ(tr[0].x(1, 2), 0.7 * std::exp(-2.0 * model.base.alpha));
}

TEST(ExactRollout, IsDeterministicAndIndependentOfTheBatch) {
  const Policy policy(RandomModel(8));
  const Eigen::Matrix3Xd starts = StartsAround(policy);
  const RolloutOptions o = Options(Method::kExact, 20, 0.01);
  const std::vector<Trajectory> a = Rollout(policy, starts, o);
  const std::vector<Trajectory> b = Rollout(policy, starts, o);
  EXPECT_EQ(MaxDifference(a, b), 0.0);
  for (Eigen::Index j = 0; j < starts.cols(); ++j) {
    const Trajectory alone = Rollout(policy, Eigen::Matrix3Xd(starts.col(j)), o)[0];
    EXPECT_LT((alone.x - a[static_cast<std::size_t>(j)].x).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(Eigen::Vector3d(alone.x.col(0)), Eigen::Vector3d(starts.col(j)));
  }
}

TEST(ExactRollout, WorldFrameIsTheSurfaceFrameSeenFromTheWorld) {
  Model model = RandomModel(5);
  model.X_WS.linear() =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, -0.5).normalized()).toRotationMatrix();
  model.X_WS.translation() = Eigen::Vector3d(1.0, -0.5, 2.0);
  const Policy policy(model);
  const Eigen::Matrix3Xd starts_S = StartsAround(policy);
  RolloutOptions o = Options(Method::kExact, 5, 0.05);
  const std::vector<Trajectory> surface = Rollout(policy, starts_S, o);
  o.world = true;
  const std::vector<Trajectory> world = Rollout(policy, model.X_WS * starts_S, o);
  o.method = Method::kDopri5;
  const std::vector<Trajectory> world_dopri5 = Rollout(policy, model.X_WS * starts_S, o);
  for (std::size_t j = 0; j < surface.size(); ++j) {
    EXPECT_LT((world[j].x - model.X_WS * surface[j].x).cwiseAbs().maxCoeff(), 1e-12);
  }
  EXPECT_LT(MaxDifference(world, world_dopri5), 1e-7);
}

TEST(ExactRollout, ConvergesFromFarOutWhereRk4Diverges) {
  // 1000 radii out the cubic base field is stiff: RK4 at dt 0.5 overflows, the closed form does
  // not.
  const Policy policy(Model::Identity(1.0));
  const Eigen::Matrix3Xd start = Eigen::Vector3d(1000.0, 0.0, 0.0);
  EXPECT_THROW(Rollout(policy, start, Options(Method::kRk4, 1, 0.5)), Error);
  const Trajectory tr = Rollout(policy, start, Options(Method::kExact, 20, 0.5))[0];
  EXPECT_NEAR(tr.x.col(tr.x.cols() - 1).norm(), 1.0, 1e-12);
}

TEST(ExactRollout, RefusesWhatItCannotDoWithAClearError) {
  const BaseSystem g;
  const Eigen::Matrix3Xd start = Eigen::Vector3d(1, 0, 0);
  try {
    Rollout(FieldOf(g), start, Options(Method::kExact, 1, 0.1));
    ADD_FAILURE() << "a vector field has no exact flow";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'exact' needs a model"), std::string::npos) << e.what();
  }
  // A start beyond the model's range, and a non-finite one, name their trajectory; nothing else
  // is returned.
  const Policy policy(RandomModel(3));
  const double far = 2e6 * policy.model().normalisation.scale;
  Eigen::Matrix3Xd starts(3, 3);
  starts << 0.5, far, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0;
  starts(2, 2) = NAN;
  try {
    Rollout(policy, starts.leftCols(2), Options(Method::kExact, 1, 0.1));
    ADD_FAILURE() << "a start 2e6 radii out is outside the model's range";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("trajectory 1"), std::string::npos) << what;
    EXPECT_NE(what.find("cannot be mapped to the base system"), std::string::npos) << what;
  }
  Eigen::Matrix3Xd with_nan(3, 2);
  with_nan.col(0) = starts.col(0);
  with_nan.col(1) = starts.col(2);
  try {
    Rollout(policy, with_nan, Options(Method::kExact, 1, 0.1));
    ADD_FAILURE() << "a NaN start";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("trajectory 1"), std::string::npos) << e.what();
  }
  RolloutOptions invalid = Options(Method::kExact, 0.0, 0.1);
  EXPECT_THROW(Rollout(policy, start, invalid), InputError);
}

TEST(ExactRollout, NamesAndDefaults) {
  EXPECT_STREQ(ToString(Method::kExact), "exact");
  EXPECT_STREQ(ToString(Method::kRk4), "rk4");
  EXPECT_STREQ(ToString(Method::kDopri5), "dopri5");
  EXPECT_EQ(RolloutMethodFromString("exact"), Method::kExact);
  EXPECT_EQ(RolloutMethodFromString("rk4"), Method::kRk4);
  EXPECT_EQ(RolloutMethodFromString("dopri5"), Method::kDopri5);
  try {
    RolloutMethodFromString("Exact");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("expected exact, rk4 or dopri5"), std::string::npos);
  }
  EXPECT_EQ(ContactEvaluationOptions().method, Method::kExact);
  EXPECT_EQ(RolloutOptions().method, Method::kRk4) << "the library's default is unchanged";
}

// ---------------------------------------------------------------------------------------------
// The contact evaluation.

TEST(ExactContact, MatchesTheDormandPrinceEvaluation) {
  const Model& model = FittedStar();
  const Eigen::Matrix2Xd sketch =
      testing::Transformed(testing::Star(5, 2.0, 1.0), 1.0, Eigen::Vector2d(1.0, -0.5));
  const ContactEvaluation exact = EvaluateContact(model, sketch);
  ContactEvaluationOptions o;
  o.method = Method::kDopri5;
  const ContactEvaluation dopri5 = EvaluateContact(model, sketch, o);
  ASSERT_TRUE(exact.ok) << exact.message;
  ASSERT_TRUE(dopri5.ok) << dopri5.message;
  EXPECT_NEAR(exact.hausdorff_normalised, dopri5.hausdorff_normalised, 1e-7);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(exact.per_start_normalised[j], dopri5.per_start_normalised[j], 1e-7) << j;
  }
  // The touch-down time agrees to a sample or two per start.
  EXPECT_NEAR(exact.contact_points, dopri5.contact_points, 6);
  EXPECT_GT(exact.contact_points, 3 * 4000);
}

TEST(ExactContact, AVectorFieldStillIntegrates) {
  // No model: the exact default means Dormand-Prince, which gives the base system's own numbers.
  const Model model = Model::Identity(2.0);
  const BaseSystem g(model.base);
  const Eigen::Matrix2Xd sketch = testing::Circle(2.0, 200);
  const VectorField field = [&g](const Eigen::Vector3d& p) {
    // The identity model in sketch units: u = p / 2, v = 2 g(u).
    return Eigen::Vector3d(2.0 * g.Velocity(0.5 * p));
  };
  const ContactEvaluation integrated = EvaluateContact(field, model.base.Period(), sketch);
  ContactEvaluationOptions o;
  o.method = Method::kDopri5;
  const ContactEvaluation model_dopri5 = EvaluateContact(model, sketch, o);
  const ContactEvaluation exact = EvaluateContact(model, sketch);
  ASSERT_TRUE(integrated.ok) << integrated.message;
  // The same integrator as the model's dopri5 (to rounding: the identity network's rotations), and
  // within dopri5's global error (tolerances 1e-8 over six periods) of the exact flow.
  EXPECT_NEAR(integrated.hausdorff, model_dopri5.hausdorff, 1e-10);
  EXPECT_EQ(integrated.contact_points, model_dopri5.contact_points);
  EXPECT_NEAR(integrated.hausdorff, exact.hausdorff, 1e-5);
}

// ---------------------------------------------------------------------------------------------
// The command line.

class ExactCli : public testing::CliTest {};

TEST_F(ExactCli, RolloutDefaultsToExact) {
  const Model model = RandomModel(6);
  const std::string path = Path("model.json");
  SaveModel(model, path);
  const std::string common =
      "rollout '" + path + "' --start 0.9,0.4,-0.1 --start 3,-1,2 " + "--duration 4 --dt 0.1 -o ";
  const testing::CliResult implicit = Run(common + "'" + Path("a.csv") + "'");
  ASSERT_EQ(implicit.code, 0) << implicit.err;
  EXPECT_NE(implicit.out.find("(exact, surface frame)"), std::string::npos) << implicit.out;
  const testing::CliResult explicit_exact = Run(common + "'" + Path("b.csv") + "' --method exact");
  ASSERT_EQ(explicit_exact.code, 0) << explicit_exact.err;
  const std::string a = testing::ReadFile(Path("a.csv"));
  EXPECT_EQ(a, testing::ReadFile(Path("b.csv")));
  // The same numbers as the library's exact rollout, to the 17 digits written.
  Eigen::Matrix3Xd starts(3, 2);
  starts << 0.9, 3, 0.4, -1, -0.1, 2;
  const std::vector<Trajectory> expected =
      Rollout(Policy(LoadModel(path)), starts, Options(Method::kExact, 4, 0.1));
  std::istringstream lines(a);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "traj,t,x,y,z");
  int rows = 0;
  while (std::getline(lines, line)) {
    std::istringstream fields(line);
    std::string field;
    std::vector<double> v;
    while (std::getline(fields, field, ',')) v.push_back(std::stod(field));
    ASSERT_EQ(v.size(), 5u);
    const Trajectory& tr = expected[static_cast<std::size_t>(v[0])];
    const int k = rows % 41;
    EXPECT_EQ(v[1], tr.t[k]);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(v[2 + i], tr.x(i, k)) << line;
    ++rows;
  }
  EXPECT_EQ(rows, 2 * 41);
  // rk4 and dopri5 are still there; --help names the three.
  for (const char* method : {"rk4", "dopri5"}) {
    const testing::CliResult r = Run("rollout '" + path + "' --start 0.9,0.4,-0.1 --duration 4 " +
                                     "--dt 0.01 -o '" + Path("c.csv") + "' --method " + method);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find(std::string("(") + method + ", surface frame)"), std::string::npos);
  }
  const testing::CliResult help = Run("rollout --help");
  EXPECT_EQ(help.code, 0);
  for (const char* word : {"exact", "rk4", "dopri5"}) {
    EXPECT_NE(help.out.find(word), std::string::npos) << help.out;
  }
  // A start 1000 radii out: the closed form converges where RK4 (the old default) diverges.
  const std::string identity = Path("identity.json");
  SaveModel(Model::Identity(1.0), identity);
  const std::string far = "rollout '" + identity + "' --start 1000,0,0 --duration 1 --dt 0.5 -o '" +
                          Path("far.csv") + "'";
  const testing::CliResult converges = Run(far);
  EXPECT_EQ(converges.code, 0) << converges.err;
  const testing::CliResult diverges = Run(far + " --method rk4");
  EXPECT_EQ(diverges.code, 1);
  EXPECT_NE(diverges.err.find("non-finite"), std::string::npos) << diverges.err;
}

}  // namespace
}  // namespace sddt
