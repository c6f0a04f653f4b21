// Property tests of the coupling INN, instantiated for several architectures: exact inverse,
// every derivative against central finite differences, log-determinant, single-point paths.
#include "sddt/inn.hpp"
#include "testing/architectures.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/LU>

#include "sddt/error.hpp"
#include "sddt/polyline_distance.hpp"

namespace sddt {
namespace {

struct InnCase {
  const char* name;
  InnArchitecture architecture;
  double output_scale;  // standard deviation of the output layers' random weights
};

using sddt::testing::Arch;

class InnProperties : public ::testing::TestWithParam<InnCase> {
 protected:
  void SetUp() override {
    inn_ = CouplingInn(GetParam().architecture, 7);
    // Large output weights make a strongly non-linear map (the clamp keeps it invertible);
    // Fourier subnets need less to reach Jacobian entries of the order of 10.
    inn_.Initialise(11, GetParam().output_scale);
  }
  Eigen::Matrix2Xd RandomPoints(int n, double scale, unsigned seed = 3) const {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> uni(-scale, scale);
    Eigen::Matrix2Xd p(2, n);
    for (int k = 0; k < n; ++k) p.col(k) << uni(rng), uni(rng);
    return p;
  }
  CouplingInn inn_;
};

TEST_P(InnProperties, IdentityWhenOutputLayersAreZero) {
  CouplingInn identity(GetParam().architecture, 5);
  const Eigen::Matrix2Xd y = RandomPoints(50, 3.0);
  EXPECT_LT((identity.Forward(y) - y).cwiseAbs().maxCoeff(), 1e-14);
}

TEST_P(InnProperties, MapIsNotTrivial) {
  const Eigen::Matrix2Xd y = RandomPoints(50, 1.0);
  EXPECT_GT((inn_.Forward(y) - y).cwiseAbs().maxCoeff(), 0.1);
  Jacobians2 J;
  inn_.Forward(y, &J);
  EXPECT_GT(J.cwiseAbs().maxCoeff(), 1.5);
}

TEST_P(InnProperties, InverseRoundTripsToMachinePrecision) {
  for (double scale : {1.0, 10.0, 1e3, 1e6}) {
    const Eigen::Matrix2Xd y = RandomPoints(200, scale);
    const Eigen::Matrix2Xd x = inn_.Forward(y);
    ASSERT_TRUE(x.allFinite()) << "scale " << scale;
    const Eigen::Matrix2Xd y_back = inn_.Inverse(x);
    const Eigen::Matrix2Xd x_back = inn_.Forward(inn_.Inverse(y));
    for (int k = 0; k < y.cols(); ++k) {
      const double ny = std::max(1.0, y.col(k).norm());
      EXPECT_LT((y_back.col(k) - y.col(k)).norm() / ny, 1e-12) << "scale " << scale;
      EXPECT_LT((x_back.col(k) - y.col(k)).norm() / ny, 1e-12) << "scale " << scale;
    }
  }
}

TEST_P(InnProperties, InputJacobianMatchesFiniteDifferences) {
  const Eigen::Matrix2Xd y = RandomPoints(20, 1.5);
  Jacobians2 J;
  Eigen::VectorXd log_det;
  inn_.Forward(y, &J, &log_det);
  const double h = 1e-6;
  for (int k = 0; k < y.cols(); ++k) {
    Eigen::Matrix2d fd;
    for (int d = 0; d < 2; ++d) {
      Eigen::Matrix2Xd yp = y.col(k), ym = y.col(k);
      yp(d, 0) += h;
      ym(d, 0) -= h;
      fd.col(d) = (inn_.Forward(yp) - inn_.Forward(ym)) / (2 * h);
    }
    const Eigen::Matrix2d Jk = Eigen::Map<const Eigen::Matrix2d>(J.col(k).data());
    EXPECT_LT((Jk - fd).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, fd.cwiseAbs().maxCoeff()));
    EXPECT_NEAR(log_det[k], std::log(std::abs(Jk.determinant())), 1e-10);
  }
}

TEST_P(InnProperties, InverseReportsTheForwardJacobianAtItsOutput) {
  const Eigen::Matrix2Xd x = RandomPoints(30, 2.0);
  Jacobians2 J_inv, J_fwd;
  const Eigen::Matrix2Xd y = inn_.Inverse(x, &J_inv);
  inn_.Forward(y, &J_fwd);
  EXPECT_LT((J_inv - J_fwd).cwiseAbs().maxCoeff(),
            1e-10 * std::max(1.0, J_fwd.cwiseAbs().maxCoeff()));
}

TEST_P(InnProperties, SinglePointPathsMatchBatches) {
  const Eigen::Matrix2Xd y = RandomPoints(10, 2.0);
  Jacobians2 J;
  const Eigen::Matrix2Xd x = inn_.Forward(y, &J);
  InnWorkspace ws = inn_.MakeWorkspace();
  for (int k = 0; k < y.cols(); ++k) {
    Eigen::Matrix2d Jp, Jq;
    const Eigen::Vector2d xp = inn_.ForwardPoint(y.col(k), &Jp, ws);
    EXPECT_LT((xp - x.col(k)).norm(), 1e-13 * std::max(1.0, x.col(k).norm()));
    EXPECT_LT((Jp - Eigen::Map<const Eigen::Matrix2d>(J.col(k).data())).norm(), 1e-11 * Jp.norm());
    Eigen::Vector2d yq;
    inn_.InverseWithJacobian(x.col(k), &yq, &Jq, ws);
    EXPECT_LT((yq - y.col(k)).norm(), 1e-12 * std::max(1.0, y.col(k).norm()));
    EXPECT_LT((Jq - Jp).norm(), 1e-10 * Jp.norm());
  }
}

// The inverse's own Jacobian dy/dx against central differences of the inverse, and the inverse
// of dx/dy.
TEST_P(InnProperties, InverseJacobianMatchesFiniteDifferences) {
  const Eigen::Matrix2Xd x = RandomPoints(20, 2.0, 41);
  InnWorkspace ws = inn_.MakeWorkspace();
  const double h = 1e-6;
  for (int k = 0; k < x.cols(); ++k) {
    Eigen::Vector2d y;
    Eigen::Matrix2d J_x_y, J_y_x;
    inn_.InverseWithJacobian(x.col(k), &y, &J_x_y, ws, nullptr, &J_y_x);
    Eigen::Matrix2d fd;
    for (int d = 0; d < 2; ++d) {
      Eigen::Vector2d yp, ym;
      inn_.InverseWithJacobian(x.col(k) + h * Eigen::Vector2d::Unit(d), &yp, nullptr, ws);
      inn_.InverseWithJacobian(x.col(k) - h * Eigen::Vector2d::Unit(d), &ym, nullptr, ws);
      fd.col(d) = (yp - ym) / (2 * h);
    }
    EXPECT_LT((J_y_x - fd).cwiseAbs().maxCoeff(), 1e-6 * std::max(1.0, fd.cwiseAbs().maxCoeff()))
        << "point " << k;
    EXPECT_LT((J_y_x * J_x_y - Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff(),
              1e-12 * J_y_x.norm() * J_x_y.norm())
        << "point " << k;
  }
}

// Second derivatives of F (forward and from the inverse's output end) against central differences
// of the exact Jacobian, and symmetric.
TEST_P(InnProperties, SecondDerivativesMatchFiniteDifferencesOfTheJacobian) {
  const Eigen::Matrix2Xd y = RandomPoints(20, 1.5, 31);
  InnWorkspace ws = inn_.MakeWorkspace();
  const double h = 1e-6;  // the Fourier maps curve on a scale of 1e-3
  double largest = 0.0;
  for (int k = 0; k < y.cols(); ++k) {
    Hessians2 H, H_inv;
    Eigen::Matrix2d J, J_with_H;
    const Eigen::Vector2d x = inn_.ForwardPoint(y.col(k), &J, ws);
    EXPECT_EQ(inn_.ForwardPoint(y.col(k), &J_with_H, ws, &H), x);
    EXPECT_LT((J_with_H - J).norm(), 1e-14 * J.norm());
    Eigen::Vector2d y_back;
    inn_.InverseWithJacobian(x, &y_back, nullptr, ws, &H_inv);
    // fd[i](l, d) = d J(i, l) / dy_d = d^2 x_i / dy_l dy_d.
    // Fourth-order stencil: the Fourier maps are curved enough for h^2 errors to show.
    auto jacobian = [&](const Eigen::Vector2d& q) {
      Eigen::Matrix2d Jq;
      inn_.ForwardPoint(q, &Jq, ws);
      return Jq;
    };
    Hessians2 fd;
    for (int d = 0; d < 2; ++d) {
      const Eigen::Vector2d dy = h * Eigen::Vector2d::Unit(d);
      const Eigen::Matrix2d dJ = (8.0 * (jacobian(y.col(k) + dy) - jacobian(y.col(k) - dy)) -
                                  (jacobian(y.col(k) + 2.0 * dy) - jacobian(y.col(k) - 2.0 * dy))) /
                                 (12.0 * h);
      for (int i = 0; i < 2; ++i) fd[i].col(d) = dJ.row(i).transpose();
    }
    for (int i = 0; i < 2; ++i) {
      const double scale = std::max(1.0, fd[i].cwiseAbs().maxCoeff());
      largest = std::max(largest, fd[i].cwiseAbs().maxCoeff());
      EXPECT_LT((H[i] - fd[i]).cwiseAbs().maxCoeff(), 1e-6 * scale) << "point " << k;
      EXPECT_LT((H_inv[i] - H[i]).cwiseAbs().maxCoeff(), 1e-10 * scale) << "point " << k;
      EXPECT_NEAR(H[i](0, 1), H[i](1, 0), 1e-14 * scale);
    }
  }
  EXPECT_GT(largest, 1.0) << "the random map should be curved";
}

TEST_P(InnProperties, ParameterJacobianMatchesFiniteDifferences) {
  const Eigen::Matrix2Xd y = RandomPoints(6, 1.5);
  Eigen::MatrixXd J;
  inn_.ParameterJacobian(y, &J);
  ASSERT_EQ(J.rows(), 12);
  ASSERT_EQ(J.cols(), inn_.num_parameters());
  CouplingInn probe = inn_;
  const Eigen::VectorXd theta = inn_.parameters();
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> pick(0, inn_.num_parameters() - 1);
  const double h = 1e-6;
  // Every parameter of the first and the last subnet, and a random sample of the rest.
  std::vector<int> indices;
  const int per_subnet = GetParam().architecture.NumSubnetParameters();
  for (int p = 0; p < per_subnet; ++p) indices.push_back(p);
  for (int p = inn_.num_parameters() - per_subnet; p < inn_.num_parameters(); ++p)
    indices.push_back(p);
  for (int r = 0; r < 200; ++r) indices.push_back(pick(rng));
  for (int p : indices) {
    Eigen::VectorXd tp = theta, tm = theta;
    tp[p] += h;
    tm[p] -= h;
    probe.set_parameters(tp);
    const Eigen::Matrix2Xd xp = probe.Forward(y);
    probe.set_parameters(tm);
    const Eigen::Matrix2Xd xm = probe.Forward(y);
    const Eigen::Matrix2Xd fd = (xp - xm) / (2 * h);
    for (int k = 0; k < y.cols(); ++k) {
      for (int d = 0; d < 2; ++d) {
        ASSERT_NEAR(J(2 * k + d, p), fd(d, k), 1e-6 * std::max(1.0, std::abs(fd(d, k))))
            << "parameter " << p << " point " << k << " output " << d;
      }
    }
  }
}

TEST_P(InnProperties, BackwardAgreesWithTheJacobianAndFiniteDifferences) {
  const Eigen::Matrix2Xd y = RandomPoints(9, 1.5);
  const Eigen::Matrix2Xd g = RandomPoints(9, 1.0, 17);
  InnTape tape;
  inn_.Forward(y, nullptr, nullptr, &tape);
  Eigen::VectorXd grad;
  Eigen::Matrix2Xd grad_y;
  Eigen::MatrixXd rows;
  inn_.Backward(tape, g, &grad, &grad_y, &rows);
  Eigen::MatrixXd J;
  inn_.ParameterJacobian(y, &J);
  Eigen::VectorXd expected = Eigen::VectorXd::Zero(inn_.num_parameters());
  for (int k = 0; k < y.cols(); ++k) {
    const Eigen::RowVectorXd row_k = g(0, k) * J.row(2 * k) + g(1, k) * J.row(2 * k + 1);
    EXPECT_LT((rows.row(k) - row_k).cwiseAbs().maxCoeff(),
              1e-12 * std::max(1.0, row_k.cwiseAbs().maxCoeff()));
    expected += row_k.transpose();
  }
  EXPECT_LT((grad - expected).cwiseAbs().maxCoeff(),
            1e-11 * std::max(1.0, expected.cwiseAbs().maxCoeff()));
  // Input cotangent: d/dy of g . F(y) by finite differences.
  const double h = 1e-6;
  for (int k = 0; k < y.cols(); ++k) {
    for (int d = 0; d < 2; ++d) {
      Eigen::Matrix2Xd yp = y.col(k), ym = y.col(k);
      yp(d, 0) += h;
      ym(d, 0) -= h;
      const double fd = g.col(k).dot((inn_.Forward(yp) - inn_.Forward(ym)).col(0)) / (2 * h);
      EXPECT_NEAR(grad_y(d, k), fd, 1e-6 * std::max(1.0, std::abs(fd)));
    }
  }
}

// Batches are processed in chunks of columns: a batch that spans several chunks (with a ragged
// last one) must give what the points give one at a time, and a reused tape must not carry
// anything over from a previous, larger batch.
TEST_P(InnProperties, BatchesSpanningSeveralChunksMatchSinglePoints) {
  // The reference's chunks (the fast kernels' ragged chunks are checked against the reference in
  // inn_kernels_test.cpp): a batch and its single points then run the same arithmetic.
  inn_.set_kernels(InnKernels::kReference);
  const int m = 613;
  const Eigen::Matrix2Xd y = RandomPoints(m, 1.5, 21);
  const Eigen::Matrix2Xd g = RandomPoints(m, 1.0, 22);
  InnTape tape;
  inn_.Forward(RandomPoints(1000, 1.0, 23), nullptr, nullptr, &tape);  // a larger batch first
  Jacobians2 J;
  Eigen::VectorXd log_det;
  const Eigen::Matrix2Xd x = inn_.Forward(y, &J, &log_det, &tape);
  Eigen::VectorXd grad;
  Eigen::Matrix2Xd grad_y;
  Eigen::MatrixXd rows;
  inn_.Backward(tape, g, &grad, &grad_y, &rows);
  ASSERT_EQ(rows.rows(), m);
  Eigen::VectorXd grad_sum = Eigen::VectorXd::Zero(inn_.num_parameters());
  InnWorkspace ws = inn_.MakeWorkspace();
  for (int k : {0, 255, 256, 257, 511, 512, m - 1}) {
    Eigen::Matrix2d Jk;
    const Eigen::Vector2d xk = inn_.ForwardPoint(y.col(k), &Jk, ws);
    EXPECT_LT((xk - x.col(k)).norm(), 1e-13) << "point " << k;
    EXPECT_LT((Jk - Eigen::Map<const Eigen::Matrix2d>(J.col(k).data())).norm(), 1e-12);
    EXPECT_NEAR(log_det[k], std::log(std::abs(Jk.determinant())), 1e-12);
    InnTape one;
    inn_.Forward(y.col(k), nullptr, nullptr, &one);
    Eigen::VectorXd grad_k;
    Eigen::Matrix2Xd grad_y_k;
    inn_.Backward(one, g.col(k), &grad_k, &grad_y_k);
    EXPECT_LT((grad_k.transpose() - rows.row(k)).cwiseAbs().maxCoeff(),
              1e-12 * std::max(1.0, grad_k.cwiseAbs().maxCoeff()))
        << "point " << k;
    EXPECT_LT((grad_y_k.col(0) - grad_y.col(k)).norm(), 1e-12) << "point " << k;
  }
  for (int k = 0; k < m; ++k) grad_sum += rows.row(k).transpose();
  EXPECT_LT((grad_sum - grad).cwiseAbs().maxCoeff(), 1e-10 * std::max(1.0, grad.norm()));
}

// The adaptive polyline of F(circle) stays within its tolerance of the curve: every point of a
// much denser uniform sampling lies that close to it (the bisection only stops where chords are
// straight to the tolerance), with fewer points than the uniform sampling.
TEST_P(InnProperties, AdaptiveImageOfACircleIsWithinItsTolerance) {
  const double tolerance = 1e-5;
  const Eigen::Vector2d centre(0.2, -0.1);
  const Eigen::Matrix2Xd polyline = SampleImageOfCircle(inn_, centre, 1.3, tolerance, 256);
  const int dense = 1 << 17;
  Eigen::Matrix2Xd y(2, dense);
  for (int k = 0; k < dense; ++k) {
    const double phi = 2.0 * 3.14159265358979323846 * k / dense;
    y.col(k) = centre + 1.3 * Eigen::Vector2d(std::cos(phi), std::sin(phi));
  }
  const Eigen::Matrix2Xd curve = inn_.Forward(y);
  Eigen::VectorXd d;
  PolylineDistance(polyline).Query(curve, &d);
  EXPECT_LT(d.maxCoeff(), 2.0 * tolerance);
  EXPECT_LT(polyline.cols(), dense);
  EXPECT_GT(polyline.cols(), 256);  // the random maps bend more than 256 chords can follow
  // A cap on the points stops the refinement before it would pass the cap.
  const Eigen::Matrix2Xd capped = SampleImageOfCircle(inn_, centre, 1.3, tolerance, 256, 300);
  EXPECT_GE(capped.cols(), 256);
  EXPECT_LE(capped.cols(), 300);
}

TEST_P(InnProperties, NoNonFiniteValuesFarAway) {
  const Eigen::Matrix2Xd y = RandomPoints(100, 1e6, 9);
  Jacobians2 J;
  Eigen::VectorXd log_det;
  EXPECT_TRUE(inn_.Forward(y, &J, &log_det).allFinite());
  EXPECT_TRUE(J.allFinite());
  EXPECT_TRUE(log_det.allFinite());
  EXPECT_TRUE(inn_.Inverse(y, &J).allFinite());
  EXPECT_TRUE(J.allFinite());
}

INSTANTIATE_TEST_SUITE_P(
    Architectures, InnProperties,
    ::testing::Values(InnCase{"tanh_plain", Arch(3, 8, 1, 0, Activation::kTanh), 0.4},
                      InnCase{"tanh_deep", Arch(4, 6, 3, 0, Activation::kTanh), 0.4},
                      InnCase{"silu_fourier", Arch(3, 8, 2, 4, Activation::kSilu), 0.15},
                      InnCase{"tanh_fourier", Arch(2, 5, 2, 8, Activation::kTanh), 0.15}),
    [](const ::testing::TestParamInfo<InnCase>& param_info) {
      return std::string(param_info.param.name);
    });

TEST(InnArchitecture, CountsAndValidation) {
  InnArchitecture a = Arch(8, 64, 2, 0, Activation::kTanh);
  // The paper's network: 8 blocks of 1-64-64-2 subnets, two couplings each.
  EXPECT_EQ(a.NumSubnetParameters(), (1 * 64 + 64) + (64 * 64 + 64) + (64 * 2 + 2));
  EXPECT_EQ(CouplingInn(a).num_parameters(), 16 * a.NumSubnetParameters());
  std::string why;
  a.depth = 0;
  EXPECT_FALSE(a.IsValid(&why));
  EXPECT_NE(why.find("depth"), std::string::npos);
  EXPECT_THROW(CouplingInn{a}, InputError);
  EXPECT_THROW(ActivationFromString("relu"), InputError);
}

TEST(InnArchitecture, CountsAreSixtyFourBitAndBounded) {
  // 16 blocks of 1-4096x16-2 subnets: 8.05e9 parameters, which an int count wrapped.
  const InnArchitecture big = Arch(16, 4096, 16, 0, Activation::kTanh);
  const std::int64_t w = 4096;
  const std::int64_t subnet = (w + w) + 15 * (w * w + w) + (2 * w + 2);
  EXPECT_EQ(big.NumSubnetParameters(), subnet);
  EXPECT_EQ(big.NumParameters(), 32 * subnet);
  std::string why;
  EXPECT_FALSE(big.IsValid(&why));
  EXPECT_NE(why.find(std::to_string(32 * subnet) + " parameters"), std::string::npos) << why;
  EXPECT_NE(why.find("at most " + std::to_string(InnArchitecture::kMaxParameters)),
            std::string::npos)
      << why;
  EXPECT_THROW(CouplingInn{big}, InputError);
  EXPECT_EQ(big.Describe().rfind("invalid architecture", 0), 0u) << big.Describe();
  // Just inside the limit and just past it.
  InnArchitecture a = Arch(1, 2048, 1, 0, Activation::kTanh);  // 2 x 8194 parameters
  EXPECT_TRUE(a.IsValid(&why)) << why;
  a.depth = 2;  // 2 x (4096 + 4196352 + 4098) = 8409092 > 8388608
  EXPECT_FALSE(a.IsValid(&why));
  EXPECT_NE(why.find("8409092"), std::string::npos) << why;
  // Fields outside their ranges say so, and counts that would overflow 64 bits throw instead of
  // wrapping.
  InnArchitecture huge = Arch(1, std::numeric_limits<int>::max(), std::numeric_limits<int>::max(),
                              std::numeric_limits<int>::max(), Activation::kTanh);
  EXPECT_FALSE(huge.IsValid(&why));
  EXPECT_NE(why.find("width must be an integer in [1, 4096]"), std::string::npos) << why;
  EXPECT_THROW(huge.NumParameters(), InputError);
  EXPECT_EQ(huge.Describe().rfind("invalid architecture", 0), 0u);
}

TEST(Inn, ImagesThatLeaveDoublePrecisionAreRefused) {
  const InnArchitecture arch = Arch(3, 8, 2, 1, Activation::kTanh);
  CouplingInn inn(arch, 1);
  inn.Initialise(2, 0.3);
  // A sane network passes and its image of a circle is returned.
  EXPECT_EQ(SampleImageOfCircle(inn, Eigen::Vector2d::Zero(), 1.0, 1e-4).cols() >= 4096, true);
  // Finite but huge weights: the shifts reach 1e200 and every point of the circle lands on the
  // same image; before, these went on as inf or a polyline of identical points.
  for (double scale : {1e200, 1e300}) {
    inn.Initialise(2, scale);
    try {
      SampleImageOfCircle(inn, Eigen::Vector2d::Zero(), 1.0, 1e-4);
      ADD_FAILURE() << "expected sddt::Error for weights of " << scale;
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("at phase"), std::string::npos) << what;
      EXPECT_TRUE(what.find("not finite") != std::string::npos ||
                  what.find("farther than 1e+06") != std::string::npos)
          << what;
    }
  }
  // Within range but not invertible in double precision: every coupling scales by exp(-20), so
  // after 20 blocks the images of all points coincide (to rounding) near the last shift.
  InnArchitecture contracting = Arch(20, 1, 1, 0, Activation::kTanh);
  contracting.clamp = 20.0;
  CouplingInn flat(contracting);
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(flat.num_parameters());
  const std::int64_t per_subnet = contracting.NumSubnetParameters();  // W1, b1, W_out (2), b_out
  for (int q = 0; q < 2 * contracting.blocks; ++q) {
    theta[q * per_subnet + 4] = -1e3;  // raw log-scale: s = -clamp
    theta[q * per_subnet + 5] = 0.5;   // shift
  }
  flat.set_parameters(theta);
  const Eigen::Matrix2Xd y = 0.5 * Eigen::Matrix2Xd::Random(2, 16);
  const Eigen::Matrix2Xd x = flat.Forward(y);
  ASSERT_TRUE(x.allFinite());
  ASSERT_LT(x.cwiseAbs().maxCoeff(), 10.0);
  const ImageCheck check = CheckImages(flat, y, x);
  EXPECT_FALSE(check.ok());
  EXPECT_NE(check.reason.find("not invertible in double precision"), std::string::npos)
      << check.reason;
  EXPECT_THROW(SampleImageOfCircle(flat, Eigen::Vector2d::Zero(), 1.0, 1e-4), Error);
}

TEST(Inn, InitialisationIsDeterministicForASeed) {
  CouplingInn a(InnArchitecture(), 3), b(InnArchitecture(), 3), c(InnArchitecture(), 4);
  a.Initialise(42, 0.1);
  b.Initialise(42, 0.1);
  c.Initialise(43, 0.1);
  EXPECT_EQ(a.parameters(), b.parameters());
  EXPECT_NE(a.parameters(), c.parameters());
}

TEST(Inn, RejectsParametersOfTheWrongSize) {
  CouplingInn inn;
  EXPECT_THROW(inn.set_parameters(Eigen::VectorXd::Zero(3)), InputError);
}

}  // namespace
}  // namespace sddt
