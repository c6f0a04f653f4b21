#pragma once
// Internal: the INN's batched kernels, written once (inn_kernels.cpp) and compiled for three
// instruction sets (x86-64 baseline, AVX2 + FMA, AVX-512); CouplingInn picks one at run time with
// the CPU's feature bits, so the library still runs on any x86-64. Only plain types cross this
// boundary: the kernel objects are compiled with other -m flags and must not instantiate any
// inline function (Eigen, the standard library) that the rest of the library shares, or the linker
// could hand AVX-512 code to a baseline caller.
//
// Layout: a batch is processed in chunks of kChunk points (the last one ragged); within a chunk the
// kernels run coupling by coupling over tiles of points held in SIMD registers (points in lanes).
// A tape holds, per chunk and coupling, the updated coordinate before the coupling and the
// conditioning one, then the subnet's hidden activations, tanh(raw / clamp) and exp(s) per point:
// the reverse pass recomputes only the features from them, not the whole subnet (its hidden
// layers are most of the forward pass's work; the features are a sixth of it, and storing them
// too gained 2 % for 1.7 times the tape). The single-point paths (point_subnet, and point_inverse
// with every subnet inlined) put a subnet's hidden units in the lanes instead, since one point
// cannot fill them.
#include <cstddef>
#include <cstdint>

namespace sddt {
namespace inn_kernels {

constexpr int kChunk = 256;

// A network as the kernels see it: parameters of subnet q start at parameters + q * per_subnet;
// layer l (0..depth; depth is the output layer) has its column-major weights at weight_offset[l]
// and biases at bias_offset[l] within a subnet. Rotations: 4 doubles per block, column-major.
struct Net {
  int blocks = 0, width = 0, depth = 0, frequencies = 0;
  double clamp = 1.0;
  bool silu = false;
  const double* parameters = nullptr;
  std::int64_t per_subnet = 0;
  const int* weight_offset = nullptr;
  const int* bias_offset = nullptr;
  const double* rotations = nullptr;
  int features() const { return 1 + 2 * frequencies; }
};

// Doubles of tape per point and coupling for its subnet: the hidden layers' activations (and
// pre-activations, which silu's derivative needs), tanh(raw / clamp) and exp(s).
inline std::size_t SubnetTapeDoubles(const Net& net) {
  return static_cast<std::size_t>(net.silu ? 2 : 1) * static_cast<std::size_t>(net.depth) *
             static_cast<std::size_t>(net.width) +
         2;
}

// Doubles of tape per chunk: two coordinates and the subnet's values per point and coupling.
inline std::size_t TapeDoublesPerChunk(const Net& net) {
  return (4 + 2 * SubnetTapeDoubles(net)) * static_cast<std::size_t>(net.blocks) * kChunk;
}

struct Table {
  const char* name;
  // Doubles of scratch (64-byte aligned) one call on one chunk needs.
  std::size_t (*scratch_doubles)(const Net& net);
  // v: 2 x count, column-major (a Matrix2Xd's storage), updated in place; count <= kChunk.
  // tape: TapeDoublesPerChunk doubles, or null.
  void (*forward)(const Net& net, double* v, int count, double* tape, double* scratch);
  void (*inverse)(const Net& net, double* v, int count, double* scratch);
  // G: 2 x count cotangents of the outputs in, cotangents of the inputs out. grad (num_parameters
  // doubles) receives this chunk's parameter gradient (overwritten), or is null. per_point, when
  // not null, is column-major with leading dimension ld: row r of parameter p at
  // per_point[p * ld + r], rows [row0, row0 + count) written.
  void (*backward)(const Net& net, const double* tape, double* G, int count, double* grad,
                   double* per_point, std::int64_t ld, std::int64_t row0, double* scratch);
  // v: 2 x count inputs y in, F(y) out; dv: 2 x count tangents dy in, J_F(y) dy out.
  void (*tangent)(const Net& net, double* v, double* dv, int count, double* scratch);
  // Subnet q at one conditioning value u, for the single-point paths (the policy's query):
  // out = {s, exp(s), t, ds/du, dt/du, d2s/du2, d2t/du2}, vectorised over the hidden units
  // instead of over points. The second derivatives only when `second` (else 0); s, exp(s), t and
  // the first derivatives are the same bits either way. scratch: PointScratchDoubles(net)
  // doubles, any alignment.
  void (*point_subnet)(const Net& net, int q, double u, bool second, double* out, double* scratch);
  // F^-1 at one point (CouplingInn::InverseWithJacobian): x (2 doubles) in, y (2) out, M (4,
  // column-major) the Jacobian dx/dy of F at y; H (8: d2x_0/dy2 then d2x_1/dy2, each 2 x 2
  // column-major) and N (4: dy/dx) when not null. y and M are the same bits whether or not H and
  // N are asked for. scratch: PointScratchDoubles(net) doubles.
  void (*point_inverse)(const Net& net, const double* x, double* y, double* M, double* H,
                        double* N, double* scratch);
};

// Scratch of point_subnet and point_inverse for every instruction set: two sets of value, first
// and second derivative rows, each as long as the features or the hidden layer (the longer)
// padded to 8 lanes. (The kernels compute the same with their own copy: see the note at the top.)
inline std::size_t PointScratchDoubles(const Net& net) {
  const int longer = net.width > net.features() ? net.width : net.features();
  return static_cast<std::size_t>(6) * static_cast<std::size_t>((longer + 7) / 8 * 8);
}

namespace baseline {
const Table& GetTable();
}
namespace avx2 {
const Table& GetTable();
}
namespace avx512 {
const Table& GetTable();
}

}  // namespace inn_kernels
}  // namespace sddt
