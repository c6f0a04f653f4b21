// Rollouts of fitted models (issue 15): the exact flow F(phi_t(F^-1(x0))) against Dormand-Prince
// on the star and the eagle of datasets/silhouettes, fitted here with the default pipeline
// (seed 0). 300 starts drawn uniformly (seeded) in the ball of three sketch radii about the
// sketch's centroid, 40 time units sampled every 0.05, dopri5 at the command line's tolerances
// (1e-9).
//   BM_RolloutExactBatch/S      all 300 starts in one call; items_per_second = trajectories / s
//   BM_RolloutExactEach/S       one start per call (cycling through the 300)
//   BM_ExactVsDopri5/S/STRIDE   one run: every STRIDE-th start rolled out alone by dopri5 (once)
//                               and by exact (median of 9), the per-start ratio dopri5 / exact;
//                               counters: median_ratio, min_ratio, the medians in ms, starts
// S: 0 star, 1 eagle. The eagle's dopri5 takes seconds per start, so it uses every 10th start.
//   build/bench/rollout_bench --benchmark_counters_tabular=true
#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "fitted_policy.hpp"
#include "sddt/error.hpp"
#include "sddt/model.hpp"
#include "sddt/policy.hpp"
#include "sddt/rollout.hpp"

namespace {

const char* ShapeName(int index) { return index == 0 ? "star" : "eagle"; }

const sddt::Policy& FittedPolicy(int index) { return sddt_bench::FittedPolicy(ShapeName(index)); }

// Uniform in the ball of radius 3 s about (c_x, 0, c_z): s the sketch's mean radius, c its
// centroid (the fit's normalisation).
Eigen::Matrix3Xd Starts(const sddt::Policy& policy, int n = 300) {
  const sddt::Normalisation& norm = policy.model().normalisation;
  std::mt19937 rng(15);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  Eigen::Matrix3Xd starts(3, n);
  for (int j = 0; j < n;) {
    const Eigen::Vector3d u(uni(rng), uni(rng), uni(rng));
    if (u.squaredNorm() > 1.0) continue;
    starts.col(j++) << norm.centre.x() + 3.0 * norm.scale * u.x(), 3.0 * norm.scale * u.y(),
        norm.centre.y() + 3.0 * norm.scale * u.z();
  }
  return starts;
}

sddt::RolloutOptions Options(sddt::RolloutOptions::Method method) {
  sddt::RolloutOptions o;
  o.duration = 40.0;
  o.dt = 0.05;
  o.method = method;
  return o;  // abs_tol = rel_tol = 1e-9, as `sddt rollout --method dopri5`
}

void Label(benchmark::State& state, const sddt::Policy& policy) {
  state.SetLabel(std::string(ShapeName(static_cast<int>(state.range(0)))) + ", " +
                 policy.model().architecture.Describe());
}

void BM_RolloutExactBatch(benchmark::State& state) {
  const sddt::Policy& policy = FittedPolicy(static_cast<int>(state.range(0)));
  const Eigen::Matrix3Xd starts = Starts(policy);
  const sddt::RolloutOptions o = Options(sddt::RolloutOptions::Method::kExact);
  for (auto _ : state) benchmark::DoNotOptimize(sddt::Rollout(policy, starts, o));
  state.SetItemsProcessed(state.iterations() * starts.cols());
  Label(state, policy);
}
BENCHMARK(BM_RolloutExactBatch)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_RolloutExactEach(benchmark::State& state) {
  const sddt::Policy& policy = FittedPolicy(static_cast<int>(state.range(0)));
  const Eigen::Matrix3Xd starts = Starts(policy);
  const sddt::RolloutOptions o = Options(sddt::RolloutOptions::Method::kExact);
  Eigen::Index j = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(sddt::Rollout(policy, Eigen::Matrix3Xd(starts.col(j)), o));
    j = (j + 1) % starts.cols();
  }
  state.SetItemsProcessed(state.iterations());
  Label(state, policy);
}
BENCHMARK(BM_RolloutExactEach)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

template <class F>
double SecondsOf(F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void BM_ExactVsDopri5(benchmark::State& state) {
  const sddt::Policy& policy = FittedPolicy(static_cast<int>(state.range(0)));
  const Eigen::Index stride = state.range(1);
  const Eigen::Matrix3Xd starts = Starts(policy);
  const sddt::RolloutOptions exact = Options(sddt::RolloutOptions::Method::kExact);
  const sddt::RolloutOptions dopri5 = Options(sddt::RolloutOptions::Method::kDopri5);
  std::vector<double> ratios, exact_s, dopri5_s;
  double worst_difference = 0.0;
  int failed = 0;
  for (auto _ : state) {
    for (Eigen::Index j = 0; j < starts.cols(); j += stride) {
      const Eigen::Matrix3Xd start = starts.col(j);
      std::vector<sddt::Trajectory> a, b;
      std::vector<double> repeats;
      for (int r = 0; r < 9; ++r) {
        repeats.push_back(SecondsOf([&] { a = sddt::Rollout(policy, start, exact); }));
      }
      double d = 0.0;
      try {
        d = SecondsOf([&] { b = sddt::Rollout(policy, start, dopri5); });
      } catch (const sddt::Error&) {
        ++failed;  // counted, left out of the ratios
        continue;
      }
      const double e = Median(repeats);
      exact_s.push_back(e);
      dopri5_s.push_back(d);
      ratios.push_back(d / e);
      worst_difference = std::max(worst_difference, (a[0].x - b[0].x).cwiseAbs().maxCoeff());
    }
  }
  if (ratios.empty()) {
    state.SkipWithError("every dopri5 rollout failed");
    return;
  }
  state.counters["starts"] = static_cast<double>(ratios.size());
  state.counters["dopri5_failed"] = failed;
  state.counters["median_ratio"] = Median(ratios);
  state.counters["min_ratio"] = *std::min_element(ratios.begin(), ratios.end());
  state.counters["exact_ms"] = 1e3 * Median(exact_s);
  state.counters["dopri5_ms"] = 1e3 * Median(dopri5_s);
  state.counters["dopri5_max_ms"] = 1e3 * *std::max_element(dopri5_s.begin(), dopri5_s.end());
  // Largest |exact - dopri5| over every sample, over the sketch's mean radius.
  state.counters["max_diff_rel"] = worst_difference / policy.model().normalisation.scale;
  Label(state, policy);
}
BENCHMARK(BM_ExactVsDopri5)->Args({0, 1})->Args({1, 10})->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
