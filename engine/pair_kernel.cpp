// The pair kernel and its run-time choice of instruction set (see pair_kernel.h).
//
// Why this shape: the pairs are independent, so the loop vectorises over pairs once its
// branches (touching or not, the law's no-tension and Coulomb cases) are selects. Each
// pair reads 9 values of each of its two elements by index (gathers) and writes its
// force into two slots chosen by the neighbour list (scatters). AVX2 has no scatter, so
// the vector loop writes the force on i and the two torques of a block of pairs into
// small contiguous buffers, and a scalar loop copies them into the slots. The portable path is the scalar loop the
// engine always ran (branches, and the law's own contact_force()); the vector paths are one function compiled for two
// targets. Build flags (engine/CMakeLists.txt), none of which changes a result:
// -ffp-contract=off for the whole engine (no fused multiply-add, which would change the
// last bits between paths), and for this file -fno-math-errno (sqrt as an instruction;
// its argument is a sum of squares) and -fno-trapping-math (lets the compiler evaluate
// both sides of a select without AVX-512's masks; without it GCC 12 does not vectorise
// the AVX2 path). GCC 12 builds the gathers out of scalar loads; gather instructions
// (-mtune-ctrl=use_gather*) measured slower on this machine (docs/PERFORMANCE.md).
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
  constexpr double kInf = std::numeric_limits<double>::infinity()

// The portable path: one pair at a time, branching on contact and calling the law itself.
double forces_generic(const PairKernelArgs& A, std::int64_t p0, std::int64_t p1) {
  DECM_PAIR_POINTERS;
  const ContactLaw law = A.law;
  double excess = -kInf;
  for (std::int64_t p = p0; p < p1; ++p) {
    const auto a = static_cast<std::size_t>(I[p]), b = static_cast<std::size_t>(J[p]);
    const auto si = static_cast<std::size_t>(SI[p]), sj = static_cast<std::size_t>(SJ[p]);
    const double ex = X[b] - X[a], ey = Y[b] - Y[a];
    const double d2 = ex * ex + ey * ey;
    const double reach = RAD[a] + RAD[b];
    if (d2 >= reach * reach) {
      // apart: no force; a shear spring that was loaded loses its energy to friction
      if (SHEAR[p] != 0.0) {
        FRIC[p] += 0.5 * SHEAR[p] * SHEAR[p] * ks_inv;
        SHEAR[p] = 0.0;
      }
      SFX[si] = SFY[si] = ST[si] = 0.0;
      SFX[sj] = SFY[sj] = ST[sj] = 0.0;
      continue;
    }
    const double d = std::sqrt(d2);
    const double inv_d = 1.0 / d;
    const double nx = ex * inv_d, ny = ey * inv_d;  // from a to b
    const double tx = -ny, ty = nx;
    const double overlap = reach - d;
    const double aa = RAD[a] - 0.5 * overlap, ab = RAD[b] - 0.5 * overlap;  // lever arms [m]
    const double rvx = VX[a] - VX[b], rvy = VY[a] - VY[b];
    const double vn = rvx * nx + rvy * ny;
    const double vt = rvx * tx + rvy * ty + W[a] * aa + W[b] * ab;
    const double slip = (DX[a] - DX[b]) * tx + (DY[a] - DY[b]) * ty + DTH[a] * aa + DTH[b] * ab;
    const ContactForce f = contact_force(law, overlap, vn, vt, slip, SHEAR[p], h);
    const double fxa = -f.fn * nx + f.ft * tx, fya = -f.fn * ny + f.ft * ty;
    SFX[si] = fxa;
    SFY[si] = fya;
    ST[si] = aa * f.ft;
    SFX[sj] = 0.0 - fxa;  // 0 - f, not -f: +0 for a pair without force, as on the vector paths
    SFY[sj] = 0.0 - fya;
    ST[sj] = ab * f.ft;
    FRIC[p] += f.friction_J;
    DAMP[p] += f.damping_J;
    excess = std::max(excess, overlap - limit * std::min(RAD[a], RAD[b]));
  }
  return excess;
}

// The vector paths: the same expressions in the same order, with selects for the
// branches (contact or not, the law's no-tension and Coulomb branches).
[[gnu::always_inline]] inline double kernel_simd(const PairKernelArgs& A, std::int64_t p0, std::int64_t p1) {
  DECM_PAIR_POINTERS;
  const double kn = A.law.kn, ks = A.law.ks, cn = A.law.cn, cs = A.law.cs, mu = A.law.mu, coh = A.law.cohesion;
  double excess = -kInf;
  alignas(64) double bfx[kBlock], bfy[kBlock], bta[kBlock], btb[kBlock];

  for (std::int64_t b0 = p0; b0 < p1; b0 += kBlock) {
    const int m = static_cast<int>(std::min<std::int64_t>(kBlock, p1 - b0));
#pragma omp simd reduction(max : excess)
    for (int q = 0; q < m; ++q) {
      const std::int64_t p = b0 + q;
      const auto a = static_cast<std::size_t>(I[p]), b = static_cast<std::size_t>(J[p]);
      const double ex = X[b] - X[a], ey = Y[b] - Y[a];
      const double d2 = ex * ex + ey * ey;
      const double reach = RAD[a] + RAD[b];
      const bool touch = d2 < reach * reach;
      // apart pairs compute these too (d > 0 there, so nothing is infinite) and keep none
      const double d = std::sqrt(d2);
      const double inv_d = 1.0 / d;
      const double nx = ex * inv_d, ny = ey * inv_d;
      const double tx = -ny, ty = nx;
      const double overlap = reach - d;
      const double aa = RAD[a] - 0.5 * overlap, ab = RAD[b] - 0.5 * overlap;
      const double rvx = VX[a] - VX[b], rvy = VY[a] - VY[b];
      const double vn = rvx * nx + rvy * ny;
      const double vt = rvx * tx + rvy * ty + W[a] * aa + W[b] * ab;
      const double slip = (DX[a] - DX[b]) * tx + (DY[a] - DY[b]) * ty + DTH[a] * aa + DTH[b] * ab;
      // contact_force()
      const double fn_el = kn * overlap;
      double fn = fn_el + cn * vn;
      fn = fn < 0 ? 0.0 : fn;
      double damp = (fn - fn_el) * vn * h;
      const double s_old = SHEAR[p];
      double s_new = s_old - ks * slip;
      const double ft_damp = -cs * vt;
      double ft = s_new + ft_damp;
      const double cap = mu * fn + coh;
      const bool sliding = std::abs(ft) > cap;
      ft = sliding ? std::copysign(cap, ft) : ft;
      s_new = sliding ? ft - ft_damp : s_new;
      const double fric = sliding ? -ft * slip - 0.5 * (s_new * s_new - s_old * s_old) * ks_inv : 0.0;
      damp = sliding ? damp : damp + -ft_damp * slip;
      // apart: the shear spring's energy goes to friction (0 when it held none)
      FRIC[p] += touch ? fric : 0.5 * s_old * s_old * ks_inv;
      DAMP[p] += touch ? damp : 0.0;
      SHEAR[p] = touch ? s_new : 0.0;
      bfx[q] = touch ? -fn * nx + ft * tx : 0.0;
      bfy[q] = touch ? -fn * ny + ft * ty : 0.0;
      bta[q] = touch ? aa * ft : 0.0;
      btb[q] = touch ? ab * ft : 0.0;
      const double e = touch ? overlap - limit * std::min(RAD[a], RAD[b]) : -kInf;
      excess = excess < e ? e : excess;  // std::max's order: a NaN is not taken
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
__attribute__((target("avx2"))) double forces_avx2_gather(const PairKernelArgs& a, std::int64_t p0, std::int64_t p1) {
  return kernel_simd(a, p0, p1);
}

// Lanes k = 0..3 of the two values at offset `off` of the packed records of elements
// e[0..3]: two 16-byte loads into each of two registers, and one shuffle per value.
__attribute__((target("avx2"), always_inline)) inline void unpack2(const double* __restrict pk, const std::size_t* e,
                                                                   int off, __m256d& lo, __m256d& hi) {
  const __m256d u0 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_load_pd(pk + kPackedStride * e[0] + off)),
                                          _mm_load_pd(pk + kPackedStride * e[2] + off), 1);
  const __m256d u1 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_load_pd(pk + kPackedStride * e[1] + off)),
                                          _mm_load_pd(pk + kPackedStride * e[3] + off), 1);
  lo = _mm256_unpacklo_pd(u0, u1);
  hi = _mm256_unpackhi_pd(u0, u1);
}

// out[at[k]] = lane k of v.
__attribute__((target("avx2"), always_inline)) inline void store_lanes(double* __restrict out, const std::size_t* at,
                                                                       __m256d v) {
  const __m128d l = _mm256_castpd256_pd128(v), u = _mm256_extractf128_pd(v, 1);
  _mm_store_sd(out + at[0], l);
  _mm_storeh_pd(out + at[1], l);
  _mm_store_sd(out + at[2], u);
  _mm_storeh_pd(out + at[3], u);
}

// The AVX2 path written out in intrinsics, four pairs at a time, on the packed state.
// What it saves over kernel_simd: each element of a pair arrives as four 16-byte loads
// of its cache line (unpacked into lanes by one shuffle per two values) instead of 16
// scalar loads and inserts, and the 16 element indices of a vector stay in registers
// instead of being spilled and reloaded for every array (GCC 12 runs out of registers
// for them). The expressions and their order are kernel_simd's, line for line; the
// pairs of a range that do not fill a vector go through forces_generic (the same bits).
__attribute__((target("avx2"))) double forces_avx2(const PairKernelArgs& A, std::int64_t p0, std::int64_t p1) {
  if (!A.packed) return forces_avx2_gather(A, p0, p1);
  DECM_PAIR_POINTERS;
  const double* __restrict PK = A.packed;
  const __m256d kn = _mm256_set1_pd(A.law.kn), ks = _mm256_set1_pd(A.law.ks), cn = _mm256_set1_pd(A.law.cn);
  const __m256d neg_cs = _mm256_set1_pd(-A.law.cs), mu = _mm256_set1_pd(A.law.mu);
  const __m256d coh = _mm256_set1_pd(A.law.cohesion), vh = _mm256_set1_pd(h), vks_inv = _mm256_set1_pd(ks_inv);
  const __m256d vlimit = _mm256_set1_pd(limit), half = _mm256_set1_pd(0.5), zero = _mm256_setzero_pd();
  const __m256d sign = _mm256_set1_pd(-0.0), one = _mm256_set1_pd(1.0), neg_inf = _mm256_set1_pd(-kInf);
  __m256d vexcess = neg_inf;
  std::int64_t p = p0;
  for (; p + 4 <= p1; p += 4) {
    std::size_t ea[4], eb[4];
    for (int k = 0; k < 4; ++k) {
      ea[k] = static_cast<std::size_t>(I[p + k]);
      eb[k] = static_cast<std::size_t>(J[p + k]);
    }
    __m256d xa, ya, vxa, vya, wa, dxa, dya, dtha, xb, yb, vxb, vyb, wb, dxb, dyb, dthb;
    unpack2(PK, ea, 0, xa, ya);
    unpack2(PK, ea, 2, vxa, vya);
    unpack2(PK, ea, 4, wa, dxa);
    unpack2(PK, ea, 6, dya, dtha);
    unpack2(PK, eb, 0, xb, yb);
    unpack2(PK, eb, 2, vxb, vyb);
    unpack2(PK, eb, 4, wb, dxb);
    unpack2(PK, eb, 6, dyb, dthb);
    const __m256d ra = _mm256_set_pd(RAD[ea[3]], RAD[ea[2]], RAD[ea[1]], RAD[ea[0]]);
    const __m256d rb = _mm256_set_pd(RAD[eb[3]], RAD[eb[2]], RAD[eb[1]], RAD[eb[0]]);

    const __m256d ex = _mm256_sub_pd(xb, xa), ey = _mm256_sub_pd(yb, ya);
    const __m256d d2 = _mm256_add_pd(_mm256_mul_pd(ex, ex), _mm256_mul_pd(ey, ey));
    const __m256d reach = _mm256_add_pd(ra, rb);
    const __m256d touch = _mm256_cmp_pd(d2, _mm256_mul_pd(reach, reach), _CMP_LT_OQ);
    const __m256d d = _mm256_sqrt_pd(d2);
    const __m256d inv_d = _mm256_div_pd(one, d);
    const __m256d nx = _mm256_mul_pd(ex, inv_d), ny = _mm256_mul_pd(ey, inv_d);
    const __m256d tx = _mm256_xor_pd(ny, sign), ty = nx;
    const __m256d overlap = _mm256_sub_pd(reach, d);
    const __m256d half_ov = _mm256_mul_pd(half, overlap);
    const __m256d aa = _mm256_sub_pd(ra, half_ov), ab = _mm256_sub_pd(rb, half_ov);
    const __m256d rvx = _mm256_sub_pd(vxa, vxb), rvy = _mm256_sub_pd(vya, vyb);
    const __m256d vn = _mm256_add_pd(_mm256_mul_pd(rvx, nx), _mm256_mul_pd(rvy, ny));
    const __m256d vt = _mm256_add_pd(
        _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(rvx, tx), _mm256_mul_pd(rvy, ty)), _mm256_mul_pd(wa, aa)),
        _mm256_mul_pd(wb, ab));
    const __m256d slip = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(_mm256_sub_pd(dxa, dxb), tx),
                                                                   _mm256_mul_pd(_mm256_sub_pd(dya, dyb), ty)),
                                                     _mm256_mul_pd(dtha, aa)),
                                       _mm256_mul_pd(dthb, ab));
    // contact_force()
    const __m256d fn_el = _mm256_mul_pd(kn, overlap);
    __m256d fn = _mm256_add_pd(fn_el, _mm256_mul_pd(cn, vn));
    fn = _mm256_blendv_pd(fn, zero, _mm256_cmp_pd(fn, zero, _CMP_LT_OQ));
    __m256d damp = _mm256_mul_pd(_mm256_mul_pd(_mm256_sub_pd(fn, fn_el), vn), vh);
    const __m256d s_old = _mm256_loadu_pd(SHEAR + p);
    __m256d s_new = _mm256_sub_pd(s_old, _mm256_mul_pd(ks, slip));
    const __m256d ft_damp = _mm256_mul_pd(neg_cs, vt);
    __m256d ft = _mm256_add_pd(s_new, ft_damp);
    const __m256d cap = _mm256_add_pd(_mm256_mul_pd(mu, fn), coh);
    const __m256d sliding = _mm256_cmp_pd(_mm256_andnot_pd(sign, ft), cap, _CMP_GT_OQ);
    ft = _mm256_blendv_pd(ft, _mm256_or_pd(_mm256_andnot_pd(sign, cap), _mm256_and_pd(sign, ft)), sliding);
    s_new = _mm256_blendv_pd(s_new, _mm256_sub_pd(ft, ft_damp), sliding);
    const __m256d fric_slide = _mm256_sub_pd(
        _mm256_mul_pd(_mm256_xor_pd(ft, sign), slip),
        _mm256_mul_pd(_mm256_mul_pd(half, _mm256_sub_pd(_mm256_mul_pd(s_new, s_new), _mm256_mul_pd(s_old, s_old))),
                      vks_inv));
    const __m256d fric = _mm256_blendv_pd(zero, fric_slide, sliding);
    damp = _mm256_blendv_pd(_mm256_add_pd(damp, _mm256_mul_pd(_mm256_xor_pd(ft_damp, sign), slip)), damp, sliding);
    // apart: the shear spring's energy goes to friction (0 when it held none)
    const __m256d fric_apart = _mm256_mul_pd(_mm256_mul_pd(_mm256_mul_pd(half, s_old), s_old), vks_inv);
    _mm256_storeu_pd(FRIC + p, _mm256_add_pd(_mm256_loadu_pd(FRIC + p), _mm256_blendv_pd(fric_apart, fric, touch)));
    _mm256_storeu_pd(DAMP + p, _mm256_add_pd(_mm256_loadu_pd(DAMP + p), _mm256_and_pd(touch, damp)));
    _mm256_storeu_pd(SHEAR + p, _mm256_and_pd(touch, s_new));
    const __m256d neg_fn = _mm256_xor_pd(fn, sign);
    const __m256d fxa = _mm256_and_pd(touch, _mm256_add_pd(_mm256_mul_pd(neg_fn, nx), _mm256_mul_pd(ft, tx)));
    const __m256d fya = _mm256_and_pd(touch, _mm256_add_pd(_mm256_mul_pd(neg_fn, ny), _mm256_mul_pd(ft, ty)));
    const __m256d ta = _mm256_and_pd(touch, _mm256_mul_pd(aa, ft));
    const __m256d tb = _mm256_and_pd(touch, _mm256_mul_pd(ab, ft));
    const __m256d e =
        _mm256_blendv_pd(neg_inf, _mm256_sub_pd(overlap, _mm256_mul_pd(vlimit, _mm256_min_pd(rb, ra))), touch);
    vexcess = _mm256_blendv_pd(vexcess, e, _mm256_cmp_pd(vexcess, e, _CMP_LT_OQ));  // std::max's order
    // the forces into their slots, on j the opposite of i's
    std::size_t si[4], sj[4];
    for (int k = 0; k < 4; ++k) {
      si[k] = static_cast<std::size_t>(SI[p + k]);
      sj[k] = static_cast<std::size_t>(SJ[p + k]);
    }
    store_lanes(SFX, si, fxa);
    store_lanes(SFY, si, fya);
    store_lanes(ST, si, ta);
    store_lanes(SFX, sj, _mm256_sub_pd(zero, fxa));
    store_lanes(SFY, sj, _mm256_sub_pd(zero, fya));
    store_lanes(ST, sj, tb);
  }
  alignas(32) double lanes[4];
  _mm256_store_pd(lanes, vexcess);
  double excess = forces_generic(A, p, p1);
  for (double e : lanes) excess = excess < e ? e : excess;
  return excess;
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
