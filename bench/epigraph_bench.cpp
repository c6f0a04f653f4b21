// Epigraph kernels at three network sizes: one constraint-Jacobian evaluation (160 live rows), one
// Ipopt iteration and one MMA evaluation; and, with --fit_comparison, how far each epigraph
// backend gets in 5 s on an ellipse and a star from the identity and from a smooth-fit start.
//
//   build-*/bench/epigraph_bench                      # the kernels
//   build-*/bench/epigraph_bench --fit_comparison     # the 5 s fits (prints a table)
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "backend.hpp"
#include "epigraph.hpp"
#include "hausdorff_problem.hpp"
#include "ipopt/ipopt_backend.hpp"
#include "nlopt/nlopt_backend.hpp"
#include "sddt/constants.hpp"
#include "staged_driver.hpp"
#include "sddt/fit.hpp"
#include "sddt/inn.hpp"
#include "sddt/polyline_distance.hpp"
#include "sddt/sketch.hpp"

namespace {

using namespace sddt;
using namespace sddt::solvers;


Eigen::Matrix2Xd Ellipse(int n) {
  Eigen::Matrix2Xd p(2, n);
  for (int k = 0; k < n; ++k)
    p.col(k) << 3.0 * std::cos(kTwoPi * k / n), 1.6 * std::sin(kTwoPi * k / n);
  return p;
}

// A 5-tip star, sharp tips and notches (radii 1 and 0.45), 40 points per edge.
Eigen::Matrix2Xd Star() {
  const int tips = 5, per_edge = 40;
  Eigen::Matrix2Xd corners(2, 2 * tips);
  for (int i = 0; i < 2 * tips; ++i) {
    const double r = i % 2 == 0 ? 1.0 : 0.45, a = kTwoPi * i / (2 * tips) + kTwoPi / 4;
    corners.col(i) << r * std::cos(a), r * std::sin(a);
  }
  Eigen::Matrix2Xd p(2, 2 * tips * per_edge);
  for (int i = 0; i < 2 * tips; ++i) {
    for (int j = 0; j < per_edge; ++j) {
      const double s = static_cast<double>(j) / per_edge;
      p.col(i * per_edge + j) = (1 - s) * corners.col(i) + s * corners.col((i + 1) % (2 * tips));
    }
  }
  return p;
}

// The problem exactly as Fit() sets it up (solvers/fit.cpp): n = m = 256 by default.
ProblemSetup MakeSetup(const Eigen::Matrix2Xd& sketch, int n, int m) {
  const Normalisation normalisation = NormaliseSketch(sketch);
  const Eigen::Matrix2Xd polyline = ToNormalised(normalisation, sketch);
  ProblemSetup setup;
  setup.sketch_samples = ResampleByArcLength(polyline, n);
  double c = 0.0, s = 0.0;
  for (int k = 0; k < n; ++k) {
    const double polar = std::atan2(setup.sketch_samples(1, k), setup.sketch_samples(0, k));
    c += std::cos(polar - kTwoPi * k / n);
    s += std::sin(polar - kTwoPi * k / n);
  }
  setup.initial_phases.resize(n);
  for (int k = 0; k < n; ++k) setup.initial_phases[k] = std::atan2(s, c) + kTwoPi * k / n;
  setup.sketch_polyline = polyline;
  setup.cycle_samples = m;
  setup.phase_variables = true;
  const double reach = setup.sketch_samples.colwise().norm().maxCoeff();
  const int r = 64;
  setup.regularization_samples.resize(2, r);
  for (int k = 0; k < r; ++k) {
    const double radius = 1.1 * reach * std::sqrt((k + 0.5) / r);
    setup.regularization_samples.col(k) << radius * std::cos(k * 2.39996322972865332),
        radius * std::sin(k * 2.39996322972865332);
  }
  setup.regularization = 1e-5;
  return setup;
}

InnArchitecture Architecture(int size) {
  InnArchitecture a = FitOptions::DefaultArchitecture();
  if (size == 0) {
    a.blocks = 4;
    a.width = 16;
    a.depth = 1;
    a.fourier_frequencies = 4;
  } else if (size == 2) {
    a.blocks = 8;
    a.width = 32;
    a.depth = 2;
    a.fourier_frequencies = 6;
  }
  return a;
}

// A problem at a non-identity point (the output layers drawn small), so derivatives are generic.
struct Fixture {
  explicit Fixture(int size)
      : architecture(Architecture(size)), problem(MakeSetup(Ellipse(400), 256, 256), architecture) {
    CouplingInn inn(architecture, 1);
    inn.Initialise(1, 0.05);
    x = problem.InitialVariables(inn.parameters());
    options.architecture = architecture;
  }
  InnArchitecture architecture;
  HausdorffProblem problem;
  Eigen::VectorXd x;
  FitOptions options;
  std::vector<FitIteration> log;
};

std::vector<int> LargestTerms(const HausdorffProblem& problem, const Eigen::VectorXd& x, int K) {
  Eigen::VectorXd terms;
  problem.Terms(x, &terms);
  EpigraphDriverOptions options;
  options.active_constraints = K;
  options.near_max_margin = 0.0;
  options.max_live_factor = 1;
  return ChooseLiveTerms(terms, {}, options);
}

void BM_ConstraintJacobian(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)));
  const int live_count = static_cast<int>(state.range(1));
  BackendContext context(f.options, f.problem, BackendContext::Clock::now(), 1e9, &f.log);
  EpigraphTracker tracker;
  EpigraphSubproblem sub(context, tracker, f.x, LargestTerms(f.problem, f.x, live_count), 1.0);
  Eigen::VectorXd z = sub.StartPoint();
  std::vector<double> values(sub.JacobianNonZeros());
  for (auto _ : state) {
    z[0] += 1e-12;  // a new point each time: no cache hit
    sub.JacobianValues(z.data(), values.data());
    benchmark::DoNotOptimize(values.data());
  }
  state.counters["P"] = f.problem.num_parameters();
  state.counters["live"] = live_count;
}
BENCHMARK(BM_ConstraintJacobian)
    ->ArgsProduct({{0, 1, 2}, {160}})
    ->Args({1, 40})
    ->Args({1, 320})
    ->Unit(benchmark::kMillisecond);

// Active-set runs limited to `iterations` inner iterations (the first round of the driver); the
// counter is milliseconds per inner iteration, driver overhead (all-term evaluations) included.
void RoundBenchmark(benchmark::State& state, const InnArchitecture& architecture,
                    const std::string& algorithm, int iterations) {
  HausdorffProblem problem(MakeSetup(Ellipse(400), 256, 256), architecture);
  CouplingInn inn(architecture, 1);
  inn.Initialise(1, 0.05);
  const Eigen::VectorXd x = problem.InitialVariables(inn.parameters());
  FitOptions options;
  options.architecture = architecture;
  options.max_iterations = iterations;
  options.active_constraints = static_cast<int>(state.range(1));
  int total_iterations = 0;
  double total_seconds = 0.0;
  std::string status;
  for (auto _ : state) {
    const std::clock_t cpu0 = std::clock();
    std::vector<FitIteration> log;
    BackendContext context(options, problem, BackendContext::Clock::now(), 1e9, &log);
    NloptSettings unlimited;  // measure SLSQP past its refusal threshold
    unlimited.slsqp_max_variables = 1 << 30;
    IpoptSettings uncapped;  // exactly range(1) live rows
    uncapped.max_live_rows = 0;
    const BackendResult r = algorithm == "ipopt"
                                ? RunIpoptWithSettings(context, x, uncapped)
                                : RunNloptWithSettings(context, x, algorithm, unlimited);
    // CPU time: the machine is shared and wall time says more about the load than the code.
    total_seconds += static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
    total_iterations += std::max(1, r.iterations);
    status = r.backend_status;
  }
  state.counters["P"] = problem.num_parameters();
  state.counters["live"] = static_cast<double>(state.range(1));
  state.counters["ms_per_iteration"] = 1e3 * total_seconds / std::max(1, total_iterations);
  state.SetLabel(status);
}

void BM_IpoptIteration(benchmark::State& state) {
  RoundBenchmark(state, Architecture(static_cast<int>(state.range(0))), "ipopt", 4);
}
BENCHMARK(BM_IpoptIteration)
    ->ArgsProduct({{0, 1, 2}, {160}})
    ->Args({1, 40})
    ->Args({1, 320})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

void BM_MmaEvaluation(benchmark::State& state) {
  RoundBenchmark(state, Architecture(static_cast<int>(state.range(0))), "mma", 20);
}
BENCHMARK(BM_MmaEvaluation)
    ->ArgsProduct({{0, 1, 2}, {160}})
    ->Args({1, 40})
    ->Args({1, 320})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// SLSQP on 3 blocks of 1-layer subnets of width range(0): P = 6 (8 w + 2); its dense BFGS and
// least-squares matrices grow with the square of the variable count.
void BM_SlsqpIteration(benchmark::State& state) {
  InnArchitecture a = Architecture(0);
  a.blocks = 3;
  a.width = static_cast<int>(state.range(0));
  a.depth = 1;
  a.fourier_frequencies = 2;
  RoundBenchmark(state, a, "slsqp", 10);
}
BENCHMARK(BM_SlsqpIteration)
    ->ArgsProduct({{8, 16, 32, 64}, {160}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

// --- 5 s fits ---------------------------------------------------------------------------------

double MaxDistance(const HausdorffProblem& problem, const Eigen::VectorXd& x) {
  Eigen::VectorXd terms;
  problem.Terms(x, &terms);
  return std::sqrt(terms.maxCoeff());
}

void FitComparison(double seconds, double smooth_seconds) {
  const std::vector<std::string> backends = {"ipopt", "mma", "ccsaq", "auglag"};
  std::printf("%-8s %-8s %-9s %8s %8s %9s %10s %8s %6s  %s\n", "shape", "start", "backend", "P",
              "d_start", "d_final", "H_exact/d", "seconds", "iters", "status");
  for (const std::string shape : {"ellipse", "star"}) {
    const Eigen::Matrix2Xd sketch = shape == "ellipse" ? Ellipse(400) : Star();
    const double diagonal = (sketch.rowwise().maxCoeff() - sketch.rowwise().minCoeff()).norm() /
                            NormaliseSketch(sketch).scale;
    const InnArchitecture architecture = FitOptions::DefaultArchitecture();
    HausdorffProblem problem(MakeSetup(sketch, 256, 256), architecture);
    FitOptions options;
    options.architecture = architecture;
    const Eigen::VectorXd identity =
        problem.InitialVariables(CouplingInn(architecture, 0).parameters());
    std::vector<FitIteration> log;
    BackendContext smooth_context(options, problem, BackendContext::Clock::now(), smooth_seconds,
                                  &log);
    const Eigen::VectorXd smooth = RunStaged(smooth_context, identity, MakeStageBackend(Solver::kLbfgsSmooth)).x;
    for (const std::string start : {"identity", "smooth"}) {
      const Eigen::VectorXd& x0 = start == "identity" ? identity : smooth;
      for (const std::string& backend : backends) {
        log.clear();
        BackendContext context(options, problem, BackendContext::Clock::now(), seconds, &log);
        const BackendResult r =
            backend == "ipopt" ? RunIpopt(context, x0) : RunNlopt(context, x0, backend);
        std::printf("%-8s %-8s %-9s %8d %8.5f %9.5f %10.5f %8.2f %6d  %s | %s\n", shape.c_str(),
                    start.c_str(), backend.c_str(), problem.num_parameters(),
                    MaxDistance(problem, x0), MaxDistance(problem, r.x),
                    problem.ExactHausdorff(r.x).value / diagonal, context.ElapsedSeconds(),
                    r.iterations, ToString(r.termination), r.message.c_str());
        std::fflush(stdout);
      }
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--fit_comparison") == 0) {
      const double seconds = i + 1 < argc ? std::atof(argv[i + 1]) : 5.0;
      FitComparison(seconds > 0 ? seconds : 5.0, 3.0);
      return 0;
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
