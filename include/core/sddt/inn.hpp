#pragma once
// Coupling-based invertible network on R^2 (RealNVP affine couplings), with its exact inverse,
// its input Jacobian and log-determinant, and batched reverse-mode derivatives with respect to
// its parameters. Points are the columns of a Matrix2Xd; the INN acts on the sketch's
// normalised coordinates (see sddt/model.hpp).
//
// One block = two affine couplings and a fixed rotation:
//   v0 <- v0 * exp(s_a(v1)) + t_a(v1)          (coupling a: update v0 given v1)
//   v1 <- v1 * exp(s_b(v0)) + t_b(v0)          (coupling b: update v1 given the new v0)
//   v  <- R_k v
// and its exact inverse, in reverse order: v <- R_k^T v, v1 <- (v1 - t_b(v0)) * exp(-s_b(v0)),
// v0 <- (v0 - t_a(v1)) * exp(-s_a(v1)). (The paper prints exp(+p) in the inverse: a sign typo.)
// The log-scale is soft-clamped, s = c * tanh(raw / c), so |s| < c and exp(s) never overflows.
// The rotations R_0..R_{K-2} turn by the golden angle; R_{K-1} undoes their product, so a
// network whose subnets output zero is exactly the identity.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace sddt {
namespace inn_kernels {
struct Net;
}

enum class Activation { kTanh, kSilu };
const char* ToString(Activation activation);
// Throws sddt::InputError for an unknown name ("tanh", "silu").
Activation ActivationFromString(const std::string& name);

struct InnArchitecture {
  // Limits IsValid() enforces, so that every size below is exact in 64 bits and a network (and
  // its file) stays within memory: kMaxParameters doubles are 64 MiB, and their model file is
  // within the reader's 256 MiB bound (sddt/model.hpp).
  static constexpr int kMaxBlocks = 256;
  static constexpr int kMaxWidth = 4096;
  static constexpr int kMaxDepth = 16;
  static constexpr int kMaxFourierFrequencies = 64;
  static constexpr double kMaxClamp = 20.0;
  static constexpr std::int64_t kMaxParameters = std::int64_t{1} << 23;  // 8388608

  int blocks = 8;  // coupling blocks, each updating both coordinates
  int width = 32;  // hidden units per subnet layer
  int depth = 2;   // hidden layers per subnet (>= 1)
  // k_max: subnet inputs (w, sin k pi w, cos k pi w), k = 1..k_max, where w = 3 tanh(u / 3) ~ u
  // near the sketch saturates far away, so F tends to an affine map there (see inn.cpp).
  int fourier_frequencies = 0;
  double clamp = 2.0;  // soft clamp of the log-scale
  Activation activation = Activation::kTanh;

  // Every field in its range and at most kMaxParameters parameters; `why` names the field (or
  // the count) and the limit.
  bool IsValid(std::string* why) const;
  int NumFeatures() const { return 1 + 2 * fourier_frequencies; }
  // Counts in 64-bit arithmetic; they throw sddt::InputError when a count does not fit in 64
  // bits (only possible for an architecture that is not IsValid()).
  std::int64_t NumSubnetParameters() const;
  std::int64_t NumParameters() const;
  // e.g. "8 blocks x 2 couplings, subnets 17-32-32-2 tanh, clamp 2, 12345 parameters"
  std::string Describe() const;
};

// Per-point 2x2 Jacobians, column k = [J(0,0), J(1,0), J(0,1), J(1,1)] (column-major) of point k.
using Jacobians2 = Eigen::Matrix<double, 4, Eigen::Dynamic>;

// Second derivatives of a map x(y) from R^2 to R^2 at one point: H[i](k, l) = d^2 x_i / dy_k dy_l,
// each symmetric.
using Hessians2 = std::array<Eigen::Matrix2d, 2>;

// d(J(y) v)/dy for a fixed vector v, from the second derivatives of x(y): row i is (H[i] v)^T.
inline Eigen::Matrix2d JacobianTimesVectorDerivative(const Hessians2& H_x_yy,
                                                     const Eigen::Vector2d& v) {
  Eigen::Matrix2d D;
  D.row(0) = (H_x_yy[0] * v).transpose();
  D.row(1) = (H_x_yy[1] * v).transpose();
  return D;
}

// Which implementation a network's batched passes (Forward, Inverse and Backward) use. kAuto: the
// fastest kernels this CPU runs, chosen at run time from its feature bits (AVX-512, else AVX2 with
// FMA, else the x86-64 baseline; the library runs on any x86-64). kReference: the original
// Eigen implementation, kept as the reference the kernels are tested and benchmarked against (and
// used by every kernel choice for what the kernels do not compute: per-point Jacobians and
// log-determinants). kBaseline, kAvx2 and kAvx512 force one instruction set. The kernels agree
// with the reference to rounding, not bit for bit; for a given choice on a given machine results
// are deterministic. The environment variable SDDT_INN_KERNELS (reference, baseline, avx2, avx512,
// auto), read once, sets the default of new networks.
enum class InnKernels { kAuto, kReference, kBaseline, kAvx2, kAvx512 };

// Intermediates of one batched forward pass, kept for a reverse pass at the same points. The batch
// is processed in chunks of columns small enough to stay in cache; a tape reused for a batch of the
// same size reuses its buffers (no allocation after the first pass).
struct InnTape {
  struct Coupling {
    Eigen::RowVectorXd updated_in;           // the updated coordinate before the coupling
    Eigen::RowVectorXd s, exp_s;             // clamped log-scale and its exponential
    Eigen::MatrixXd features;                // subnet inputs (NumFeatures x chunk)
    Eigen::MatrixXd features_du;             // d features / d u
    std::vector<Eigen::MatrixXd> pre, post;  // per hidden layer: pre-activation, activation
  };
  struct Chunk {
    Eigen::Index first = 0, count = 0;  // columns [first, first + count) of the batch
    std::vector<Coupling> couplings;    // 2 * blocks, in forward order
  };
  std::vector<Chunk> chunks;
  int num_points = 0;
  // The fast kernels' tape instead of `chunks`: per chunk of 256 points and coupling, the updated
  // and the conditioning coordinate before it and the subnet's hidden activations, tanh(raw /
  // clamp) and exp(s) (the reverse pass recomputes only the features; 2.5 KiB per point at the
  // fit's default architecture).
  std::vector<double> states;
  bool fast = false;  // true when `states` holds the tape
  // The kernels that wrote `states` (never kAuto or kReference): the reverse pass runs the same
  // ones, so its subnets recompute the forward pass's bits whatever the network uses since.
  InnKernels kernels = InnKernels::kBaseline;
};

const char* ToString(InnKernels kernels);
// Whether this CPU runs them (kAuto and kReference: always).
bool IsSupported(InnKernels kernels);
// kAuto resolved on this CPU: kAvx512, kAvx2 or kBaseline.
InnKernels BestInnKernels();
// Thread count of networks made from now on (CouplingInn::set_threads); 1 unless set. Values
// below 1 count as 1.
void SetDefaultInnThreads(int threads);
int DefaultInnThreads();

// Preallocated scratch for the allocation-free single-point path (one per thread). Made by
// CouplingInn::MakeWorkspace(); CouplingInn::IsCompatible() checks one taken from elsewhere.
struct InnWorkspace {
  std::vector<Eigen::MatrixX3d> layers;  // per hidden layer: value, d/du and d^2/du^2
  std::vector<Eigen::ArrayXd> post;      // per hidden layer: the activation's scratch
  Eigen::MatrixX3d features;             // subnet inputs, d/du and d^2/du^2
  std::vector<double> kernel_scratch;    // the fast kernels' single-point subnet
};

class CouplingInn {
 public:
  // The identity map: hidden layers get a seeded Xavier draw, output layers are zero.
  explicit CouplingInn(const InnArchitecture& architecture = InnArchitecture(),
                       std::uint64_t seed = 0);

  const InnArchitecture& architecture() const { return architecture_; }
  // At most InnArchitecture::kMaxParameters, so it fits in an int.
  int num_parameters() const { return static_cast<int>(parameters_.size()); }
  const Eigen::VectorXd& parameters() const { return parameters_; }
  // Throws sddt::InputError when the size differs from num_parameters().
  void set_parameters(const Eigen::Ref<const Eigen::VectorXd>& parameters);
  // Re-draws every weight from the seed: hidden layers Xavier-normal, output layers normal with
  // standard deviation output_scale (0 gives the identity map). Deterministic for a seed.
  void Initialise(std::uint64_t seed, double output_scale = 0.0);

  // The implementation of the batched passes (see InnKernels); throws sddt::InputError for an
  // instruction set this CPU lacks.
  void set_kernels(InnKernels kernels);
  InnKernels kernels() const { return kernels_; }
  // Threads the fast kernels' batched passes use (at least 1): each chunk of 256 points goes to
  // one thread and chunk results are combined in chunk order, so results are identical for any
  // count. New networks take DefaultInnThreads().
  void set_threads(int threads);
  int threads() const { return threads_; }

  // x = F(y) for every column. Optionally the per-point Jacobian dx/dy and log|det dx/dy|, and
  // the tape for a later Backward() at the same points.
  Eigen::Matrix2Xd Forward(const Eigen::Ref<const Eigen::Matrix2Xd>& y, Jacobians2* J_x_y = nullptr,
                           Eigen::VectorXd* log_det = nullptr, InnTape* tape = nullptr) const;
  // y = F^-1(x) for every column, optionally with the Jacobian dx/dy of F at y.
  Eigen::Matrix2Xd Inverse(const Eigen::Ref<const Eigen::Matrix2Xd>& x,
                           Jacobians2* J_x_y_at_y = nullptr) const;

  // J_F(y_k) dy_k for every column (a Jacobian-vector product, forward mode): the per-point
  // directional derivative without forming the Jacobians. What the batched policy needs
  // (J_F g along the base field). Throws sddt::InputError for sizes that differ.
  Eigen::Matrix2Xd JacobianVectorProduct(const Eigen::Ref<const Eigen::Matrix2Xd>& y,
                                         const Eigen::Ref<const Eigen::Matrix2Xd>& dy) const;

  // Reverse pass with cotangents g (2 x M) on the outputs of the taped forward pass. Each output
  // is optional:
  //   grad_theta (P):     sum_k g_k^T dx_k/dtheta
  //   grad_y (2 x M):     g_k^T dx_k/dy_k
  //   per_point (M x P):  row k = g_k^T dx_k/dtheta (dense constraint-Jacobian rows)
  void Backward(const InnTape& tape, const Eigen::Ref<const Eigen::Matrix2Xd>& g,
                Eigen::VectorXd* grad_theta, Eigen::Matrix2Xd* grad_y = nullptr,
                Eigen::MatrixXd* per_point = nullptr) const;
  // Full per-point parameter Jacobian: rows 2k and 2k+1 of J (2M x P) are dx_k/dtheta.
  void ParameterJacobian(const Eigen::Ref<const Eigen::Matrix2Xd>& y, Eigen::MatrixXd* J) const;

  // Single point, allocation-free once the workspace is made: y = F^-1(x), optionally the
  // Jacobian of F at y, its second derivatives at y (exact, forward mode on the subnets' scalar
  // input) and the Jacobian of F^-1 at x, accumulated step by step: a strongly bent F has a J_x_y
  // too ill-conditioned to invert (entries ~1e8, determinant exp(sum s) ~ 1). What the policy's
  // Jacobian needs. With the fast kernels (kernels() not kReference) each subnet runs vectorised
  // over its hidden units (about 1.7 us per policy query at the fit's default architecture on
  // AVX-512, bench/results/single_query/); the values are the same bits with or without the
  // second derivatives. noexcept: non-finite input gives non-finite output, never an exception.
  // `ws` must be compatible with this network (IsCompatible).
  InnWorkspace MakeWorkspace() const;
  // True when ws has the buffers the single-point paths need: made by MakeWorkspace() of a network
  // with the same width, depth and Fourier features (blocks, clamp and activation do not change
  // the scratch). Using an incompatible workspace is undefined behaviour.
  bool IsCompatible(const InnWorkspace& ws) const noexcept;
  void InverseWithJacobian(const Eigen::Vector2d& x, Eigen::Vector2d* y, Eigen::Matrix2d* J_x_y,
                           InnWorkspace& ws, Hessians2* H_x_yy = nullptr,
                           Eigen::Matrix2d* J_y_x = nullptr) const noexcept;
  Eigen::Vector2d ForwardPoint(const Eigen::Vector2d& y, Eigen::Matrix2d* J_x_y, InnWorkspace& ws,
                               Hessians2* H_x_yy = nullptr) const noexcept;

 private:
  struct Layer {
    int rows, cols, weight_offset, bias_offset;
  };
  void BuildLayout();
  // Forward and Backward on one chunk of columns (the public versions split the batch).
  void ForwardChunk(Eigen::Ref<Eigen::Matrix2Xd> v, Jacobians2* J_x_y, Eigen::VectorXd* log_det,
                    InnTape::Chunk* tape) const;
  void BackwardChunk(const InnTape::Chunk& tape, Eigen::Ref<Eigen::Matrix2Xd> G,
                     Eigen::VectorXd* grad_theta, Eigen::MatrixXd* per_point) const;
  void InverseChunk(Eigen::Ref<Eigen::Matrix2Xd> v, Jacobians2* J_x_y_at_y) const;
  // The fast kernels' versions of Forward (no Jacobian, no log-determinant), Inverse (no Jacobian)
  // and Backward (on a fast tape).
  inn_kernels::Net KernelNet() const;
  void ForwardFast(Eigen::Matrix2Xd& v, InnTape* tape) const;
  void InverseFast(Eigen::Matrix2Xd& v) const;
  void TangentFast(Eigen::Matrix2Xd& v, Eigen::Matrix2Xd& dv) const;
  void BackwardFast(const InnTape& tape, Eigen::Matrix2Xd& G, Eigen::VectorXd* grad_theta,
                    Eigen::MatrixXd* per_point) const;
  // Subnet q on the conditioning values u: fills rec (features, layers, s, exp_s), the shift t and,
  // when want_du, the derivatives of s and t with respect to u.
  void EvaluateSubnet(int q, const Eigen::Ref<const Eigen::RowVectorXd>& u, bool want_du,
                      InnTape::Coupling* rec, Eigen::RowVectorXd* t, Eigen::RowVectorXd* ds_du,
                      Eigen::RowVectorXd* dt_du) const;
  // The same for one value, allocation-free: s, exp(s), t and their first (and, when `second`,
  // second) derivatives with respect to u.
  struct SubnetValue {
    double s, exp_s, t, ds, dt, d2s, d2t;
  };
  SubnetValue SubnetPoint(int q, double u, bool second, InnWorkspace& ws) const noexcept;
  template <int kColumns>
  SubnetValue SubnetPointOfOrder(int q, double u, InnWorkspace& ws) const noexcept;

  InnArchitecture architecture_;
  Eigen::VectorXd parameters_;
  std::vector<Layer> layers_;               // depth + 1 layers of one subnet (offsets within it)
  std::vector<Eigen::Matrix2d> rotations_;  // one per block
  std::vector<int> weight_offsets_, bias_offsets_;  // of layers_, for the kernels
  InnKernels kernels_;
  int threads_;
};

// Where images F(y) may lie: the INN works in normalised coordinates, where the sketch has mean
// radius 1, so an image farther than this from the origin is an overflowing network, not a shape.
constexpr double kMaxImageMagnitude = 1e6;

// Whether images x = F(y) (columns of x; y the points they are the images of) may leave the
// library: every x finite and within kMaxImageMagnitude of the origin, and F^-1(x) back within
// 1e-6 max(1, |x|, |y|) of y. The last fails when F has lost its invertibility to rounding (huge
// shifts or vanishing scales), e.g. when every point of a cycle lands on the same x.
struct ImageCheck {
  Eigen::Index column = -1;  // the first failing column, -1 when all pass
  std::string reason;        // what failed there
  bool ok() const { return column < 0; }
};
ImageCheck CheckImages(const CouplingInn& inn, const Eigen::Ref<const Eigen::Matrix2Xd>& y,
                       const Eigen::Ref<const Eigen::Matrix2Xd>& x);

// The image F(C) of the circle C (centre, radius) as a closed polyline that stays within
// `tolerance` of the curve: `initial` equal phases, then every chord whose midpoint's image lies
// farther than the tolerance from the chord's midpoint is bisected, for up to 16 rounds and
// max_points points (a round that would pass it is not done). Equal phases alone miss the short,
// sharp excursions a fitted F can put between samples (and so under-estimate a Hausdorff distance).
// `phases`, when given, receives each point's phase on the circle (increasing, in [0, 2 pi)).
// Throws sddt::Error, naming the phase, when the polyline fails CheckImages.
Eigen::Matrix2Xd SampleImageOfCircle(const CouplingInn& inn, const Eigen::Vector2d& centre,
                                     double radius, double tolerance, int initial = 4096,
                                     int max_points = 1 << 20,
                                     std::vector<double>* phases = nullptr);

}  // namespace sddt
