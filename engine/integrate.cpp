// Integration (integrate.h): the sums, the force terms and the update, written once over
// a value type (engine/simd.h) and run as the portable loop or four elements at a time.
//
// Why a kernel of its own, with the slots in columns (ContactTable): four neighbouring
// elements sum one slot column with one vector load, and their update follows in the
// same registers, without storing the forces and reading them back.
//
// Why the loop is a template over its modes and reads restrict locals: the intrinsics'
// stores may alias any object, so a loop that read IntegrateArgs through its reference
// reloaded every pointer and constant after each store, and tested the integrator, the
// records and the three force terms on every element; the arrays are distinct, so the
// locals are restrict, and each call picks the loop of its modes once.
#include "engine/integrate.h"

#include "engine/packed_records.h"
#include "engine/simd.h"

namespace decm {

namespace {

using simd::load;
using simd::select;
using simd::splat;
using simd::store;

inline void store_records(double* __restrict rec, double x, double y, double vx, double vy, double w, double dx,
                          double dy, double dth) {
  store_record(rec, x, y, vx, vy, w, dx, dy, dth);
}
#ifdef DECM_SIMD_AVX2
[[gnu::target("avx2")]] inline void store_records(double* __restrict rec, simd::Vec4 x, simd::Vec4 y, simd::Vec4 vx,
                                                  simd::Vec4 vy, simd::Vec4 w, simd::Vec4 dx, simd::Vec4 dy,
                                                  simd::Vec4 dth) {
  store_records4(rec, x.v, y.v, vx.v, vy.v, w.v, dx.v, dy.v, dth.v);
}
#endif

// The modes of one call, fixed for its loop: velocity Verlet's kick (else the paper's
// scheme), the records written, and any of the scene's force terms (top stress, drag,
// force ratio; tested per element only when one is on).
struct Modes {
  bool verlet, records, terms;
};

// IntegrateArgs' arrays as restrict locals: each is its own array of the World's.
#define DECM_INTEGRATE_POINTERS                                          \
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
  [[maybe_unused]] const double* __restrict RAD = A.r;                   \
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
  [[maybe_unused]] double* __restrict REC = A.records;                   \
  [[maybe_unused]] double* __restrict WORK = A.work_J;                   \
  [[maybe_unused]] double* __restrict RATIO = A.force_ratio;             \
  [[maybe_unused]] const std::int64_t cols = A.slot_cols, rows = A.rows; \
  [[maybe_unused]] const double g = A.g, dt = A.dt, v2_limit = A.v2_limit

// Elements ahead at which the slot columns are prefetched (four cache lines).
constexpr std::int64_t kPrefetchAhead = 32;

// Elements [k, k1) kLanes<V> at a time (k1 - k a multiple of them): forces summed and
// stored, then updated (integrate_update). Returns the first element not updated.
template <class V, Modes M>
inline std::int64_t update_range(const IntegrateArgs& A, std::int64_t k, std::int64_t k1, V& vmax, simd::Mask<V>& bad) {
  DECM_INTEGRATE_POINTERS;
  [[maybe_unused]] const double top_stress = A.top_stress_Pa, top_y = A.top_y_m, drag = A.drag_per_s;
  constexpr int L = simd::kLanes<V>;
  const V zero = splat<V>(0.0), vg = splat<V>(g), h = splat<V>(dt), half = splat<V>(0.5);
  const V half_h = splat<V>(0.5 * dt), limit = splat<V>(v2_limit);
  const std::int64_t k0 = k;
  for (; k + L <= k1; k += L) {
    // The slot columns, 3 x slot_cols streams beside the element arrays' 25, are more than
    // the hardware prefetcher follows: each column's line 256 bytes ahead, once per line
    // (measured faster from L3; prefetching the element arrays as well was slower).
    if (((k - k0) & 7) == 0)
      for (std::int64_t q = 0; q < cols; ++q) {
        __builtin_prefetch(SFX + q * rows + k + kPrefetchAhead);
        __builtin_prefetch(SFY + q * rows + k + kPrefetchAhead);
        __builtin_prefetch(ST + q * rows + k + kPrefetchAhead);
      }
    V Fx = zero, Fy = zero, T = zero;
    for (std::int64_t q = 0; q < cols; ++q) {
      Fx = Fx + load<V>(SFX + q * rows + k);
      Fy = Fy + load<V>(SFY + q * rows + k);
      T = T + load<V>(ST + q * rows + k);
    }
    // a lane without a wall adds +0, the bits of adding nothing (the sum is never -0)
    const auto wall = simd::nonzero_u8(WM + k, zero);
    Fx = Fx + select(wall, load<V>(WFX + k), zero);
    Fy = Fy + select(wall, load<V>(WFY + k), zero);
    T = T + select(wall, load<V>(WTQ + k), zero);
    if constexpr (M.terms) {
      if (top_stress > 0) {
        // the shear box: constant stress on the elements that reach above the top plate
        const V rad = load<V>(RAD + k);
        const auto above = load<V>(Y + k) + rad > splat<V>(top_y);
        const V f_top = splat<V>(-top_stress * 2.0) * rad;
        Fy = Fy + select(above, f_top, zero);
        store(WORK + k, load<V>(WORK + k) + select(above, f_top * load<V>(VY + k) * h, zero));
      }
    }
    const V mass = load<V>(MASS + k);
    Fy = Fy - mass * vg;
    if constexpr (M.terms) {
      if (RATIO) {
        // settling's criterion on the net force (std::hypot, one lane at a time)
        alignas(32) double fx[L], fy[L];
        store(fx, Fx);
        store(fy, Fy);
        for (int i = 0; i < L; ++i) RATIO[k + i] = std::hypot(fx[i], fy[i]) / (MASS[k + i] * g);
      }
      if (drag != 0) {
        // the settling drag, not part of the net force the criterion takes
        const V minus_drag = splat<V>(-drag);
        Fx = Fx + minus_drag * mass * load<V>(VX + k);
        Fy = Fy + minus_drag * mass * load<V>(VY + k);
        T = T + minus_drag * load<V>(W + k) / load<V>(INV_I + k);
      }
    }
    store(FX + k, Fx);
    store(FY + k, Fy);
    store(TQ + k, T);
    const V inv_m = load<V>(INV_M + k);
    const V ax = Fx * inv_m, ay = Fy * inv_m, al = T * load<V>(INV_I + k);
    const V vx = load<V>(VX + k), vy = load<V>(VY + k), w = load<V>(W + k);
    V nvx, nvy, nw;
    if constexpr (!M.verlet) {
      // the paper's A8-A13: Euler for velocity, trapezoid for position
      nvx = vx + ax * h, nvy = vy + ay * h, nw = w + al * h;
    } else {
      // velocity Verlet's second half kick
      nvx = vx + half_h * ax, nvy = vy + half_h * ay, nw = w + half_h * al;
    }
    store(VX + k, nvx);
    store(VY + k, nvy);
    store(W + k, nw);
    if constexpr (!M.verlet) {
      const V dx = half * (vx + nvx) * h, dy = half * (vy + nvy) * h, dth = half * (w + nw) * h;
      // the displacement stored and added to the position, the record written when asked
      // for, the largest squared displacement since the last build (std::max's order)
      store(DX + k, dx);
      store(DY + k, dy);
      store(DTH + k, dth);
      const V x = load<V>(X + k) + dx, y = load<V>(Y + k) + dy;
      store(X + k, x);
      store(Y + k, y);
      store(TH + k, load<V>(TH + k) + dth);
      if constexpr (M.records) store_records(REC + 8 * k, x, y, nvx, nvy, nw, dx, dy, dth);
      const V ex = x - load<V>(XR + k), ey = y - load<V>(YR + k);
      const V d2 = ex * ex + ey * ey;
      vmax = select(vmax < d2, d2, vmax);
    }
    bad = bad | !(nvx * nvx + nvy * nvy <= limit);
  }
  return k;
}

// Velocity Verlet's first half kick and drift of elements [k, k1), kLanes<V> at a time
// (integrate_drift). Returns the first element not moved.
template <class V, bool kRecords>
inline std::int64_t drift_range(const IntegrateArgs& A, std::int64_t k, std::int64_t k1, V& vmax) {
  DECM_INTEGRATE_POINTERS;
  constexpr int L = simd::kLanes<V>;
  const V half_h = splat<V>(0.5 * dt), h = splat<V>(dt);
  for (; k + L <= k1; k += L) {
    const V inv_m = load<V>(INV_M + k);
    const V vx = load<V>(VX + k) + half_h * load<V>(FX + k) * inv_m;
    const V vy = load<V>(VY + k) + half_h * load<V>(FY + k) * inv_m;
    const V w = load<V>(W + k) + half_h * load<V>(TQ + k) * load<V>(INV_I + k);
    store(VX + k, vx);
    store(VY + k, vy);
    store(W + k, w);
    const V dx = vx * h, dy = vy * h, dth = w * h;
    store(DX + k, dx);
    store(DY + k, dy);
    store(DTH + k, dth);
    const V x = load<V>(X + k) + dx, y = load<V>(Y + k) + dy;
    store(X + k, x);
    store(Y + k, y);
    store(TH + k, load<V>(TH + k) + dth);
    if constexpr (kRecords) store_records(REC + 8 * k, x, y, vx, vy, w, dx, dy, dth);
    const V ex = x - load<V>(XR + k), ey = y - load<V>(YR + k);
    const V d2 = ex * ex + ey * ey;
    vmax = select(vmax < d2, d2, vmax);
  }
  return k;
}
#undef DECM_INTEGRATE_POINTERS

// Elements [k, k1) one at a time.
template <Modes M>
[[gnu::flatten]] void update_portable(const IntegrateArgs& A, std::int64_t k, std::int64_t k1, double* max_d2,
                                      int* runaway) {
  double vmax = *max_d2;
  bool bad = false;
  update_range<double, M>(A, k, k1, vmax, bad);
  *max_d2 = vmax;
  *runaway |= bad;
}
template <bool kRecords>
[[gnu::flatten]] void drift_portable(const IntegrateArgs& A, std::int64_t k, std::int64_t k1, double* max_d2) {
  double vmax = *max_d2;
  drift_range<double, kRecords>(A, k, k1, vmax);
  *max_d2 = vmax;
}

#ifdef DECM_SIMD_AVX2
// Four elements at a time, the rest one at a time (the same bits).
template <Modes M>
[[gnu::target("avx2"), gnu::flatten]] void update_avx2(const IntegrateArgs& A, std::int64_t k, std::int64_t k1,
                                                       double* max_d2, int* runaway) {
  simd::Vec4 vmax = splat<simd::Vec4>(*max_d2);
  simd::Mask4 bad{_mm256_setzero_pd()};
  k = update_range<simd::Vec4, M>(A, k, k1, vmax, bad);
  double m = simd::max_lanes(vmax, *max_d2);
  bool bad1 = simd::any(bad);
  update_range<double, M>(A, k, k1, m, bad1);
  *max_d2 = m;
  *runaway |= bad1;
}
template <bool kRecords>
[[gnu::target("avx2"), gnu::flatten]] void drift_avx2(const IntegrateArgs& A, std::int64_t k, std::int64_t k1,
                                                      double* max_d2) {
  simd::Vec4 vmax = splat<simd::Vec4>(*max_d2);
  k = drift_range<simd::Vec4, kRecords>(A, k, k1, vmax);
  double m = simd::max_lanes(vmax, *max_d2);
  drift_range<double, kRecords>(A, k, k1, m);
  *max_d2 = m;
}
#endif

using UpdateFn = void (*)(const IntegrateArgs&, std::int64_t, std::int64_t, double*, int*);

// The loops of the eight modes on one path, indexed by mode_index.
template <template <Modes> class Loop>
constexpr UpdateFn kLoops[8] = {Loop<Modes{false, false, false}>::fn, Loop<Modes{false, false, true}>::fn,
                                Loop<Modes{false, true, false}>::fn,  Loop<Modes{false, true, true}>::fn,
                                Loop<Modes{true, false, false}>::fn,  Loop<Modes{true, false, true}>::fn,
                                Loop<Modes{true, true, false}>::fn,   Loop<Modes{true, true, true}>::fn};
template <Modes M>
struct Portable {
  static constexpr UpdateFn fn = update_portable<M>;
};
#ifdef DECM_SIMD_AVX2
template <Modes M>
struct Avx2 {
  static constexpr UpdateFn fn = update_avx2<M>;
};
#endif

int mode_index(const IntegrateArgs& a) {
  const bool terms = a.top_stress_Pa > 0 || a.drag_per_s != 0 || a.force_ratio != nullptr;
  const bool records = !a.verlet && a.records != nullptr;  // the kick writes no record
  return (a.verlet ? 4 : 0) + (records ? 2 : 0) + (terms ? 1 : 0);
}

}  // namespace

bool integrate_path_runs(IntegratePath p) {
#ifdef DECM_SIMD_AVX2
  if (p == IntegratePath::Avx2) return __builtin_cpu_supports("avx2");
#endif
  return p == IntegratePath::Portable;
}

void integrate_update(IntegratePath p, const IntegrateArgs& a, std::int64_t k0, std::int64_t k1, double* max_d2,
                      int* runaway) {
#ifdef DECM_SIMD_AVX2
  if (p == IntegratePath::Avx2) return kLoops<Avx2>[mode_index(a)](a, k0, k1, max_d2, runaway);
#endif
  kLoops<Portable>[mode_index(a)](a, k0, k1, max_d2, runaway);
}

void integrate_drift(IntegratePath p, const IntegrateArgs& a, std::int64_t k0, std::int64_t k1, double* max_d2) {
  const bool records = a.records != nullptr;
#ifdef DECM_SIMD_AVX2
  if (p == IntegratePath::Avx2)
    return records ? drift_avx2<true>(a, k0, k1, max_d2) : drift_avx2<false>(a, k0, k1, max_d2);
#endif
  records ? drift_portable<true>(a, k0, k1, max_d2) : drift_portable<false>(a, k0, k1, max_d2);
}

}  // namespace decm
