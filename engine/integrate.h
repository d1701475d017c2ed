#pragma once
// Integration, the last phase of a step and (velocity Verlet) the first: for each element
// the sum of its forces (its pair force slots, its wall forces, gravity, and the force
// terms a scene adds: the shear box's top stress, the settling drag), then the update of
// the paper's scheme (A8-A13: Euler for velocity, trapezoid for position) or velocity
// Verlet's second half kick; and Verlet's first half kick and drift. One source for the
// portable loop and the AVX2 loop (engine/simd.h): an element gets the same bits on either,
// whichever thread and whichever lane it falls on. Any thread, on its own elements.
#include <cstdint>

namespace decm {

// What the phase reads and writes, all indexed by element (the slots by q * rows + k).
// Plain pointers into the World's arrays; one per step, shared by its threads.
struct IntegrateArgs {
  const double *sfx, *sfy, *st;  // pair force [N] and torque [N m] slots, slot_cols columns of rows
  std::int64_t slot_cols, rows;
  const std::uint8_t* wall_mask;                     // nonzero: wfx, wfy, wtq hold the element's wall forces
  const double *wfx, *wfy, *wtq;                     // [N], [N m]
  const double *mass, *inv_m, *inv_i, *r;            // [kg], [1/kg], [1/(kg m2)], [m]
  const double *x_ref, *y_ref;                       // positions at the last neighbour build [m]
  double *x, *y, *th, *vx, *vy, *w, *dx, *dy, *dth;  // [m], [rad], [m/s], [rad/s], [m], [rad]
  double *fx, *fy, *tq;                              // total force [N] and torque [N m], written
  // Not null: the pair kernel's packed records (PairKernelArgs::packed) of the elements
  // moved, written from the new state by the paper's update and by the drift (the
  // records the next force evaluation reads); velocity Verlet's kick leaves them stale.
  double* records;
  double g;         // gravity [m/s2]
  double dt;        // [s]
  double v2_limit;  // runaway above this speed squared [m2/s2]
  bool verlet;      // velocity Verlet's kick (else the paper's scheme)
  // Force terms, each off at 0 / null:
  // - the shear box's top plate: -top_stress 2R on each element reaching above top_y
  //   (added before gravity), its work added to work_J;
  double top_stress_Pa, top_y_m;
  double* work_J;  // [J]
  // - the settling drag -drag m v and -drag I w, after the net force is taken [1/s];
  double drag_per_s;
  // - not null: |net force| / weight of each element (before the drag), settling's test.
  double* force_ratio;
};

// The kernel path: the portable loop, or AVX2 (four elements at a time).
enum class IntegratePath { Portable, Avx2 };
bool integrate_path_runs(IntegratePath p);  // whether this CPU runs it

// Elements [k0, k1): forces summed and stored in fx, fy, tq, then updated. *max_d2 takes
// the largest squared displacement since the last build [m2] (the paper's scheme);
// *runaway is set when a speed after the update is above the limit or not a number.
void integrate_update(IntegratePath p, const IntegrateArgs& a, std::int64_t k0, std::int64_t k1, double* max_d2,
                      int* runaway);

// Velocity Verlet's first half kick and drift of elements [k0, k1) from the forces in fx,
// fy, tq: v += dt/2 F/m, d = v dt, x += d; the records written when asked for. *max_d2
// takes the largest squared displacement since the last build [m2].
void integrate_drift(IntegratePath p, const IntegrateArgs& a, std::int64_t k0, std::int64_t k1, double* max_d2);

}  // namespace decm
