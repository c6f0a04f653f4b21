// Kernels of the learned policy for two or three architecture sizes: one f(x) query (the 1 kHz
// control loop; target <= 5 us for the fit's default architecture), a batch of 1e5 queries, F and
// F^-1 batches, and the per-point parameter Jacobian for 400 points.
//   build-*/bench/policy_bench --benchmark_counters_tabular=true
#include <random>
#include <string>

#include <benchmark/benchmark.h>

#include "sddt/fit.hpp"
#include "sddt/model.hpp"
#include "sddt/policy.hpp"

namespace {

using sddt::InnArchitecture;

// 0: small; 1: InnArchitecture's own default (8 blocks, width 32, depth 2); 2: large; 3: the fit's
// default (FitOptions::DefaultArchitecture, 8 blocks of 13-16-2 tanh); 4: the largest the fit
// grows to for intricate sketches (16 blocks of the same subnets).
InnArchitecture Architecture(int index) {
  InnArchitecture a;
  if (index == 0) {
    a.blocks = 4;
    a.width = 16;
  } else if (index == 2) {
    a.blocks = 12;
    a.width = 64;
    a.fourier_frequencies = 4;
  } else if (index >= 3) {
    a = sddt::FitOptions::DefaultArchitecture();
    if (index == 4) a.blocks = 16;
  }
  return a;
}

sddt::Model RandomModel(int index) {
  const InnArchitecture arch = Architecture(index);
  sddt::Model model = sddt::Model::Identity(1.0, Eigen::Vector2d::Zero(), arch);
  sddt::CouplingInn inn(arch);
  inn.Initialise(1, 0.3);
  model.parameters = inn.parameters();
  return model;
}

Eigen::Matrix3Xd Points3(int n) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(-1.5, 1.5);
  Eigen::Matrix3Xd p(3, n);
  for (int k = 0; k < n; ++k) p.col(k) << uni(rng), uni(rng), uni(rng);
  return p;
}

Eigen::Matrix2Xd Points2(int n) {
  const Eigen::Matrix3Xd p = Points3(n);
  Eigen::Matrix2Xd q(2, n);
  q.row(0) = p.row(0);
  q.row(1) = p.row(2);
  return q;
}

void Label(benchmark::State& state, const InnArchitecture& arch) {
  state.counters["parameters"] = arch.NumParameters();
  state.SetLabel(arch.Describe());
}

void BM_PolicyVelocitySingle(benchmark::State& state) {
  const sddt::Policy policy(RandomModel(static_cast<int>(state.range(0))));
  sddt::PolicyWorkspace ws = policy.MakeWorkspace();
  const Eigen::Matrix3Xd points = Points3(1024);
  Eigen::Index k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(policy.Velocity(points.col(k), ws));
    k = (k + 1) & 1023;
  }
  Label(state, policy.model().architecture);
}
BENCHMARK(BM_PolicyVelocitySingle)->DenseRange(0, 4)->Unit(benchmark::kMicrosecond);

void BM_PolicyVelocityBatch(benchmark::State& state) {
  const sddt::Policy policy(RandomModel(static_cast<int>(state.range(0))));
  const Eigen::Matrix3Xd points = Points3(100000);
  for (auto _ : state) benchmark::DoNotOptimize(policy.Velocity(points).data());
  state.SetItemsProcessed(state.iterations() * points.cols());
  Label(state, policy.model().architecture);
}
BENCHMARK(BM_PolicyVelocityBatch)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

void BM_InnForwardBatch(benchmark::State& state) {
  sddt::CouplingInn inn(Architecture(static_cast<int>(state.range(0))));
  inn.Initialise(1, 0.3);
  const Eigen::Matrix2Xd points = Points2(100000);
  for (auto _ : state) benchmark::DoNotOptimize(inn.Forward(points).data());
  state.SetItemsProcessed(state.iterations() * points.cols());
  Label(state, inn.architecture());
}
BENCHMARK(BM_InnForwardBatch)->DenseRange(0, 4)->Unit(benchmark::kMillisecond);

void BM_InnInverseBatch(benchmark::State& state) {
  sddt::CouplingInn inn(Architecture(static_cast<int>(state.range(0))));
  inn.Initialise(1, 0.3);
  const Eigen::Matrix2Xd points = Points2(100000);
  for (auto _ : state) benchmark::DoNotOptimize(inn.Inverse(points).data());
  state.SetItemsProcessed(state.iterations() * points.cols());
  Label(state, inn.architecture());
}
BENCHMARK(BM_InnInverseBatch)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

void BM_InnParameterJacobian400(benchmark::State& state) {
  sddt::CouplingInn inn(Architecture(static_cast<int>(state.range(0))));
  inn.Initialise(1, 0.3);
  const Eigen::Matrix2Xd points = Points2(400);
  Eigen::MatrixXd J;
  for (auto _ : state) {
    inn.ParameterJacobian(points, &J);
    benchmark::DoNotOptimize(J.data());
  }
  state.SetItemsProcessed(state.iterations() * points.cols());
  Label(state, inn.architecture());
}
BENCHMARK(BM_InnParameterJacobian400)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
