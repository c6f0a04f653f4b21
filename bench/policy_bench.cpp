// Kernels of the learned policy for two or three architecture sizes: one f(x) query (the 1 kHz
// control loop; target <= 2 us for the fit's default architecture), on random models and on the
// paper shapes' fits, a batch of 1e5 queries (and
// the same through per-point Jacobians, as before the tangent kernel), F and
// F^-1 batches, one fit evaluation (taped forward and reverse pass of 1 000 points), the reverse
// pass alone, the per-point parameter Jacobian for 400 points, and one fit evaluation at a fit's
// batch sizes on one and two threads. The INN benchmarks take a second argument: 0 the reference
// implementation, 1 the fast kernels, measured in the same run (the threads row: the thread count).
//   build-*/bench/policy_bench --benchmark_counters_tabular=true
#include <exception>
#include <random>
#include <string>

#include <benchmark/benchmark.h>

#include "fitted_policy.hpp"
#include "sddt/fit.hpp"
#include "sddt/model.hpp"
#include "sddt/policy.hpp"
#include "sddt/rollout.hpp"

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
  // 16 Fourier couplings with output weights of 0.3 are not invertible in double precision on the
  // cycle (Policy refuses them); a query costs the same for any weights.
  inn.Initialise(1, arch.fourier_frequencies >= 6 ? 0.05 : 0.3);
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
// Not 2, as for the batch below: its random 0.3 output weights fail the policy's cycle check (the
// constructor throws, which ended the whole run).
BENCHMARK(BM_PolicyVelocitySingle)->Arg(0)->Arg(1)->Arg(3)->Arg(4)->Unit(benchmark::kMicrosecond);

// The paper's eight shapes (fitted by the default pipeline, once per shape and process).
const char* const kPaperShapes[] = {"star", "pentagon", "arrow", "knight",
                                    "flower", "whale", "dog", "eagle"};

// One query on a fitted model at the states a control loop asks about, in their order: 1 024
// samples of the exact rollout (40 time units) from a start 2 sketch radii off the centre, above
// the surface, through the approach onto the cycle and along it. (A random model at random points,
// as above, has smaller subnet outputs than a fit's.)
void BM_PolicyVelocityFitted(benchmark::State& state) {
  const sddt::Policy* fitted = nullptr;
  Eigen::Matrix3Xd points;
  try {  // a fit or a rollout that fails skips this row, not the whole run
    fitted = &sddt_bench::FittedPolicy(kPaperShapes[state.range(0)]);
    const sddt::Normalisation& norm = fitted->model().normalisation;
    Eigen::Matrix3Xd start(3, 1);
    start << norm.centre.x() + 1.6 * norm.scale, 0.8 * norm.scale,
        norm.centre.y() + 0.8 * norm.scale;
    sddt::RolloutOptions options;
    options.duration = 40.0;
    options.dt = 40.0 / 1023;
    options.method = sddt::RolloutOptions::Method::kExact;
    points = sddt::Rollout(*fitted, start, options).front().x;
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  const sddt::Policy& policy = *fitted;
  sddt::PolicyWorkspace ws = policy.MakeWorkspace();
  Eigen::Index k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(policy.Velocity(points.col(k), ws));
    k = (k + 1) % points.cols();
  }
  state.SetLabel(std::string(kPaperShapes[state.range(0)]) + ", " +
                 policy.model().architecture.Describe());
}
BENCHMARK(BM_PolicyVelocityFitted)->DenseRange(0, 7)->Unit(benchmark::kMicrosecond);

void BM_PolicyVelocityBatch(benchmark::State& state) {
  const sddt::Policy policy(RandomModel(static_cast<int>(state.range(0))));
  const Eigen::Matrix3Xd points = Points3(100000);
  for (auto _ : state) benchmark::DoNotOptimize(policy.Velocity(points).data());
  state.SetItemsProcessed(state.iterations() * points.cols());
  Label(state, policy.model().architecture);
}
// Not 2: its random 0.3 output weights fail the policy's cycle check (Policy refuses the model).
BENCHMARK(BM_PolicyVelocityBatch)->Arg(0)->Arg(1)->Arg(3)->Arg(4)->Unit(benchmark::kMillisecond);

// The same batch as the policy computed it before its tangent pass: the reference inverse with
// per-point Jacobians, then J_F g per point. Beside BM_PolicyVelocityBatch in the same run.
void BM_PolicyVelocityBatchViaJacobians(benchmark::State& state) {
  const sddt::Policy policy(RandomModel(static_cast<int>(state.range(0))));
  const Eigen::Matrix3Xd points = Points3(100000);
  const Eigen::Matrix2Xd u = Points2(100000);  // the model's normalisation is the identity
  for (auto _ : state) {
    sddt::Jacobians2 J;
    const Eigen::Matrix2Xd y = policy.inn().Inverse(u, &J);
    Eigen::Matrix2Xd v(2, y.cols());
    for (Eigen::Index k = 0; k < y.cols(); ++k) {
      v.col(k) = Eigen::Map<const Eigen::Matrix2d>(J.col(k).data()) *
                 policy.base().PlanarVelocity(y.col(k));
    }
    benchmark::DoNotOptimize(v.data());
  }
  state.SetItemsProcessed(state.iterations() * points.cols());
  Label(state, policy.model().architecture);
}
BENCHMARK(BM_PolicyVelocityBatchViaJacobians)->DenseRange(3, 4)->Unit(benchmark::kMillisecond);

// Second argument of the INN benchmarks: 0 the reference implementation (the kernels before the
// fast ones), 1 the fast kernels, so one run measures both side by side. The fast ones are those
// SDDT_INN_KERNELS names (baseline, avx2 or avx512: another machine's kernels measured on this
// one), else the best this CPU runs.
sddt::InnKernels FastKernels(const sddt::CouplingInn& inn) {
  const sddt::InnKernels named = inn.kernels();  // SDDT_INN_KERNELS's choice, else kAuto
  return named == sddt::InnKernels::kReference ? sddt::InnKernels::kAuto : named;
}
sddt::CouplingInn BenchInn(const benchmark::State& state) {
  sddt::CouplingInn inn(Architecture(static_cast<int>(state.range(0))));
  inn.Initialise(1, 0.3);
  inn.set_kernels(state.range(1) == 0 ? sddt::InnKernels::kReference : FastKernels(inn));
  return inn;
}

void LabelKernels(benchmark::State& state, const sddt::CouplingInn& inn) {
  const sddt::InnKernels kernels =
      inn.kernels() == sddt::InnKernels::kAuto ? sddt::BestInnKernels() : inn.kernels();
  state.SetLabel(std::string(sddt::ToString(kernels)) + ", " + inn.architecture().Describe());
  state.counters["parameters"] = inn.architecture().NumParameters();
}

// One F^-1 with the Jacobian of F at one point: the INN's share of a policy query, without (0)
// and with (1) the second derivatives the policy's Jacobian needs.
void BM_InnInverseSingle(benchmark::State& state) {
  const sddt::CouplingInn inn = BenchInn(state);
  sddt::InnWorkspace ws = inn.MakeWorkspace();
  const Eigen::Matrix2Xd points = Points2(1024);
  const bool second = state.range(2) != 0;
  Eigen::Vector2d y;
  Eigen::Matrix2d J, N;
  sddt::Hessians2 H;
  Eigen::Index k = 0;
  for (auto _ : state) {
    inn.InverseWithJacobian(points.col(k), &y, &J, ws, second ? &H : nullptr,
                            second ? &N : nullptr);
    benchmark::DoNotOptimize(y.data());
    benchmark::DoNotOptimize(J.data());
    k = (k + 1) & 1023;
  }
  LabelKernels(state, inn);
}
BENCHMARK(BM_InnInverseSingle)
    ->ArgsProduct({{0, 3, 4}, {0, 1}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

void BM_InnForwardBatch(benchmark::State& state) {
  const sddt::CouplingInn inn = BenchInn(state);
  const Eigen::Matrix2Xd points = Points2(100000);
  for (auto _ : state) benchmark::DoNotOptimize(inn.Forward(points).data());
  state.SetItemsProcessed(state.iterations() * points.cols());
  LabelKernels(state, inn);
}
BENCHMARK(BM_InnForwardBatch)
    ->ArgsProduct({{0, 1, 2, 3, 4}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

void BM_InnInverseBatch(benchmark::State& state) {
  const sddt::CouplingInn inn = BenchInn(state);
  const Eigen::Matrix2Xd points = Points2(100000);
  for (auto _ : state) benchmark::DoNotOptimize(inn.Inverse(points).data());
  state.SetItemsProcessed(state.iterations() * points.cols());
  LabelKernels(state, inn);
}
BENCHMARK(BM_InnInverseBatch)->ArgsProduct({{0, 1, 2, 3}, {0, 1}})->Unit(benchmark::kMillisecond);

// What one evaluation of the fit costs (HausdorffProblem::WeightedGradient's network share): a
// taped forward pass of n points, then the reverse pass with the parameter gradient and the
// input cotangents. Items are points.
void TimeFitEvaluations(benchmark::State& state, const sddt::CouplingInn& inn, int n) {
  const Eigen::Matrix2Xd points = Points2(n);
  const Eigen::Matrix2Xd g = Points2(n) * 0.1;
  sddt::InnTape tape;
  Eigen::VectorXd grad;
  Eigen::Matrix2Xd grad_y;
  for (auto _ : state) {
    benchmark::DoNotOptimize(inn.Forward(points, nullptr, nullptr, &tape).data());
    inn.Backward(tape, g, &grad, &grad_y);
    benchmark::DoNotOptimize(grad.data());
  }
  state.SetItemsProcessed(state.iterations() * points.cols());
  LabelKernels(state, inn);
}

// At 1 000 points, the reference beside the fast kernels.
void BM_InnFitEvaluation1000(benchmark::State& state) {
  TimeFitEvaluations(state, BenchInn(state), 1000);
}
BENCHMARK(BM_InnFitEvaluation1000)
    ->ArgsProduct({{0, 1, 2, 3, 4}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

// One fit evaluation (taped forward, then the reverse pass) at the fit's default architecture on
// the fast kernels (BenchInn's), at a fit's batch sizes (first argument: points) over 1 or 2
// threads (second): how much of a second core the passes themselves use, apart from the fit's
// serial work.
void BM_InnFitEvaluationThreads(benchmark::State& state) {
  sddt::CouplingInn inn(Architecture(3));
  inn.Initialise(1, 0.3);
  inn.set_kernels(FastKernels(inn));
  inn.set_threads(static_cast<int>(state.range(1)));
  TimeFitEvaluations(state, inn, static_cast<int>(state.range(0)));
}
BENCHMARK(BM_InnFitEvaluationThreads)
    ->ArgsProduct({{448, 768, 896, 1536}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The reverse pass alone (parameter gradient and input cotangents) on a tape of 1 000 points.
void BM_InnBackward1000(benchmark::State& state) {
  const sddt::CouplingInn inn = BenchInn(state);
  const Eigen::Matrix2Xd points = Points2(1000);
  const Eigen::Matrix2Xd g = Points2(1000) * 0.1;
  sddt::InnTape tape;
  inn.Forward(points, nullptr, nullptr, &tape);
  Eigen::VectorXd grad;
  Eigen::Matrix2Xd grad_y;
  for (auto _ : state) {
    inn.Backward(tape, g, &grad, &grad_y);
    benchmark::DoNotOptimize(grad.data());
  }
  state.SetItemsProcessed(state.iterations() * points.cols());
  LabelKernels(state, inn);
}
BENCHMARK(BM_InnBackward1000)->ArgsProduct({{3, 4}, {0, 1}})->Unit(benchmark::kMillisecond);

void BM_InnParameterJacobian400(benchmark::State& state) {
  const sddt::CouplingInn inn = BenchInn(state);
  const Eigen::Matrix2Xd points = Points2(400);
  Eigen::MatrixXd J;
  for (auto _ : state) {
    inn.ParameterJacobian(points, &J);
    benchmark::DoNotOptimize(J.data());
  }
  state.SetItemsProcessed(state.iterations() * points.cols());
  LabelKernels(state, inn);
}
BENCHMARK(BM_InnParameterJacobian400)
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
