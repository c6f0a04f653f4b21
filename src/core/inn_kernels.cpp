// The INN's batched kernels for one instruction set, chosen by the build: SDDT_KERNEL_NS names the
// namespace (baseline, avx2, avx512) and SDDT_VECTOR_BYTES the SIMD register width (16, 32, 64).
// GCC vector extensions keep one source for every width. Everything here has internal linkage and
// no Eigen or standard-library inline function is used (see inn_kernels.hpp), and exp, tanh, sin
// and cos are our own polynomials, branch-free in their vector forms, so every lane runs the same
// instructions (the single-point paths' tanh of one value, TanhOne, branches on |z| < 1).
//
// Per coupling and tile of points the reference (inn.cpp) and this agree to rounding: the same
// formulas (tanh through exp, the angle-addition recurrence for the harmonics) in another order.
#include "inn_kernels.hpp"

#include <immintrin.h>

#if !defined(SDDT_KERNEL_NS) || !defined(SDDT_VECTOR_BYTES)
#error "inn_kernels.cpp is compiled once per instruction set with SDDT_KERNEL_NS and SDDT_VECTOR_BYTES"
#endif

namespace sddt {
namespace inn_kernels {
namespace SDDT_KERNEL_NS {
namespace {

typedef double vd __attribute__((vector_size(SDDT_VECTOR_BYTES)));
typedef long long vl __attribute__((vector_size(SDDT_VECTOR_BYTES)));
// The same, for loads and stores at any double-aligned address.
typedef double vd_unaligned __attribute__((vector_size(SDDT_VECTOR_BYTES), aligned(8), may_alias));

constexpr int kLanes = SDDT_VECTOR_BYTES / 8;
#ifndef SDDT_TILE_VECTORS
#define SDDT_TILE_VECTORS 4
#endif
constexpr int kVectors = SDDT_TILE_VECTORS;  // vectors per tile: independent chains for the FMA pipes
constexpr int kTile = kLanes * kVectors;
static_assert(kChunk % kTile == 0, "a chunk is a whole number of tiles");

constexpr double kPi = 3.14159265358979323846;
constexpr double kInputSaturation = 3.0;  // as in inn.cpp: w = 3 tanh(u / 3)
constexpr double kShifter = 6755399441055744.0;      // 1.5 * 2^52: x + kShifter rounds x
constexpr long long kShifterBits = 0x4338000000000000LL;  // its bit pattern

inline vd Load(const double* p) { return *reinterpret_cast<const vd_unaligned*>(p); }
inline void Store(double* p, vd x) { *reinterpret_cast<vd_unaligned*>(p) = x; }
// Splat: c in every lane, one broadcast (vd{} + c would add +0.0 first, an addition the
// compiler must keep for c = -0.0, in every chain that broadcasts a loaded value).
// minpd / maxpd: one instruction where a ternary takes a compare and a blend. Both return the
// second operand when either is NaN, so Min(c, x) and Max(c, x) keep a NaN x. (The zero-masking
// AVX-512 forms with a full mask are the plain instruction; GCC 12's unmasked ones warn.)
// MulAdd: a * b + c, one rounding where the set has FMA, whatever the compiler contracts.
#if SDDT_VECTOR_BYTES == 64
typedef __m512d vd_native;
inline vd_native Native(vd x) { return reinterpret_cast<vd_native>(x); }
inline vd Splat(double c) { return reinterpret_cast<vd>(_mm512_set1_pd(c)); }
inline vd Min(vd a, vd b) {
  return reinterpret_cast<vd>(_mm512_maskz_min_pd(0xFF, Native(a), Native(b)));
}
inline vd Max(vd a, vd b) {
  return reinterpret_cast<vd>(_mm512_maskz_max_pd(0xFF, Native(a), Native(b)));
}
inline vd MulAdd(vd a, vd b, vd c) {
  return reinterpret_cast<vd>(_mm512_fmadd_pd(Native(a), Native(b), Native(c)));
}
#elif SDDT_VECTOR_BYTES == 32
typedef __m256d vd_native;
inline vd_native Native(vd x) { return reinterpret_cast<vd_native>(x); }
inline vd Splat(double c) { return reinterpret_cast<vd>(_mm256_set1_pd(c)); }
inline vd Min(vd a, vd b) { return reinterpret_cast<vd>(_mm256_min_pd(Native(a), Native(b))); }
inline vd Max(vd a, vd b) { return reinterpret_cast<vd>(_mm256_max_pd(Native(a), Native(b))); }
inline vd MulAdd(vd a, vd b, vd c) {
  return reinterpret_cast<vd>(_mm256_fmadd_pd(Native(a), Native(b), Native(c)));
}
#else
typedef __m128d vd_native;
inline vd_native Native(vd x) { return reinterpret_cast<vd_native>(x); }
inline vd Splat(double c) { return reinterpret_cast<vd>(_mm_set1_pd(c)); }
inline vd Min(vd a, vd b) { return reinterpret_cast<vd>(_mm_min_pd(Native(a), Native(b))); }
inline vd Max(vd a, vd b) { return reinterpret_cast<vd>(_mm_max_pd(Native(a), Native(b))); }
inline vd MulAdd(vd a, vd b, vd c) { return a * b + c; }  // no FMA in the baseline set
#endif
// The scalar forms, for the single-point paths' one-value functions (the input's and the clamp's
// tanh, exp(s)): scalar instructions where a whole vector would hold one useful lane, and on CPUs
// that split 512-bit operations in two would occupy both halves for it. The same formulas as the
// vector forms, lane for lane. (minsd and maxsd: the same NaN rule as above.)
inline double Min(double a, double b) { return a < b ? a : b; }
inline double Max(double a, double b) { return a > b ? a : b; }
// The bits of a value (or of each lane) as integers and back: unsigned for one value, so that the
// exponent arithmetic below wraps instead of overflowing.
inline vl Bits(vd x) { return reinterpret_cast<vl>(x); }
inline vd FromBits(vl x) { return reinterpret_cast<vd>(x); }
inline unsigned long long Bits(double x) { return __builtin_bit_cast(unsigned long long, x); }
inline double FromBits(unsigned long long x) { return __builtin_bit_cast(double, x); }

inline double Sum(vd x) {
  double s = x[0];
  for (int l = 1; l < kLanes; ++l) s += x[l];
  return s;
}

// x = n ln2 + r with |r| <= ln2 / 2 (Cody-Waite, two constants): r, and 2^n built in the
// exponent bits.
// V: vd, or double for one value (as for every function below that is a template on V).
template <typename V>
struct Ln2Reduced {
  V r, scale;
};
template <typename V>
inline Ln2Reduced<V> ReduceByLn2(V x) {
  const V kd = x * 1.4426950408889634074 + kShifter;
  const V n = kd - kShifter;
  const V r = (x - n * 6.93147180369123816490e-01) - n * 1.90821492927058770002e-10;
  // n + 1023 in the exponent field: kd's low bits hold n (two's complement) above kShifterBits.
  const auto bits = (Bits(kd) - (kShifterBits - 1023)) << 52;
  return {r, FromBits(bits)};
}

// How a polynomial is evaluated. The batched passes keep the FMA pipes busy with independent
// points, so Horner's rule (fewest operations) is fastest there; a single point waits on every
// result, so the single-point subnet uses Estrin's scheme: the same polynomials in a chain about
// half as long, for a few more multiplies. The two agree to rounding.
enum class Order { kHorner, kEstrin };

// (exp(r) - 1) / r for |r| <= ln2 / 2 by its minimax polynomial of degree 10 (Remez, in 60-digit
// arithmetic): with its coefficients rounded to double, within 2.1e-17 of the function, so
// exp(r) = 1 + r p is within 1.0e-17 relative before rounding, as accurate as the degree-12 Taylor
// polynomial it replaces (both 0.71 ulp at worst after rounding, over 2e6 points) with two
// multiply-adds fewer in every exp. Coefficients of r^0 .. r^10.
constexpr double kExpQuotient[11] = {1.0,
                                     0.5000000000000006,
                                     0.1666666666666669,
                                     0.041666666666573135,
                                     0.008333333333313054,
                                     0.001388888893249062,
                                     0.0001984126990530941,
                                     2.4801504344758727e-05,
                                     2.75572263970243e-06,
                                     2.762635806939412e-07,
                                     2.511487341578675e-08};

template <Order order = Order::kHorner, typename V>
inline V ExpQuotient(V r) {
  const double* a = kExpQuotient;
  if constexpr (order == Order::kHorner) {
    V p = V{} + a[10];
    p = p * r + a[9];
    p = p * r + a[8];
    p = p * r + a[7];
    p = p * r + a[6];
    p = p * r + a[5];
    p = p * r + a[4];
    p = p * r + a[3];
    p = p * r + a[2];
    p = p * r + a[1];
    return p * r + a[0];
  } else {
    const V r2 = r * r, r4 = r2 * r2, r8 = r4 * r4;
    const V b0 = a[1] * r + a[0], b1 = a[3] * r + a[2], b2 = a[5] * r + a[4];
    const V b3 = a[7] * r + a[6], b4 = a[9] * r + a[8];
    const V c0 = b1 * r2 + b0, c1 = b3 * r2 + b2, c2 = a[10] * r2 + b4;
    return c2 * r8 + (c1 * r4 + c0);
  }
}

// exp(x) for x in [-708, 709] (clamped outside; NaN stays NaN).
template <Order order = Order::kHorner, typename V>
inline V Exp(V x) {
  x = Max(V{} - 708.0, Min(V{} + 709.0, x));
  const Ln2Reduced<V> t = ReduceByLn2(x);
  return (ExpQuotient<order>(t.r) * t.r + 1.0) * t.scale;
}

// exp(x) - 1 for x <= 0 down to -708, accurate relative to the result also near 0: with
// exp(x) = 2^n (1 + q), exp(x) - 1 = 2^n q + (2^n - 1), exact when n = 0.
template <Order order = Order::kHorner>
inline vd Expm1Negative(vd x) {
  x = Max(Splat(-708.0), x);
  const Ln2Reduced<vd> t = ReduceByLn2(x);
  const vd q = ExpQuotient<order>(t.r) * t.r;  // exp(r) - 1
  return t.scale * q + (t.scale - 1.0);
}

// tanh through one exp, as the reference's hidden layers do: absolute error at rounding level.
template <Order order = Order::kHorner, typename V>
inline V Tanh(V z) { return 1.0 - 2.0 / (1.0 + Exp<order>(2.0 * z)); }

// tanh accurate relative to its value (as std::tanh, which the reference uses for the features
// and the clamp): tanh |z| = -expm1(-2|z|) / (2 + expm1(-2|z|)), then the sign. (The one-value
// form is TanhOne, below.)
template <Order order = Order::kHorner>
inline vd TanhAccurate(vd z) {
  const vd zero = Splat(0.0);
  const vd a = z < zero ? -z : z;
  const vd e = Expm1Negative<order>(-2.0 * a);
  const vd t = -e / (2.0 + e);
  return z < zero ? -t : t;
}

// (tanh(x) / x - 1) / x^2 as a polynomial p in z = x^2 for |x| <= 1 (interpolation at 16
// Chebyshev nodes of [0, 1] in 60-digit arithmetic, then rounded to double): tanh x = x + x z p(z)
// evaluated as below is within 1.14 ulp of tanh over |x| < 1 (against long double on 4e6 points;
// TanhAccurate: 3.8 ulp, glibc's tanh: 2.2). Coefficients of z^0 .. z^15.
constexpr double kTanhSmall[16] = {-0.3333333333333333,
                                   0.1333333333333309,
                                   -0.05396825396804637,
                                   0.02186948852912909,
                                   -0.008863235404578283,
                                   0.003592126679366341,
                                   -0.0014558246920964941,
                                   0.0005899792946300052,
                                   -0.00023895705228738225,
                                   9.646277743313181e-05,
                                   -3.8389607893147334e-05,
                                   1.4606131676715378e-05,
                                   -4.987760317520347e-06,
                                   1.3791814499083342e-06,
                                   -2.6330772232959337e-07,
                                   2.5155023659382105e-08};

// tanh of one value, accurate relative to it (as std::tanh), for the single-point paths, which
// wait on its result: for |z| < 1 the odd polynomial above (no exp, no division: a third of
// TanhAccurate's chain), else 1 - 2 / (1 + exp(2 |z|)), which does not cancel there (1.1 ulp).
// A branch: one value takes one path. In the fits of the star, whale, knight and dog both the
// input's and the clamp's tanh took the first at every coupling of 20 000 queries within two
// radii of the centre (the input's takes the second for |u| >= 3); NaN takes the second, which
// keeps it.
inline double TanhOne(double z) {
  const double z2 = z * z;
  if (z2 < 1.0) {
    const double* c = kTanhSmall;
    const double z4 = z2 * z2, z8 = z4 * z4;
    const double b0 = c[1] * z2 + c[0], b1 = c[3] * z2 + c[2], b2 = c[5] * z2 + c[4];
    const double b3 = c[7] * z2 + c[6], b4 = c[9] * z2 + c[8], b5 = c[11] * z2 + c[10];
    const double b6 = c[13] * z2 + c[12], b7 = c[15] * z2 + c[14];
    const double d0 = b1 * z4 + b0, d1 = b3 * z4 + b2, d2 = b5 * z4 + b4, d3 = b7 * z4 + b6;
    const double p = (d3 * z8 + d2) * (z8 * z8) + (d1 * z8 + d0);
    return (z * z2) * p + z;  // (+0 for -0: nothing the subnet computes depends on a zero's sign)
  }
  const double t = Tanh<Order::kEstrin>(z < 0.0 ? -z : z);
  return z < 0.0 ? -t : t;
}

// sin and cos of x for |x| < 2^20 or so (here |x| < 3 pi K): x = q pi/2 + r, |r| <= pi/4, Taylor
// to r^15 and r^16, then the quadrant q swaps and negates.
template <Order order = Order::kHorner>
inline void SinCos(vd x, vd* sin_x, vd* cos_x) {
  const vd kd = x * 0.63661977236758134308 + kShifter;
  const vd n = kd - kShifter;
  const vd r = (x - n * 1.57079632673412561417e+00) - n * 6.07710050650619224932e-11;
  const vd r2 = r * r;
  // sin r = r + r^3 ps(r^2), cos r = 1 + r^2 pc(r^2); coefficients of (r^2)^0, (r^2)^1, ...
  constexpr double s[7] = {-1.0 / 6.0,       1.0 / 120.0,        -1.0 / 5040.0,
                           1.0 / 362880.0,   -1.0 / 39916800.0,  1.0 / 6227020800.0,
                           -1.0 / 1307674368000.0};
  constexpr double c[8] = {-0.5,
                           1.0 / 24.0,
                           -1.0 / 720.0,
                           1.0 / 40320.0,
                           -1.0 / 3628800.0,
                           1.0 / 479001600.0,
                           -1.0 / 87178291200.0,
                           1.0 / 20922789888000.0};
  vd ps, pc;
  if constexpr (order == Order::kHorner) {
    ps = Splat(s[6]);
    for (int i = 5; i >= 0; --i) ps = ps * r2 + s[i];
    pc = Splat(c[7]);
    for (int i = 6; i >= 0; --i) pc = pc * r2 + c[i];
  } else {
    const vd r4 = r2 * r2, r8 = r4 * r4;
    ps = (s[6] * r4 + (s[5] * r2 + s[4])) * r8 + ((s[3] * r2 + s[2]) * r4 + (s[1] * r2 + s[0]));
    pc = ((c[7] * r2 + c[6]) * r4 + (c[5] * r2 + c[4])) * r8 +
         ((c[3] * r2 + c[2]) * r4 + (c[1] * r2 + c[0]));
  }
  const vd sr = r + r * r2 * ps;
  const vd cr = 1.0 + r2 * pc;
  const vl q = reinterpret_cast<vl>(kd) - kShifterBits;
  const vl odd = (q & 1) != 0;
  vd s_x = odd ? cr : sr;
  vd c_x = odd ? sr : cr;
  s_x = (q & 2) != 0 ? -s_x : s_x;
  c_x = ((q + 1) & 2) != 0 ? -c_x : c_x;
  *sin_x = s_x;
  *cos_x = c_x;
}

inline vd Activate(bool silu, vd z) { return silu ? z / (1.0 + Exp(-z)) : Tanh(z); }

// d act / dz from the pre-activation z and the activation a.
inline vd ActivationDerivative(bool silu, vd z, vd a) {
  if (!silu) return 1.0 - a * a;
  const vd sig = 1.0 / (1.0 + Exp(-z));
  return sig * (1.0 + z * (1.0 - sig));
}

int MaxInt(int a, int b) { return a > b ? a : b; }

// Scratch of one call, in vectors: the chunk's two coordinate rows, a tile's subnet (features,
// pre-activations and activations of every hidden layer, two cotangent rows), the tangent pass's
// two tangent rows and one subnet's lane-wise gradient accumulators.
struct Scratch {
  vd* row0;
  vd* row1;
  vd* features;
  vd* pre;
  vd* post;
  vd* delta;
  vd* delta_prev;
  vd* tangent0;  // the tangent pass's two tangent rows
  vd* tangent1;
  vd* grad;

  Scratch(const Net& net, double* memory) {
    vd* p = reinterpret_cast<vd*>(memory);
    const int rows = MaxInt(net.width, net.features());
    row0 = p;
    p += kChunk / kLanes;
    row1 = p;
    p += kChunk / kLanes;
    features = p;
    p += net.features() * kVectors;
    pre = p;
    p += net.depth * net.width * kVectors;
    post = p;
    p += net.depth * net.width * kVectors;
    delta = p;
    p += rows * kVectors;
    delta_prev = p;
    p += rows * kVectors;
    tangent0 = p;
    p += kChunk / kLanes;
    tangent1 = p;
    p += kChunk / kLanes;
    grad = p;
  }
  static std::size_t Doubles(const Net& net) {
    const std::size_t rows = static_cast<std::size_t>(MaxInt(net.width, net.features()));
    const std::size_t vectors =
        2 * kChunk / kLanes + static_cast<std::size_t>(net.features()) * kVectors +
        2 * static_cast<std::size_t>(net.depth) * net.width * kVectors + 2 * rows * kVectors +
        2 * kChunk / kLanes + static_cast<std::size_t>(net.per_subnet);
    return vectors * kLanes;
  }
};

// What a subnet gives for one tile: s, exp(s), t, tanh(raw / c) and dw/du.
struct TileOut {
  vd s[kVectors], exp_s[kVectors], t[kVectors], th[kVectors], dw[kVectors];
};

// The subnet's features on the tile's conditioning values u into the scratch, and dw/du. Not
// inlined: the reverse pass recomputes them with the forward pass's instructions, bit for bit.
__attribute__((noinline)) void Features(const Net& net, const vd* u, Scratch& w, vd* dw) {
  const int K = net.frequencies;
  for (int v = 0; v < kVectors; ++v) {
    const vd th = TanhAccurate(u[v] * (1.0 / kInputSaturation));
    const vd x = kInputSaturation * th;
    dw[v] = 1.0 - th * th;
    w.features[v] = x;
    if (K == 0) continue;
    vd s1, c1;
    SinCos(kPi * x, &s1, &c1);
    vd sk = s1, ck = c1;
    for (int k = 1; k <= K; ++k) {
      w.features[(2 * k - 1) * kVectors + v] = sk;
      w.features[(2 * k) * kVectors + v] = ck;
      const vd next = sk * c1 + ck * s1;
      ck = ck * c1 - sk * s1;
      sk = next;
    }
  }
}

// Subnet `base` on the tile's conditioning values u (kVectors vectors): fills the scratch's
// features and layers and `out`. Not inlined: the forward and inverse passes then run the same
// instructions (contracted multiply-adds included), so F^-1 undoes F up to the affine steps'
// rounding, as in the reference.
__attribute__((noinline)) void Subnet(const Net& net, const double* base, const vd* u, Scratch& w, TileOut& out) {
  const int W = net.width;
  Features(net, u, w, out.dw);
  const vd* in = w.features;
  int in_rows = net.features();
  for (int l = 0; l < net.depth; ++l) {
    const double* Wl = base + net.weight_offset[l];
    const double* bl = base + net.bias_offset[l];
    vd* pre = w.pre + l * W * kVectors;
    vd* post = w.post + l * W * kVectors;
    for (int h = 0; h < W; ++h) {
      vd acc[kVectors];
      for (int v = 0; v < kVectors; ++v) acc[v] = Splat(bl[h]);
      for (int f = 0; f < in_rows; ++f) {
        const double c = Wl[h + W * f];
        for (int v = 0; v < kVectors; ++v) acc[v] += c * in[f * kVectors + v];
      }
      for (int v = 0; v < kVectors; ++v) {
        pre[h * kVectors + v] = acc[v];
        post[h * kVectors + v] = Activate(net.silu, acc[v]);
      }
    }
    in = post;
    in_rows = W;
  }
  const double* Wo = base + net.weight_offset[net.depth];
  const double* bo = base + net.bias_offset[net.depth];
  const double inv_clamp = 1.0 / net.clamp;
  for (int v = 0; v < kVectors; ++v) {
    vd raw = Splat(bo[0]), t = Splat(bo[1]);
    for (int h = 0; h < in_rows; ++h) {
      raw += Wo[2 * h] * in[h * kVectors + v];
      t += Wo[2 * h + 1] * in[h * kVectors + v];
    }
    const vd th = TanhAccurate(raw * inv_clamp);
    out.th[v] = th;
    out.s[v] = net.clamp * th;
    out.exp_s[v] = Exp(out.s[v]);
    out.t[v] = t;
  }
}

// What the tangent pass needs of a subnet for one tile: s, exp(s), t and their derivatives with
// respect to the conditioning value u.
struct TileTangent {
  vd exp_s[kVectors], t[kVectors], ds[kVectors], dt[kVectors];
};

// Subnet `base` on u with forward-mode derivatives d/du carried through the features and every
// layer (one extra multiply-add per weight): the Jacobian-vector product needs s'(u) and t'(u).
// Uses the scratch's features, pre and post for values and delta, delta_prev for derivatives.
__attribute__((noinline)) void SubnetTangent(const Net& net, const double* base, const vd* u,
                                             Scratch& w, TileTangent& out) {
  const int K = net.frequencies, W = net.width, F = net.features();
  vd* d_in = w.delta;
  vd* d_out = w.delta_prev;
  for (int v = 0; v < kVectors; ++v) {
    const vd th = TanhAccurate(u[v] * (1.0 / kInputSaturation));
    const vd x = kInputSaturation * th;
    const vd dx = 1.0 - th * th;  // d/du of 3 tanh(u / 3)
    w.features[v] = x;
    d_in[v] = dx;
    if (K == 0) continue;
    vd s1, c1;
    SinCos(kPi * x, &s1, &c1);
    vd sk = s1, ck = c1;
    for (int k = 1; k <= K; ++k) {
      const vd scale = (kPi * k) * dx;
      w.features[(2 * k - 1) * kVectors + v] = sk;
      w.features[(2 * k) * kVectors + v] = ck;
      d_in[(2 * k - 1) * kVectors + v] = scale * ck;
      d_in[(2 * k) * kVectors + v] = -scale * sk;
      const vd next = sk * c1 + ck * s1;
      ck = ck * c1 - sk * s1;
      sk = next;
    }
  }
  const vd* in = w.features;
  int in_rows = F;
  for (int l = 0; l < net.depth; ++l) {
    const double* Wl = base + net.weight_offset[l];
    const double* bl = base + net.bias_offset[l];
    vd* post = w.post + l * W * kVectors;
    for (int h = 0; h < W; ++h) {
      vd acc[kVectors], dacc[kVectors];
      for (int v = 0; v < kVectors; ++v) {
        acc[v] = Splat(bl[h]);
        dacc[v] = Splat(0.0);
      }
      for (int f = 0; f < in_rows; ++f) {
        const double c = Wl[h + W * f];
        for (int v = 0; v < kVectors; ++v) {
          acc[v] += c * in[f * kVectors + v];
          dacc[v] += c * d_in[f * kVectors + v];
        }
      }
      for (int v = 0; v < kVectors; ++v) {
        const vd a = Activate(net.silu, acc[v]);
        post[h * kVectors + v] = a;
        d_out[h * kVectors + v] = ActivationDerivative(net.silu, acc[v], a) * dacc[v];
      }
    }
    in = post;
    in_rows = W;
    vd* swap = d_in;
    d_in = d_out;
    d_out = swap;
  }
  const double* Wo = base + net.weight_offset[net.depth];
  const double* bo = base + net.bias_offset[net.depth];
  const double inv_clamp = 1.0 / net.clamp;
  for (int v = 0; v < kVectors; ++v) {
    vd raw = Splat(bo[0]), t = Splat(bo[1]), d_raw = Splat(0.0), d_t = Splat(0.0);
    for (int h = 0; h < in_rows; ++h) {
      raw += Wo[2 * h] * in[h * kVectors + v];
      t += Wo[2 * h + 1] * in[h * kVectors + v];
      d_raw += Wo[2 * h] * d_in[h * kVectors + v];
      d_t += Wo[2 * h + 1] * d_in[h * kVectors + v];
    }
    const vd th = TanhAccurate(raw * inv_clamp);
    out.exp_s[v] = Exp(net.clamp * th);
    out.t[v] = t;
    out.ds[v] = (1.0 - th * th) * d_raw;  // s = clamp tanh(raw / clamp)
    out.dt[v] = d_t;
  }
}

int Tiles(int count) { return (count + kTile - 1) / kTile; }

// Deinterleaves v (2 x count) into two rows, zero-padded to whole tiles.
void SplitRows(const double* v, int count, vd* row0, vd* row1) {
  double* r0 = reinterpret_cast<double*>(row0);
  double* r1 = reinterpret_cast<double*>(row1);
  const int padded = Tiles(count) * kTile;
  for (int k = 0; k < count; ++k) {
    r0[k] = v[2 * k];
    r1[k] = v[2 * k + 1];
  }
  for (int k = count; k < padded; ++k) r0[k] = r1[k] = 0.0;
}
void SplitRows(const double* v, int count, Scratch& w) { SplitRows(v, count, w.row0, w.row1); }

void JoinRows(const vd* row0, const vd* row1, int count, double* v) {
  const double* r0 = reinterpret_cast<const double*>(row0);
  const double* r1 = reinterpret_cast<const double*>(row1);
  for (int k = 0; k < count; ++k) {
    v[2 * k] = r0[k];
    v[2 * k + 1] = r1[k];
  }
}
void JoinRows(const Scratch& w, int count, double* v) { JoinRows(w.row0, w.row1, count, v); }

// (r0, r1) <- R (r0, r1), or R^T when transpose; R column-major.
void Rotate(const double* R, bool transpose, int count, vd* row0, vd* row1) {
  const double a = R[0], b = transpose ? R[1] : R[2], c = transpose ? R[2] : R[1], d = R[3];
  const int vectors = Tiles(count) * kVectors;
  for (int k = 0; k < vectors; ++k) {
    const vd x = row0[k], y = row1[k];
    row0[k] = a * x + b * y;
    row1[k] = c * x + d * y;
  }
}
void Rotate(const double* R, bool transpose, int count, Scratch& w) {
  Rotate(R, transpose, count, w.row0, w.row1);
}

// Where a tape keeps coupling q's subnet values of one tile, after the chunk's coordinates: the
// activations of every hidden layer (then their pre-activations, for silu only) in the scratch's
// order, then tanh(raw / clamp) and exp(s), kVectors vectors each. The tape's storage is only
// double-aligned, hence Load and Store. (Writable pointers: the forward pass writes through them,
// the reverse pass only reads its const tape.)
struct TapedTile {
  double* post;
  double* pre;  // null unless silu
  double* th;
  double* exp_s;
};
inline int TapedLayerVectors(const Net& net) { return net.depth * net.width * kVectors; }
TapedTile SubnetTape(const Net& net, const double* tape, int q, int tile) {
  double* p = const_cast<double*>(tape) + static_cast<std::size_t>(4) * net.blocks * kChunk +
              SubnetTapeDoubles(net) *
                  (static_cast<std::size_t>(q) * kChunk + static_cast<std::size_t>(tile) * kTile);
  const int layer_doubles = TapedLayerVectors(net) * kLanes;
  TapedTile t;
  t.post = p;
  p += layer_doubles;
  t.pre = net.silu ? p : nullptr;
  if (net.silu) p += layer_doubles;
  t.th = p;
  t.exp_s = p + kVectors * kLanes;
  return t;
}

void KeepSubnet(const Net& net, const Scratch& w, const TileOut& out, const TapedTile& kept) {
  for (int k = 0; k < TapedLayerVectors(net); ++k) {
    Store(kept.post + k * kLanes, w.post[k]);
    if (kept.pre) Store(kept.pre + k * kLanes, w.pre[k]);
  }
  for (int v = 0; v < kVectors; ++v) {
    Store(kept.th + v * kLanes, out.th[v]);
    Store(kept.exp_s + v * kLanes, out.exp_s[v]);
  }
}

// The forward pass's subnet on a tile from the tape: the layers and out's th and exp_s from what
// KeepSubnet stored, the features and dw/du recomputed by the same instructions.
void RestoreSubnet(const Net& net, const TapedTile& kept, const vd* u, Scratch& w, TileOut& out) {
  Features(net, u, w, out.dw);
  for (int k = 0; k < TapedLayerVectors(net); ++k) {
    w.post[k] = Load(kept.post + k * kLanes);
    if (kept.pre) w.pre[k] = Load(kept.pre + k * kLanes);
  }
  for (int v = 0; v < kVectors; ++v) {
    out.th[v] = Load(kept.th + v * kLanes);
    out.exp_s[v] = Load(kept.exp_s + v * kLanes);
  }
}

void ForwardChunk(const Net& net, double* v, int count, double* tape, double* memory) {
  Scratch w(net, memory);
  SplitRows(v, count, w);
  const int tiles = Tiles(count);
  TileOut out;
  for (int b = 0; b < net.blocks; ++b) {
    for (int c = 0; c < 2; ++c) {
      const int q = 2 * b + c;
      vd* xi = c == 0 ? w.row0 : w.row1;
      const vd* uj = c == 0 ? w.row1 : w.row0;
      const double* base = net.parameters + q * net.per_subnet;
      if (tape) {
        double* t_xi = tape + static_cast<std::size_t>(2 * q) * kChunk;
        double* t_u = t_xi + kChunk;
        for (int k = 0; k < tiles * kVectors; ++k) {
          Store(t_xi + k * kLanes, xi[k]);
          Store(t_u + k * kLanes, uj[k]);
        }
      }
      for (int tile = 0; tile < tiles; ++tile) {
        Subnet(net, base, uj + tile * kVectors, w, out);
        if (tape) KeepSubnet(net, w, out, SubnetTape(net, tape, q, tile));
        vd* x = xi + tile * kVectors;
        for (int k = 0; k < kVectors; ++k) x[k] = x[k] * out.exp_s[k] + out.t[k];
      }
    }
    Rotate(net.rotations + 4 * b, false, count, w);
  }
  JoinRows(w, count, v);
}

void InverseChunk(const Net& net, double* v, int count, double* memory) {
  Scratch w(net, memory);
  SplitRows(v, count, w);
  const int tiles = Tiles(count);
  TileOut out;
  for (int b = net.blocks - 1; b >= 0; --b) {
    Rotate(net.rotations + 4 * b, true, count, w);
    for (int c = 1; c >= 0; --c) {
      const int q = 2 * b + c;
      vd* xi = c == 0 ? w.row0 : w.row1;
      const vd* uj = c == 0 ? w.row1 : w.row0;
      const double* base = net.parameters + q * net.per_subnet;
      for (int tile = 0; tile < tiles; ++tile) {
        Subnet(net, base, uj + tile * kVectors, w, out);
        vd* x = xi + tile * kVectors;
        for (int k = 0; k < kVectors; ++k) x[k] = (x[k] - out.t[k]) / out.exp_s[k];
      }
    }
  }
  JoinRows(w, count, v);
}

// x = F(y) with the tangent dx = J_F(y) dy, both 2 x count, in place: a coupling
// x_i <- x_i exp(s(u)) + t(u) carries dx_i <- dx_i exp(s) + (x_i exp(s) s'(u) + t'(u)) du.
void TangentChunk(const Net& net, double* v, double* dv, int count, double* memory) {
  Scratch w(net, memory);
  SplitRows(v, count, w);
  SplitRows(dv, count, w.tangent0, w.tangent1);
  const int tiles = Tiles(count);
  TileTangent out;
  for (int b = 0; b < net.blocks; ++b) {
    for (int c = 0; c < 2; ++c) {
      const int q = 2 * b + c;
      vd* xi = c == 0 ? w.row0 : w.row1;
      const vd* uj = c == 0 ? w.row1 : w.row0;
      vd* dxi = c == 0 ? w.tangent0 : w.tangent1;
      const vd* duj = c == 0 ? w.tangent1 : w.tangent0;
      const double* base = net.parameters + q * net.per_subnet;
      for (int tile = 0; tile < tiles; ++tile) {
        SubnetTangent(net, base, uj + tile * kVectors, w, out);
        vd* x = xi + tile * kVectors;
        vd* dx = dxi + tile * kVectors;
        const vd* du = duj + tile * kVectors;
        for (int k = 0; k < kVectors; ++k) {
          const vd scaled = x[k] * out.exp_s[k];
          dx[k] = dx[k] * out.exp_s[k] + (scaled * out.ds[k] + out.dt[k]) * du[k];
          x[k] = scaled + out.t[k];
        }
      }
    }
    Rotate(net.rotations + 4 * b, false, count, w);
    Rotate(net.rotations + 4 * b, false, count, w.tangent0, w.tangent1);
  }
  JoinRows(w, count, v);
  JoinRows(w.tangent0, w.tangent1, count, dv);
}

// Per-point rows of one parameter for one tile: `n` valid points from `row`.
inline void StoreRows(double* row, const vd* values, int n) {
  if (n >= kTile) {
    for (int v = 0; v < kVectors; ++v) Store(row + v * kLanes, values[v]);
    return;
  }
  for (int k = 0; k < n; ++k) row[k] = values[k / kLanes][k % kLanes];
}

// One parameter's contribution on a tile: the lane-wise products go into its accumulator and,
// when wanted, its per-point row.
struct Sink {
  vd* grad;               // lane accumulators of the subnet, or null
  double* per_point;      // column of the subnet's first parameter at this tile's first row
  std::int64_t ld;
  int valid;              // points of this tile in the batch
  inline void Add(int index, const vd* values) const {
    if (grad) {
      vd s = values[0];
      for (int v = 1; v < kVectors; ++v) s += values[v];
      grad[index] += s;
    }
    if (per_point) StoreRows(per_point + index * ld, values, valid);
  }
  // The same for the lane-wise products a[v] * b[v], multiply-added straight into the
  // accumulator: the products then never round-trip through memory in the reverse pass's hottest
  // loop (20 % of its time).
  inline void AddProducts(int index, const vd* a, const vd* b) const {
    if (grad) {  // explicit FMAs: the same bits whether or not the products are also stored
      vd s = grad[index];
      for (int v = 0; v < kVectors; ++v) s = MulAdd(a[v], b[v], s);
      grad[index] = s;
    }
    if (per_point) {
      vd values[kVectors];
      for (int v = 0; v < kVectors; ++v) values[v] = a[v] * b[v];
      StoreRows(per_point + index * ld, values, valid);
    }
  }
};

void BackwardChunk(const Net& net, const double* tape, double* G, int count, double* grad,
                   double* per_point, std::int64_t ld, std::int64_t row0, double* memory) {
  Scratch w(net, memory);
  SplitRows(G, count, w);
  const int tiles = Tiles(count);
  const int W = net.width, F = net.features(), K = net.frequencies, depth = net.depth;
  const int P = static_cast<int>(net.per_subnet);
  TileOut out;
  for (int b = net.blocks - 1; b >= 0; --b) {
    Rotate(net.rotations + 4 * b, true, count, w);
    for (int c = 1; c >= 0; --c) {
      const int q = 2 * b + c;
      vd* gi_row = c == 0 ? w.row0 : w.row1;
      vd* gj_row = c == 0 ? w.row1 : w.row0;
      const double* base = net.parameters + q * net.per_subnet;
      const double* t_xi = tape + static_cast<std::size_t>(2 * q) * kChunk;
      const double* t_u = t_xi + kChunk;
      if (grad) {
        for (int p = 0; p < P; ++p) w.grad[p] = Splat(0.0);
      }
      for (int tile = 0; tile < tiles; ++tile) {
        vd u[kVectors], xi[kVectors], g[kVectors], d_raw[kVectors];
        for (int v = 0; v < kVectors; ++v) {
          u[v] = Load(t_u + (tile * kVectors + v) * kLanes);
          xi[v] = Load(t_xi + (tile * kVectors + v) * kLanes);
          g[v] = gi_row[tile * kVectors + v];
        }
        RestoreSubnet(net, SubnetTape(net, tape, q, tile), u, w, out);
        for (int v = 0; v < kVectors; ++v) {
          gi_row[tile * kVectors + v] = g[v] * out.exp_s[v];
          d_raw[v] = g[v] * xi[v] * out.exp_s[v] * (1.0 - out.th[v] * out.th[v]);
        }
        const Sink sink{grad ? w.grad : nullptr,
                        per_point ? per_point + (q * net.per_subnet) * ld + row0 + tile * kTile
                                  : nullptr,
                        ld, count - tile * kTile};
        // Output layer: raw log-scale (row 0) and shift (row 1).
        const int wo = net.weight_offset[depth], bo = net.bias_offset[depth];
        const double* Wo = base + wo;
        const vd* last = depth > 0 ? w.post + (depth - 1) * W * kVectors : w.features;
        const vd* last_pre = depth > 0 ? w.pre + (depth - 1) * W * kVectors : w.features;
        for (int h = 0; h < W; ++h) {
          sink.AddProducts(wo + 2 * h, d_raw, last + h * kVectors);
          sink.AddProducts(wo + 2 * h + 1, g, last + h * kVectors);
          for (int v = 0; v < kVectors; ++v) {
            w.delta[h * kVectors + v] =
                (Wo[2 * h] * d_raw[v] + Wo[2 * h + 1] * g[v]) *
                ActivationDerivative(net.silu, last_pre[h * kVectors + v], last[h * kVectors + v]);
          }
        }
        sink.Add(bo, d_raw);
        sink.Add(bo + 1, g);
        // Hidden layers, last to first; delta holds d loss / d pre-activation of layer l.
        for (int l = depth - 1; l >= 0; --l) {
          const int in_rows = l == 0 ? F : W;
          const vd* in = l == 0 ? w.features : w.post + (l - 1) * W * kVectors;
          const double* Wl = base + net.weight_offset[l];
          const int wl = net.weight_offset[l], bl = net.bias_offset[l];
          for (int f = 0; f < in_rows; ++f) {
            vd acc[kVectors];
            for (int v = 0; v < kVectors; ++v) acc[v] = Splat(0.0);
            for (int h = 0; h < W; ++h) {
              sink.AddProducts(wl + h + W * f, w.delta + h * kVectors, in + f * kVectors);
              const double coefficient = Wl[h + W * f];
              for (int v = 0; v < kVectors; ++v) acc[v] += coefficient * w.delta[h * kVectors + v];
            }
            for (int v = 0; v < kVectors; ++v) w.delta_prev[f * kVectors + v] = acc[v];
          }
          for (int h = 0; h < W; ++h) sink.Add(bl + h, w.delta + h * kVectors);
          if (l > 0) {
            const vd* pre = w.pre + (l - 1) * W * kVectors;
            for (int f = 0; f < W * kVectors; ++f) {
              w.delta[f] = w.delta_prev[f] * ActivationDerivative(net.silu, pre[f], in[f]);
            }
          }
        }
        // delta_prev holds the features' cotangent: d features / du = (1, k pi cos, -k pi sin) dw.
        for (int v = 0; v < kVectors; ++v) {
          vd d = w.delta_prev[v];
          for (int k = 1; k <= K; ++k) {
            d += (k * kPi) * (w.delta_prev[(2 * k - 1) * kVectors + v] *
                                  w.features[(2 * k) * kVectors + v] -
                              w.delta_prev[(2 * k) * kVectors + v] *
                                  w.features[(2 * k - 1) * kVectors + v]);
          }
          gj_row[tile * kVectors + v] += d * out.dw[v];
        }
      }
      if (grad) {
        double* dst = grad + q * net.per_subnet;
        for (int p = 0; p < P; ++p) dst[p] = Sum(w.grad[p]);
      }
    }
  }
  JoinRows(w, count, G);
}

// ---- One subnet at one value (the single-point paths), vectorised over the hidden units ----
//
// A single query runs its 2 x blocks couplings one after another, so its time is the latency of
// one subnet times their number: here the hidden units fill the lanes, each layer's products run
// as two chains, the harmonics come from one SinCos of all k at once (instead of the batched
// passes' recurrence, whose chain is K steps long) and the output weights are split into their
// s and t rows by shuffles that do not wait for the data.

// p[0..n) in the first lanes, zeros after (n < kLanes at a tail): never reads p[n] or beyond.
inline vd LoadFirst(const double* p, int n) {
  if (n >= kLanes) return Load(p);
  vd x = Splat(0.0);
  for (int l = 0; l < n; ++l) x[l] = p[l];
  return x;
}

// The sum of the lanes as a tree (a chain of log2(lanes) additions instead of lanes - 1), the
// halves added in registers: ((x0 + x4) + (x2 + x6)) + ((x1 + x5) + (x3 + x7)) for 8 lanes.
inline double SumTree(vd x) {
#if SDDT_VECTOR_BYTES == 64
  // (The zero-masking extract with a full mask is the plain instruction; GCC 12's unmasked one
  // warns, as above.)
  typedef double v4d __attribute__((vector_size(32)));
  const v4d low = __builtin_shufflevector(x, x, 0, 1, 2, 3);
  const __m256d h = _mm256_add_pd(reinterpret_cast<__m256d>(low),
                                  _mm512_maskz_extractf64x4_pd(0xF, Native(x), 1));
  const __m128d q = _mm_add_pd(_mm256_castpd256_pd128(h), _mm256_extractf128_pd(h, 1));
#elif SDDT_VECTOR_BYTES == 32
  const vd_native n = Native(x);
  const __m128d q = _mm_add_pd(_mm256_castpd256_pd128(n), _mm256_extractf128_pd(n, 1));
#else
  const __m128d q = Native(x);
#endif
  return _mm_cvtsd_f64(_mm_add_sd(q, _mm_unpackhi_pd(q, q)));
}

// Lanes of two vectors (lo then hi) holding interleaved pairs: the even ones, the odd ones.
#if SDDT_VECTOR_BYTES == 64
const vl kEvenLanes = {0, 2, 4, 6, 8, 10, 12, 14};
const vl kOddLanes = {1, 3, 5, 7, 9, 11, 13, 15};
#elif SDDT_VECTOR_BYTES == 32
const vl kEvenLanes = {0, 2, 4, 6};
const vl kOddLanes = {1, 3, 5, 7};
#else
const vl kEvenLanes = {0, 2};
const vl kOddLanes = {1, 3};
#endif

// Rows of one value, first and second derivative row in the point scratch (PointScratchDoubles).
int PointRows(const Net& net) {
  const int rows = MaxInt(net.width, net.features());
  return (rows + 7) / 8 * 8;
}

// (Always inlined into PointInverse's loop: out stays in registers and the next coupling's work
// can start before this one's derivatives are done. With a call per coupling the policy query
// took 1.93 us instead of 1.72.)
__attribute__((always_inline)) inline void PointSubnet(const Net& net, int q, double u,
                                                       bool second, double* out,
                                                       double* scratch) {
  const int K = net.frequencies, W = net.width, F = net.features();
  const int rows = PointRows(net);
  double* in[3] = {scratch, scratch + rows, scratch + 2 * rows};
  double* next[3] = {scratch + 3 * rows, scratch + 4 * rows, scratch + 5 * rows};
  const double* base = net.parameters + q * net.per_subnet;
  const vd zero = Splat(0.0);

  // Features (value, d/du, d2/du2): w = 3 tanh(u / 3), then sin and cos of k pi w.
  const double th_in = TanhOne(u * (1.0 / kInputSaturation));
  const double w = kInputSaturation * th_in, dw = 1.0 - th_in * th_in;
  const double d2w = -2.0 * th_in * dw * (1.0 / kInputSaturation);
  in[0][0] = w;
  in[1][0] = dw;
  in[2][0] = second ? d2w : 0.0;
  for (int k0 = 1; k0 <= K; k0 += kLanes) {
    vd k = zero;
    for (int l = 0; l < kLanes; ++l) k[l] = k0 + l;
    vd sk, ck;
    SinCos<Order::kEstrin>((kPi * w) * k, &sk, &ck);
    const vd omega = kPi * k;
    const vd d_sk = omega * ck * dw, d_ck = -omega * sk * dw;
    vd d2_sk = zero, d2_ck = zero;
    if (second) {
      // (sin omega w)'' = -omega^2 sin(omega w) w'^2 + omega cos(omega w) w'', and alike for cos.
      d2_sk = -omega * omega * sk * (dw * dw) + omega * ck * d2w;
      d2_ck = -omega * omega * ck * (dw * dw) - omega * sk * d2w;
    }
    for (int l = 0; l < kLanes && k0 + l <= K; ++l) {
      const int f = 2 * (k0 + l);
      in[0][f - 1] = sk[l];
      in[0][f] = ck[l];
      in[1][f - 1] = d_sk[l];
      in[1][f] = d_ck[l];
      in[2][f - 1] = d2_sk[l];
      in[2][f] = d2_ck[l];
    }
  }

  // Hidden layers: z = W x + b with its derivatives, each lane one hidden unit.
  int in_rows = F;
  for (int l = 0; l < net.depth; ++l) {
    const double* Wl = base + net.weight_offset[l];
    const double* bl = base + net.bias_offset[l];
    for (int h0 = 0; h0 < W; h0 += kLanes) {
      const int n = W - h0;
      // Two chains for each of value, first and second derivative: even and odd inputs.
      vd z0 = LoadFirst(bl + h0, n), z1 = zero, z2 = zero;
      vd z0_odd = zero, z1_odd = zero, z2_odd = zero;
      const double* column = Wl + h0;
      int f = 0;
      for (; f + 1 < in_rows; f += 2, column += 2 * W) {
        const vd c = LoadFirst(column, n), c_odd = LoadFirst(column + W, n);
        z0 = MulAdd(c, Splat(in[0][f]), z0);
        z0_odd = MulAdd(c_odd, Splat(in[0][f + 1]), z0_odd);
        z1 = MulAdd(c, Splat(in[1][f]), z1);
        z1_odd = MulAdd(c_odd, Splat(in[1][f + 1]), z1_odd);
        if (second) {
          z2 = MulAdd(c, Splat(in[2][f]), z2);
          z2_odd = MulAdd(c_odd, Splat(in[2][f + 1]), z2_odd);
        }
      }
      if (f < in_rows) {
        const vd c = LoadFirst(column, n);
        z0 = MulAdd(c, Splat(in[0][f]), z0);
        z1 = MulAdd(c, Splat(in[1][f]), z1);
        if (second) z2 = MulAdd(c, Splat(in[2][f]), z2);
      }
      const vd z = z0 + z0_odd, dz = z1 + z1_odd, d2z = z2 + z2_odd;
      vd a, da, d2a = zero;
      if (!net.silu) {
        a = Tanh<Order::kEstrin>(z);
        const vd e = 1.0 - a * a;  // tanh' = 1 - tanh^2, tanh'' = -2 tanh tanh'
        da = e * dz;
        if (second) d2a = e * d2z - 2.0 * a * e * (dz * dz);
      } else {
        // silu = z sig(z): silu' = sig (1 + z (1 - sig)), silu'' = sig (1 - sig) (2 + z (1 - 2 sig)).
        const vd sig = 1.0 / (1.0 + Exp<Order::kEstrin>(-z));
        const vd d1 = sig * (1.0 + z * (1.0 - sig));
        a = z * sig;
        da = d1 * dz;
        if (second) d2a = d1 * d2z + sig * (1.0 - sig) * (2.0 + z * (1.0 - 2.0 * sig)) * (dz * dz);
      }
      Store(next[0] + h0, a);
      Store(next[1] + h0, da);
      Store(next[2] + h0, d2a);
    }
    for (int r = 0; r < 3; ++r) {
      double* swap = in[r];
      in[r] = next[r];
      next[r] = swap;
    }
    in_rows = W;
  }

  // Output layer: raw log-scale and shift, their weights interleaved (2 h, 2 h + 1).
  const double* Wo = base + net.weight_offset[net.depth];
  const double* bo = base + net.bias_offset[net.depth];
  vd raw0 = zero, raw1 = zero, raw2 = zero, t0 = zero, t1 = zero, t2 = zero;
  for (int h0 = 0; h0 < in_rows; h0 += kLanes) {
    const int n = 2 * (in_rows - h0);
    const vd lo = LoadFirst(Wo + 2 * h0, n), hi = LoadFirst(Wo + 2 * h0 + kLanes, n - kLanes);
    const vd ws = __builtin_shuffle(lo, hi, kEvenLanes), wt = __builtin_shuffle(lo, hi, kOddLanes);
    // (Without hidden layers the inputs are the features, not padded to whole vectors.)
    const vd a0 = LoadFirst(in[0] + h0, in_rows - h0), a1 = LoadFirst(in[1] + h0, in_rows - h0);
    raw0 = MulAdd(ws, a0, raw0);
    t0 = MulAdd(wt, a0, t0);
    raw1 = MulAdd(ws, a1, raw1);
    t1 = MulAdd(wt, a1, t1);
    if (second) {
      const vd a2 = LoadFirst(in[2] + h0, in_rows - h0);
      raw2 = MulAdd(ws, a2, raw2);
      t2 = MulAdd(wt, a2, t2);
    }
  }
  const double raw = SumTree(raw0) + bo[0], d_raw = SumTree(raw1);
  // s = c tanh(raw / c): s' = tanh' raw', s'' = tanh' raw'' - 2 tanh tanh' raw'^2 / c.
  const double th = TanhOne(raw * (1.0 / net.clamp));
  const double dth = 1.0 - th * th;
  const double s = net.clamp * th;
  out[0] = s;
  out[1] = Exp<Order::kEstrin>(s);
  out[2] = SumTree(t0) + bo[1];
  out[3] = dth * d_raw;
  out[4] = SumTree(t1);
  out[5] = second ? dth * SumTree(raw2) - 2.0 * th * dth * d_raw * d_raw / net.clamp : 0.0;
  out[6] = second ? SumTree(t2) : 0.0;
}

void PointSubnetCall(const Net& net, int q, double u, bool second, double* out, double* scratch) {
  PointSubnet(net, q, u, second, out, scratch);
}

// A 2 x 2 matrix, column-major as Eigen's Matrix2d.
struct Mat2 {
  double m[4];
  double& operator()(int r, int c) { return m[r + 2 * c]; }
  double operator()(int r, int c) const { return m[r + 2 * c]; }
};

// A B, and A^T B.
Mat2 Product(const Mat2& A, const Mat2& B) {
  Mat2 out;
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c) out(r, c) = A(r, 0) * B(0, c) + A(r, 1) * B(1, c);
  }
  return out;
}
Mat2 TransposeProduct(const Mat2& A, const Mat2& B) {
  Mat2 out;
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c) out(r, c) = A(0, r) * B(0, c) + A(1, r) * B(1, c);
  }
  return out;
}
// A^T H A: a Hessian through the map whose Jacobian is A.
Mat2 Conjugate(const Mat2& H, const Mat2& A) { return TransposeProduct(A, Product(H, A)); }

// F^-1 at one point, the couplings undone from the output end as in CouplingInn's reference
// (inn.cpp, InverseWithJacobian: the same recursions for M = dx/dv, H[m] = d2x_m/dv2 and
// N = dv/dx), with every subnet inlined.
void PointInverse(const Net& net, const double* x, double* y, double* M_out, double* H_out,
                  double* N_out, double* scratch) {
  const bool second = H_out != nullptr;
  double v[2] = {x[0], x[1]};
  Mat2 M = {{1.0, 0.0, 0.0, 1.0}}, N = {{1.0, 0.0, 0.0, 1.0}};
  Mat2 H[2] = {{{0.0, 0.0, 0.0, 0.0}}, {{0.0, 0.0, 0.0, 0.0}}};
  for (int b = net.blocks - 1; b >= 0; --b) {
    Mat2 R;
    for (int k = 0; k < 4; ++k) R.m[k] = net.rotations[4 * b + k];
    const double v0 = R(0, 0) * v[0] + R(1, 0) * v[1], v1 = R(0, 1) * v[0] + R(1, 1) * v[1];
    v[0] = v0;
    v[1] = v1;
    M = Product(M, R);
    if (N_out) N = TransposeProduct(R, N);
    if (second) {
      H[0] = Conjugate(H[0], R);
      H[1] = Conjugate(H[1], R);
    }
    for (int c = 1; c >= 0; --c) {
      const int i = c, j = 1 - c;
      // sv = {s, exp(s), t, ds, dt, d2s, d2t}; exp(-s) beside exp(s), so that the step multiplies
      // instead of waiting on a division.
      double sv[7];
      PointSubnet(net, 2 * b + c, v[j], second, sv, scratch);
      const double exp_s = sv[1], exp_minus_s = Exp<Order::kEstrin>(-sv[0]);
      v[i] = (v[i] - sv[2]) * exp_minus_s;
      const double a_ij = v[i] * exp_s * sv[3] + sv[4];
      if (second) {
        // x_i' = x_i e^s + t: A = I but A(i, i) = e^s, A(i, j) = a_ij; its Hessian in (i, j):
        // d2/dx_i dx_j = e^s s', d2/dx_j^2 = x_i e^s (s'' + s'^2) + t''.
        Mat2 A = {{1.0, 0.0, 0.0, 1.0}};
        A(i, i) = exp_s;
        A(i, j) = a_ij;
        Mat2 HL = {{0.0, 0.0, 0.0, 0.0}};
        HL(i, j) = HL(j, i) = exp_s * sv[3];
        HL(j, j) = v[i] * exp_s * (sv[5] + sv[3] * sv[3]) + sv[6];
        for (int m = 0; m < 2; ++m) {
          const Mat2 AtHA = Conjugate(H[m], A);
          for (int k = 0; k < 4; ++k) H[m].m[k] = AtHA.m[k] + M(m, i) * HL.m[k];
        }
      }
      for (int r = 0; r < 2; ++r) {
        M(r, j) += a_ij * M(r, i);
        M(r, i) *= exp_s;
      }
      if (N_out) {
        // A^-1 = I except row i: [e^-s, -a_ij e^-s] in columns (i, j).
        for (int cc = 0; cc < 2; ++cc) N(i, cc) = (N(i, cc) - a_ij * N(j, cc)) * exp_minus_s;
      }
    }
  }
  y[0] = v[0];
  y[1] = v[1];
  for (int k = 0; k < 4; ++k) M_out[k] = M.m[k];
  if (second) {
    for (int k = 0; k < 4; ++k) {
      H_out[k] = H[0].m[k];
      H_out[4 + k] = H[1].m[k];
    }
  }
  if (N_out) {
    for (int k = 0; k < 4; ++k) N_out[k] = N.m[k];
  }
}

std::size_t ScratchDoubles(const Net& net) { return Scratch::Doubles(net); }

}  // namespace

const Table& GetTable() {
  static const Table table{SDDT_KERNEL_NAME, &ScratchDoubles, &ForwardChunk,   &InverseChunk,
                           &BackwardChunk,   &TangentChunk,  &PointSubnetCall, &PointInverse};
  return table;
}

}  // namespace SDDT_KERNEL_NS
}  // namespace inn_kernels
}  // namespace sddt
