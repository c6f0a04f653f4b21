// The learned policy: its definition f(F(y)) = J_F(y) g(y), the identity model, batched vs
// single-point paths, world vs surface frame, the learned limit cycle, the exact Jacobian against
// finite differences, workspace compatibility, and that the single-point query (with or without
// the Jacobian) allocates nothing.
//
// Allocation checks: EIGEN_RUNTIME_NO_MALLOC (defined before Eigen is included) catches Eigen
// allocations inlined into this file. The library itself is compiled without it (and eigen_assert
// is off under NDEBUG), so every heap allocation in the process is also counted by interposing
// malloc (not under AddressSanitizer, which owns malloc).
#define EIGEN_RUNTIME_NO_MALLOC
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sddt/policy.hpp"
#include "testing/architectures.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "sddt/error.hpp"

#if defined(__SANITIZE_ADDRESS__)
#define SDDT_COUNT_MALLOC 0
#else
#define SDDT_COUNT_MALLOC 1
#endif

#if SDDT_COUNT_MALLOC
namespace {
std::atomic<long> g_heap_allocations{0};
thread_local bool g_count_heap = false;
}  // namespace
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t n, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* malloc(std::size_t size) {
  if (g_count_heap) ++g_heap_allocations;
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) {
  if (g_count_heap) ++g_heap_allocations;
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) {
  if (g_count_heap) ++g_heap_allocations;
  return __libc_realloc(p, size);
}
}
#endif

namespace sddt {
namespace {

InnArchitecture SmallArchitecture() {
  InnArchitecture a;
  a.blocks = 4;
  a.width = 16;
  a.fourier_frequencies = 2;
  return a;
}

Model RandomModel(std::uint64_t seed, const InnArchitecture& arch = SmallArchitecture(),
                  double output_scale = 0.3) {
  Model model = Model::Identity(1.5, Eigen::Vector2d(0.5, -0.2), arch);
  CouplingInn inn(arch);
  inn.Initialise(seed, output_scale);
  model.parameters = inn.parameters();
  model.base.mu = 0.7;
  model.base.alpha = 1.3;
  return model;
}

Eigen::Matrix3Xd RandomPoints(int n, double half_width, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(-half_width, half_width);
  Eigen::Matrix3Xd p(3, n);
  for (int k = 0; k < n; ++k) p.col(k) << uni(rng), uni(rng), uni(rng);
  return p;
}

TEST(Policy, IdentityModelIsTheBaseSystemInSketchUnits) {
  const Policy policy(Model::Identity(2.0, Eigen::Vector2d(1.0, 1.0)));
  BaseSystemParams sketch_base;
  sketch_base.radius = 2.0;
  sketch_base.centre = Eigen::Vector2d(1.0, 1.0);
  const BaseSystem g(sketch_base);
  PolicyWorkspace ws = policy.MakeWorkspace();
  const Eigen::Matrix3Xd p = RandomPoints(100, 4.0, 1);
  for (int k = 0; k < p.cols(); ++k) {
    const Eigen::Vector3d expected = g.Velocity(p.col(k));
    EXPECT_LT((policy.Velocity(p.col(k), ws) - expected).norm(), 1e-12 * (1 + expected.norm()));
  }
}

TEST(Policy, IsThePushForwardOfTheBaseSystem) {
  // f(F(y)) = J_F(y) g(y) in normalised coordinates, with a non-trivial random INN.
  const Policy policy(RandomModel(3));
  PolicyWorkspace ws = policy.MakeWorkspace();
  InnWorkspace inn_ws = policy.inn().MakeWorkspace();
  const Eigen::Matrix3Xd y = RandomPoints(100, 2.0, 2);
  double max_displacement = 0.0;
  for (int k = 0; k < y.cols(); ++k) {
    Eigen::Matrix2d J;
    const Eigen::Vector2d x =
        policy.inn().ForwardPoint(Eigen::Vector2d(y(0, k), y(2, k)), &J, inn_ws);
    max_displacement = std::max(max_displacement, (x - Eigen::Vector2d(y(0, k), y(2, k))).norm());
    const Eigen::Vector2d expected =
        J * policy.base().PlanarVelocity(Eigen::Vector2d(y(0, k), y(2, k)));
    const Eigen::Vector3d v = policy.NormalisedVelocity(Eigen::Vector3d(x.x(), y(1, k), x.y()), ws);
    EXPECT_LT((Eigen::Vector2d(v.x(), v.z()) - expected).norm(), 1e-9 * (1 + expected.norm()));
    EXPECT_DOUBLE_EQ(v.y(), -1.3 * y(1, k));
  }
  EXPECT_GT(max_displacement, 0.05) << "the random INN should not be close to the identity";
}

TEST(Policy, SketchUnitsScaleTheNormalisedVelocity) {
  const Policy policy(RandomModel(4));
  PolicyWorkspace ws = policy.MakeWorkspace();
  const Eigen::Matrix3Xd p = RandomPoints(50, 3.0, 3);
  for (int k = 0; k < p.cols(); ++k) {
    const Eigen::Vector3d u = policy.SurfaceToNormalised(p.col(k));
    EXPECT_LT((policy.NormalisedToSurface(u) - p.col(k)).norm(), 1e-14);
    EXPECT_LT((policy.Velocity(p.col(k), ws) - 1.5 * policy.NormalisedVelocity(u, ws)).norm(),
              1e-12);
  }
}

TEST(Policy, BatchedVelocityMatchesSinglePoint) {
  const Policy policy(RandomModel(5));
  PolicyWorkspace ws = policy.MakeWorkspace();
  const Eigen::Matrix3Xd p = RandomPoints(300, 3.0, 4);
  const Eigen::Matrix3Xd v = policy.Velocity(p);
  ASSERT_EQ(v.cols(), p.cols());
  for (int k = 0; k < p.cols(); ++k) {
    const Eigen::Vector3d single = policy.Velocity(p.col(k), ws);
    // The batched path runs the fast kernels (an inverse, then a forward pass carrying the base
    // velocity as its tangent), which agree with the single-point reference to rounding.
    EXPECT_LT((v.col(k) - single).norm(), 1e-10 * (1 + single.norm())) << k;
  }
}

TEST(Policy, WorldFrameIsTheRotatedSurfaceFrame) {
  Model model = RandomModel(6);
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  const Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
  model.X_WS = Eigen::Isometry3d::Identity();
  model.X_WS.linear() = q.normalized().toRotationMatrix();
  model.X_WS.translation() = Eigen::Vector3d(0.3, -2.0, 1.1);
  const Policy policy(model);
  PolicyWorkspace ws = policy.MakeWorkspace();
  const Eigen::Matrix3Xd p_S = RandomPoints(50, 3.0, 5);
  for (int k = 0; k < p_S.cols(); ++k) {
    const Eigen::Vector3d p_W = model.X_WS * Eigen::Vector3d(p_S.col(k));
    const Eigen::Vector3d v_W = policy.VelocityWorld(p_W, ws);
    Eigen::Matrix3d J_S;
    const Eigen::Vector3d v_S = policy.Velocity(p_S.col(k), ws, &J_S);
    // p_S -> p_W -> p_S loses a few ulps of p, which the policy's Jacobian amplifies (|J| reaches
    // 1e7 on this bent network): rounding of the point times |J|, and of the velocity itself.
    const double tolerance = 1e-12 * (1 + v_S.norm()) +
                             64 * std::numeric_limits<double>::epsilon() * J_S.norm() *
                                 (1 + p_S.col(k).norm());
    EXPECT_LT((v_W - model.X_WS.linear() * v_S).norm(), tolerance) << k;
    EXPECT_NEAR(v_W.norm(), v_S.norm(), tolerance) << k;
  }
}

TEST(Policy, LimitCycleIsTheImageOfTheBaseCycle) {
  const Policy identity(Model::Identity(2.0, Eigen::Vector2d(1.0, 1.0)));
  const Eigen::Matrix2Xd circle = identity.LimitCycle(100);
  ASSERT_EQ(circle.cols(), 100);
  for (int k = 0; k < circle.cols(); ++k) {
    EXPECT_NEAR((circle.col(k) - Eigen::Vector2d(1.0, 1.0)).norm(), 2.0, 1e-12);
  }
  EXPECT_LT((circle.col(0) - Eigen::Vector2d(3.0, 1.0)).norm(), 1e-12);

  const Policy policy(RandomModel(8));
  const Eigen::Matrix2Xd cycle = policy.LimitCycle(64);
  const Eigen::Matrix2Xd expected = policy.inn().Forward(policy.base().SampleCycle(64));
  PolicyWorkspace ws = policy.MakeWorkspace();
  for (int k = 0; k < cycle.cols(); ++k) {
    EXPECT_LT((policy.model().normalisation.ToNormalised(cycle.col(k)) - expected.col(k)).norm(),
              1e-12);
    // On the learned cycle the policy does not leave the surface and does not stop.
    const Eigen::Vector3d v = policy.Velocity(Eigen::Vector3d(cycle(0, k), 0.0, cycle(1, k)), ws);
    EXPECT_EQ(v.y(), 0.0);
    EXPECT_GT(v.norm(), 1e-3);
  }
}

TEST(Policy, FiniteFarFromTheCycle) {
  const Policy policy(RandomModel(9));
  PolicyWorkspace ws = policy.MakeWorkspace();
  for (double r : {1e2, 1e4, 1e6}) {
    for (int i = 0; i < 8; ++i) {
      const double a = 0.7 * i;
      const Eigen::Vector3d p(r * std::cos(a), r * 0.5, r * std::sin(a));
      EXPECT_TRUE(policy.Velocity(p, ws).allFinite()) << r;
      EXPECT_TRUE(policy.Velocity(Eigen::Matrix3Xd(p)).allFinite()) << r;
    }
  }
}

// Fourth-order central differences of a 3D field, column i = d field / d p_i: the random Fourier
// models are curved enough that the second-order stencil's h^2 error would dominate.
template <typename Field>
Eigen::Matrix3d CentralDifferences(const Field& field, const Eigen::Vector3d& p, double h) {
  Eigen::Matrix3d fd;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d dp = h * Eigen::Vector3d::Unit(i);
    fd.col(i) = (8.0 * (field(p + dp) - field(p - dp)) - (field(p + 2.0 * dp) - field(p - 2.0 * dp))) /
                (12.0 * h);
  }
  return fd;
}

TEST(Policy, IdentityModelJacobianIsTheBaseSystemJacobian) {
  const Policy policy(Model::Identity(2.0, Eigen::Vector2d(1.0, 1.0)));
  PolicyWorkspace ws = policy.MakeWorkspace();
  const Eigen::Matrix3Xd p = RandomPoints(50, 4.0, 11);
  for (int k = 0; k < p.cols(); ++k) {
    const Eigen::Vector3d u = policy.SurfaceToNormalised(p.col(k));
    const Eigen::Matrix2d Dg = policy.base().PlanarJacobian(Eigen::Vector2d(u.x(), u.z()));
    Eigen::Matrix3d expected;
    expected << Dg(0, 0), 0.0, Dg(0, 1), 0.0, -1.0, 0.0, Dg(1, 0), 0.0, Dg(1, 1);
    Eigen::Matrix3d J;
    policy.Velocity(p.col(k), ws, &J);
    EXPECT_LT((J - expected).cwiseAbs().maxCoeff(), 1e-13 * (1 + expected.norm())) << k;
  }
}

struct JacobianCase {
  const char* name;
  InnArchitecture architecture;
  double output_scale;
};

using sddt::testing::Arch;

class PolicyJacobian : public ::testing::TestWithParam<JacobianCase> {};

// Df against central differences in all three frames, on a strongly bent random-weight model. The
// tolerance is far below the size of either term of d/dy (J_F g) = (d/dy J_F) g + J_F Dg: dropping
// one (checked below) misses by orders of magnitude more than it allows.
TEST_P(PolicyJacobian, MatchesCentralDifferencesInEveryFrame) {
  Model model = RandomModel(21, GetParam().architecture, GetParam().output_scale);
  std::mt19937 rng(13);
  std::normal_distribution<double> normal;
  model.X_WS = Eigen::Isometry3d::Identity();
  model.X_WS.linear() =
      Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng)).normalized()
          .toRotationMatrix();
  model.X_WS.translation() = Eigen::Vector3d(1.0, -0.5, 2.0);
  const Policy policy(model);
  PolicyWorkspace ws = policy.MakeWorkspace();
  InnWorkspace inn_ws = policy.inn().MakeWorkspace();
  const double scale = model.normalisation.scale;
  // Points around the learned cycle (normalised radius <~ 1.5) and off the surface.
  const Eigen::Matrix3Xd u = RandomPoints(40, 1.5, 12);
  const double h = 1e-4;  // normalised units
  double worst_without_curvature = 0.0, worst_without_base = 0.0, largest = 0.0;
  for (int k = 0; k < u.cols(); ++k) {
    const Eigen::Vector3d u_k = u.col(k);
    auto tolerance = [](const Eigen::Matrix3d& fd) {
      return 1e-6 * std::max(1.0, fd.cwiseAbs().maxCoeff());
    };
    // Normalised coordinates.
    Eigen::Matrix3d J_u;
    const Eigen::Vector3d v_u = policy.NormalisedVelocity(u_k, ws, &J_u);
    EXPECT_EQ(v_u, policy.NormalisedVelocity(u_k, ws)) << "the Jacobian changed the velocity";
    const Eigen::Matrix3d fd_u = CentralDifferences(
        [&](const Eigen::Vector3d& q) { return policy.NormalisedVelocity(q, ws); }, u_k, h);
    EXPECT_LT((J_u - fd_u).cwiseAbs().maxCoeff(), tolerance(fd_u)) << "point " << k;
    largest = std::max(largest, fd_u.cwiseAbs().maxCoeff());

    // Surface frame, sketch units.
    const Eigen::Vector3d p_S = policy.NormalisedToSurface(u_k);
    Eigen::Matrix3d J_S;
    policy.Velocity(p_S, ws, &J_S);
    const Eigen::Matrix3d fd_S = CentralDifferences(
        [&](const Eigen::Vector3d& q) { return policy.Velocity(q, ws); }, p_S, h * scale);
    EXPECT_LT((J_S - fd_S).cwiseAbs().maxCoeff(), tolerance(fd_S)) << "point " << k;

    // World frame.
    const Eigen::Vector3d p_W = model.X_WS * p_S;
    Eigen::Matrix3d J_W;
    policy.VelocityWorld(p_W, ws, &J_W);
    const Eigen::Matrix3d fd_W = CentralDifferences(
        [&](const Eigen::Vector3d& q) { return policy.VelocityWorld(q, ws); }, p_W, h * scale);
    EXPECT_LT((J_W - fd_W).cwiseAbs().maxCoeff(), tolerance(fd_W)) << "point " << k;

    // The two terms of the planar Jacobian, each alone, are far from the differences.
    Eigen::Vector2d y;
    Eigen::Matrix2d J_F, J_F_inv;
    Hessians2 H;
    policy.inn().InverseWithJacobian(Eigen::Vector2d(u_k.x(), u_k.z()), &y, &J_F, inn_ws, &H,
                                     &J_F_inv);
    const Eigen::Matrix2d curvature_term =
        JacobianTimesVectorDerivative(H, policy.base().PlanarVelocity(y)) * J_F_inv;
    const Eigen::Matrix2d base_term = J_F * policy.base().PlanarJacobian(y) * J_F_inv;
    Eigen::Matrix2d fd_planar;
    fd_planar << fd_u(0, 0), fd_u(0, 2), fd_u(2, 0), fd_u(2, 2);
    worst_without_curvature = std::max(
        worst_without_curvature, (base_term - fd_planar).cwiseAbs().maxCoeff() / tolerance(fd_u));
    worst_without_base = std::max(
        worst_without_base, (curvature_term - fd_planar).cwiseAbs().maxCoeff() / tolerance(fd_u));
  }
  EXPECT_GT(largest, 3.0) << "the random model should have a Jacobian well away from the base's";
  EXPECT_GT(worst_without_curvature, 1e3) << "the test would pass without d/dy J_F";
  EXPECT_GT(worst_without_base, 1e3) << "the test would pass without J_F Dg";
}

INSTANTIATE_TEST_SUITE_P(
    Architectures, PolicyJacobian,
    ::testing::Values(JacobianCase{"tanh_plain", Arch(3, 8, 1, 0, Activation::kTanh), 0.4},
                      JacobianCase{"tanh_deep", Arch(4, 6, 3, 0, Activation::kTanh), 0.4},
                      JacobianCase{"silu_fourier", Arch(3, 8, 2, 4, Activation::kSilu), 0.15},
                      JacobianCase{"silu_plain", Arch(4, 16, 2, 0, Activation::kSilu), 0.3},
                      JacobianCase{"default", InnArchitecture(), 0.1}),
    [](const ::testing::TestParamInfo<JacobianCase>& param_info) {
      return std::string(param_info.param.name);
    });

TEST(Policy, WorkspaceCompatibility) {
  const Policy policy(RandomModel(12));
  EXPECT_TRUE(policy.IsCompatible(policy.MakeWorkspace()));
  // The same shape from another seed and another number of blocks: the same scratch.
  InnArchitecture more_blocks = SmallArchitecture();
  more_blocks.blocks = 7;
  EXPECT_TRUE(policy.IsCompatible(Policy(RandomModel(13, more_blocks)).MakeWorkspace()));
  // Another width, depth or feature count is refused, and so is an empty workspace.
  for (int change = 0; change < 3; ++change) {
    InnArchitecture other = SmallArchitecture();
    if (change == 0) other.width += 1;
    if (change == 1) other.depth += 1;
    if (change == 2) other.fourier_frequencies += 1;
    const Policy different(RandomModel(14, other));
    EXPECT_FALSE(policy.IsCompatible(different.MakeWorkspace())) << change;
    EXPECT_FALSE(different.IsCompatible(policy.MakeWorkspace())) << change;
  }
  EXPECT_FALSE(policy.IsCompatible(PolicyWorkspace{}));
  // A workspace resized by hand after it was made is refused too.
  PolicyWorkspace tampered = policy.MakeWorkspace();
  tampered.inn.post.back().resize(3);
  EXPECT_FALSE(policy.IsCompatible(tampered));
}

TEST(Policy, RejectsAnInvalidModel) {
  Model model = Model::Identity(1.0);
  model.parameters.conservativeResize(model.parameters.size() - 1);
  EXPECT_THROW(Policy{model}, InputError);
  model = Model::Identity(1.0);
  model.normalisation.scale = 0.0;
  EXPECT_THROW(Policy{model}, InputError);
  model = Model::Identity(1.0);
  model.X_WS.linear()(0, 0) = 2.0;
  EXPECT_THROW(Policy{model}, InputError);
}

TEST(Policy, SinglePointVelocityAllocatesNothing) {
  const Policy policy(RandomModel(10, InnArchitecture()));  // the default architecture
  PolicyWorkspace ws = policy.MakeWorkspace();
  const Eigen::Vector3d p(0.4, 0.2, -0.9);
  Eigen::Vector3d v_S = Eigen::Vector3d::Zero(), v_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_J = Eigen::Vector3d::Zero(), v_WJ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d J_S = Eigen::Matrix3d::Zero(), J_W = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d J_u = Eigen::Matrix3d::Zero();
  const Eigen::Vector3d v_expected = policy.Velocity(p, ws);
  static_assert(noexcept(policy.Velocity(p, ws, &J_S)) && noexcept(policy.VelocityWorld(p, ws, &J_W)),
                "the control-loop queries throw nothing, with or without the Jacobian");
  Eigen::internal::set_is_malloc_allowed(false);
#if SDDT_COUNT_MALLOC
  const long before = g_heap_allocations.load();
  g_count_heap = true;
#endif
  for (int i = 0; i < 10; ++i) {
    v_S = policy.Velocity(p, ws);
    v_W = policy.VelocityWorld(p, ws);
    // The same queries with the Jacobian requested.
    v_J = policy.Velocity(p, ws, &J_S);
    v_WJ = policy.VelocityWorld(p, ws, &J_W);
    policy.NormalisedVelocity(p, ws, &J_u);
  }
#if SDDT_COUNT_MALLOC
  g_count_heap = false;
  const long allocations = g_heap_allocations.load() - before;
#endif
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(v_S, v_expected);
  EXPECT_EQ(v_J, v_expected);
  EXPECT_EQ(v_WJ, v_W);
  EXPECT_TRUE(v_W.allFinite());
  EXPECT_TRUE(J_S.allFinite() && J_W.allFinite() && J_u.allFinite());
  EXPECT_GT(J_S.norm(), 0.0);
#if SDDT_COUNT_MALLOC
  EXPECT_EQ(allocations, 0) << "Policy::Velocity allocated on the heap";
  // The counter works: a dynamic Eigen vector does allocate.
  g_count_heap = true;
  Eigen::VectorXd scratch(100);
  g_count_heap = false;
  EXPECT_GE(g_heap_allocations.load() - before, 1);
  scratch.setZero();
#else
  GTEST_LOG_(INFO) << "malloc counting is off under AddressSanitizer";
#endif
}

}  // namespace
}  // namespace sddt
