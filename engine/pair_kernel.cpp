// The pair kernel and its run-time choice of instruction set (see pair_kernel.h).
//
// Why this shape: the pairs are independent, so the loop vectorises over pairs once its
// branches (touching or not, the law's no-tension and Coulomb cases) are selects. Each
// pair reads 9 values of each of its two elements by index (gathers) and writes its
// force into two slots chosen by the neighbour list (scatters).
//
// One source for every path: pair_contact() below (the pair's geometry) and
// contact_force() of contact_law.h (the law) are templates over a value type of
// engine/simd.h. The portable path runs them on doubles one pair at a time; the AVX2
// path on simd::Vec4, four pairs at a time on the packed records; the AVX2-on-arrays and
// AVX-512 paths are the compiler's vectorisation of the double instance. A new contact
// law is a new header like contact_law.h, picked by PairLaw below.
//
// Build flags (engine/CMakeLists.txt), none of which changes a result: -ffp-contract=off
// for the whole engine (no fused multiply-add, which would change the last bits between
// paths), and for this file -fno-math-errno (sqrt as an instruction; its argument is a
// sum of squares) and -fno-trapping-math (lets the compiler evaluate both sides of a
// select without AVX-512's masks; without it GCC 12 does not vectorise the loop). GCC 12
// builds the gathers out of scalar loads; gather instructions (-mtune-ctrl=use_gather*)
// measured slower on this machine (docs/PERFORMANCE.md).
#include "engine/pair_kernel.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "engine/packed_records.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

namespace decm {

namespace {

constexpr int kBlock = 64;  // pairs per buffer: 4 buffers x 64 doubles = 2 KiB, in L1

// The pointers of the arguments as restrict locals, the same names in both kernels.
#define DECM_PAIR_POINTERS                                   \
  const std::int32_t* __restrict I = A.i;                    \
  const std::int32_t* __restrict J = A.j;                    \
  const std::int32_t* __restrict SI = A.slot_i;              \
  const std::int32_t* __restrict SJ = A.slot_j;              \
  [[maybe_unused]] const double* __restrict X = A.x;         \
  [[maybe_unused]] const double* __restrict Y = A.y;         \
  [[maybe_unused]] const double* __restrict VX = A.vx;       \
  [[maybe_unused]] const double* __restrict VY = A.vy;       \
  [[maybe_unused]] const double* __restrict W = A.w;         \
  [[maybe_unused]] const double* __restrict DX = A.dx;       \
  [[maybe_unused]] const double* __restrict DY = A.dy;       \
  [[maybe_unused]] const double* __restrict DTH = A.dth;     \
  const double* __restrict RAD = A.r;                        \
  double* __restrict SHEAR = A.shear;                        \
  double* __restrict SFX = A.sfx;                            \
  double* __restrict SFY = A.sfy;                            \
  double* __restrict ST = A.st;                              \
  double* __restrict FRIC = A.friction_J;                    \
  double* __restrict DAMP = A.damping_J;                     \
  const double ks_inv = A.ks_inv, h = A.dt, limit = A.limit; \
  [[maybe_unused]] constexpr double kInf = std::numeric_limits<double>::infinity()

// The law element pairs run, as values of V: a law is its constants' type with a
// contact_force() and a shear_spring_energy() (contact_law.h), and this line picks it.
template <class V>
using PairLaw = ContactLawOf<V>;

// One side of a contact: an element's state as values of V (one element per lane).
template <class V>
struct Side {
  V x, y, vx, vy, w, dx, dy, dth;  // [m], [m/s], [rad/s], [m], [rad]
  V r;                             // [m]
};

// What a pair (a lane of pairs) gives: the contact law of contact_law.h applied to the
// pair's geometry, with a pair that does not touch computing the same expressions and
// keeping none of them.
template <class V>
struct PairResult {
  V shear;              // elastic shear force after the step [N]
  V friction, damping;  // to add to the pair's tallies [J]
  V fx, fy;             // force on i [N] (on j: 0 - f, +0 for a pair without force)
  V ta, tb;             // torques on i and j [N m]
  V excess;             // overlap - limit * smaller radius, -infinity when apart [m]
};

// The kernel's constants beyond the law's, as values of V.
template <class V>
struct PairConstants {
  V limit, neg_inf;
  explicit PairConstants(double limit_fraction)
      : limit(simd::splat<V>(limit_fraction)), neg_inf(simd::splat<V>(-std::numeric_limits<double>::infinity())) {}
};

// The pair geometry of contact_law.h (n from a to b, t = n turned +90 degrees, the contact
// point at a's lever arm aa and b's ab) and the law, on lanes of pairs. Every path runs
// this one body, so every path gives the same bits.
// Whether the discs touch: closer than the sum of their radii [m].
template <class V>
inline simd::Mask<V> touching(const Side<V>& a, const Side<V>& b) {
  const V ex = b.x - a.x, ey = b.y - a.y;
  const V reach = a.r + b.r;
  return ex * ex + ey * ey < reach * reach;
}

template <class V, class Law>
inline PairResult<V> pair_contact(const Law& law, const PairConstants<V>& c, const Side<V>& a, const Side<V>& b,
                                  const V& s_old) {
  using simd::select;
  const V zero = simd::splat<V>(0.0);  // a literal, so that a select of it is an and
  const V ex = b.x - a.x, ey = b.y - a.y;
  const V d2 = ex * ex + ey * ey;
  const V reach = a.r + b.r;
  const auto touch = touching(a, b);  // (the same expressions: the compiler shares them)
  // apart pairs compute these too (d > 0 there, so nothing is infinite) and keep none
  const V d = simd::sqrt(d2);
  const V inv_d = simd::splat<V>(1.0) / d;
  const V nx = ex * inv_d, ny = ey * inv_d;
  const V tx = -ny, ty = nx;
  const V overlap = reach - d;
  const V half_overlap = simd::splat<V>(0.5) * overlap;
  const V aa = a.r - half_overlap, ab = b.r - half_overlap;  // lever arms [m]
  const V rvx = a.vx - b.vx, rvy = a.vy - b.vy;
  const V vn = rvx * nx + rvy * ny;
  const V vt = rvx * tx + rvy * ty + a.w * aa + b.w * ab;
  const V slip = (a.dx - b.dx) * tx + (a.dy - b.dy) * ty + a.dth * aa + b.dth * ab;
  const ContactForceOf<V> f = contact_force(law, overlap, vn, vt, slip, s_old);
  PairResult<V> r;
  // apart: the shear spring's energy goes to friction (0 when it held none)
  r.friction = select(touch, f.friction_J, shear_spring_energy(law, s_old));
  r.damping = select(touch, f.damping_J, zero);
  r.shear = select(touch, f.shear, zero);
  r.fx = select(touch, -f.fn * nx + f.ft * tx, zero);
  r.fy = select(touch, -f.fn * ny + f.ft * ty, zero);
  r.ta = select(touch, aa * f.ft, zero);
  r.tb = select(touch, ab * f.ft, zero);
  r.excess = select(touch, overlap - c.limit * simd::min(a.r, b.r), c.neg_inf);
  return r;
}

// Element e's side from the plain arrays.
template <class V>
inline Side<V> side_from_arrays(const PairKernelArgs& A, const simd::Index<V>& e) {
  using simd::gather;
  return {gather(A.x, e),  gather(A.y, e),  gather(A.vx, e),  gather(A.vy, e), gather(A.w, e),
          gather(A.dx, e), gather(A.dy, e), gather(A.dth, e), gather(A.r, e)};
}

// Element e's side from its packed record: four 16-byte loads (one cache line).
template <class V>
inline Side<V> side_from_records(const double* __restrict packed, const double* __restrict rad,
                                 const simd::Index<V>& e) {
  Side<V> s;
  simd::gather_pair<kPackedStride>(packed, e, 0, s.x, s.y);
  simd::gather_pair<kPackedStride>(packed, e, 2, s.vx, s.vy);
  simd::gather_pair<kPackedStride>(packed, e, 4, s.w, s.dx);
  simd::gather_pair<kPackedStride>(packed, e, 6, s.dy, s.dth);
  s.r = simd::gather(rad, e);
  return s;
}

// Pairs [p, p1) kLanes<V> at a time (p1 - p a multiple of them), each written to its
// pair's arrays and its two force slots; the element sides from the records when
// `packed`, else from the arrays. Returns the first pair not evaluated; *excess takes the
// largest excess (std::max's order: a NaN is not taken).
template <class V, bool kPacked>
inline std::int64_t pairs_direct(const PairKernelArgs& A, std::int64_t p, std::int64_t p1, V& excess) {
  DECM_PAIR_POINTERS;
  [[maybe_unused]] const double* __restrict PK = A.packed;
  const PairLaw<V> law(A.law, ks_inv, h);
  const PairConstants<V> c(limit);
  const V zero = simd::splat<V>(0.0);
  constexpr int L = simd::kLanes<V>;
  for (; p + L <= p1; p += L) {
    const auto ea = simd::load_index<V>(I + p), eb = simd::load_index<V>(J + p);
    Side<V> a, b;
    if constexpr (kPacked) {
      a = side_from_records<V>(PK, RAD, ea);
      b = side_from_records<V>(PK, RAD, eb);
    } else {
      a = side_from_arrays<V>(A, ea);
      b = side_from_arrays<V>(A, eb);
    }
    const auto si = simd::load_index<V>(SI + p), sj = simd::load_index<V>(SJ + p);
    if constexpr (L == 1) {
      // one pair at a time, a pair apart branches past the law: the values pair_contact
      // keeps for it (the apart third or so of the list costs no sqrt or division)
      if (!touching(a, b)) {
        FRIC[p] += shear_spring_energy(law, SHEAR[p]);
        DAMP[p] += zero;
        SHEAR[p] = zero;
        SFX[si] = SFY[si] = ST[si] = zero;
        SFX[sj] = SFY[sj] = zero - zero;
        ST[sj] = zero;
        continue;
      }
    }
    const PairResult<V> r = pair_contact(law, c, a, b, simd::load<V>(SHEAR + p));
    simd::store(FRIC + p, simd::load<V>(FRIC + p) + r.friction);
    simd::store(DAMP + p, simd::load<V>(DAMP + p) + r.damping);
    simd::store(SHEAR + p, r.shear);
    excess = simd::select(excess < r.excess, r.excess, excess);
    // the forces into their slots, on j the opposite of i's
    simd::scatter(SFX, si, r.fx);
    simd::scatter(SFY, si, r.fy);
    simd::scatter(ST, si, r.ta);
    simd::scatter(SFX, sj, zero - r.fx);
    simd::scatter(SFY, sj, zero - r.fy);
    simd::scatter(ST, sj, r.tb);
  }
  return p;
}

// The portable path: one pair at a time, on the plain arrays.
[[gnu::flatten]] double forces_generic(const PairKernelArgs& A, std::int64_t p0, std::int64_t p1) {
  double excess = -std::numeric_limits<double>::infinity();
  pairs_direct<double, false>(A, p0, p1, excess);
  return excess;
}

// The compiler's vectorisation of pair_contact on doubles over a block of pairs (the
// AVX-512 path). Its scatters have no vector instruction
// in AVX2, so the vector loop writes the force on i and the two torques of a block into
// small contiguous buffers, and a scalar loop copies them into the slots.
[[gnu::always_inline]] inline double kernel_simd(const PairKernelArgs& A, std::int64_t p0, std::int64_t p1) {
  DECM_PAIR_POINTERS;
  const PairLaw<double> law(A.law, ks_inv, h);
  const PairConstants<double> c(limit);
  double excess = -kInf;
  alignas(64) double bfx[kBlock], bfy[kBlock], bta[kBlock], btb[kBlock];

  for (std::int64_t b0 = p0; b0 < p1; b0 += kBlock) {
    const int m = static_cast<int>(std::min<std::int64_t>(kBlock, p1 - b0));
#pragma omp simd reduction(max : excess)
    for (int q = 0; q < m; ++q) {
      const std::int64_t p = b0 + q;
      const auto ea = static_cast<std::size_t>(I[p]), eb = static_cast<std::size_t>(J[p]);
      const Side<double> a{X[ea], Y[ea], VX[ea], VY[ea], W[ea], DX[ea], DY[ea], DTH[ea], RAD[ea]};
      const Side<double> b{X[eb], Y[eb], VX[eb], VY[eb], W[eb], DX[eb], DY[eb], DTH[eb], RAD[eb]};
      const PairResult<double> r = pair_contact(law, c, a, b, SHEAR[p]);
      FRIC[p] += r.friction;
      DAMP[p] += r.damping;
      SHEAR[p] = r.shear;
      bfx[q] = r.fx;
      bfy[q] = r.fy;
      bta[q] = r.ta;
      btb[q] = r.tb;
      excess = excess < r.excess ? r.excess : excess;  // std::max's order: a NaN is not taken
    }
    // the forces into their slots, on j the opposite of i's
    for (int q = 0; q < m; ++q) {
      const std::int64_t p = b0 + q;
      const auto si = static_cast<std::size_t>(SI[p]), sj = static_cast<std::size_t>(SJ[p]);
      SFX[si] = bfx[q];
      SFY[si] = bfy[q];
      ST[si] = bta[q];
      SFX[sj] = 0.0 - bfx[q];
      SFY[sj] = 0.0 - bfy[q];
      ST[sj] = btb[q];
    }
  }
  return excess;
}

#if defined(__x86_64__) && defined(__GNUC__)
#define DECM_PAIR_KERNEL_X86 1
// The AVX2 path on the plain arrays (no packed records): pair_contact on simd::Vec4,
// each element value a gather of four scalar loads. GCC's vectorisation of the double
// instance (kernel_simd) measured slower here: GCC 12 makes twice the blends of it.
[[gnu::target("avx2"), gnu::flatten, gnu::noinline]] double forces_avx2_gather(const PairKernelArgs& A, std::int64_t p0,
                                                                               std::int64_t p1) {
  simd::Vec4 vexcess = simd::splat<simd::Vec4>(-std::numeric_limits<double>::infinity());
  const std::int64_t p = pairs_direct<simd::Vec4, false>(A, p0, p1, vexcess);
  double excess = -std::numeric_limits<double>::infinity();
  pairs_direct<double, false>(A, p, p1, excess);
  return simd::max_lanes(vexcess, excess);
}

// The AVX2 path: pair_contact on four pairs at a time (simd::Vec4), the element sides
// from the packed records. What the records save over the plain arrays: each element of
// a pair arrives as four 16-byte loads of its cache line (unpacked into lanes by one
// shuffle per two values) instead of 16 scalar loads and inserts. The pairs of a range
// that do not fill a vector go through the same body on doubles (the same bits).
[[gnu::target("avx2"), gnu::flatten]] double forces_avx2(const PairKernelArgs& A, std::int64_t p0, std::int64_t p1) {
  if (!A.packed) return forces_avx2_gather(A, p0, p1);
  simd::Vec4 vexcess = simd::splat<simd::Vec4>(-std::numeric_limits<double>::infinity());
  const std::int64_t p = pairs_direct<simd::Vec4, true>(A, p0, p1, vexcess);
  double excess = -std::numeric_limits<double>::infinity();
  pairs_direct<double, false>(A, p, p1, excess);
  return simd::max_lanes(vexcess, excess);
}
__attribute__((target("avx512f,avx512vl,avx512dq,avx512bw,avx512cd"))) double forces_avx512(const PairKernelArgs& a,
                                                                                            std::int64_t p0,
                                                                                            std::int64_t p1) {
  return kernel_simd(a, p0, p1);
}
#endif

using Fn = double (*)(const PairKernelArgs&, std::int64_t, std::int64_t);
struct Path {
  const char* name;
  Fn fn;
  bool (*supported)();
  bool packed;  // reads PairKernelArgs::packed
};

// In the order of preference. AVX2 before AVX-512: on this project's machine (AMD EPYC,
// load 1.7-2.6) the AVX2 path took 0.79-0.86 of the scalar path's time and the AVX-512
// one 0.97-1.04 (docs/PERFORMANCE.md), so AVX-512 runs only when asked for by name.
const Path kPaths[] = {
#ifdef DECM_PAIR_KERNEL_X86
    {"avx2", forces_avx2, [] { return static_cast<bool>(__builtin_cpu_supports("avx2")); }, true},
    {"avx2-gather", forces_avx2_gather, [] { return static_cast<bool>(__builtin_cpu_supports("avx2")); }, false},
    {"avx512", forces_avx512,
     [] {
       return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") &&
              __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw") &&
              __builtin_cpu_supports("avx512cd");
     },
     false},
#endif
    {"generic", forces_generic, [] { return true; }, false},
};

const Path* by_name(const char* name) {
  for (const Path& p : kPaths)
    if (std::strcmp(p.name, name) == 0) return &p;
  return nullptr;
}

// The CPU's best path, or DECM_PAIR_KERNEL's when set and runnable.
const Path* choose() {
  if (const char* env = std::getenv("DECM_PAIR_KERNEL"); env && *env) {
    const Path* p = by_name(env);
    return p && p->supported() ? p : by_name("generic");
  }
  for (const Path& p : kPaths)
    if (p.supported()) return &p;
  return by_name("generic");
}

std::atomic<const Path*> g_path{nullptr};

const Path* current() {
  const Path* p = g_path.load(std::memory_order_acquire);
  if (!p) {
    p = choose();
    g_path.store(p, std::memory_order_release);
  }
  return p;
}

}  // namespace

double pair_forces(const PairKernelArgs& a, std::int64_t p0, std::int64_t p1) { return current()->fn(a, p0, p1); }

const char* pair_kernel_name() { return current()->name; }

bool pair_kernel_reads_packed() { return current()->packed; }

namespace {
#ifdef DECM_PAIR_KERNEL_X86
// Four elements at a time: their eight arrays' values as eight 4-lane loads, transposed
// (two 4 x 4 blocks) into four 64-byte records. Returns the first element not packed.
__attribute__((target("avx2"))) std::int64_t pack_avx2(const PairKernelArgs& a, double* __restrict packed,
                                                       std::int64_t k0, std::int64_t k1) {
  const double* const src[8] = {a.x, a.y, a.vx, a.vy, a.w, a.dx, a.dy, a.dth};
  std::int64_t k = k0;
  for (; k + 4 <= k1; k += 4)
    for (int half = 0; half < 2; ++half)
      store_records4_half(packed + kPackedStride * k, half, _mm256_loadu_pd(src[4 * half + 0] + k),
                          _mm256_loadu_pd(src[4 * half + 1] + k), _mm256_loadu_pd(src[4 * half + 2] + k),
                          _mm256_loadu_pd(src[4 * half + 3] + k));
  return k;
}
#endif
}  // namespace

void pack_elements(const PairKernelArgs& a, double* packed, std::int64_t k0, std::int64_t k1) {
#ifdef DECM_PAIR_KERNEL_X86
  // packed must be 64-byte aligned here (the World's and the tests' copies are)
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2) k0 = pack_avx2(a, packed, k0, k1);
#endif
  for (std::int64_t k = k0; k < k1; ++k)
    store_record(packed + kPackedStride * k, a.x[k], a.y[k], a.vx[k], a.vy[k], a.w[k], a.dx[k], a.dy[k], a.dth[k]);
}

std::vector<const char*> pair_kernel_paths() {
  std::vector<const char*> names;
  for (const Path& p : kPaths) names.push_back(p.name);
  return names;
}

bool set_pair_kernel(const char* name) {
  if (!name || !*name) {
    g_path.store(choose(), std::memory_order_release);
    return true;
  }
  const Path* p = by_name(name);
  if (!p || !p->supported()) return false;
  g_path.store(p, std::memory_order_release);
  return true;
}

}  // namespace decm
