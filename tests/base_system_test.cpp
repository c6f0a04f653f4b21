// The base O.A.S. system against its polar form, its Jacobian against finite differences, and its
// analytic limit cycle and Floquet multipliers.
#include "sddt/base_system.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "sddt/error.hpp"

namespace sddt {
namespace {

constexpr double kPi = 3.14159265358979323846;

BaseSystemParams Params(double mu, double alpha, double radius, Eigen::Vector2d centre,
                        double angular_speed, int direction) {
  BaseSystemParams p;
  p.mu = mu;
  p.alpha = alpha;
  p.radius = radius;
  p.centre = centre;
  p.angular_speed = angular_speed;
  p.direction = direction;
  return p;
}

class BaseSystemCases : public ::testing::TestWithParam<BaseSystemParams> {};

TEST_P(BaseSystemCases, CartesianVelocityIsThePolarSystem) {
  const BaseSystemParams& p = GetParam();
  const BaseSystem g(p);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> uni(-3.0, 3.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d x(p.centre.x() + uni(rng), uni(rng), p.centre.y() + uni(rng));
    const Eigen::Vector3d v = g.Velocity(x);
    const Eigen::Vector2d d(x.x() - p.centre.x(), x.z() - p.centre.y());
    const Eigen::Vector2d vp(v.x(), v.z());
    const double r = d.norm();
    // r' = d.v / r and w' = (d x v) / r^2.
    EXPECT_NEAR(d.dot(vp) / r, p.mu * (1.0 - r * r / (p.radius * p.radius)) * r,
                1e-12 * (1 + r * r * r));
    EXPECT_NEAR((d.x() * vp.y() - d.y() * vp.x()) / (r * r), p.direction * p.angular_speed, 1e-12);
    EXPECT_DOUBLE_EQ(v.y(), -p.alpha * x.y());
    EXPECT_EQ(g.PlanarVelocity(Eigen::Vector2d(x.x(), x.z())), vp);
  }
}

TEST_P(BaseSystemCases, PlanarJacobianMatchesFiniteDifferences) {
  const BaseSystem g(GetParam());
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> uni(-3.0, 3.0);
  const double h = 1e-6;
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector2d p(uni(rng), uni(rng));
    Eigen::Matrix2d fd;
    for (int j = 0; j < 2; ++j) {
      const Eigen::Vector2d e = h * Eigen::Vector2d::Unit(j);
      fd.col(j) = (g.PlanarVelocity(p + e) - g.PlanarVelocity(p - e)) / (2 * h);
    }
    const Eigen::Matrix2d J = g.PlanarJacobian(p);
    EXPECT_LT((J - fd).cwiseAbs().maxCoeff(), 1e-8 * (1.0 + J.cwiseAbs().maxCoeff())) << p.transpose();
  }
}

TEST_P(BaseSystemCases, CycleIsInvariantAndTracedInItsDirection) {
  const BaseSystemParams& p = GetParam();
  const BaseSystem g(p);
  const int n = 64;
  const Eigen::Matrix2Xd c = g.SampleCycle(n);
  ASSERT_EQ(c.cols(), n);
  EXPECT_LT((c.col(0) - g.CyclePoint(0.0)).norm(), 1e-15);
  double twice_area = 0.0;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d d = c.col(k) - p.centre;
    EXPECT_NEAR(d.norm(), p.radius, 1e-12);
    // On the cycle the flow is tangent, with speed R * angular_speed.
    const Eigen::Vector2d v = g.PlanarVelocity(c.col(k));
    EXPECT_NEAR(v.dot(d), 0.0, 1e-12 * p.radius);
    EXPECT_NEAR(v.norm(), p.radius * p.angular_speed, 1e-12);
    const Eigen::Vector2d a = c.col(k), b = c.col((k + 1) % n);
    twice_area += (a - p.centre).x() * (b - p.centre).y() - (b - p.centre).x() * (a - p.centre).y();
    // Consecutive samples follow the flow: the velocity points towards the next sample.
    EXPECT_GT(v.dot(b - a), 0.0);
  }
  EXPECT_EQ(twice_area > 0.0, p.direction > 0);
}

TEST_P(BaseSystemCases, AnalyticMultipliers) {
  const BaseSystemParams& p = GetParam();
  const FloquetMultipliers m = BaseSystem(p).AnalyticMultipliers();
  const double T = 2.0 * kPi / p.angular_speed;
  EXPECT_DOUBLE_EQ(p.Period(), T);
  EXPECT_EQ(m.tangential, 1.0);
  EXPECT_DOUBLE_EQ(m.radial, std::exp(-2.0 * p.mu * T));
  EXPECT_DOUBLE_EQ(m.normal, std::exp(-p.alpha * T));
  // The radial rate is the derivative of r' = mu (1 - r^2/R^2) r at r = R.
  const BaseSystem g(p);
  const Eigen::Vector2d e = (g.CyclePoint(0.3) - p.centre).normalized();
  EXPECT_NEAR(e.dot(g.PlanarJacobian(g.CyclePoint(0.3)) * e), -2.0 * p.mu, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(
    Params, BaseSystemCases,
    ::testing::Values(BaseSystemParams(),
                      Params(0.5, 2.0, 1.7, Eigen::Vector2d(0.3, -1.2), 1.5, -1),
                      Params(3.0, 0.2, 0.25, Eigen::Vector2d(-2.0, 4.0), 0.7, 1)));

TEST(BaseSystem, RejectsInvalidParameters) {
  const auto invalid = [](auto mutate) {
    BaseSystemParams p;
    mutate(p);
    std::string why;
    EXPECT_FALSE(p.IsValid(&why));
    EXPECT_FALSE(why.empty());
    EXPECT_THROW(BaseSystem{p}, InputError);
  };
  invalid([](BaseSystemParams& p) { p.mu = 0.0; });
  invalid([](BaseSystemParams& p) { p.alpha = -1.0; });
  invalid([](BaseSystemParams& p) { p.radius = std::nan(""); });
  invalid([](BaseSystemParams& p) { p.angular_speed = INFINITY; });
  invalid([](BaseSystemParams& p) { p.direction = 0; });
  invalid([](BaseSystemParams& p) { p.centre.x() = INFINITY; });
  std::string why = "stale";
  EXPECT_TRUE(BaseSystemParams().IsValid(&why));
  EXPECT_TRUE(why.empty());
  EXPECT_THROW(BaseSystem().SampleCycle(0), InputError);
}

}  // namespace
}  // namespace sddt
