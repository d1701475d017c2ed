#pragma once
// The contact law of the paper's Appendix A, as one inline kernel shared by element
// pairs and element-wall contacts, so that the tests of the law test what runs.
//
// Geometry (2-D): n is the unit normal from element i towards its neighbour j (or the
// wall), t = n rotated +90 degrees (anticlockwise, the paper's positive shear). The
// contact point lies at distance ai = Ri - overlap/2 from i's centre and aj from j's
// (aj = 0 for a wall's plane), so ai + aj = centre distance. Surface velocities at the
// contact are vi + wi ai t and vj - wj aj t, hence
//     vn = (vi - vj) . n                (rate of overlap growth)
//     vt = (vi - vj) . t + wi ai + wj aj  (slip of i's surface over j's)
// Eq. (A4) as printed, -R(dthi - dthj), would make two discs that roll on each other
// feel shear; with (ai wi + aj wj) pure rolling gives vt = 0 and a rigid rotation of a
// touching pair (vi - vj = -W D t, wi = wj = W) gives vt = W (ai + aj - D) = 0.
//
// Forces on i:  F_i = -fn n + ft t,  torque_i = ai ft,  and on j: -F_i, torque_j = aj ft.
//  - normal: fn = kn overlap + cn vn, computed from the current overlap (exact for a
//    linear spring, no drift from accumulated increments), and when it would be
//    negative the contact carries no force at all (no attraction).
//  - shear: the elastic part s is kept per contact between steps (contact history) and
//    incremented by -ks * (slip over the step); with the dashpot -cs vt the total is
//    capped at mu fn + c (Coulomb); when it slides the spring is set so that the total
//    equals the cap, as in LAMMPS's gran/hooke/history. So a sliding contact transmits
//    exactly mu fn.
#include <cmath>

#include "engine/simd.h"

namespace decm {

// Constants of one kind of contact. Any thread (read-only).
struct ContactLaw {
  double kn, ks;    // stiffness [N/m]
  double cn, cs;    // dashpots [N s/m]
  double mu;        // friction coefficient
  double cohesion;  // [N]
};

// What one evaluation gives. Plain values, stack only.
struct ContactForce {
  double fn = 0;          // normal force on i, repulsive >= 0 [N]
  double ft = 0;          // tangential force on i along t [N]
  double damping_J = 0;   // energy taken by the dashpots over the step [J]
  double friction_J = 0;  // energy taken by Coulomb slip over the step [J]
  bool sliding = false;
};

// The law over a value type V (engine/simd.h): double for one contact, or a vector of
// contacts in lanes, so that the scalar callers (the walls, the portable pair loop) and the
// vector pair kernels run this one copy. Its branches (no tension, Coulomb) are selects,
// each lane the bits of the branching code it replaced: a select keeps the value the
// branch would have computed, and no branch computed anything else.

// The law's constants as values of V, made once per kernel call. Any thread (a value).
template <class V>
struct ContactLawOf {
  V kn, ks;      // stiffness [N/m]
  V cn, neg_cs;  // normal dashpot, shear dashpot negated [N s/m]
  V mu;          // friction coefficient
  V cohesion;    // [N]
  V ks_inv;      // 1 / ks, 0 without shear stiffness [m/N]
  V dt;          // [s]
  ContactLawOf(const ContactLaw& law, double ks_inv_m_N, double dt_s)
      : kn(simd::splat<V>(law.kn)),
        ks(simd::splat<V>(law.ks)),
        cn(simd::splat<V>(law.cn)),
        neg_cs(simd::splat<V>(-law.cs)),
        mu(simd::splat<V>(law.mu)),
        cohesion(simd::splat<V>(law.cohesion)),
        ks_inv(simd::splat<V>(ks_inv_m_N)),
        dt(simd::splat<V>(dt_s)) {}
};

// What one evaluation gives, per lane: ContactForce's values and the shear spring after
// the step. Plain values, stack only.
template <class V>
struct ContactForceOf {
  V fn, ft;                 // [N]
  V shear;                  // elastic shear force after the step [N]
  V damping_J, friction_J;  // [J]
  simd::Mask<V> sliding;
};

// contact_force() below, on lanes: s_old is the elastic shear force before the step [N].
template <class V>
inline ContactForceOf<V> contact_force(const ContactLawOf<V>& c, const V& overlap, const V& vn, const V& vt,
                                       const V& slip_t, const V& s_old) {
  using simd::select;
  const V zero = simd::splat<V>(0.0), half = simd::splat<V>(0.5);  // literals, for the compiler
  ContactForceOf<V> r;
  const V fn_el = c.kn * overlap;
  V fn = fn_el + c.cn * vn;
  fn = select(fn < zero, zero, fn);  // no attractive force: the contact carries nothing
  r.fn = fn;
  // damping power of the normal dashpot actually acting (fn - fn_el) on the approach rate
  const V damp_n = (fn - fn_el) * vn * c.dt;

  V s_new = s_old - c.ks * slip_t;
  const V ft_damp = c.neg_cs * vt;
  V ft = s_new + ft_damp;
  const V cap = c.mu * fn + c.cohesion;
  r.sliding = simd::abs(ft) > cap;
  ft = select(r.sliding, simd::copysign(cap, ft), ft);
  s_new = select(r.sliding, ft - ft_damp, s_new);
  r.ft = ft;
  r.shear = s_new;
  // tangential energy: while stuck the dashpot takes cs vt slip; while sliding the work
  // the contact took from the relative motion minus what the spring stored is Coulomb's.
  r.friction_J = select(r.sliding, -ft * slip_t - half * (s_new * s_new - s_old * s_old) * c.ks_inv, zero);
  r.damping_J = select(r.sliding, damp_n, damp_n + -ft_damp * slip_t);
  return r;
}

// overlap > 0 [m]; vn, vt from the velocities used for damping [m/s]; slip_t = tangential
// slip of the surfaces over the step [m] (vt dt for velocity Verlet); s = elastic shear
// force, updated in place [N]; dt [s].
inline ContactForce contact_force(const ContactLaw& law, double overlap, double vn, double vt, double slip_t, double& s,
                                  double dt) {
  const ContactLawOf<double> c(law, law.ks > 0 ? 1.0 / law.ks : 0.0, dt);
  const ContactForceOf<double> f = contact_force(c, overlap, vn, vt, slip_t, s);
  s = f.shear;
  return {f.fn, f.ft, f.damping_J, f.friction_J, f.sliding};
}

// Energy held by the shear spring s [N] of a contact that opens, given to friction [J]:
// 0.5 s^2 / ks, as ((0.5 s) s) ks_inv.
template <class V>
inline V shear_spring_energy(const ContactLawOf<V>& c, const V& s) {
  return simd::splat<V>(0.5) * s * s * c.ks_inv;
}

// Energy stored in a contact's springs [J].
inline double contact_elastic_energy(const ContactLaw& law, double overlap, double s) {
  return 0.5 * law.kn * overlap * overlap + (law.ks > 0 ? 0.5 * s * s / law.ks : 0.0);
}

}  // namespace decm
