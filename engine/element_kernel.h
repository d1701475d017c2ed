#pragma once
// The element kernel: for each element during compression, the sum of its pair force
// slots (NeighbourList's columns) and its wall forces, gravity, and the update of the
// paper's scheme (A8-A13) or velocity Verlet's second half kick, in one pass over the
// element arrays. Compiled for AVX2 (four elements at a time, in intrinsics) and as the
// portable scalar loop; it follows the pair kernel's path (engine/pair_kernel.h): the
// scalar loop with "generic", AVX2 with any vector path. Both do the same IEEE operations
// in the same order per element (no fused multiply-add: -ffp-contract=off), so either
// gives the bits of the other, and an element the same bits whichever thread and whichever
// lane it falls on. Settling (the force-ratio check, the extra damping) and the shear
// box's top stress keep their own loop in world.cpp.
#include <cstdint>

namespace decm {

// What the kernel reads and writes, all indexed by element (the slots by q * rows + k).
struct ElementKernelArgs {
  const double *sfx, *sfy, *st;  // pair force [N] and torque [N m] slots, slot_cols columns of rows
  std::int64_t slot_cols, rows;
  const std::uint8_t* wall_mask;                     // nonzero: wfx, wfy, wtq hold the element's wall forces
  const double *wfx, *wfy, *wtq;                     // [N], [N m]
  const double *mass, *inv_m, *inv_i;                // [kg], [1/kg], [1/(kg m2)]
  const double *x_ref, *y_ref;                       // positions at the last neighbour build [m]
  double *x, *y, *th, *vx, *vy, *w, *dx, *dy, *dth;  // [m], [rad], [m/s], [rad/s], [m], [rad]
  double *fx, *fy, *tq;                              // total force [N] and torque [N m], written
  // Not null: the pair kernel's packed records (PairKernelArgs::packed) of the elements
  // moved, written from the new state by the paper's update and by the drift (the
  // records the next force evaluation reads, without a pass of its own to copy them);
  // velocity Verlet's kick leaves them stale.
  double* packed;
  double g;         // gravity [m/s2]
  double dt;        // [s]
  double v2_limit;  // runaway above this speed squared [m2/s2]
  bool verlet;      // velocity Verlet's kick (else the paper's scheme)
  // Velocity Verlet only: after the second half kick, the next step's first half kick and
  // drift (element_drift's operations, on the forces just summed), so that the next step
  // begins at its force evaluation without a pass of its own over the elements; *max_d2
  // then takes the drift's displacement and the records (packed) are written.
  bool drift_next;
};

// Elements [k0, k1). *max_d2 takes the largest squared displacement since the last build
// (the paper's scheme, or Verlet's drift_next) [m2]; *runaway is set when a speed (the
// step's, before any drift_next) is above the limit or not a number.
void element_update(const ElementKernelArgs& a, std::int64_t k0, std::int64_t k1, double* max_d2, int* runaway);

// The update alone of elements [k0, k1), from the forces already in fx, fy, tq (settling
// and the shear box, which add their own terms to the sums): element_update's, scalar.
void element_integrate(const ElementKernelArgs& a, std::int64_t k0, std::int64_t k1, double* max_d2, int* runaway);

// Velocity Verlet's first half kick and the drift of elements [k0, k1) (settling and
// compression): v += dt/2 a from the last step's forces, d = v dt, x += d. Reads fx, fy,
// tq, inv_m, inv_i, x_ref, y_ref and dt; *max_d2 takes the largest squared displacement
// since the last build [m2]. The same path choice as element_update.
void element_drift(const ElementKernelArgs& a, std::int64_t k0, std::int64_t k1, double* max_d2);

}  // namespace decm
