// Coupling INN: forward, exact inverse, input Jacobians and batched reverse-mode derivatives.
// Every batched kernel works on rows of 2 x M (or F x M, W x M) blocks so that a batch costs
// matrix products; the single-point path reuses a preallocated workspace and allocates nothing.
#include "sddt/inn.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <sstream>

#include "inn_kernels.hpp"
#include "pass_workers.hpp"
#include "sddt/constants.hpp"
#include "sddt/error.hpp"

namespace sddt {
namespace {

// Golden angle: successive blocks condition on directions that never repeat.
constexpr double kGoldenAngle = 2.39996322972865332;

// Portable, seeded standard normal draws (std::normal_distribution differs between libraries).
class NormalDraws {
 public:
  explicit NormalDraws(std::uint64_t seed) : state_(seed ^ 0x9E3779B97F4A7C15ULL) {}
  double Next() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = Uniform(), u2 = Uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * kPi * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * kPi * u2);
  }

 private:
  // splitmix64, mapped to (0, 1].
  double Uniform() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return (static_cast<double>(z >> 11) + 1.0) * (1.0 / 9007199254740992.0);
  }
  std::uint64_t state_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// Activation and its derivative, elementwise on arrays. `pre` is the pre-activation. tanh is
// written through exp, which Eigen vectorises (its double tanh is scalar std::tanh, several times
// slower); the absolute error stays at rounding level.
template <typename In, typename Out>
void Activate(Activation activation, const In& pre, Out& post) {
  if (activation == Activation::kTanh) {
    post = 1.0 - 2.0 / (1.0 + (2.0 * pre).exp());
  } else {
    post = pre / (1.0 + (-pre).exp());
  }
}

template <typename In, typename Post>
auto ActivationDerivative(Activation activation, const In& pre, const Post& post) {
  using Array = typename In::PlainObject;
  Array d;
  if (activation == Activation::kTanh) {
    d = 1.0 - post.square();
  } else {
    const Array sig = 1.0 / (1.0 + (-pre).exp());
    d = sig * (1.0 + pre * (1.0 - sig));
  }
  return d;
}

// Subnets see w = L tanh(u / L) rather than u: nearly the same near the sketch (|u| <~ 1.5) but
// saturating far away, so that every coupling tends to a fixed affine map and F stays well
// conditioned far outside the region it was fitted on, instead of oscillating or growing there.
constexpr double kInputSaturation = 3.0;

// Subnet inputs of a batch: rows (w, sin(pi w), cos(pi w), ..., sin(K pi w), cos(K pi w)) and their
// derivatives with respect to u. Higher harmonics come from the angle-addition recurrence.
void Features(const Eigen::Ref<const Eigen::RowVectorXd>& u, int frequencies, Eigen::MatrixXd* f,
              Eigen::MatrixXd* f_du) {
  const Eigen::Index m = u.size();
  f->resize(1 + 2 * frequencies, m);
  f_du->resize(1 + 2 * frequencies, m);
  const Eigen::ArrayXXd th = (u.array() / kInputSaturation).tanh();
  const Eigen::ArrayXXd w = kInputSaturation * th, dw_du = 1.0 - th.square();
  f->row(0) = w.matrix();
  f_du->row(0) = dw_du.matrix();
  if (frequencies == 0) return;
  const Eigen::ArrayXXd s1 = (kPi * w).sin(), c1 = (kPi * w).cos();
  Eigen::ArrayXXd sk = s1, ck = c1;
  for (int k = 1; k <= frequencies; ++k) {
    f->row(2 * k - 1) = sk.matrix();
    f->row(2 * k) = ck.matrix();
    f_du->row(2 * k - 1) = ((k * kPi) * ck * dw_du).matrix();
    f_du->row(2 * k) = ((-k * kPi) * sk * dw_du).matrix();
    const Eigen::ArrayXXd next_s = sk * c1 + ck * s1;
    ck = ck * c1 - sk * s1;
    sk = next_s;
  }
}

// The same for one value: column 0 the features, column 1 their derivatives and, for
// kColumns == 3, column 2 their second derivatives.
template <int kColumns>
inline void FeaturesPoint(double u, int frequencies, Eigen::MatrixX3d& f) {
  const double th = std::tanh(u / kInputSaturation);
  const double w = kInputSaturation * th, dw_du = 1.0 - th * th;
  const double d2w_du2 = -2.0 * th * dw_du / kInputSaturation;
  f(0, 0) = w;
  f(0, 1) = dw_du;
  if constexpr (kColumns == 3) f(0, 2) = d2w_du2;
  if (frequencies == 0) return;
  const double s1 = std::sin(kPi * w), c1 = std::cos(kPi * w);
  double sk = s1, ck = c1;
  for (int k = 1; k <= frequencies; ++k) {
    const double omega = k * kPi;
    f(2 * k - 1, 0) = sk;
    f(2 * k, 0) = ck;
    f(2 * k - 1, 1) = omega * ck * dw_du;
    f(2 * k, 1) = -omega * sk * dw_du;
    if constexpr (kColumns == 3) {
      // (sin omega w)'' = -omega^2 sin(omega w) w'^2 + omega cos(omega w) w'', and alike for cos.
      f(2 * k - 1, 2) = -omega * omega * sk * dw_du * dw_du + omega * ck * d2w_du2;
      f(2 * k, 2) = -omega * omega * ck * dw_du * dw_du - omega * sk * d2w_du2;
    }
    const double next_s = sk * c1 + ck * s1;
    ck = ck * c1 - sk * s1;
    sk = next_s;
  }
}

Eigen::Matrix2d Rotation(double angle) {
  Eigen::Matrix2d r;
  r << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
  return r;
}

}  // namespace

const char* ToString(Activation activation) {
  return activation == Activation::kTanh ? "tanh" : "silu";
}

Activation ActivationFromString(const std::string& name) {
  if (name == "tanh") return Activation::kTanh;
  if (name == "silu") return Activation::kSilu;
  throw InputError("unknown activation '" + name + "': expected 'tanh' or 'silu'");
}

const char* ToString(InnKernels kernels) {
  switch (kernels) {
    case InnKernels::kAuto:
      return "auto";
    case InnKernels::kReference:
      return "reference";
    case InnKernels::kBaseline:
      return "baseline";
    case InnKernels::kAvx2:
      return "avx2";
    case InnKernels::kAvx512:
      return "avx512";
  }
  return "unknown";
}

bool IsSupported(InnKernels kernels) {
  switch (kernels) {
    case InnKernels::kAvx512:
      __builtin_cpu_init();
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
             __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw") &&
             __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case InnKernels::kAvx2:
      __builtin_cpu_init();
      return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    default:
      return true;
  }
}

InnKernels BestInnKernels() {
  static const InnKernels best = IsSupported(InnKernels::kAvx512) ? InnKernels::kAvx512
                                 : IsSupported(InnKernels::kAvx2) ? InnKernels::kAvx2
                                                                  : InnKernels::kBaseline;
  return best;
}

namespace {

// The default of new networks: SDDT_INN_KERNELS when set to a name this CPU runs, else kAuto.
InnKernels DefaultKernels() {
  static const InnKernels chosen = [] {
    const char* name = std::getenv("SDDT_INN_KERNELS");
    if (name == nullptr) return InnKernels::kAuto;
    for (InnKernels k : {InnKernels::kAuto, InnKernels::kReference, InnKernels::kBaseline,
                         InnKernels::kAvx2, InnKernels::kAvx512}) {
      if (std::strcmp(name, ToString(k)) == 0 && IsSupported(k)) return k;
    }
    return InnKernels::kAuto;
  }();
  return chosen;
}

// The kernels a choice runs (kAuto resolved).
InnKernels Resolved(InnKernels kernels) {
  return kernels == InnKernels::kAuto ? BestInnKernels() : kernels;
}

// The kernel table for a choice, or null for the reference.
const inn_kernels::Table* KernelTable(InnKernels kernels) {
  switch (Resolved(kernels)) {
    case InnKernels::kBaseline:
      return &inn_kernels::baseline::GetTable();
    case InnKernels::kAvx2:
      return &inn_kernels::avx2::GetTable();
    case InnKernels::kAvx512:
      return &inn_kernels::avx512::GetTable();
    default:
      return nullptr;
  }
}

// Kernel scratch, 64-byte aligned.
class KernelScratch {
 public:
  explicit KernelScratch(std::size_t doubles) : memory_(doubles + 8) {
    void* p = memory_.data();
    std::size_t space = memory_.size() * sizeof(double);
    aligned_ = static_cast<double*>(std::align(64, doubles * sizeof(double), p, space));
  }
  double* data() { return aligned_; }

 private:
  std::vector<double> memory_;
  double* aligned_ = nullptr;
};

}  // namespace

namespace {

// a * b + c in 64 bits, or false when it overflows.
bool MultiplyAdd(std::int64_t a, std::int64_t b, std::int64_t c, std::int64_t* out) {
  std::int64_t product = 0;
  return !__builtin_mul_overflow(a, b, &product) && !__builtin_add_overflow(product, c, out);
}

[[noreturn]] void ThrowCountOverflow(const char* what) {
  throw InputError(std::string("INN architecture: the ") + what +
                   " count overflows 64 bits (the architecture is not valid)");
}

}  // namespace

static_assert(InnArchitecture::kMaxParameters <= std::numeric_limits<int>::max(),
              "parameter offsets and CouplingInn::num_parameters() are int");

bool InnArchitecture::IsValid(std::string* why) const {
  auto fail = [why](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  auto range = [](const char* field, int lo, int hi) {
    return std::string(field) + " must be an integer in [" + std::to_string(lo) + ", " +
           std::to_string(hi) + "]";
  };
  if (blocks < 1 || blocks > kMaxBlocks) return fail(range("blocks", 1, kMaxBlocks));
  if (width < 1 || width > kMaxWidth) return fail(range("width", 1, kMaxWidth));
  if (depth < 1 || depth > kMaxDepth) return fail(range("depth", 1, kMaxDepth));
  if (fourier_frequencies < 0 || fourier_frequencies > kMaxFourierFrequencies)
    return fail(range("fourier_frequencies", 0, kMaxFourierFrequencies));
  if (!(clamp > 0.0) || !std::isfinite(clamp) || clamp > kMaxClamp)
    return fail("clamp must be a finite number in (0, 20]");
  // In range, every count is far below 2^63 (at most ~1.3e11), so NumParameters() is exact.
  const std::int64_t count = NumParameters();
  if (count > kMaxParameters) {
    return fail("the architecture has " + std::to_string(count) + " parameters (" +
                std::to_string(2 * blocks) + " subnets of " +
                std::to_string(NumSubnetParameters()) + "); at most " +
                std::to_string(kMaxParameters) +
                " are allowed (64 MiB of weights): use fewer blocks, a smaller width or depth");
  }
  return true;
}

std::int64_t InnArchitecture::NumSubnetParameters() const {
  const std::int64_t w = width;
  std::int64_t first = 0, hidden = 0, further = 0, output = 0, count = 0;
  const std::int64_t features = 1 + 2 * std::int64_t{fourier_frequencies};
  if (!MultiplyAdd(features, w, w, &first) ||                          // first hidden layer
      !MultiplyAdd(w, w, w, &hidden) ||                                // a further hidden layer
      !MultiplyAdd(std::int64_t{depth} - 1, hidden, first, &further) ||  // depth - 1 of them
      !MultiplyAdd(2, w, 2, &output) ||  // output layer: raw log-scale and shift
      __builtin_add_overflow(further, output, &count)) {
    ThrowCountOverflow("subnet parameter");
  }
  return count;
}

std::int64_t InnArchitecture::NumParameters() const {
  std::int64_t count = 0;
  if (!MultiplyAdd(2 * std::int64_t{blocks}, NumSubnetParameters(), 0, &count))
    ThrowCountOverflow("parameter");
  return count;
}

std::string InnArchitecture::Describe() const {
  // An invalid architecture may have counts that overflow or a depth of billions of layers.
  std::string why;
  if (!IsValid(&why)) return "invalid architecture: " + why;
  std::ostringstream out;
  out << blocks << " blocks x 2 couplings, subnets " << NumFeatures();
  for (int l = 0; l < depth; ++l) out << "-" << width;
  out << "-2 " << ToString(activation) << ", clamp " << clamp;
  if (fourier_frequencies > 0) out << ", Fourier k<=" << fourier_frequencies;
  out << ", " << NumParameters() << " parameters";
  return out.str();
}

CouplingInn::CouplingInn(const InnArchitecture& architecture, std::uint64_t seed)
    : architecture_(architecture), kernels_(DefaultKernels()), threads_(DefaultInnThreads()) {
  std::string why;
  if (!architecture_.IsValid(&why)) throw InputError("invalid INN architecture: " + why);
  BuildLayout();
  Initialise(seed, 0.0);
}

void CouplingInn::BuildLayout() {
  const InnArchitecture& a = architecture_;
  layers_.clear();
  int offset = 0;
  for (int l = 0; l <= a.depth; ++l) {
    Layer layer;
    layer.rows = l == a.depth ? 2 : a.width;
    layer.cols = l == 0 ? a.NumFeatures() : a.width;
    layer.weight_offset = offset;
    offset += layer.rows * layer.cols;
    layer.bias_offset = offset;
    offset += layer.rows;
    layers_.push_back(layer);
  }
  weight_offsets_.clear();
  bias_offsets_.clear();
  for (const Layer& layer : layers_) {
    weight_offsets_.push_back(layer.weight_offset);
    bias_offsets_.push_back(layer.bias_offset);
  }
  rotations_.assign(a.blocks, Rotation(kGoldenAngle));
  rotations_.back() = Rotation(-kGoldenAngle * (a.blocks - 1));
  parameters_ = Eigen::VectorXd::Zero(a.NumParameters());
}

void CouplingInn::set_parameters(const Eigen::Ref<const Eigen::VectorXd>& parameters) {
  if (parameters.size() != parameters_.size()) {
    throw InputError("INN parameters: expected " + std::to_string(parameters_.size()) +
                     " values for " + architecture_.Describe() + ", got " +
                     std::to_string(parameters.size()));
  }
  parameters_ = parameters;
}

namespace {
std::atomic<int> default_threads{1};
}  // namespace

void SetDefaultInnThreads(int threads) { default_threads = std::max(1, threads); }
int DefaultInnThreads() { return default_threads; }

void CouplingInn::set_threads(int threads) { threads_ = std::max(1, threads); }

void CouplingInn::set_kernels(InnKernels kernels) {
  if (!IsSupported(kernels)) {
    throw InputError(std::string("INN kernels '") + ToString(kernels) +
                     "' need instructions this CPU lacks");
  }
  kernels_ = kernels;
}

void CouplingInn::Initialise(std::uint64_t seed, double output_scale) {
  NormalDraws draws(seed);
  const std::int64_t per_subnet = architecture_.NumSubnetParameters();
  for (int q = 0; q < 2 * architecture_.blocks; ++q) {
    double* base = parameters_.data() + static_cast<std::ptrdiff_t>(q) * per_subnet;
    for (std::size_t l = 0; l < layers_.size(); ++l) {
      const Layer& layer = layers_[l];
      const bool output = l + 1 == layers_.size();
      const double sd = output ? output_scale : std::sqrt(2.0 / (layer.rows + layer.cols));
      for (int i = 0; i < layer.rows * layer.cols; ++i)
        base[layer.weight_offset + i] = sd * draws.Next();
      for (int i = 0; i < layer.rows; ++i) {
        base[layer.bias_offset + i] = output ? output_scale * draws.Next() : 0.1 * draws.Next();
      }
    }
  }
}

namespace {

using ConstMatrixMap = Eigen::Map<const Eigen::MatrixXd>;
using ConstVectorMap = Eigen::Map<const Eigen::VectorXd>;

}  // namespace

void CouplingInn::EvaluateSubnet(int q, const Eigen::Ref<const Eigen::RowVectorXd>& u, bool want_du,
                                 InnTape::Coupling* rec, Eigen::RowVectorXd* t,
                                 Eigen::RowVectorXd* ds_du, Eigen::RowVectorXd* dt_du) const {
  const InnArchitecture& a = architecture_;
  const double* base =
      parameters_.data() + static_cast<std::ptrdiff_t>(q) * a.NumSubnetParameters();
  Features(u, a.fourier_frequencies, &rec->features, &rec->features_du);
  rec->pre.resize(a.depth);
  rec->post.resize(a.depth);
  const Eigen::MatrixXd* input = &rec->features;
  Eigen::MatrixXd tangent, next_tangent;
  if (want_du) tangent = rec->features_du;
  for (int l = 0; l < a.depth; ++l) {
    const Layer& layer = layers_[l];
    ConstMatrixMap W(base + layer.weight_offset, layer.rows, layer.cols);
    ConstVectorMap bias(base + layer.bias_offset, layer.rows);
    rec->pre[l].noalias() = W * *input;
    rec->pre[l].colwise() += bias;
    Activate(a.activation, rec->pre[l].array(), rec->post[l]);
    if (want_du) {
      next_tangent.noalias() = W * tangent;
      tangent = (ActivationDerivative(a.activation, rec->pre[l].array(), rec->post[l].array()) *
                 next_tangent.array())
                    .matrix();
    }
    input = &rec->post[l];
  }
  const Layer& out_layer = layers_[a.depth];
  ConstMatrixMap W_out(base + out_layer.weight_offset, 2, out_layer.cols);
  ConstVectorMap b_out(base + out_layer.bias_offset, 2);
  Eigen::Matrix2Xd out = W_out * *input;
  out.colwise() += b_out;
  rec->s = a.clamp * (out.row(0).array() / a.clamp).tanh();
  rec->exp_s = rec->s.array().exp();
  *t = out.row(1);
  if (want_du) {
    const Eigen::Matrix2Xd d_out = W_out * tangent;
    *ds_du = ((1.0 - (rec->s.array() / a.clamp).square()) * d_out.row(0).array()).matrix();
    *dt_du = d_out.row(1);
  }
}

namespace {

void SetIdentity(Jacobians2* J, Eigen::Index m) {
  J->resize(4, m);
  J->row(0).setOnes();
  J->row(1).setZero();
  J->row(2).setZero();
  J->row(3).setOnes();
}

}  // namespace

// Columns per chunk of a batched pass: the tape and temporaries of one coupling on a chunk (a few
// dozen rows of doubles) then stay in cache, and no buffer is large enough for the allocator to
// map and unmap fresh pages on every call.
constexpr Eigen::Index kChunkColumns = 256;

namespace {

// Widest subnets the kernels take: their scratch (a tile's layers and one subnet's lane-wise
// gradient) stays within a few MiB; wider networks use the reference.
constexpr int kMaxKernelWidth = 512;

const inn_kernels::Table* ActiveTable(const InnArchitecture& a, InnKernels kernels) {
  return a.width <= kMaxKernelWidth ? KernelTable(kernels) : nullptr;
}

}  // namespace

inn_kernels::Net CouplingInn::KernelNet() const {
  const InnArchitecture& a = architecture_;
  inn_kernels::Net net;
  net.blocks = a.blocks;
  net.width = a.width;
  net.depth = a.depth;
  net.frequencies = a.fourier_frequencies;
  net.clamp = a.clamp;
  net.silu = a.activation == Activation::kSilu;
  net.parameters = parameters_.data();
  net.per_subnet = a.NumSubnetParameters();
  net.weight_offset = weight_offsets_.data();
  net.bias_offset = bias_offsets_.data();
  net.rotations = rotations_.front().data();  // Matrix2d: 4 contiguous doubles, no padding
  return net;
}

static_assert(sizeof(Eigen::Matrix2d) == 4 * sizeof(double), "rotations are contiguous");

namespace {

// The threads a pass of `chunks` chunks runs on: at most `threads`, one per chunk.
int Workers(int threads, Eigen::Index chunks) {
  return static_cast<int>(std::max<Eigen::Index>(1, std::min<Eigen::Index>(threads, chunks)));
}

// Runs body(chunk, worker) for chunks 0..chunks-1 on up to `threads` threads (worker w takes
// chunks w, w + n, ...). Each chunk's work depends on that chunk alone, so results do not depend
// on the thread count.
template <typename Body>
void ForEachChunk(int threads, Eigen::Index chunks, const Body& body) {
  const int n = Workers(threads, chunks);
  internal::RunOnPassWorkers(n, [&](int worker) {
    for (Eigen::Index c = worker; c < chunks; c += n) body(c, worker);
  });
}

int ChunkCount(Eigen::Index first, Eigen::Index m) {
  return static_cast<int>(std::min<Eigen::Index>(inn_kernels::kChunk, m - first));
}

// Runs kernel(chunk, first column, column count, scratch) on every chunk of m points over
// `threads` threads, with one kernel scratch per worker.
template <typename Kernel>
void RunKernelChunks(const inn_kernels::Table& table, const inn_kernels::Net& net, int threads,
                     Eigen::Index m, const Kernel& kernel) {
  const Eigen::Index chunks = (m + inn_kernels::kChunk - 1) / inn_kernels::kChunk;
  std::vector<KernelScratch> scratch;
  for (int w = 0; w < Workers(threads, chunks); ++w) scratch.emplace_back(table.scratch_doubles(net));
  ForEachChunk(threads, chunks, [&](Eigen::Index c, int worker) {
    const Eigen::Index first = c * inn_kernels::kChunk;
    kernel(c, first, ChunkCount(first, m), scratch[static_cast<std::size_t>(worker)].data());
  });
}

}  // namespace

void CouplingInn::ForwardFast(Eigen::Matrix2Xd& v, InnTape* tape) const {
  const inn_kernels::Table& table = *ActiveTable(architecture_, kernels_);
  const inn_kernels::Net net = KernelNet();
  const Eigen::Index m = v.cols();
  const std::size_t per_chunk = inn_kernels::TapeDoublesPerChunk(net);
  if (tape) {
    tape->chunks.clear();
    tape->states.resize(static_cast<std::size_t>((m + inn_kernels::kChunk - 1) / inn_kernels::kChunk) *
                        per_chunk);
    tape->num_points = static_cast<int>(m);
    tape->fast = true;
    tape->kernels = Resolved(kernels_);
  }
  RunKernelChunks(table, net, threads_, m,
                  [&](Eigen::Index c, Eigen::Index first, int count, double* scratch) {
                    table.forward(net, v.data() + 2 * first, count,
                                  tape ? tape->states.data() + static_cast<std::size_t>(c) * per_chunk
                                       : nullptr,
                                  scratch);
                  });
}

void CouplingInn::InverseFast(Eigen::Matrix2Xd& v) const {
  const inn_kernels::Table& table = *ActiveTable(architecture_, kernels_);
  const inn_kernels::Net net = KernelNet();
  RunKernelChunks(table, net, threads_, v.cols(),
                  [&](Eigen::Index, Eigen::Index first, int count, double* scratch) {
                    table.inverse(net, v.data() + 2 * first, count, scratch);
                  });
}

void CouplingInn::TangentFast(Eigen::Matrix2Xd& v, Eigen::Matrix2Xd& dv) const {
  const inn_kernels::Table& table = *ActiveTable(architecture_, kernels_);
  const inn_kernels::Net net = KernelNet();
  RunKernelChunks(table, net, threads_, v.cols(),
                  [&](Eigen::Index, Eigen::Index first, int count, double* scratch) {
                    table.tangent(net, v.data() + 2 * first, dv.data() + 2 * first, count, scratch);
                  });
}

Eigen::Matrix2Xd CouplingInn::JacobianVectorProduct(
    const Eigen::Ref<const Eigen::Matrix2Xd>& y, const Eigen::Ref<const Eigen::Matrix2Xd>& dy) const {
  if (y.cols() != dy.cols()) {
    throw InputError("JacobianVectorProduct: " + std::to_string(y.cols()) + " points but " +
                     std::to_string(dy.cols()) + " tangents");
  }
  if (ActiveTable(architecture_, kernels_)) {
    Eigen::Matrix2Xd v = y, dv = dy;
    TangentFast(v, dv);
    return dv;
  }
  // The reference: the per-point Jacobians, then the products.
  Jacobians2 J;
  Forward(y, &J);
  Eigen::Matrix2Xd out(2, y.cols());
  for (Eigen::Index k = 0; k < y.cols(); ++k)
    out.col(k) = Eigen::Map<const Eigen::Matrix2d>(J.col(k).data()) * dy.col(k);
  return out;
}

void CouplingInn::BackwardFast(const InnTape& tape, Eigen::Matrix2Xd& G,
                               Eigen::VectorXd* grad_theta, Eigen::MatrixXd* per_point) const {
  // The kernels that made the tape, even when this network has been switched since (to the
  // reference or another instruction set): the tape is laid out in their tiles, and the features
  // recomputed here must match theirs.
  const inn_kernels::Table& table = *KernelTable(tape.kernels);
  const inn_kernels::Net net = KernelNet();
  const Eigen::Index m = G.cols();
  const Eigen::Index chunks = (m + inn_kernels::kChunk - 1) / inn_kernels::kChunk;
  const std::size_t per_chunk = inn_kernels::TapeDoublesPerChunk(net);
  if (per_point) per_point->resize(m, num_parameters());
  // One gradient per chunk, added up in chunk order afterwards: the same sum for any thread count.
  Eigen::MatrixXd chunk_grads(grad_theta ? num_parameters() : 0, grad_theta ? chunks : 0);
  RunKernelChunks(table, net, threads_, m,
                  [&](Eigen::Index c, Eigen::Index first, int count, double* scratch) {
                    table.backward(net, tape.states.data() + static_cast<std::size_t>(c) * per_chunk,
                                   G.data() + 2 * first, count,
                                   grad_theta ? chunk_grads.col(c).data() : nullptr,
                                   per_point ? per_point->data() : nullptr, m, first, scratch);
                  });
  if (grad_theta) {
    grad_theta->setZero(num_parameters());
    for (Eigen::Index c = 0; c < chunks; ++c) *grad_theta += chunk_grads.col(c);
  }
}

Eigen::Matrix2Xd CouplingInn::Forward(const Eigen::Ref<const Eigen::Matrix2Xd>& y,
                                      Jacobians2* J_x_y, Eigen::VectorXd* log_det,
                                      InnTape* tape) const {
  const Eigen::Index m = y.cols();
  Eigen::Matrix2Xd v = y;
  if (!J_x_y && !log_det && ActiveTable(architecture_, kernels_)) {
    ForwardFast(v, tape);
    return v;
  }
  if (tape) {
    tape->fast = false;
    tape->states.clear();
  }
  if (J_x_y) J_x_y->resize(4, m);
  if (log_det) log_det->resize(m);
  const Eigen::Index num_chunks = (m + kChunkColumns - 1) / kChunkColumns;
  if (tape) {
    tape->chunks.resize(static_cast<std::size_t>(num_chunks));
    tape->num_points = static_cast<int>(m);
  }
  InnTape::Chunk scratch;
  Jacobians2 J_chunk;
  Eigen::VectorXd log_det_chunk;
  for (Eigen::Index c = 0; c < num_chunks; ++c) {
    const Eigen::Index first = c * kChunkColumns, count = std::min(kChunkColumns, m - first);
    InnTape::Chunk& rec = tape ? tape->chunks[static_cast<std::size_t>(c)] : scratch;
    rec.first = first;
    rec.count = count;
    ForwardChunk(v.middleCols(first, count), J_x_y ? &J_chunk : nullptr,
                 log_det ? &log_det_chunk : nullptr, &rec);
    if (J_x_y) J_x_y->middleCols(first, count) = J_chunk;
    if (log_det) log_det->segment(first, count) = log_det_chunk;
  }
  return v;
}

void CouplingInn::ForwardChunk(Eigen::Ref<Eigen::Matrix2Xd> v, Jacobians2* J_x_y,
                               Eigen::VectorXd* log_det, InnTape::Chunk* tape) const {
  const InnArchitecture& a = architecture_;
  const Eigen::Index m = v.cols();
  if (J_x_y) SetIdentity(J_x_y, m);
  if (log_det) log_det->setZero(m);
  tape->couplings.resize(2 * a.blocks);
  Eigen::RowVectorXd t, ds_du, dt_du;
  for (int b = 0; b < a.blocks; ++b) {
    for (int c = 0; c < 2; ++c) {
      const int q = 2 * b + c;
      const int i = c, j = 1 - c;  // update v_i conditioned on v_j
      InnTape::Coupling& rec = tape->couplings[q];
      EvaluateSubnet(q, v.row(j), J_x_y != nullptr, &rec, &t, &ds_du, &dt_du);
      rec.updated_in = v.row(i);
      v.row(i) = (v.row(i).array() * rec.exp_s.array() + t.array()).matrix();
      if (log_det) *log_det += rec.s.transpose();
      if (J_x_y) {
        // Row i of the step Jacobian: [d v_i'/d v_i, d v_i'/d v_j] = [e^s, v_i e^s s' + t'].
        const Eigen::ArrayXXd a_ii = rec.exp_s.array();
        const Eigen::ArrayXXd a_ij = rec.updated_in.array() * a_ii * ds_du.array() + dt_du.array();
        for (int col = 0; col < 2; ++col) {
          const int ri = i + 2 * col, rj = j + 2 * col;
          J_x_y->row(ri) = (a_ii * J_x_y->row(ri).array() + a_ij * J_x_y->row(rj).array()).matrix();
        }
      }
    }
    const Eigen::Matrix2d& R = rotations_[b];
    v = R * v;
    if (J_x_y) {
      // J <- R J, one 2 x M column block of the per-point matrices at a time.
      for (int col = 0; col < 2; ++col) {
        Eigen::Matrix2Xd block = R * J_x_y->middleRows(2 * col, 2);
        J_x_y->middleRows(2 * col, 2) = block;
      }
    }
  }
}

Eigen::Matrix2Xd CouplingInn::Inverse(const Eigen::Ref<const Eigen::Matrix2Xd>& x,
                                      Jacobians2* J_x_y_at_y) const {
  const Eigen::Index m = x.cols();
  Eigen::Matrix2Xd v = x;
  if (!J_x_y_at_y && ActiveTable(architecture_, kernels_)) {
    InverseFast(v);
    return v;
  }
  if (J_x_y_at_y) J_x_y_at_y->resize(4, m);
  Jacobians2 J_chunk;
  for (Eigen::Index first = 0; first < m; first += kChunkColumns) {
    const Eigen::Index count = std::min(kChunkColumns, m - first);
    InverseChunk(v.middleCols(first, count), J_x_y_at_y ? &J_chunk : nullptr);
    if (J_x_y_at_y) J_x_y_at_y->middleCols(first, count) = J_chunk;
  }
  return v;
}

void CouplingInn::InverseChunk(Eigen::Ref<Eigen::Matrix2Xd> v, Jacobians2* J_x_y_at_y) const {
  const InnArchitecture& a = architecture_;
  const Eigen::Index m = v.cols();
  // M accumulates the forward Jacobian from the output end: M <- M * A_step.
  Jacobians2* M = J_x_y_at_y;
  if (M) SetIdentity(M, m);
  InnTape::Coupling rec;
  Eigen::RowVectorXd t, ds_du, dt_du;
  for (int b = a.blocks - 1; b >= 0; --b) {
    const Eigen::Matrix2d& R = rotations_[b];
    v = R.transpose() * v;
    if (M) {
      // M <- M R: each row of a per-point matrix is multiplied by R on the right.
      for (int r = 0; r < 2; ++r) {
        const Eigen::ArrayXXd m0 = M->row(r), m1 = M->row(r + 2);
        M->row(r) = (m0 * R(0, 0) + m1 * R(1, 0)).matrix();
        M->row(r + 2) = (m0 * R(0, 1) + m1 * R(1, 1)).matrix();
      }
    }
    for (int c = 1; c >= 0; --c) {
      const int q = 2 * b + c;
      const int i = c, j = 1 - c;
      EvaluateSubnet(q, v.row(j), M != nullptr, &rec, &t, &ds_du, &dt_du);
      v.row(i) = ((v.row(i).array() - t.array()) / rec.exp_s.array()).matrix();
      if (M) {
        const Eigen::ArrayXXd a_ij =
            v.row(i).array() * rec.exp_s.array() * ds_du.array() + dt_du.array();
        // M <- M A with A = I except A(i,i) = e^s, A(i,j) = a_ij:
        // (M A)(:, j) = M(:, j) + a_ij M(:, i), then (M A)(:, i) = e^s M(:, i).
        for (int r = 0; r < 2; ++r) {
          const int mi = r + 2 * i, mj = r + 2 * j;
          M->row(mj) = (M->row(mj).array() + a_ij * M->row(mi).array()).matrix();
          M->row(mi) = (M->row(mi).array() * rec.exp_s.array()).matrix();
        }
      }
    }
  }
}

void CouplingInn::Backward(const InnTape& tape, const Eigen::Ref<const Eigen::Matrix2Xd>& g,
                           Eigen::VectorXd* grad_theta, Eigen::Matrix2Xd* grad_y,
                           Eigen::MatrixXd* per_point) const {
  const Eigen::Index m = g.cols();
  if (tape.fast) {
    const std::size_t chunks = static_cast<std::size_t>((m + inn_kernels::kChunk - 1) / inn_kernels::kChunk);
    if (tape.num_points != m || tape.states.size() != chunks * inn_kernels::TapeDoublesPerChunk(KernelNet())) {
      throw Error("CouplingInn::Backward: the tape does not match the cotangents (" +
                  std::to_string(tape.num_points) + " taped points, " + std::to_string(m) +
                  " cotangent columns)");
    }
    Eigen::Matrix2Xd G = g;
    BackwardFast(tape, G, grad_theta, per_point);
    if (grad_y) *grad_y = std::move(G);
    return;
  }
  Eigen::Index covered = 0;
  for (const InnTape::Chunk& chunk : tape.chunks) {
    if (chunk.first != covered || chunk.couplings.size() != 2u * architecture_.blocks) break;
    covered += chunk.count;
  }
  if (tape.num_points != m || covered != m) {
    throw Error("CouplingInn::Backward: the tape does not match the cotangents (" +
                std::to_string(tape.num_points) + " taped points, " + std::to_string(m) +
                " cotangent columns)");
  }
  if (grad_theta) grad_theta->setZero(num_parameters());
  if (per_point) per_point->resize(m, num_parameters());
  Eigen::Matrix2Xd G = g;
  for (const InnTape::Chunk& chunk : tape.chunks) {
    BackwardChunk(chunk, G.middleCols(chunk.first, chunk.count), grad_theta, per_point);
  }
  if (grad_y) *grad_y = std::move(G);
}

void CouplingInn::BackwardChunk(const InnTape::Chunk& tape, Eigen::Ref<Eigen::Matrix2Xd> G,
                                Eigen::VectorXd* grad_theta, Eigen::MatrixXd* per_point) const {
  const InnArchitecture& a = architecture_;
  const Eigen::Index m = G.cols(), row0 = tape.first;
  const std::int64_t per_subnet = a.NumSubnetParameters();
  Eigen::MatrixXd delta, delta_prev;
  for (int b = a.blocks - 1; b >= 0; --b) {
    G = rotations_[b].transpose() * G;
    for (int c = 1; c >= 0; --c) {
      const int q = 2 * b + c;
      const int i = c, j = 1 - c;
      const InnTape::Coupling& rec = tape.couplings[q];
      const double* base = parameters_.data() + static_cast<std::ptrdiff_t>(q) * per_subnet;
      const std::ptrdiff_t param_base = static_cast<std::ptrdiff_t>(q) * per_subnet;
      const Eigen::ArrayXXd g_out = G.row(i).array();
      G.row(i) = (g_out * rec.exp_s.array()).matrix();
      delta.resize(2, m);
      delta.row(0) = (g_out * rec.updated_in.array() * rec.exp_s.array() *
                      (1.0 - (rec.s.array() / a.clamp).square()))
                         .matrix();
      delta.row(1) = g_out.matrix();
      for (int l = a.depth; l >= 0; --l) {
        const Layer& layer = layers_[l];
        const Eigen::MatrixXd& a_prev = l == 0 ? rec.features : rec.post[l - 1];
        if (grad_theta) {
          Eigen::Map<Eigen::MatrixXd> gW(grad_theta->data() + param_base + layer.weight_offset,
                                         layer.rows, layer.cols);
          gW.noalias() += delta * a_prev.transpose();
          grad_theta->segment(param_base + layer.bias_offset, layer.rows) += delta.rowwise().sum();
        }
        if (per_point) {
          for (int col = 0; col < layer.cols; ++col) {
            const auto a_col = a_prev.row(col).transpose().array();
            for (int row = 0; row < layer.rows; ++row) {
              per_point->col(param_base + layer.weight_offset + row + layer.rows * col).segment(row0, m) =
                  (delta.row(row).transpose().array() * a_col).matrix();
            }
          }
          for (int row = 0; row < layer.rows; ++row) {
            per_point->col(param_base + layer.bias_offset + row).segment(row0, m) =
                delta.row(row).transpose();
          }
        }
        ConstMatrixMap W(base + layer.weight_offset, layer.rows, layer.cols);
        delta_prev.noalias() = W.transpose() * delta;
        if (l > 0) {
          delta = (delta_prev.array() * ActivationDerivative(a.activation, rec.pre[l - 1].array(),
                                                             rec.post[l - 1].array()))
                      .matrix();
        }
      }
      // delta_prev now holds the cotangent of the features.
      G.row(j) += (delta_prev.array() * rec.features_du.array()).colwise().sum().matrix();
    }
  }
}

void CouplingInn::ParameterJacobian(const Eigen::Ref<const Eigen::Matrix2Xd>& y,
                                    Eigen::MatrixXd* J) const {
  InnTape tape;
  Forward(y, nullptr, nullptr, &tape);
  const Eigen::Index m = y.cols();
  Eigen::MatrixXd rows;
  J->resize(2 * m, num_parameters());
  for (int d = 0; d < 2; ++d) {
    Eigen::Matrix2Xd g = Eigen::Matrix2Xd::Zero(2, m);
    g.row(d).setOnes();
    Backward(tape, g, nullptr, nullptr, &rows);
    for (Eigen::Index k = 0; k < m; ++k) J->row(2 * k + d) = rows.row(k);
  }
}

InnWorkspace CouplingInn::MakeWorkspace() const {
  InnWorkspace ws;
  for (int l = 0; l < architecture_.depth; ++l) {
    ws.layers.emplace_back(Eigen::MatrixX3d::Zero(layers_[l].rows, 3));
    ws.post.emplace_back(Eigen::ArrayXd::Zero(layers_[l].rows));
  }
  ws.features = Eigen::MatrixX3d::Zero(architecture_.NumFeatures(), 3);
  ws.kernel_scratch.assign(inn_kernels::PointScratchDoubles(KernelNet()), 0.0);
  return ws;
}

bool CouplingInn::IsCompatible(const InnWorkspace& ws) const noexcept {
  const int depth = architecture_.depth;
  if (static_cast<int>(ws.layers.size()) != depth || static_cast<int>(ws.post.size()) != depth ||
      ws.features.rows() != architecture_.NumFeatures() ||
      ws.kernel_scratch.size() < inn_kernels::PointScratchDoubles(KernelNet())) {
    return false;
  }
  for (int l = 0; l < depth; ++l) {
    const std::size_t k = static_cast<std::size_t>(l);
    if (ws.layers[k].rows() != layers_[l].rows || ws.post[k].size() != layers_[l].rows) {
      return false;
    }
  }
  return true;
}

// Column 0 carries values, column 1 their derivatives with respect to u and, for kColumns == 3,
// column 2 the second derivatives: one product per layer. With h = act(z):
//   h' = act'(z) z',   h'' = act''(z) z'^2 + act'(z) z''.
template <int kColumns>
CouplingInn::SubnetValue CouplingInn::SubnetPointOfOrder(int q, double u,
                                                         InnWorkspace& ws) const noexcept {
  const InnArchitecture& a = architecture_;
  const double* base =
      parameters_.data() + static_cast<std::ptrdiff_t>(q) * a.NumSubnetParameters();
  FeaturesPoint<kColumns>(u, a.fourier_frequencies, ws.features);
  const Eigen::MatrixX3d* in = &ws.features;
  for (int l = 0; l < a.depth; ++l) {
    const Layer& layer = layers_[l];
    ConstMatrixMap W(base + layer.weight_offset, layer.rows, layer.cols);
    Eigen::MatrixX3d& z = ws.layers[static_cast<std::size_t>(l)];
    // Coefficient-based product: for these sizes GEMM's blocking costs more than it saves.
    z.leftCols<kColumns>().noalias() = W.lazyProduct(in->leftCols<kColumns>());
    z.col(0) += ConstVectorMap(base + layer.bias_offset, layer.rows);
    Eigen::ArrayXd& e = ws.post[static_cast<std::size_t>(l)];
    auto value = z.col(0).array();
    auto d1 = z.col(1).array();
    auto d2 = z.col(2).array();
    if (a.activation == Activation::kTanh) {
      e = (2.0 * value).exp();
      value = 1.0 - 2.0 / (1.0 + e);
      e = 1.0 - value.square();  // tanh' = 1 - tanh^2, tanh'' = -2 tanh tanh'
      if constexpr (kColumns == 3) d2 = e * d2 - 2.0 * value * e * d1.square();
      d1 *= e;
    } else {
      // silu = z sig(z): silu' = sig (1 + z (1 - sig)), silu'' = sig (1 - sig) (2 + z (1 - 2 sig)).
      e = 1.0 / (1.0 + (-value).exp());  // sig at the pre-activation z
      if constexpr (kColumns == 3) {
        d2 = e * (1.0 + value * (1.0 - e)) * d2 +
             e * (1.0 - e) * (2.0 + value * (1.0 - 2.0 * e)) * d1.square();
      }
      d1 *= e * (1.0 + value * (1.0 - e));
      value *= e;
    }
    in = &z;
  }
  const Layer& out_layer = layers_[a.depth];
  ConstMatrixMap W_out(base + out_layer.weight_offset, 2, out_layer.cols);
  const Eigen::Matrix<double, 2, kColumns> out = W_out.lazyProduct(in->leftCols<kColumns>());
  const double raw = out(0, 0) + base[out_layer.bias_offset];
  const double th = std::tanh(raw / a.clamp);
  const double dth = 1.0 - th * th;
  SubnetValue r;
  r.s = a.clamp * th;
  r.exp_s = std::exp(r.s);
  r.t = out(1, 0) + base[out_layer.bias_offset + 1];
  r.ds = dth * out(0, 1);
  r.dt = out(1, 1);
  r.d2s = 0.0;
  r.d2t = 0.0;
  if constexpr (kColumns == 3) {
    // s = c tanh(raw / c): s'' = tanh' raw'' - 2 tanh tanh' raw'^2 / c.
    r.d2s = dth * out(0, 2) - 2.0 * th * dth * out(0, 1) * out(0, 1) / a.clamp;
    r.d2t = out(1, 2);
  }
  return r;
}

namespace {

// The kernels' subnet at one value as a SubnetValue (a template: the type is CouplingInn's own):
// the same formulas as the reference vectorised over the hidden units, 2.1 to 2.7 times faster
// (bench/results/single_query/), with s, t and their first derivatives the same bits whether or
// not the second derivatives are asked for. ForwardPoint resolves table and net once per point
// (InverseWithJacobian runs the kernels' whole inverse instead).
template <typename Value>
Value KernelSubnetPoint(const inn_kernels::Table& table, const inn_kernels::Net& net, int q,
                        double u, bool second, InnWorkspace& ws) noexcept {
  double out[7];
  table.point_subnet(net, q, u, second, out, ws.kernel_scratch.data());
  return Value{out[0], out[1], out[2], out[3], out[4], out[5], out[6]};
}

}  // namespace

CouplingInn::SubnetValue CouplingInn::SubnetPoint(int q, double u, bool second,
                                                  InnWorkspace& ws) const noexcept {
  // The reference's; with the kernels, ForwardPoint calls KernelSubnetPoint instead and
  // InverseWithJacobian the kernels' whole inverse.
  return second ? SubnetPointOfOrder<3>(q, u, ws) : SubnetPointOfOrder<2>(q, u, ws);
}

namespace {

// Second partial derivatives of one coupling x_i' = x_i exp(s(u)) + t(u), u = x_j, with respect to
// (x_i, x_j): d2/dx_i^2 = 0, d2/dx_i dx_j = e^s s', d2/dx_j^2 = x_i e^s (s'' + s'^2) + t''.
struct CouplingCurvature {
  double ij, jj;
};

template <typename V>
CouplingCurvature Curvature(double x_i, const V& sv) {
  return {sv.exp_s * sv.ds, x_i * sv.exp_s * (sv.d2s + sv.ds * sv.ds) + sv.d2t};
}

// H[i] (in state coordinates) of one coupling that updates coordinate i given j.
Eigen::Matrix2d CouplingHessian(int i, int j, const CouplingCurvature& c) {
  Eigen::Matrix2d H;
  H(i, i) = 0.0;
  H(i, j) = H(j, i) = c.ij;
  H(j, j) = c.jj;
  return H;
}

}  // namespace

Eigen::Vector2d CouplingInn::ForwardPoint(const Eigen::Vector2d& y, Eigen::Matrix2d* J_x_y,
                                          InnWorkspace& ws, Hessians2* H_x_yy) const noexcept {
  const InnArchitecture& a = architecture_;
  const bool second = H_x_yy != nullptr;
  Eigen::Vector2d v = y;
  Eigen::Matrix2d J = Eigen::Matrix2d::Identity();
  // H[m] = d^2 v_m / dy^2 of the current state, by the chain rule through each step.
  Hessians2 H = {Eigen::Matrix2d::Zero(), Eigen::Matrix2d::Zero()};
  // The kernels and their view of the network once per point, not per coupling (9 % of a query);
  // no table: the reference.
  const inn_kernels::Table* table = ActiveTable(architecture_, kernels_);
  const inn_kernels::Net net = table ? KernelNet() : inn_kernels::Net{};
  for (int b = 0; b < a.blocks; ++b) {
    for (int c = 0; c < 2; ++c) {
      const int q = 2 * b + c;
      const int i = c, j = 1 - c;
      const SubnetValue sv = table ? KernelSubnetPoint<SubnetValue>(*table, net, q, v[j], second, ws)
                                   : SubnetPoint(q, v[j], second, ws);
      const double a_ij = v[i] * sv.exp_s * sv.ds + sv.dt;
      if (second) {
        // H_i <- e^s H_i + a_ij H_j + J^T (coupling Hessian) J, rows i and j of J only.
        const CouplingCurvature k = Curvature(v[i], sv);
        const Eigen::RowVector2d gi = J.row(i), gj = J.row(j);
        H[i] = sv.exp_s * H[i] + a_ij * H[j] +
               k.ij * (gi.transpose() * gj + gj.transpose() * gi) + k.jj * gj.transpose() * gj;
      }
      J.row(i) = sv.exp_s * J.row(i) + a_ij * J.row(j);
      v[i] = v[i] * sv.exp_s + sv.t;
    }
    const Eigen::Matrix2d& R = rotations_[b];
    v = R * v;
    J = R * J;
    if (second) {
      const Eigen::Matrix2d H0 = R(0, 0) * H[0] + R(0, 1) * H[1];
      H[1] = R(1, 0) * H[0] + R(1, 1) * H[1];
      H[0] = H0;
    }
  }
  if (J_x_y) *J_x_y = J;
  if (H_x_yy) *H_x_yy = H;
  return v;
}

void CouplingInn::InverseWithJacobian(const Eigen::Vector2d& x, Eigen::Vector2d* y,
                                      Eigen::Matrix2d* J_x_y, InnWorkspace& ws, Hessians2* H_x_yy,
                                      Eigen::Matrix2d* J_y_x) const noexcept {
  // The kernels run the whole inverse, every subnet inlined into one loop (with a call per
  // coupling the policy query took 1.93 us instead of 1.72), with the same recursions as below.
  if (const inn_kernels::Table* table = ActiveTable(architecture_, kernels_)) {
    const inn_kernels::Net net = KernelNet();
    double M[4], H[8], N[4];
    table->point_inverse(net, x.data(), y->data(), M, H_x_yy ? H : nullptr, J_y_x ? N : nullptr,
                         ws.kernel_scratch.data());
    if (J_x_y) *J_x_y = Eigen::Map<const Eigen::Matrix2d>(M);
    if (H_x_yy) {
      (*H_x_yy)[0] = Eigen::Map<const Eigen::Matrix2d>(H);
      (*H_x_yy)[1] = Eigen::Map<const Eigen::Matrix2d>(H + 4);
    }
    if (J_y_x) *J_y_x = Eigen::Map<const Eigen::Matrix2d>(N);
    return;
  }
  // The reference.
  const InnArchitecture& a = architecture_;
  const bool second = H_x_yy != nullptr;
  Eigen::Vector2d v = x;
  // M = dx/dv and H[m] = d^2 x_m / dv^2 of the steps already undone (from the output end). For
  // x = G(L(v)): M <- M A and H[m] <- A^T H[m] A + sum_r M(m, r) H_L[r], with A = DL(v).
  // N = dv/dx: N <- A^-1 N, exact step by step.
  Eigen::Matrix2d M = Eigen::Matrix2d::Identity(), N = Eigen::Matrix2d::Identity();
  Hessians2 H = {Eigen::Matrix2d::Zero(), Eigen::Matrix2d::Zero()};
  for (int b = a.blocks - 1; b >= 0; --b) {
    const Eigen::Matrix2d& R = rotations_[b];
    v = R.transpose() * v;
    M = M * R;
    if (J_y_x) N = R.transpose() * N;
    if (second) {
      H[0] = R.transpose() * H[0] * R;
      H[1] = R.transpose() * H[1] * R;
    }
    for (int c = 1; c >= 0; --c) {
      const int q = 2 * b + c;
      const int i = c, j = 1 - c;
      const SubnetValue sv = SubnetPoint(q, v[j], second, ws);
      v[i] = (v[i] - sv.t) / sv.exp_s;
      const double a_ij = v[i] * sv.exp_s * sv.ds + sv.dt;
      if (second) {
        Eigen::Matrix2d A = Eigen::Matrix2d::Identity();
        A(i, i) = sv.exp_s;
        A(i, j) = a_ij;
        const Eigen::Matrix2d H_L = CouplingHessian(i, j, Curvature(v[i], sv));
        for (int m = 0; m < 2; ++m) H[m] = A.transpose() * H[m] * A + M(m, i) * H_L;
      }
      M.col(j) += a_ij * M.col(i);
      M.col(i) *= sv.exp_s;
      // A^-1 = I except row i: [e^-s, -a_ij e^-s] in columns (i, j).
      if (J_y_x) N.row(i) = (N.row(i) - a_ij * N.row(j)) / sv.exp_s;
    }
  }
  *y = v;
  if (J_x_y) *J_x_y = M;
  if (H_x_yy) *H_x_yy = H;
  if (J_y_x) *J_y_x = N;
}

ImageCheck CheckImages(const CouplingInn& inn, const Eigen::Ref<const Eigen::Matrix2Xd>& y,
                       const Eigen::Ref<const Eigen::Matrix2Xd>& x) {
  ImageCheck check;
  auto point = [](const Eigen::Vector2d& p) {
    return "(" + ShortestNumber(p.x()) + ", " + ShortestNumber(p.y()) + ")";
  };
  for (Eigen::Index k = 0; k < x.cols() && check.ok(); ++k) {
    if (!x.col(k).allFinite()) {
      check = {k, "F" + point(y.col(k)) + " is not finite"};
    } else if (!(x.col(k).norm() <= kMaxImageMagnitude)) {
      check = {k, "F" + point(y.col(k)) + " = " + point(x.col(k)) + " is farther than " +
                      ShortestNumber(kMaxImageMagnitude) + " from the origin"};
    }
  }
  // In chunks, so that a long cycle does not need a second copy of itself.
  for (Eigen::Index first = 0; first < x.cols() && check.ok(); first += kChunkColumns) {
    const Eigen::Index count = std::min(kChunkColumns, x.cols() - first);
    const Eigen::Matrix2Xd back = inn.Inverse(x.middleCols(first, count));
    for (Eigen::Index c = 0; c < count; ++c) {
      const Eigen::Index k = first + c;
      const double scale = std::max({1.0, x.col(k).norm(), y.col(k).norm()});
      const double error = (back.col(c) - y.col(k)).norm();
      if (!(error <= 1e-6 * scale)) {
        check = {k, "F^-1(F" + point(y.col(k)) + ") = " + point(back.col(c)) + " is " +
                        ShortestNumber(error) +
                        " away: F is not invertible in double precision there"};
        break;
      }
    }
  }
  return check;
}

Eigen::Matrix2Xd SampleImageOfCircle(const CouplingInn& inn, const Eigen::Vector2d& centre,
                                     double radius, double tolerance, int initial,
                                     int max_points, std::vector<double>* phases_out) {
  if (initial < 3 || !(tolerance > 0.0)) {
    throw InputError("SampleImageOfCircle: need at least 3 initial phases and a tolerance > 0");
  }
  auto circle = [&](const std::vector<double>& phases) {
    Eigen::Matrix2Xd y(2, static_cast<Eigen::Index>(phases.size()));
    for (std::size_t k = 0; k < phases.size(); ++k) {
      y.col(static_cast<Eigen::Index>(k)) =
          centre + radius * Eigen::Vector2d(std::cos(phases[k]), std::sin(phases[k]));
    }
    return y;
  };
  std::vector<double> phases(static_cast<std::size_t>(initial));
  for (int k = 0; k < initial; ++k) phases[static_cast<std::size_t>(k)] = 2.0 * kPi * k / initial;
  Eigen::Matrix2Xd points = inn.Forward(circle(phases));
  // Checked before refining too: a network that overflows would otherwise be bisected everywhere,
  // up to max_points, before it is refused.
  auto check = [&](const Eigen::Matrix2Xd& images) {
    if (const ImageCheck c = CheckImages(inn, circle(phases), images); !c.ok()) {
      throw Error("the image of the circle is unusable at phase " +
                  ShortestNumber(phases[static_cast<std::size_t>(c.column)]) + ": " + c.reason +
                  " (the network's weights are too large for double precision)");
    }
  };
  check(points);
  for (int round = 0; round < 16; ++round) {
    const std::size_t n = phases.size();
    std::vector<double> middles(n);
    for (std::size_t k = 0; k < n; ++k) {
      const double next = k + 1 < n ? phases[k + 1] : phases[0] + 2.0 * kPi;
      middles[k] = 0.5 * (phases[k] + next);
    }
    const Eigen::Matrix2Xd mid_points = inn.Forward(circle(middles));
    std::vector<double> refined;
    std::vector<Eigen::Index> source;  // >= 0: column of points, < 0: -1 - column of mid_points
    refined.reserve(2 * n);
    source.reserve(2 * n);
    bool any = false;
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Index a = static_cast<Eigen::Index>(k);
      const Eigen::Index b = static_cast<Eigen::Index>((k + 1) % n);
      refined.push_back(phases[k]);
      source.push_back(a);
      const Eigen::Vector2d chord_middle = 0.5 * (points.col(a) + points.col(b));
      if (!((mid_points.col(a) - chord_middle).norm() <= tolerance)) {
        refined.push_back(middles[k]);
        source.push_back(-1 - a);
        any = true;
      }
    }
    if (!any || static_cast<Eigen::Index>(refined.size()) > max_points) break;
    Eigen::Matrix2Xd next_points(2, static_cast<Eigen::Index>(refined.size()));
    for (std::size_t k = 0; k < refined.size(); ++k) {
      const Eigen::Index c = source[k];
      next_points.col(static_cast<Eigen::Index>(k)) =
          c >= 0 ? Eigen::Vector2d(points.col(c)) : Eigen::Vector2d(mid_points.col(-1 - c));
    }
    phases = std::move(refined);
    points = std::move(next_points);
  }
  check(points);
  if (phases_out) *phases_out = std::move(phases);
  return points;
}

}  // namespace sddt
