// Geometry kernels: AABB-tree distance queries (1000 query points against closed polylines of 500
// and 5000 segments), kd-tree nearest neighbours, admissibility (with the stroke repair, without
// it, and on a jittery stroke with and without smoothing) and Hausdorff.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>

#include "sddt/admissibility.hpp"
#include "sddt/polyline_distance.hpp"

namespace {

Eigen::Matrix2Xd Ellipse(int n) {
  Eigen::Matrix2Xd p(2, n);
  for (int k = 0; k < n; ++k) {
    const double t = 2.0 * 3.14159265358979323846 * k / n;
    p.col(k) = Eigen::Vector2d(2.0 * std::cos(t), std::sin(t) * (1.0 + 0.2 * std::cos(5 * t)));
  }
  return p;
}

Eigen::Matrix2Xd Queries(int n) {
  std::uint64_t state = 12345;
  Eigen::Matrix2Xd q(2, n);
  for (int k = 0; k < n; ++k) {
    for (int r = 0; r < 2; ++r) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      q(r, k) = -3.0 + 6.0 * static_cast<double>(state >> 11) * 0x1.0p-53;
    }
  }
  return q;
}

void BM_PolylineDistanceQuery(benchmark::State& state) {
  const sddt::PolylineDistance tree(Ellipse(static_cast<int>(state.range(0))));
  const Eigen::Matrix2Xd q = Queries(1000);
  Eigen::VectorXd d;
  Eigen::Matrix2Xd closest, gradient;
  for (auto _ : state) {
    tree.Query(q, &d, &closest, &gradient);
    benchmark::DoNotOptimize(d.data());
  }
  state.SetItemsProcessed(state.iterations() * q.cols());
}
BENCHMARK(BM_PolylineDistanceQuery)->Arg(500)->Arg(5000)->Unit(benchmark::kMicrosecond);

void BM_PolylineDistanceBuild(benchmark::State& state) {
  const Eigen::Matrix2Xd p = Ellipse(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    sddt::PolylineDistance tree(p);
    benchmark::DoNotOptimize(&tree);
  }
}
BENCHMARK(BM_PolylineDistanceBuild)->Arg(500)->Arg(5000)->Unit(benchmark::kMicrosecond);

void BM_PointSetNearestQuery(benchmark::State& state) {
  const sddt::PointSetNearest nearest(Ellipse(static_cast<int>(state.range(0))));
  const Eigen::Matrix2Xd q = Queries(1000);
  Eigen::VectorXd d;
  for (auto _ : state) {
    nearest.Query(q, &d);
    benchmark::DoNotOptimize(d.data());
  }
  state.SetItemsProcessed(state.iterations() * q.cols());
}
BENCHMARK(BM_PointSetNearestQuery)->Arg(500)->Arg(5000)->Unit(benchmark::kMicrosecond);

void BM_CheckAdmissibility(benchmark::State& state) {
  const Eigen::Matrix2Xd p = Ellipse(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(sddt::CheckAdmissibility(p).admissible);
}
BENCHMARK(BM_CheckAdmissibility)->Arg(500)->Arg(5000)->Arg(2000000)->Unit(benchmark::kMillisecond);

// The strict check (`--no-repair`) beside the default: what the stroke repair costs on a clean
// curve, which it only inspects.
void BM_CheckAdmissibilityNoRepair(benchmark::State& state) {
  const Eigen::Matrix2Xd p = Ellipse(static_cast<int>(state.range(0)));
  sddt::AdmissibilityOptions strict;
  strict.repair.enabled = false;
  for (auto _ : state) benchmark::DoNotOptimize(sddt::CheckAdmissibility(p, strict).admissible);
}
BENCHMARK(BM_CheckAdmissibilityNoRepair)
    ->Arg(500)
    ->Arg(5000)
    ->Arg(2000000)
    ->Unit(benchmark::kMillisecond);

// A hand-drawn stroke: the ellipse above at 200 units (about 2000 long) with 0.8 units of
// Gaussian jitter per coordinate, checked with the jitter smoothing (arg 1 = 1) and without it
// (`--no-smooth-jitter`, the other repairs still on): what smoothing a stroke costs.
void BM_CheckAdmissibilityJitteryStroke(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  Eigen::Matrix2Xd p = 200.0 * Ellipse(n);
  std::uint64_t seed = 777;
  auto uniform = [&seed] {
    seed = seed * 6364136223846793005ull + 1442695040888963407ull;
    return (static_cast<double>(seed >> 11) + 0.5) * 0x1.0p-53;
  };
  for (int k = 0; k < n; ++k)
    for (int r = 0; r < 2; ++r)  // Box-Muller
      p(r, k) += 0.8 * std::sqrt(-2.0 * std::log(uniform())) *
                 std::cos(2.0 * 3.14159265358979323846 * uniform());
  sddt::AdmissibilityOptions options;
  options.repair.smooth_jitter = state.range(1) != 0;
  for (auto _ : state) benchmark::DoNotOptimize(sddt::CheckAdmissibility(p, options).admissible);
}
BENCHMARK(BM_CheckAdmissibilityJitteryStroke)
    ->Args({600, 0})
    ->Args({600, 1})
    ->Args({2000, 0})
    ->Args({2000, 1})
    ->Unit(benchmark::kMillisecond);

void BM_HausdorffPolylines(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Eigen::Matrix2Xd a = Ellipse(n), b = 1.01 * Ellipse(n / 2 + 7);
  for (auto _ : state) benchmark::DoNotOptimize(sddt::HausdorffPolylines(a, b, 1e-6).value);
}
BENCHMARK(BM_HausdorffPolylines)->Arg(500)->Arg(5000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
