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

// overlap > 0 [m]; vn, vt from the velocities used for damping [m/s]; slip_t = tangential
// slip of the surfaces over the step [m] (vt dt for velocity Verlet); s = elastic shear
// force, updated in place [N]; dt [s].
inline ContactForce contact_force(const ContactLaw& law, double overlap, double vn, double vt, double slip_t, double& s,
                                  double dt) {
  ContactForce r;
  const double fn_el = law.kn * overlap;
  double fn = fn_el + law.cn * vn;
  if (fn < 0) fn = 0;  // no attractive force: the contact carries nothing
  r.fn = fn;
  // damping power of the normal dashpot actually acting (fn - fn_el) on the approach rate
  r.damping_J = (fn - fn_el) * vn * dt;

  const double s_old = s;
  double s_new = s_old - law.ks * slip_t;
  const double ft_damp = -law.cs * vt;
  double ft = s_new + ft_damp;
  const double cap = law.mu * fn + law.cohesion;
  if (std::abs(ft) > cap) {
    r.sliding = true;
    ft = std::copysign(cap, ft);
    s_new = ft - ft_damp;
  }
  r.ft = ft;
  s = s_new;
  // tangential energy: while stuck the dashpot takes cs vt slip; while sliding the work
  // the contact took from the relative motion minus what the spring stored is Coulomb's.
  if (r.sliding) {
    const double ks_inv = law.ks > 0 ? 1.0 / law.ks : 0.0;
    r.friction_J = -ft * slip_t - 0.5 * (s_new * s_new - s_old * s_old) * ks_inv;
  } else {
    r.damping_J += -ft_damp * slip_t;
  }
  return r;
}

// Energy stored in a contact's springs [J].
inline double contact_elastic_energy(const ContactLaw& law, double overlap, double s) {
  return 0.5 * law.kn * overlap * overlap + (law.ks > 0 ? 0.5 * s * s / law.ks : 0.0);
}

}  // namespace decm
