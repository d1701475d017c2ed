// Integration (integrate.h): the sums, the force terms and the update, written once over
// a value type (engine/simd.h) and run as the portable loop or four elements at a time.
//
// Why a kernel of its own, with the slots in columns (ContactTable): four neighbouring
// elements sum one slot column with one vector load, and their update follows in the
// same registers, without storing the forces and reading them back.
#include "engine/integrate.h"

#include "engine/packed_records.h"
#include "engine/simd.h"

namespace decm {

namespace {

using simd::load;
using simd::select;
using simd::splat;
using simd::store;

inline void store_records(double* rec, double x, double y, double vx, double vy, double w, double dx, double dy,
                          double dth) {
  store_record(rec, x, y, vx, vy, w, dx, dy, dth);
}
#ifdef DECM_SIMD_AVX2
[[gnu::target("avx2")]] inline void store_records(double* rec, simd::Vec4 x, simd::Vec4 y, simd::Vec4 vx, simd::Vec4 vy,
                                                  simd::Vec4 w, simd::Vec4 dx, simd::Vec4 dy, simd::Vec4 dth) {
  store_records4(rec, x.v, y.v, vx.v, vy.v, w.v, dx.v, dy.v, dth.v);
}
#endif

// The end of every update of elements k.. (one lane each) whose new velocities are vx, vy,
// w and displacement dx, dy, dth: the displacement stored and added to the position, the
// record written when asked for, the largest squared displacement since the last build
// kept in vmax (std::max's order).
template <class V>
inline void advance(const IntegrateArgs& A, std::int64_t k, V vx, V vy, V w, V dx, V dy, V dth, V& vmax) {
  store(A.dx + k, dx);
  store(A.dy + k, dy);
  store(A.dth + k, dth);
  const V x = load<V>(A.x + k) + dx, y = load<V>(A.y + k) + dy;
  store(A.x + k, x);
  store(A.y + k, y);
  store(A.th + k, load<V>(A.th + k) + dth);
  if (A.records) store_records(A.records + 8 * k, x, y, vx, vy, w, dx, dy, dth);
  const V ex = x - load<V>(A.x_ref + k), ey = y - load<V>(A.y_ref + k);
  const V d2 = ex * ex + ey * ey;
  vmax = select(vmax < d2, d2, vmax);
}

// The net force on elements k.. and their update (integrate_update, one value of V).
template <class V>
inline void update(const IntegrateArgs& A, std::int64_t k, V& vmax, simd::Mask<V>& bad) {
  const V zero = splat<V>(0.0);
  V Fx = zero, Fy = zero, T = zero;
  for (std::int64_t q = 0; q < A.slot_cols; ++q) {
    Fx = Fx + load<V>(A.sfx + q * A.rows + k);
    Fy = Fy + load<V>(A.sfy + q * A.rows + k);
    T = T + load<V>(A.st + q * A.rows + k);
  }
  const auto wall = simd::nonzero_u8(A.wall_mask + k, zero);
  Fx = Fx + select(wall, load<V>(A.wfx + k), zero);
  Fy = Fy + select(wall, load<V>(A.wfy + k), zero);
  T = T + select(wall, load<V>(A.wtq + k), zero);
  if (A.top_stress_Pa > 0) {
    // the shear box: constant stress on the elements that reach above the top plate
    const V rad = load<V>(A.r + k);
    const auto above = load<V>(A.y + k) + rad > splat<V>(A.top_y_m);
    const V f_top = splat<V>(-A.top_stress_Pa * 2.0) * rad;
    Fy = Fy + select(above, f_top, zero);
    store(A.work_J + k, load<V>(A.work_J + k) + select(above, f_top * load<V>(A.vy + k) * splat<V>(A.dt), zero));
  }
  const V mass = load<V>(A.mass + k);
  Fy = Fy - mass * splat<V>(A.g);
  if (A.force_ratio) {
    // settling's criterion on the net force (std::hypot, one lane at a time)
    alignas(32) double fx[simd::kLanes<V>], fy[simd::kLanes<V>];
    store(fx, Fx);
    store(fy, Fy);
    for (int i = 0; i < simd::kLanes<V>; ++i) A.force_ratio[k + i] = std::hypot(fx[i], fy[i]) / (A.mass[k + i] * A.g);
  }
  if (A.drag_per_s != 0) {
    // the settling drag, not part of the net force the criterion takes
    const V minus_drag = splat<V>(-A.drag_per_s);
    Fx = Fx + minus_drag * mass * load<V>(A.vx + k);
    Fy = Fy + minus_drag * mass * load<V>(A.vy + k);
    T = T + minus_drag * load<V>(A.w + k) / load<V>(A.inv_i + k);
  }
  store(A.fx + k, Fx);
  store(A.fy + k, Fy);
  store(A.tq + k, T);
  const V inv_m = load<V>(A.inv_m + k);
  const V ax = Fx * inv_m, ay = Fy * inv_m, al = T * load<V>(A.inv_i + k);
  const V vx = load<V>(A.vx + k), vy = load<V>(A.vy + k), w = load<V>(A.w + k);
  const V h = splat<V>(A.dt);
  if (!A.verlet) {
    // the paper's A8-A13: Euler for velocity, trapezoid for position
    const V nvx = vx + ax * h, nvy = vy + ay * h, nw = w + al * h;
    const V half = splat<V>(0.5);
    const V dx = half * (vx + nvx) * h, dy = half * (vy + nvy) * h, dth = half * (w + nw) * h;
    store(A.vx + k, nvx);
    store(A.vy + k, nvy);
    store(A.w + k, nw);
    advance(A, k, nvx, nvy, nw, dx, dy, dth, vmax);
    bad = bad | !(nvx * nvx + nvy * nvy <= splat<V>(A.v2_limit));
  } else {
    // velocity Verlet's second half kick
    const V half_h = splat<V>(0.5 * A.dt);
    const V nvx = vx + half_h * ax, nvy = vy + half_h * ay, nw = w + half_h * al;
    store(A.vx + k, nvx);
    store(A.vy + k, nvy);
    store(A.w + k, nw);
    bad = bad | !(nvx * nvx + nvy * nvy <= splat<V>(A.v2_limit));
  }
}

// Velocity Verlet's first half kick and drift of elements k.. (integrate_drift).
template <class V>
inline void drift(const IntegrateArgs& A, std::int64_t k, V& vmax) {
  const V half_h = splat<V>(0.5 * A.dt), h = splat<V>(A.dt);
  const V inv_m = load<V>(A.inv_m + k);
  const V vx = load<V>(A.vx + k) + half_h * load<V>(A.fx + k) * inv_m;
  const V vy = load<V>(A.vy + k) + half_h * load<V>(A.fy + k) * inv_m;
  const V w = load<V>(A.w + k) + half_h * load<V>(A.tq + k) * load<V>(A.inv_i + k);
  store(A.vx + k, vx);
  store(A.vy + k, vy);
  store(A.w + k, w);
  advance(A, k, vx, vy, w, vx * h, vy * h, w * h, vmax);
}

// Elements [k, k1) one at a time.
[[gnu::flatten]] void update_portable(const IntegrateArgs& A, std::int64_t k, std::int64_t k1, double* max_d2,
                                      int* runaway) {
  double vmax = *max_d2;
  bool bad = false;
  for (; k < k1; ++k) update(A, k, vmax, bad);
  *max_d2 = vmax;
  *runaway |= bad;
}
[[gnu::flatten]] void drift_portable(const IntegrateArgs& A, std::int64_t k, std::int64_t k1, double* max_d2) {
  double vmax = *max_d2;
  for (; k < k1; ++k) drift(A, k, vmax);
  *max_d2 = vmax;
}

#ifdef DECM_SIMD_AVX2
// Four elements at a time, the rest one at a time (the same bits).
[[gnu::target("avx2"), gnu::flatten]] void update_avx2(const IntegrateArgs& A, std::int64_t k, std::int64_t k1,
                                                       double* max_d2, int* runaway) {
  simd::Vec4 vmax = splat<simd::Vec4>(*max_d2);
  simd::Mask4 bad{_mm256_setzero_pd()};
  for (; k + 4 <= k1; k += 4) update(A, k, vmax, bad);
  double m = simd::max_lanes(vmax, *max_d2);
  bool bad1 = simd::any(bad);
  for (; k < k1; ++k) update(A, k, m, bad1);
  *max_d2 = m;
  *runaway |= bad1;
}
[[gnu::target("avx2"), gnu::flatten]] void drift_avx2(const IntegrateArgs& A, std::int64_t k, std::int64_t k1,
                                                      double* max_d2) {
  simd::Vec4 vmax = splat<simd::Vec4>(*max_d2);
  for (; k + 4 <= k1; k += 4) drift(A, k, vmax);
  double m = simd::max_lanes(vmax, *max_d2);
  for (; k < k1; ++k) drift(A, k, m);
  *max_d2 = m;
}
#endif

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
  if (p == IntegratePath::Avx2) return update_avx2(a, k0, k1, max_d2, runaway);
#endif
  update_portable(a, k0, k1, max_d2, runaway);
}

void integrate_drift(IntegratePath p, const IntegrateArgs& a, std::int64_t k0, std::int64_t k1, double* max_d2) {
#ifdef DECM_SIMD_AVX2
  if (p == IntegratePath::Avx2) return drift_avx2(a, k0, k1, max_d2);
#endif
  drift_portable(a, k0, k1, max_d2);
}

}  // namespace decm
