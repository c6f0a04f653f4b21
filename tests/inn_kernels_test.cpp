// The INN's fast kernels (every instruction set this CPU runs) against the reference
// implementation: images, inverses, parameter gradients, input cotangents and per-point rows on
// random networks and ragged batches, to tight tolerances; and repeatable results.
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "sddt/error.hpp"
#include "sddt/inn.hpp"
#include "sddt/parallel.hpp"
#include "testing/architectures.hpp"

namespace sddt {
namespace {

using sddt::testing::Arch;

// The fit's default (8 x 13-16-2 tanh), a deeper tanh net without Fourier features, a SiLU net,
// and one with a width that is not a multiple of any vector length.
std::vector<InnArchitecture> Architectures() {
  return {Arch(8, 16, 1, 6, Activation::kTanh), Arch(3, 32, 2, 0, Activation::kTanh),
          Arch(2, 12, 2, 3, Activation::kSilu), Arch(4, 7, 3, 2, Activation::kTanh)};
}

std::vector<InnKernels> SupportedKernels() {
  std::vector<InnKernels> kernels;
  for (InnKernels k : {InnKernels::kBaseline, InnKernels::kAvx2, InnKernels::kAvx512}) {
    if (IsSupported(k)) kernels.push_back(k);
  }
  return kernels;
}

Eigen::Matrix2Xd RandomPoints(int n, double scale, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(-scale, scale);
  Eigen::Matrix2Xd p(2, n);
  for (int k = 0; k < n; ++k) p.col(k) << uni(rng), uni(rng);
  return p;
}

double MaxAbs(const Eigen::MatrixXd& m) { return m.size() ? m.cwiseAbs().maxCoeff() : 0.0; }

// max |a - b| relative to max(1, max |b|).
double Difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  EXPECT_EQ(a.rows(), b.rows());
  EXPECT_EQ(a.cols(), b.cols());
  if (a.rows() != b.rows() || a.cols() != b.cols()) return 1e300;
  return MaxAbs(a - b) / std::max(1.0, MaxAbs(b));
}

TEST(InnKernels, BaselineAlwaysSupportedAndAutoResolves) {
  EXPECT_TRUE(IsSupported(InnKernels::kBaseline));
  EXPECT_TRUE(IsSupported(InnKernels::kReference));
  const InnKernels best = BestInnKernels();
  EXPECT_TRUE(best == InnKernels::kBaseline || best == InnKernels::kAvx2 ||
              best == InnKernels::kAvx512);
  EXPECT_TRUE(IsSupported(best));
  CouplingInn inn;
  inn.set_kernels(InnKernels::kReference);
  EXPECT_EQ(inn.kernels(), InnKernels::kReference);
  for (InnKernels k : {InnKernels::kAvx2, InnKernels::kAvx512}) {
    if (!IsSupported(k)) {
      EXPECT_THROW(inn.set_kernels(k), InputError);
    }
  }
}

TEST(InnKernels, AgreeWithTheReference) {
  int checked = 0;
  for (const InnArchitecture& arch : Architectures()) {
    CouplingInn reference(arch, 3);
    // Output weights that bend F clearly without making 16 Fourier couplings amplify rounding
    // differences beyond the tolerances.
    reference.Initialise(5, arch.fourier_frequencies >= 6 ? 0.03 : 0.1);
    reference.set_kernels(InnKernels::kReference);
    for (InnKernels kernels : SupportedKernels()) {
      CouplingInn fast = reference;
      fast.set_kernels(kernels);
      for (int n : {1, 5, 37, 256, 300, 700}) {
        SCOPED_TRACE(arch.Describe() + ", " + ToString(kernels) + ", " + std::to_string(n) +
                     " points");
        const Eigen::Matrix2Xd y = RandomPoints(n, 1.8, static_cast<unsigned>(n));
        const Eigen::Matrix2Xd g = RandomPoints(n, 1.0, static_cast<unsigned>(n + 1));
        InnTape tape_ref, tape_fast;
        const Eigen::Matrix2Xd x_ref = reference.Forward(y, nullptr, nullptr, &tape_ref);
        const Eigen::Matrix2Xd x_fast = fast.Forward(y, nullptr, nullptr, &tape_fast);
        EXPECT_FALSE(tape_ref.fast);
        EXPECT_TRUE(tape_fast.fast);
        EXPECT_LT(Difference(x_fast, x_ref), 1e-12);
        EXPECT_LT(Difference(fast.Forward(y), x_ref), 1e-12);
        EXPECT_LT(Difference(fast.Inverse(x_ref), reference.Inverse(x_ref)), 1e-12);
        EXPECT_LT(Difference(fast.Inverse(x_fast), y), 1e-11);

        Eigen::VectorXd grad_ref, grad_fast;
        Eigen::Matrix2Xd gy_ref, gy_fast;
        Eigen::MatrixXd rows_ref, rows_fast;
        reference.Backward(tape_ref, g, &grad_ref, &gy_ref, &rows_ref);
        fast.Backward(tape_fast, g, &grad_fast, &gy_fast, &rows_fast);
        EXPECT_LT(Difference(grad_fast, grad_ref), 1e-11);
        EXPECT_LT(Difference(gy_fast, gy_ref), 1e-11);
        EXPECT_LT(Difference(rows_fast, rows_ref), 1e-11);
        // Each output on its own gives the same numbers as all together.
        Eigen::VectorXd grad_only;
        fast.Backward(tape_fast, g, &grad_only);
        EXPECT_EQ(grad_only, grad_fast);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 0);
}

// The forward-mode tangent pass against the reference's per-point Jacobians (J dy), on every
// kernel, and the reference's own product against central differences of F.
TEST(InnKernels, JacobianVectorProductsAgreeWithTheJacobians) {
  int checked = 0;
  for (const InnArchitecture& arch : Architectures()) {
    CouplingInn reference(arch, 3);
    reference.Initialise(5, arch.fourier_frequencies >= 6 ? 0.03 : 0.1);
    reference.set_kernels(InnKernels::kReference);
    for (int n : {1, 5, 256, 300, 700}) {
      SCOPED_TRACE(arch.Describe() + ", " + std::to_string(n) + " points");
      const Eigen::Matrix2Xd y = RandomPoints(n, 1.8, static_cast<unsigned>(n + 7));
      const Eigen::Matrix2Xd dy = RandomPoints(n, 1.0, static_cast<unsigned>(n + 8));
      Jacobians2 J;
      reference.Forward(y, &J);
      Eigen::Matrix2Xd expected(2, n);
      for (int k = 0; k < n; ++k)
        expected.col(k) = Eigen::Map<const Eigen::Matrix2d>(J.col(k).data()) * dy.col(k);
      EXPECT_LT(Difference(reference.JacobianVectorProduct(y, dy), expected), 1e-13);
      // Central differences: this random net is strongly bent (|J| up to ~100, the error falls
      // as h^2 down to h ~ 1e-7), so a small step.
      const double h = 1e-7;
      const Eigen::Matrix2Xd fd =
          (reference.Forward(y + h * dy) - reference.Forward(y - h * dy)) / (2 * h);
      EXPECT_LT(Difference(fd, expected), 1e-6);
      for (InnKernels kernels : SupportedKernels()) {
        SCOPED_TRACE(ToString(kernels));
        CouplingInn fast = reference;
        fast.set_kernels(kernels);
        for (int threads : {1, 3}) {
          fast.set_threads(threads);
          EXPECT_LT(Difference(fast.JacobianVectorProduct(y, dy), expected), 1e-11);
        }
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 0);
  CouplingInn inn;
  EXPECT_THROW(inn.JacobianVectorProduct(Eigen::Matrix2Xd::Zero(2, 3), Eigen::Matrix2Xd::Zero(2, 2)),
               InputError);
}

// The single-point paths (the policy's query) on every kernel against the reference: F^-1 with
// the Jacobians of F and F^-1 and the second derivatives, and F with its derivatives. A width of
// 7 or 12 leaves a ragged vector of hidden units on every instruction set, 12 frequencies two
// vectors of harmonics on AVX-512. With the fast kernels, asking for the second derivatives
// leaves the values and first derivatives bit for bit as they are.
TEST(InnKernels, SinglePointPathsAgreeWithTheReference) {
  std::vector<InnArchitecture> architectures = Architectures();
  architectures.push_back(Arch(2, 9, 1, 12, Activation::kTanh));
  int checked = 0;
  for (const InnArchitecture& arch : architectures) {
    CouplingInn reference(arch, 3);
    reference.Initialise(5, arch.fourier_frequencies >= 6 ? 0.03 : 0.1);
    reference.set_kernels(InnKernels::kReference);
    InnWorkspace ws_ref = reference.MakeWorkspace();
    const Eigen::Matrix2Xd x = RandomPoints(60, 1.8, 21);
    for (InnKernels kernels : SupportedKernels()) {
      SCOPED_TRACE(arch.Describe() + ", " + ToString(kernels));
      CouplingInn fast = reference;
      fast.set_kernels(kernels);
      InnWorkspace ws = fast.MakeWorkspace();
      ASSERT_TRUE(fast.IsCompatible(ws));
      for (int k = 0; k < x.cols(); ++k) {
        Eigen::Vector2d y_ref, y, y_first;
        Eigen::Matrix2d J_ref, J, J_first, N_ref, N;
        Hessians2 H_ref, H;
        reference.InverseWithJacobian(x.col(k), &y_ref, &J_ref, ws_ref, &H_ref, &N_ref);
        fast.InverseWithJacobian(x.col(k), &y, &J, ws, &H, &N);
        fast.InverseWithJacobian(x.col(k), &y_first, &J_first, ws);
        EXPECT_LT(Difference(y, y_ref), 1e-12) << k;
        EXPECT_LT(Difference(J, J_ref), 1e-11) << k;
        EXPECT_LT(Difference(N, N_ref), 1e-11) << k;
        for (int m = 0; m < 2; ++m) EXPECT_LT(Difference(H[m], H_ref[m]), 1e-10) << k;
        EXPECT_EQ(y_first, y) << k;
        EXPECT_EQ(J_first, J) << k;

        Eigen::Matrix2d JF_ref, JF;
        Hessians2 HF_ref, HF;
        const Eigen::Vector2d f_ref = reference.ForwardPoint(y_ref, &JF_ref, ws_ref, &HF_ref);
        const Eigen::Vector2d f = fast.ForwardPoint(y_ref, &JF, ws, &HF);
        EXPECT_LT(Difference(f, f_ref), 1e-12) << k;
        EXPECT_LT(Difference(f, x.col(k)), 1e-11) << k;
        EXPECT_LT(Difference(JF, JF_ref), 1e-11) << k;
        for (int m = 0; m < 2; ++m) EXPECT_LT(Difference(HF[m], HF_ref[m]), 1e-10) << k;
        ++checked;
      }
      // Non-finite input gives non-finite output, as the reference's (noexcept: no exception).
      Eigen::Vector2d y_nan;
      Eigen::Matrix2d J_nan;
      fast.InverseWithJacobian(Eigen::Vector2d(std::numeric_limits<double>::quiet_NaN(), 0.5),
                               &y_nan, &J_nan, ws);
      EXPECT_FALSE(y_nan.allFinite());
      fast.InverseWithJacobian(Eigen::Vector2d(0.5, std::numeric_limits<double>::infinity()),
                               &y_nan, &J_nan, ws);
      EXPECT_FALSE(y_nan.allFinite());
    }
  }
  EXPECT_GT(checked, 0);
}

// Subnets whose hidden layers are zero compute s = c tanh(b_s / c) and t = b_t from their output
// biases alone (the last two parameters of each subnet), so F is affine and the single-point
// paths differ from the reference (std::tanh, std::exp) only by the kernels' tanh and exp of one
// value: within 4e-15 here (measured: 1.4e-15, and 1.1e-15 before the kernels' own tanh of one
// value), where the test above allows 1e-12. The biases put b_s / c on both sides of 1 in
// magnitude, where that tanh turns from a polynomial to exp.
TEST(InnKernels, SinglePointPathsAreExactToRoundingOnAffineNetworks) {
  InnArchitecture arch = Arch(4, 16, 1, 6, Activation::kTanh);
  arch.clamp = 0.5;  // |s| < 0.5: F well conditioned, so that rounding stays near 1e-16
  const std::int64_t per_subnet = arch.NumSubnetParameters();
  const std::vector<double> ratios = {-3.1,  -1.0, -0.99999999, -0.41,     1e-9, 0.27,
                                      0.999, 1.0,  1.0000001,   1.9999999, 7.5};
  const Eigen::Matrix2Xd x = RandomPoints(40, 1.8, 23);
  for (std::size_t shift = 0; shift < ratios.size(); ++shift) {
    CouplingInn reference(arch, 3);
    Eigen::VectorXd p = Eigen::VectorXd::Zero(reference.num_parameters());
    for (int q = 0; q < 2 * arch.blocks; ++q) {
      p[(q + 1) * per_subnet - 2] = arch.clamp * ratios[(q + shift) % ratios.size()];
      p[(q + 1) * per_subnet - 1] = 0.3 * (q % 3) - 0.2;
    }
    reference.set_parameters(p);
    reference.set_kernels(InnKernels::kReference);
    InnWorkspace ws_ref = reference.MakeWorkspace();
    // Affine: the same Jacobian everywhere (else the layout above is not the one assumed).
    Eigen::Vector2d y0, y1;
    Eigen::Matrix2d J0, J1;
    reference.InverseWithJacobian(x.col(0), &y0, &J0, ws_ref);
    reference.InverseWithJacobian(x.col(1), &y1, &J1, ws_ref);
    ASSERT_LT(Difference(J0, J1), 1e-14) << shift;
    for (InnKernels kernels : SupportedKernels()) {
      SCOPED_TRACE(ToString(kernels) + std::string(", shift ") + std::to_string(shift));
      CouplingInn fast = reference;
      fast.set_kernels(kernels);
      InnWorkspace ws = fast.MakeWorkspace();
      for (int k = 0; k < x.cols(); ++k) {
        Eigen::Vector2d y_ref, y;
        Eigen::Matrix2d J_ref, J, N_ref, N;
        Hessians2 H_ref, H;
        reference.InverseWithJacobian(x.col(k), &y_ref, &J_ref, ws_ref, &H_ref, &N_ref);
        fast.InverseWithJacobian(x.col(k), &y, &J, ws, &H, &N);
        EXPECT_LT(Difference(y, y_ref), 4e-15) << k;
        EXPECT_LT(Difference(J, J_ref), 4e-15) << k;
        EXPECT_LT(Difference(N, N_ref), 4e-15) << k;
        for (int m = 0; m < 2; ++m) {  // affine: no curvature at all
          EXPECT_EQ(H_ref[m], Eigen::Matrix2d::Zero()) << k;
          EXPECT_EQ(H[m], Eigen::Matrix2d::Zero()) << k;
        }
        Eigen::Matrix2d JF_ref, JF;
        const Eigen::Vector2d f_ref = reference.ForwardPoint(y_ref, &JF_ref, ws_ref);
        const Eigen::Vector2d f = fast.ForwardPoint(y_ref, &JF, ws);
        EXPECT_LT(Difference(f, f_ref), 4e-15) << k;
        EXPECT_LT(Difference(JF, JF_ref), 4e-15) << k;
      }
    }
  }
}

TEST(InnKernels, RepeatableAndTapesReusable) {
  const InnArchitecture arch = Arch(8, 16, 1, 6, Activation::kTanh);
  CouplingInn inn(arch, 1);
  inn.Initialise(2, 0.3);
  const Eigen::Matrix2Xd y = RandomPoints(900, 1.5, 9), g = RandomPoints(900, 1.0, 10);
  InnTape tape;
  const Eigen::Matrix2Xd x1 = inn.Forward(y, nullptr, nullptr, &tape);
  Eigen::VectorXd grad1, grad2;
  inn.Backward(tape, g, &grad1);
  // A shorter batch in the same tape, then the first again.
  inn.Forward(y.leftCols(17), nullptr, nullptr, &tape);
  EXPECT_THROW(inn.Backward(tape, g, &grad2), Error);
  const Eigen::Matrix2Xd x2 = inn.Forward(y, nullptr, nullptr, &tape);
  inn.Backward(tape, g, &grad2);
  EXPECT_EQ(x1, x2);
  EXPECT_EQ(grad1, grad2);
  // A tape made by the kernels still serves a network switched to the reference afterwards.
  CouplingInn switched = inn;
  switched.set_kernels(InnKernels::kReference);
  Eigen::VectorXd grad3;
  switched.Backward(tape, g, &grad3);
  EXPECT_EQ(grad3, grad1);
}

// The batched passes run on worker threads kept between passes. Whatever the thread count, in
// whatever order counts follow each other, from several calling threads at once and in a forked
// child (which has none of the parent's workers), every pass gives the one-thread result bit for
// bit; and a forked child that exits without a pass exits cleanly.
TEST(InnKernels, KeptWorkersGiveOneThreadResultsBitForBit) {
  const InnArchitecture arch = Arch(8, 16, 1, 6, Activation::kTanh);
  CouplingInn inn(arch, 1);
  inn.Initialise(4, 0.3);
  inn.set_threads(1);
  const Eigen::Matrix2Xd y = RandomPoints(1300, 1.5, 31), g = RandomPoints(1300, 1.0, 32);
  InnTape tape;
  const Eigen::Matrix2Xd x1 = inn.Forward(y, nullptr, nullptr, &tape);
  Eigen::VectorXd grad1;
  Eigen::Matrix2Xd gy1;
  inn.Backward(tape, g, &grad1, &gy1);
  // Passes with 1 to 5 threads, each count after every other (a pool grown, then partly idle).
  auto passes = [&](CouplingInn net, int rounds) {
    int mismatches = 0;
    InnTape t;
    Eigen::VectorXd grad;
    Eigen::Matrix2Xd gy;
    for (int r = 0; r < rounds; ++r) {
      net.set_threads(1 + (r * 3) % 5);
      mismatches += net.Forward(y, nullptr, nullptr, &t) != x1;
      net.Backward(t, g, &grad, &gy);
      mismatches += grad != grad1 || gy != gy1;
      mismatches += net.Inverse(x1) != inn.Inverse(x1);
    }
    return mismatches;
  };
  EXPECT_EQ(passes(inn, 25), 0);
  std::vector<int> mismatches(3, -1);
  std::vector<std::thread> callers;
  for (int c = 0; c < 3; ++c)
    callers.emplace_back([&, c] { mismatches[static_cast<size_t>(c)] = passes(inn, 15); });
  for (std::thread& t : callers) t.join();
  EXPECT_EQ(mismatches, std::vector<int>(3, 0));
  // A forked child: its first pass must not wait for workers it does not have.
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    alarm(120);  // a hang fails the test instead of stalling the suite
    _exit(passes(inn, 5) == 0 ? 0 : 1);
  }
  auto expect_clean_exit = [](pid_t pid) {
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status)) << "the child was killed by signal " << WTERMSIG(status);
    EXPECT_EQ(WEXITSTATUS(status), 0);
  };
  expect_clean_exit(child);
  // A child that runs no pass and exits normally: its exit must not join the parent's workers.
  const pid_t quiet = fork();
  ASSERT_GE(quiet, 0);
  if (quiet == 0) {
    alarm(120);
    std::exit(0);
  }
  expect_clean_exit(quiet);
}

// RunOnWorkers called from inside its own work(0) (say, an INN pass inside a split of a fit's
// serial work): every call of both runs, and the outer one returns only after its other worker.
// Before, the nested call took over the pool while the outer worker was still due, and the outer
// call could return with work(1) never run.
TEST(InnKernels, ANestedRunOnWorkersRunsEveryCall) {
  for (int trial = 0; trial < 5; ++trial) {
    std::atomic<int> outer{0}, inner{0};
    RunOnWorkers(2, [&](int w) {
      if (w == 1) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      } else {
        RunOnWorkers(3, [&](int) { ++inner; });
      }
      ++outer;
    });
    EXPECT_EQ(outer.load(), 2) << "trial " << trial;
    EXPECT_EQ(inner.load(), 3) << "trial " << trial;
  }
  // An exception in any call, nested or not, reaches the caller once every call has returned.
  std::atomic<int> calls{0};
  EXPECT_THROW(RunOnWorkers(2,
                            [&](int w) {
                              if (w == 0) {
                                RunOnWorkers(2, [&](int v) {
                                  ++calls;
                                  if (v == 0) throw InputError("nested");
                                });
                              } else {
                                ++calls;
                              }
                            }),
               InputError);
  EXPECT_EQ(calls.load(), 3);
}

TEST(InnKernels, NonFiniteInputGivesNonFiniteOutput) {
  CouplingInn inn(Arch(4, 16, 1, 6, Activation::kTanh), 1);
  inn.Initialise(2, 0.3);
  Eigen::Matrix2Xd y = RandomPoints(40, 1.0, 4);
  y(0, 3) = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Matrix2Xd x = inn.Forward(y);
  EXPECT_FALSE(x.col(3).allFinite());
  EXPECT_TRUE(x.col(2).allFinite());
  EXPECT_TRUE(x.col(4).allFinite());
}

}  // namespace
}  // namespace sddt
