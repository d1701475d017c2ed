#pragma once
// The pair contact kernel: the law of contact_law.h for every element pair of the
// neighbour list, written once without branches (a pair that does not touch computes the
// same expressions and keeps none of them) over a value type (engine/simd.h), and run on
// doubles, on four lanes of AVX2, or as the compiler's AVX-512 vectorisation; chosen once
// at run time from what the CPU has (AVX2 first: engine/pair_kernel.cpp says why). Every
// lane does the same IEEE operations in the same order (no fused multiply-add: the engine
// is built with -ffp-contract=off), so every path gives the same bits, and a pair gives
// the same bits whichever thread and whichever position in a vector it falls on.
#include <cstdint>
#include <vector>

#include "engine/contact_law.h"

namespace decm {

// What the kernel reads and writes for one step (the neighbour list's and the
// elements' arrays). Element arrays are indexed by element, pair arrays by pair, the
// force slots by the pair's slot_i / slot_j.
struct PairKernelArgs {
  const std::int32_t* i;
  const std::int32_t* j;
  const std::int32_t* slot_i;
  const std::int32_t* slot_j;
  const double *x, *y, *vx, *vy, *w, *dx, *dy, *dth, *r;  // [m], [m/s], [rad/s], [m], [rad], [m]
  // The same element state interleaved, kPackedStride doubles per element (x, y, vx, vy,
  // w, dx, dy, dth), 16-byte aligned, filled by pack_elements(); the paths that read it
  // (pair_kernel_reads_packed()) need it, the others ignore it. May be null: then every
  // path reads the arrays above.
  const double* packed;
  double* shear;                   // elastic shear force of each pair [N]
  double *sfx, *sfy, *st;          // force [N] and torque [N m] slots
  double *friction_J, *damping_J;  // per-pair tallies [J]
  ContactLaw law;
  double ks_inv;  // 1 / ks, 0 without shear stiffness [m/N]
  double dt;      // [s]
  double limit;   // overlap limit as a fraction of the smaller radius
};

// Doubles per element in PairKernelArgs::packed: one 64-byte cache line.
constexpr int kPackedStride = 8;

// Fills packed[kPackedStride * k ...] for elements [k0, k1) from a's element arrays.
void pack_elements(const PairKernelArgs& a, double* packed, std::int64_t k0, std::int64_t k1);

// Evaluates pairs [p0, p1) and returns the largest overlap - limit * smaller radius over
// the touching ones [m] (-infinity if none touches).
double pair_forces(const PairKernelArgs& a, std::int64_t p0, std::int64_t p1);

// Whether the path chosen now reads PairKernelArgs::packed (then the caller fills it
// before the pairs, or the path reads the plain arrays more slowly).
bool pair_kernel_reads_packed();

// Which code runs: "avx2" (simd::Vec4, on the packed state), "avx512" (the compiler's
// vectorisation of the plain arrays) or "generic" (the portable build's SSE2, one pair at
// a time). Chosen at the first call: AVX2 when the CPU has it (measured faster than the
// AVX-512 build on this project's machine), else generic; or from the environment
// variable DECM_PAIR_KERNEL (one of those names; a path the CPU lacks falls back to
// generic).
const char* pair_kernel_name();
// Forces a path by name for tests and benchmarks ("" goes back to the CPU's choice);
// returns false (and changes nothing) for an unknown name or one this CPU cannot run.
bool set_pair_kernel(const char* name);
// Every path's name, in the order of preference, whether this CPU can run it or not.
std::vector<const char*> pair_kernel_paths();

}  // namespace decm
