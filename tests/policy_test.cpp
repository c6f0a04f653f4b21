// The learned policy: its definition f(F(y)) = J_F(y) g(y), the identity model, batched vs
// single-point paths, world vs surface frame, the learned limit cycle, and that the single-point
// query allocates nothing.
//
// Allocation checks: EIGEN_RUNTIME_NO_MALLOC (defined before Eigen is included) catches Eigen
// allocations inlined into this file. The library itself is compiled without it (and eigen_assert
// is off under NDEBUG), so every heap allocation in the process is also counted by interposing
// malloc (not under AddressSanitizer, which owns malloc).
#define EIGEN_RUNTIME_NO_MALLOC
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sddt/policy.hpp"

#include <atomic>
#include <cmath>
#include <cstdlib>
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
  inn.Initialize(seed, output_scale);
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
    EXPECT_LT((v.col(k) - single).norm(), 1e-11 * (1 + single.norm())) << k;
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
    const Eigen::Vector3d v_S = policy.Velocity(p_S.col(k), ws);
    // p_S -> p_W -> p_S loses a few ulps, which the policy's Jacobian amplifies.
    EXPECT_LT((v_W - model.X_WS.linear() * v_S).norm(), 1e-10 * (1 + v_S.norm()));
    EXPECT_NEAR(v_W.norm(), v_S.norm(), 1e-10 * (1 + v_S.norm()));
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
  const Eigen::Vector3d v_expected = policy.Velocity(p, ws);
  Eigen::internal::set_is_malloc_allowed(false);
#if SDDT_COUNT_MALLOC
  const long before = g_heap_allocations.load();
  g_count_heap = true;
#endif
  for (int i = 0; i < 10; ++i) {
    v_S = policy.Velocity(p, ws);
    v_W = policy.VelocityWorld(p, ws);
  }
#if SDDT_COUNT_MALLOC
  g_count_heap = false;
  const long allocations = g_heap_allocations.load() - before;
#endif
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(v_S, v_expected);
  EXPECT_TRUE(v_W.allFinite());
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
