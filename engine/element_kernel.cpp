// The element kernel and its choice of path (see element_kernel.h).
//
// Why a kernel of its own: GCC 12 left the update loop of world.cpp scalar (callgrind:
// 163 instructions per element for the slot sum, walls and update), and the slot sum ran
// over runs of 4 to 6 slots of varying length. With the slots in columns
// (NeighbourList) four neighbouring elements sum one column with one vector load, and
// the update of the same four follows in the same registers, without storing the forces
// and reading them back.
#include "engine/element_kernel.h"

#include <cstring>

#include "engine/packed_records.h"
#include "engine/pair_kernel.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define DECM_ELEMENT_KERNEL_X86 1
#endif

namespace decm {

namespace {

// The pointers of the arguments as restrict locals, the same names in both paths.
#define DECM_ELEMENT_KERNEL_POINTERS                                     \
  [[maybe_unused]] const double* __restrict SFX = A.sfx;                 \
  [[maybe_unused]] const double* __restrict SFY = A.sfy;                 \
  [[maybe_unused]] const double* __restrict ST = A.st;                   \
  [[maybe_unused]] const std::uint8_t* __restrict WM = A.wall_mask;      \
  [[maybe_unused]] const double* __restrict WFX = A.wfx;                 \
  [[maybe_unused]] const double* __restrict WFY = A.wfy;                 \
  [[maybe_unused]] const double* __restrict WTQ = A.wtq;                 \
  [[maybe_unused]] const double* __restrict MASS = A.mass;               \
  [[maybe_unused]] const double* __restrict INV_M = A.inv_m;             \
  [[maybe_unused]] const double* __restrict INV_I = A.inv_i;             \
  [[maybe_unused]] const double* __restrict XR = A.x_ref;                \
  [[maybe_unused]] const double* __restrict YR = A.y_ref;                \
  [[maybe_unused]] double* __restrict X = A.x;                           \
  [[maybe_unused]] double* __restrict Y = A.y;                           \
  [[maybe_unused]] double* __restrict TH = A.th;                         \
  [[maybe_unused]] double* __restrict VX = A.vx;                         \
  [[maybe_unused]] double* __restrict VY = A.vy;                         \
  [[maybe_unused]] double* __restrict W = A.w;                           \
  [[maybe_unused]] double* __restrict DX = A.dx;                         \
  [[maybe_unused]] double* __restrict DY = A.dy;                         \
  [[maybe_unused]] double* __restrict DTH = A.dth;                       \
  [[maybe_unused]] double* __restrict FX = A.fx;                         \
  [[maybe_unused]] double* __restrict FY = A.fy;                         \
  [[maybe_unused]] double* __restrict TQ = A.tq;                         \
  [[maybe_unused]] const std::int64_t cols = A.slot_cols, rows = A.rows; \
  [[maybe_unused]] const double g = A.g, h = A.dt, v2_limit = A.v2_limit

// The end of both scalar updates of element k, whose new velocities and displacement are
// stored: the displacement added to the position, the largest squared displacement since
// the last build kept in maxd2 (std::max's order), the packed record written when asked
// for (advance_avx2's scalar twin).
inline void advance_one(const ElementKernelArgs& A, std::int64_t k, double& maxd2) {
  DECM_ELEMENT_KERNEL_POINTERS;
  X[k] += DX[k];
  Y[k] += DY[k];
  TH[k] += DTH[k];
  const double ex = X[k] - XR[k], ey = Y[k] - YR[k];
  const double d2 = ex * ex + ey * ey;
  maxd2 = maxd2 < d2 ? d2 : maxd2;
  if (A.packed) store_record(A.packed + kPackedStride * k, X[k], Y[k], VX[k], VY[k], W[k], DX[k], DY[k], DTH[k]);
}

// The update of element k from its accelerations ax, ay [m/s2] and al [rad/s2]: the
// paper's A8-A13 (Euler for velocity, trapezoid for position; maxd2 takes the squared
// displacement since the last build) or velocity Verlet's second half kick. bad is set
// when the speed is above the limit or not a number.
inline void integrate_one(const ElementKernelArgs& A, std::int64_t k, double ax, double ay, double al, double& maxd2,
                          int& bad) {
  DECM_ELEMENT_KERNEL_POINTERS;
  if (!A.verlet) {
    const double nvx = VX[k] + ax * h, nvy = VY[k] + ay * h, nw_ = W[k] + al * h;
    DX[k] = 0.5 * (VX[k] + nvx) * h;
    DY[k] = 0.5 * (VY[k] + nvy) * h;
    DTH[k] = 0.5 * (W[k] + nw_) * h;
    VX[k] = nvx;
    VY[k] = nvy;
    W[k] = nw_;
    advance_one(A, k, maxd2);
    const double v2 = nvx * nvx + nvy * nvy;
    bad |= !(v2 <= v2_limit);
  } else {
    VX[k] += 0.5 * h * ax;
    VY[k] += 0.5 * h * ay;
    W[k] += 0.5 * h * al;
    const double v2 = VX[k] * VX[k] + VY[k] * VY[k];
    bad |= !(v2 <= v2_limit);
  }
}

// Velocity Verlet's first half kick and drift of element k from the forces in fx, fy, tq.
inline void drift_one(const ElementKernelArgs& A, std::int64_t k, double& maxd2) {
  DECM_ELEMENT_KERNEL_POINTERS;
  VX[k] += 0.5 * h * FX[k] * INV_M[k];
  VY[k] += 0.5 * h * FY[k] * INV_M[k];
  W[k] += 0.5 * h * TQ[k] * INV_I[k];
  DX[k] = VX[k] * h;
  DY[k] = VY[k] * h;
  DTH[k] = W[k] * h;
  advance_one(A, k, maxd2);
}

// One element at a time: the portable path, and the elements after the last full vector.
void update_generic(const ElementKernelArgs& A, std::int64_t k0, std::int64_t k1, double* max_d2, int* runaway) {
  DECM_ELEMENT_KERNEL_POINTERS;
  double maxd2 = *max_d2;
  int bad = 0;
  for (std::int64_t k = k0; k < k1; ++k) {
    double Fx = 0, Fy = 0, T = 0;
    for (std::int64_t q = 0; q < cols; ++q) {
      Fx += SFX[q * rows + k];
      Fy += SFY[q * rows + k];
      T += ST[q * rows + k];
    }
    if (WM[k] != 0) {
      Fx += WFX[k];
      Fy += WFY[k];
      T += WTQ[k];
    }
    Fy -= MASS[k] * g;
    FX[k] = Fx;
    FY[k] = Fy;
    TQ[k] = T;
    integrate_one(A, k, Fx * INV_M[k], Fy * INV_M[k], T * INV_I[k], maxd2, bad);
    if (A.drift_next) drift_one(A, k, maxd2);
  }
  *max_d2 = maxd2;
  *runaway |= bad;
}

#ifdef DECM_ELEMENT_KERNEL_X86
// The end of both AVX2 updates for elements k..k+3, whose new velocities are vx, vy, w:
// the step's displacement (dx, dy, dth) stored and added to the positions, the packed
// records written when asked for, and the largest squared displacement since the last
// build kept in vmax (std::max's order).
__attribute__((target("avx2"), always_inline)) inline __m256d advance_avx2(const ElementKernelArgs& A, std::int64_t k,
                                                                           __m256d vx, __m256d vy, __m256d w,
                                                                           __m256d dx, __m256d dy, __m256d dth,
                                                                           __m256d vmax) {
  _mm256_storeu_pd(A.dx + k, dx);
  _mm256_storeu_pd(A.dy + k, dy);
  _mm256_storeu_pd(A.dth + k, dth);
  const __m256d x = _mm256_add_pd(_mm256_loadu_pd(A.x + k), dx), y = _mm256_add_pd(_mm256_loadu_pd(A.y + k), dy);
  _mm256_storeu_pd(A.x + k, x);
  _mm256_storeu_pd(A.y + k, y);
  _mm256_storeu_pd(A.th + k, _mm256_add_pd(_mm256_loadu_pd(A.th + k), dth));
  if (A.packed) store_records4(A.packed + kPackedStride * k, x, y, vx, vy, w, dx, dy, dth);
  const __m256d ex = _mm256_sub_pd(x, _mm256_loadu_pd(A.x_ref + k)),
                ey = _mm256_sub_pd(y, _mm256_loadu_pd(A.y_ref + k));
  const __m256d d2 = _mm256_add_pd(_mm256_mul_pd(ex, ex), _mm256_mul_pd(ey, ey));
  return _mm256_blendv_pd(vmax, d2, _mm256_cmp_pd(vmax, d2, _CMP_LT_OQ));
}

// The largest of m and the four lanes of v, in std::max's order.
__attribute__((target("avx2"))) inline double max_of_lanes(__m256d v, double m) {
  alignas(32) double lanes[4];
  _mm256_store_pd(lanes, v);
  for (double d2 : lanes) m = m < d2 ? d2 : m;
  return m;
}

// Four elements at a time, update_generic's operations in its order. A lane without a
// wall adds +0 where the scalar loop adds nothing (the same bits: the sum is never -0).
__attribute__((target("avx2"))) void update_avx2(const ElementKernelArgs& A, std::int64_t k0, std::int64_t k1,
                                                 double* max_d2, int* runaway) {
  DECM_ELEMENT_KERNEL_POINTERS;
  const __m256d vg = _mm256_set1_pd(g), vh = _mm256_set1_pd(h), half = _mm256_set1_pd(0.5);
  const __m256d half_h = _mm256_set1_pd(0.5 * h), vlimit = _mm256_set1_pd(v2_limit);
  __m256d vmax = _mm256_set1_pd(*max_d2), vbad = _mm256_setzero_pd();
  std::int64_t k = k0;
  for (; k + 4 <= k1; k += 4) {
    __m256d Fx = _mm256_setzero_pd(), Fy = _mm256_setzero_pd(), T = _mm256_setzero_pd();
    for (std::int64_t q = 0; q < cols; ++q) {
      Fx = _mm256_add_pd(Fx, _mm256_loadu_pd(SFX + q * rows + k));
      Fy = _mm256_add_pd(Fy, _mm256_loadu_pd(SFY + q * rows + k));
      T = _mm256_add_pd(T, _mm256_loadu_pd(ST + q * rows + k));
    }
    std::int32_t m4;
    std::memcpy(&m4, WM + k, sizeof m4);
    const __m256d no_wall =
        _mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_cvtepu8_epi64(_mm_cvtsi32_si128(m4)), _mm256_setzero_si256()));
    Fx = _mm256_add_pd(Fx, _mm256_andnot_pd(no_wall, _mm256_loadu_pd(WFX + k)));
    Fy = _mm256_add_pd(Fy, _mm256_andnot_pd(no_wall, _mm256_loadu_pd(WFY + k)));
    T = _mm256_add_pd(T, _mm256_andnot_pd(no_wall, _mm256_loadu_pd(WTQ + k)));
    Fy = _mm256_sub_pd(Fy, _mm256_mul_pd(_mm256_loadu_pd(MASS + k), vg));
    _mm256_storeu_pd(FX + k, Fx);
    _mm256_storeu_pd(FY + k, Fy);
    _mm256_storeu_pd(TQ + k, T);
    const __m256d im = _mm256_loadu_pd(INV_M + k);
    const __m256d ax = _mm256_mul_pd(Fx, im), ay = _mm256_mul_pd(Fy, im);
    const __m256d al = _mm256_mul_pd(T, _mm256_loadu_pd(INV_I + k));
    const __m256d vx = _mm256_loadu_pd(VX + k), vy = _mm256_loadu_pd(VY + k), w = _mm256_loadu_pd(W + k);
    if (!A.verlet) {
      const __m256d nvx = _mm256_add_pd(vx, _mm256_mul_pd(ax, vh)), nvy = _mm256_add_pd(vy, _mm256_mul_pd(ay, vh));
      const __m256d nw = _mm256_add_pd(w, _mm256_mul_pd(al, vh));
      const __m256d dx = _mm256_mul_pd(_mm256_mul_pd(half, _mm256_add_pd(vx, nvx)), vh);
      const __m256d dy = _mm256_mul_pd(_mm256_mul_pd(half, _mm256_add_pd(vy, nvy)), vh);
      const __m256d dth = _mm256_mul_pd(_mm256_mul_pd(half, _mm256_add_pd(w, nw)), vh);
      _mm256_storeu_pd(VX + k, nvx);
      _mm256_storeu_pd(VY + k, nvy);
      _mm256_storeu_pd(W + k, nw);
      vmax = advance_avx2(A, k, nvx, nvy, nw, dx, dy, dth, vmax);
      const __m256d v2 = _mm256_add_pd(_mm256_mul_pd(nvx, nvx), _mm256_mul_pd(nvy, nvy));
      vbad = _mm256_or_pd(vbad, _mm256_cmp_pd(v2, vlimit, _CMP_NLE_UQ));  // !(v2 <= limit)
    } else {
      const __m256d nvx = _mm256_add_pd(vx, _mm256_mul_pd(half_h, ax)),
                    nvy = _mm256_add_pd(vy, _mm256_mul_pd(half_h, ay));
      const __m256d nw = _mm256_add_pd(w, _mm256_mul_pd(half_h, al));
      const __m256d v2 = _mm256_add_pd(_mm256_mul_pd(nvx, nvx), _mm256_mul_pd(nvy, nvy));
      vbad = _mm256_or_pd(vbad, _mm256_cmp_pd(v2, vlimit, _CMP_NLE_UQ));
      if (A.drift_next) {
        // drift_avx2's operations on the values just stored (the same bits)
        const __m256d vx2 = _mm256_add_pd(nvx, _mm256_mul_pd(_mm256_mul_pd(half_h, Fx), im));
        const __m256d vy2 = _mm256_add_pd(nvy, _mm256_mul_pd(_mm256_mul_pd(half_h, Fy), im));
        const __m256d w2 = _mm256_add_pd(nw, _mm256_mul_pd(_mm256_mul_pd(half_h, T), _mm256_loadu_pd(INV_I + k)));
        _mm256_storeu_pd(VX + k, vx2);
        _mm256_storeu_pd(VY + k, vy2);
        _mm256_storeu_pd(W + k, w2);
        vmax = advance_avx2(A, k, vx2, vy2, w2, _mm256_mul_pd(vx2, vh), _mm256_mul_pd(vy2, vh), _mm256_mul_pd(w2, vh),
                            vmax);
      } else {
        _mm256_storeu_pd(VX + k, nvx);
        _mm256_storeu_pd(VY + k, nvy);
        _mm256_storeu_pd(W + k, nw);
      }
    }
  }
  *max_d2 = max_of_lanes(vmax, *max_d2);
  *runaway |= _mm256_movemask_pd(vbad) != 0;
  // The vector registers' upper halves cleared before the scalar code: GCC 12 puts no
  // vzeroupper before this call, which it compiles as a jump (a tail call), so every
  // SSE instruction after the update ran with the upper halves in use, until the next
  // pair kernel cleared them. On this project's machines SSE code in that state ran
  // 3.5 times slower: the neighbour-list rebuild and all the serial code between steps
  // (docs/PERFORMANCE.md, "Pages both threads touch, and the vector registers' upper
  // halves"). tests/test_pair_kernel.cpp checks that every path hands them back cleared.
  _mm256_zeroupper();
  update_generic(A, k, k1, max_d2, runaway);
}
#endif

// The drift, one element at a time, in World::Impl's order of operations.
void drift_generic(const ElementKernelArgs& A, std::int64_t k0, std::int64_t k1, double* max_d2) {
  double maxd2 = *max_d2;
  for (std::int64_t k = k0; k < k1; ++k) drift_one(A, k, maxd2);
  *max_d2 = maxd2;
}

#ifdef DECM_ELEMENT_KERNEL_X86
// Four elements at a time, drift_generic's operations in its order. GCC 12 leaves the
// scalar loop unvectorised (the max reduction; the arrays' aliasing), and it had become a
// fifth of a Verlet step at Table 1's size.
__attribute__((target("avx2"))) void drift_avx2(const ElementKernelArgs& A, std::int64_t k0, std::int64_t k1,
                                                double* max_d2) {
  DECM_ELEMENT_KERNEL_POINTERS;
  const __m256d half_h = _mm256_set1_pd(0.5 * h), vh = _mm256_set1_pd(h);
  __m256d vmax = _mm256_set1_pd(*max_d2);
  std::int64_t k = k0;
  for (; k + 4 <= k1; k += 4) {
    const __m256d im = _mm256_loadu_pd(INV_M + k);
    const __m256d vx =
        _mm256_add_pd(_mm256_loadu_pd(VX + k), _mm256_mul_pd(_mm256_mul_pd(half_h, _mm256_loadu_pd(FX + k)), im));
    const __m256d vy =
        _mm256_add_pd(_mm256_loadu_pd(VY + k), _mm256_mul_pd(_mm256_mul_pd(half_h, _mm256_loadu_pd(FY + k)), im));
    const __m256d w =
        _mm256_add_pd(_mm256_loadu_pd(W + k),
                      _mm256_mul_pd(_mm256_mul_pd(half_h, _mm256_loadu_pd(TQ + k)), _mm256_loadu_pd(INV_I + k)));
    _mm256_storeu_pd(VX + k, vx);
    _mm256_storeu_pd(VY + k, vy);
    _mm256_storeu_pd(W + k, w);
    vmax = advance_avx2(A, k, vx, vy, w, _mm256_mul_pd(vx, vh), _mm256_mul_pd(vy, vh), _mm256_mul_pd(w, vh), vmax);
  }
  *max_d2 = max_of_lanes(vmax, *max_d2);
  drift_generic(A, k, k1, max_d2);
}
#endif

}  // namespace

void element_drift(const ElementKernelArgs& a, std::int64_t k0, std::int64_t k1, double* max_d2) {
#ifdef DECM_ELEMENT_KERNEL_X86
  if (std::strcmp(pair_kernel_name(), "generic") != 0) {
    drift_avx2(a, k0, k1, max_d2);
    return;
  }
#endif
  drift_generic(a, k0, k1, max_d2);
}

void element_integrate(const ElementKernelArgs& a, std::int64_t k0, std::int64_t k1, double* max_d2, int* runaway) {
  double maxd2 = *max_d2;
  int bad = 0;
  for (std::int64_t k = k0; k < k1; ++k)
    integrate_one(a, k, a.fx[k] * a.inv_m[k], a.fy[k] * a.inv_m[k], a.tq[k] * a.inv_i[k], maxd2, bad);
  *max_d2 = maxd2;
  *runaway |= bad;
}

void element_update(const ElementKernelArgs& a, std::int64_t k0, std::int64_t k1, double* max_d2, int* runaway) {
#ifdef DECM_ELEMENT_KERNEL_X86
  // the pair kernel's path names the instruction set; any vector path implies AVX2
  if (std::strcmp(pair_kernel_name(), "generic") != 0) {
    update_avx2(a, k0, k1, max_d2, runaway);
    return;
  }
#endif
  update_generic(a, k0, k1, max_d2, runaway);
}

}  // namespace decm
