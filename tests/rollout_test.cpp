// Rollouts: the base system against its closed-form solution, conjugacy of the learned flow with
// the base flow, convergence onto the learned limit cycle, frames, and non-finite states.
#include "sddt/rollout.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "sddt/error.hpp"
#include "testing/base_params.hpp"

namespace sddt {
namespace {

InnArchitecture SmallArchitecture() {
  InnArchitecture a;
  a.blocks = 4;
  a.width = 16;
  // No Fourier features: their random draws make F^-1 stretch parts of the box far out, where the
  // cubic base field is stiff and explicit steps need to be tiny.
  a.fourier_frequencies = 0;
  return a;
}

Model RandomModel(std::uint64_t seed, double output_scale = 0.3) {
  Model model = Model::Identity(1.5, Eigen::Vector2d(0.5, -0.2), SmallArchitecture());
  CouplingInn inn(model.architecture);
  inn.Initialise(seed, output_scale);
  model.parameters = inn.parameters();
  model.base.mu = 0.8;
  model.base.alpha = 1.2;
  model.base.angular_speed = 1.3;
  return model;
}

// Closed form of the base system: s = r^2 solves the logistic s' = 2 mu s (1 - s / R^2).
Eigen::Vector3d BaseSolution(const BaseSystemParams& p, const Eigen::Vector3d& x0, double t) {
  const Eigen::Vector2d d0(x0.x() - p.centre.x(), x0.z() - p.centre.y());
  const double R2 = p.radius * p.radius;
  const double s0 = d0.squaredNorm();
  const double s = R2 / (1.0 + (R2 / s0 - 1.0) * std::exp(-2.0 * p.mu * t));
  const double phi = std::atan2(d0.y(), d0.x()) + p.direction * p.angular_speed * t;
  const double r = std::sqrt(s);
  return Eigen::Vector3d(p.centre.x() + r * std::cos(phi), x0.y() * std::exp(-p.alpha * t),
                         p.centre.y() + r * std::sin(phi));
}

VectorField FieldOf(const BaseSystem& g) {
  return [&g](const Eigen::Vector3d& x) { return g.Velocity(x); };
}

// Distance from a point to a closed polyline (columns, last joined to first).
double DistanceToClosedPolyline(const Eigen::Vector2d& p, const Eigen::Matrix2Xd& poly) {
  double best = INFINITY;
  for (Eigen::Index k = 0; k < poly.cols(); ++k) {
    const Eigen::Vector2d a = poly.col(k), b = poly.col((k + 1) % poly.cols());
    const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * (b - a) - p).norm());
  }
  return best;
}

TEST(Rollout, BaseSystemMatchesItsClosedForm) {
  const BaseSystemParams p = testing::SkewedBaseParams();
  const BaseSystem g(p);
  Eigen::Matrix3Xd starts(3, 3);
  starts << 0.25, 2.0, -1.0, 0.7, -0.4, 0.0, -0.2, 1.5, -2.0;
  for (auto method : {RolloutOptions::Method::kRk4, RolloutOptions::Method::kDopri5}) {
    RolloutOptions options;
    options.duration = 6.0;
    options.dt = 0.01;
    options.method = method;
    options.abs_tol = options.rel_tol = 1e-11;
    const std::vector<Trajectory> trajectories = Rollout(FieldOf(g), starts, options);
    ASSERT_EQ(trajectories.size(), 3u);
    for (int j = 0; j < 3; ++j) {
      const Trajectory& tr = trajectories[static_cast<std::size_t>(j)];
      ASSERT_EQ(tr.t.size(), 601);
      ASSERT_EQ(tr.x.cols(), 601);
      EXPECT_EQ(tr.t[0], 0.0);
      EXPECT_EQ(tr.t[600], 6.0);
      EXPECT_EQ(Eigen::Vector3d(tr.x.col(0)), Eigen::Vector3d(starts.col(j)));
      double max_error = 0.0;
      for (Eigen::Index k = 0; k < tr.t.size(); ++k) {
        max_error =
            std::max(max_error, (tr.x.col(k) - BaseSolution(p, starts.col(j), tr.t[k])).norm());
      }
      EXPECT_LT(max_error, 1e-8) << ToString(method) << " trajectory " << j;
    }
  }
}

TEST(Rollout, TimeGridEndsExactlyAtTheDuration) {
  const BaseSystem g;
  RolloutOptions options;
  options.duration = 1.005;
  options.dt = 0.01;
  for (auto method : {RolloutOptions::Method::kRk4, RolloutOptions::Method::kDopri5}) {
    options.method = method;
    const Trajectory tr =
        Rollout(FieldOf(g), Eigen::Matrix3Xd(Eigen::Vector3d(2, 1, 0)), options)[0];
    ASSERT_EQ(tr.t.size(), 102);
    EXPECT_EQ(tr.t[101], 1.005);
    EXPECT_NEAR(tr.t[100], 1.0, 1e-15);
    EXPECT_LT((tr.x.col(101) - BaseSolution(g.params(), Eigen::Vector3d(2, 1, 0), 1.005)).norm(),
              1e-7);
  }
}

class Conjugacy : public ::testing::TestWithParam<int> {};

TEST_P(Conjugacy, LearnedFlowIsTheImageOfTheBaseFlow) {
  // phi_f(t, F(y0)) = F(phi_g(t, y0)): the trajectory of f from F(y0) stays on the image of the
  // base trajectory, in sketch units through the normalisation.
  const Policy policy(RandomModel(static_cast<std::uint64_t>(GetParam())));
  std::mt19937 rng(static_cast<unsigned>(GetParam()));
  std::uniform_real_distribution<double> uni(-1.8, 1.8);
  Eigen::Matrix3Xd y0(3, 4);
  for (int j = 0; j < 4; ++j) y0.col(j) << uni(rng), uni(rng), uni(rng);
  y0.col(0) << 0.05, 0.3, -0.02;  // near the unstable centre: a long, sensitive transient
  Eigen::Matrix3Xd x0(3, 4);
  for (int j = 0; j < 4; ++j) {
    const Eigen::Matrix2Xd Fy = policy.inn().Forward(Eigen::Vector2d(y0(0, j), y0(2, j)));
    x0.col(j) = policy.NormalisedToSurface(Eigen::Vector3d(Fy(0, 0), y0(1, j), Fy(1, 0)));
  }
  RolloutOptions options;
  options.duration = 10.0;
  options.dt = 0.05;
  options.method = RolloutOptions::Method::kDopri5;
  options.abs_tol = options.rel_tol = 1e-12;
  const std::vector<Trajectory> base = Rollout(FieldOf(policy.base()), y0, options);
  const std::vector<Trajectory> learned = Rollout(policy, x0, options);
  double max_error = 0.0, max_displacement = 0.0;
  for (int j = 0; j < 4; ++j) {
    const Trajectory& b = base[static_cast<std::size_t>(j)];
    const Trajectory& l = learned[static_cast<std::size_t>(j)];
    Eigen::Matrix2Xd planar(2, b.x.cols());
    planar.row(0) = b.x.row(0);
    planar.row(1) = b.x.row(2);
    const Eigen::Matrix2Xd mapped = policy.inn().Forward(planar);
    for (Eigen::Index k = 0; k < b.x.cols(); ++k) {
      const Eigen::Vector3d expected =
          policy.NormalisedToSurface(Eigen::Vector3d(mapped(0, k), b.x(1, k), mapped(1, k)));
      max_error = std::max(max_error, (l.x.col(k) - expected).norm());
      max_displacement =
          std::max(max_displacement,
                   (expected - policy.NormalisedToSurface(Eigen::Vector3d(b.x.col(k)))).norm());
    }
  }
  EXPECT_LT(max_error, 1e-6);
  EXPECT_GT(max_displacement, 0.05) << "the INN should not be close to the identity";
}

INSTANTIATE_TEST_SUITE_P(Seeds, Conjugacy, ::testing::Values(1, 2, 3));

TEST(Rollout, RandomStartsConvergeToTheLearnedCycle) {
  const Policy policy(RandomModel(21));
  const Eigen::Matrix2Xd cycle = policy.LimitCycle(4096);
  const Eigen::Vector2d lo = cycle.rowwise().minCoeff(), hi = cycle.rowwise().maxCoeff();
  const Eigen::Vector2d mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
  // A box twice the cycle's bounding box, and up to a cycle's size off the surface.
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const int n = 100;
  Eigen::Matrix3Xd starts(3, n);
  for (int j = 0; j < n; ++j) {
    starts.col(j) << mid.x() + 2.0 * half.x() * uni(rng), half.maxCoeff() * uni(rng),
        mid.y() + 2.0 * half.y() * uni(rng);
  }
  RolloutOptions options;
  options.duration = 30.0;
  options.dt = 1.0;
  options.method = RolloutOptions::Method::kDopri5;
  options.abs_tol = options.rel_tol = 1e-8;
  const std::vector<Trajectory> trajectories = Rollout(policy, starts, options);
  double initial_max = 0.0;
  for (int j = 0; j < n; ++j) {
    const Trajectory& tr = trajectories[static_cast<std::size_t>(j)];
    initial_max = std::max(
        initial_max, DistanceToClosedPolyline(Eigen::Vector2d(starts(0, j), starts(2, j)), cycle));
    const Eigen::Vector3d end = tr.x.col(tr.x.cols() - 1);
    EXPECT_LT(DistanceToClosedPolyline(Eigen::Vector2d(end.x(), end.z()), cycle), 1e-3)
        << "start " << starts.col(j).transpose();
    EXPECT_LT(std::abs(end.y()), 1e-9);
  }
  EXPECT_GT(initial_max, 0.3) << "the starts should not all begin near the cycle";
}

TEST(Rollout, WorldRolloutIsTheSurfaceRolloutSeenFromTheWorld) {
  Model model = RandomModel(5);
  model.X_WS = Eigen::Isometry3d::Identity();
  model.X_WS.linear() =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, -0.5).normalized()).toRotationMatrix();
  model.X_WS.translation() = Eigen::Vector3d(1.0, -0.5, 2.0);
  const Policy policy(model);
  Eigen::Matrix3Xd starts_S(3, 2);
  starts_S << 0.3, -1.0, 0.5, 0.2, 1.2, 0.4;
  RolloutOptions options;
  options.duration = 3.0;
  const std::vector<Trajectory> surface = Rollout(policy, starts_S, options);
  options.world = true;
  const std::vector<Trajectory> world = Rollout(policy, model.X_WS * starts_S, options);
  // And against integrating VelocityWorld directly.
  PolicyWorkspace ws = policy.MakeWorkspace();
  options.world = false;
  const std::vector<Trajectory> direct =
      Rollout([&](const Eigen::Vector3d& p_W) { return policy.VelocityWorld(p_W, ws); },
              model.X_WS * starts_S, options);
  for (std::size_t j = 0; j < 2; ++j) {
    EXPECT_LT((world[j].x - model.X_WS * surface[j].x).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((world[j].x - direct[j].x).cwiseAbs().maxCoeff(), 1e-9);
  }
  EXPECT_THROW(Rollout(FieldOf(policy.base()), starts_S,
                       [] {
                         RolloutOptions o;
                         o.duration = 1.0;
                         o.world = true;
                         return o;
                       }()),
               InputError);
}

TEST(Rollout, Rk4AndDormandPrinceAgree) {
  const Policy policy(RandomModel(7));
  const Eigen::Matrix3Xd starts = Eigen::Vector3d(1.5, 0.5, 1.0);
  RolloutOptions options;
  options.duration = 5.0;
  options.dt = 0.005;
  const Trajectory rk4 = Rollout(policy, starts, options)[0];
  options.method = RolloutOptions::Method::kDopri5;
  options.abs_tol = options.rel_tol = 1e-11;
  const Trajectory dopri = Rollout(policy, starts, options)[0];
  ASSERT_EQ(rk4.t.size(), dopri.t.size());
  EXPECT_LT((rk4.x - dopri.x).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(Rollout, NonFiniteStateStopsWithTheTrajectoryAndTime) {
  // x' = x^4 blows up in finite time (t = 1/3 from x0 = 1); trajectory 0 stays at rest.
  const VectorField blow_up = [](const Eigen::Vector3d& x) {
    return Eigen::Vector3d(x.x() * x.x() * x.x() * x.x(), 0.0, 0.0);
  };
  Eigen::Matrix3Xd starts(3, 2);
  starts << 0.0, 1.0, 0.0, 0.0, 0.0, 0.0;
  for (auto method : {RolloutOptions::Method::kRk4, RolloutOptions::Method::kDopri5}) {
    RolloutOptions options;
    options.duration = 5.0;
    options.dt = 0.1;
    options.method = method;
    try {
      Rollout(blow_up, starts, options);
      ADD_FAILURE() << "expected sddt::Error for " << ToString(method);
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("trajectory 1"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("t = "), std::string::npos) << e.what();
    }
  }
  RolloutOptions options;
  options.duration = 1.0;
  EXPECT_THROW(Rollout(blow_up, Eigen::Matrix3Xd(Eigen::Vector3d(NAN, 0, 0)), options), Error);
}

TEST(Rollout, RejectsInvalidOptions) {
  const BaseSystem g;
  const Eigen::Matrix3Xd start = Eigen::Vector3d(1, 0, 0);
  const auto invalid = [&](auto mutate) {
    RolloutOptions options;
    options.duration = 1.0;
    mutate(options);
    std::string why;
    EXPECT_FALSE(options.IsValid(&why));
    EXPECT_FALSE(why.empty());
    EXPECT_THROW(Rollout(FieldOf(g), start, options), InputError);
  };
  invalid([](RolloutOptions& o) { o.duration = 0.0; });
  invalid([](RolloutOptions& o) { o.duration = NAN; });
  invalid([](RolloutOptions& o) { o.dt = -0.1; });
  invalid([](RolloutOptions& o) { o.dt = 1e-12; });
  invalid([](RolloutOptions& o) {
    o.method = RolloutOptions::Method::kDopri5;
    o.abs_tol = 0.0;
  });
  EXPECT_EQ(RolloutMethodFromString("rk4"), RolloutOptions::Method::kRk4);
  EXPECT_EQ(RolloutMethodFromString("dopri5"), RolloutOptions::Method::kDopri5);
  EXPECT_THROW(RolloutMethodFromString("euler"), InputError);
}

}  // namespace
}  // namespace sddt
