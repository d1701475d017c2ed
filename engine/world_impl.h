#pragma once
// World::Impl: the engine's state and the phases of a step. Private to engine/*.cpp
// (world.cpp steps it, diagnostics.cpp measures it, snapshot.cpp saves it).
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include "engine/config.h"
#include "engine/contact_law.h"
#include "engine/fields.h"
#include "engine/frame.h"
#include "engine/integrate.h"
#include "engine/neighbour_list.h"
#include "engine/pair_kernel.h"
#include "engine/parallel/scheduler.h"
#include "engine/rng.h"
#include "engine/wall_contact.h"
#include "engine/world.h"

namespace decm {

// The standard allocator aligned to a 64-byte cache line, for an array read a line at a
// time (the pair kernel's packed element records).
template <class T>
struct CacheLineAllocator {
  using value_type = T;
  CacheLineAllocator() = default;
  template <class U>
  CacheLineAllocator(const CacheLineAllocator<U>&) {}
  T* allocate(std::size_t k) { return static_cast<T*>(::operator new (k * sizeof(T), std::align_val_t{64})); }
  void deallocate(T* p, std::size_t) { ::operator delete (p, std::align_val_t{64}); }
  template <class U>
  bool operator==(const CacheLineAllocator<U>&) const {
    return true;
  }
};

struct World::Impl {
  Config cfg;
  std::size_t n = 0;
  // elements, structure of arrays (hot)
  std::vector<double> x, y, th;     // [m], [rad]
  std::vector<double> vx, vy, w;    // velocity used for damping [m/s], [rad/s]
  std::vector<double> dx, dy, dth;  // displacement over the last step [m] (paper scheme)
  std::vector<double> fx, fy, tq;   // total force [N] and torque [N m] of the last evaluation
  std::vector<double> r, inv_m, inv_i, mass;
  // elements (cold)
  std::vector<double> x0, y0;  // at the start of compression [m]
  std::vector<std::int32_t> layer;
  std::vector<NeighbourPair> initial_pairs;  // neighbours at the start of compression (ANS)
  // walls and their per-element contact history and tallies
  std::vector<Wall> walls;
  std::vector<double> wall_shear;       // [wall * n + element] elastic shear force [N]
  std::vector<double> elem_work_J;      // work done on the element by moving walls / top stress [J]
  std::vector<double> wall_friction_J;  // [wall * n + element] friction at walls [J]
  std::vector<double> elem_damping_J;   // wall-contact damping [J]
  std::vector<double> scratch;          // per-element scratch (force ratios while settling)
  NeighbourList pairs;
  // the element state the pair kernel reads, interleaved (PairKernelArgs::packed), when
  // the kernel path reads it: written by the element kernel as it moves the elements (the
  // paper's update, Verlet's drift), or else copied from the arrays above at the start of
  // the force evaluation. Never saved.
  std::vector<double, CacheLineAllocator<double>> packed;
  // packed holds the arrays' values: set by the phases that wrote every record (the
  // paper's update, Verlet's drift), cleared by any other and on entering step() or run()
  // (between calls the state may have been changed through state())
  bool packed_fresh = false;
  // walls each element may touch before the next rebuild (bit q: wall q), and where the
  // walls were at that rebuild [m]
  std::vector<std::uint8_t> wall_mask;
  std::vector<double> wall_pos_ref;
  // the elements with a nonzero wall_mask, in index order (derived from wall_mask at
  // rebuilds and loads, not saved), and their summed wall force [N] and torque [N m] of
  // the last evaluation (meaningful only where wall_mask is set)
  std::vector<std::int32_t> wall_cand;
  std::vector<double> wall_fx, wall_fy, wall_tq;
  ContactLaw pair_law{};
  Rng rng;

  // scalars
  Phase phase = Phase::Settling;
  bool verlet = false;
  double dt = 0, speed = 0, length0 = 0, height0 = 0, skin = 0;
  double time = 0;  // compression time [s]
  // The backstop's start-up (backstop.ramp_m): its speed rises from 0 to `speed` along a
  // half cosine over ramp_s [s] (0: a jump to full speed). wall_rate is the moving walls'
  // speed now over their full speed, set with their positions at each step (derived from
  // time: not saved).
  double ramp_s = 0, wall_rate = 1;
  double foot_radius = 0;  // the backstop's rounded foot (backstop.foot_radius_m) [m]; 0: none
  Foot foot() const;       // where it is now
  std::int64_t step = 0, settle_steps = 0, total_steps = 0;
  double settle_gamma = 0;               // extra damping while settling [1/s]
  std::int64_t settle_free_since = -1;   // step the extra damping was removed (-1: not yet)
  double top_stress = 0, top_y = 0;      // shear box [Pa], [m]
  double friction_J = 0, damping_J = 0;  // folded tallies of vanished pairs [J]
  double energy0_J = 0;                  // mechanical energy at the start of compression [J]
  // Overlap limits, fractions of the (smaller) radius: the point where a centre is about
  // to enter the other disc or pass through the wall, past which a contact's geometry is
  // meaningless. A linear spring carries any load at overlap F/kn, so these are not
  // accuracy limits: how rigid the pack stays is measured (max and mean overlap in
  // metrics.csv). The corner of the base and the backstop under a strong base takes
  // contacts to 0.3-0.5 R at 4 x Table 1's kn (docs/validation-notes.md, "Stiffness").
  double max_overlap_limit = 0.9;   // between elements
  double wall_overlap_limit = 0.9;  // into a wall
  double speed_limit = 0;           // runaway above this [m/s]
  double backstop_fraction = 0;     // backstop speed / the pack's response speed 2R sqrt(kn/m)
  double last_max_force_ratio = 0;
  double max_disp_since_build = 0;
  StepProfile profile;
  // The threads a step runs on (engine/parallel/scheduler.h), and what each thread of the
  // last parallel phase hands back, a cache line each: its time at work [s], its pairs'
  // largest overlap excess [m], and its share of the step's maxima and runaway flag,
  // combined in thread order after the phase. Never saved.
  mutable Scheduler sched;
  struct alignas(64) ThreadTally {
    double busy_s = 0, excess = 0, maxd2 = 0, max_ratio = 0;
    int runaway = 0;
  };
  std::vector<ThreadTally> tally;
  std::vector<double> busy_s;
  MeasureTracker measure;  // positions at past metrics rows (diagnostics, saved)
  // The backstop's time [s]: the time a backstop at full speed from the start would have
  // taken to reach today's convergence, so that convergence = speed * backstop_time()
  // (= time without a ramp, to the bit).
  double backstop_time() const;
  double convergence() const { return speed * backstop_time(); }  // [m]

  // building (world_build.cpp)
  void init(const Config& c);
  void init(const Config& c, struct Pack pk);
  void place_walls();
  void begin_compression();
  void rebuild();
  void refresh_wall_candidates();

  // the phases of a step (world.cpp), in the order step_once() runs them
  Phase step_once();
  void drift();                                // velocity Verlet: first half kick and drift
  void move_walls(bool settling);              // the walls where they are at this step's forces
  bool needs_rebuild() const;                  // the neighbour list must be rebuilt
  void forces_and_update(bool check_settled);  // pair forces, wall forces, update
  void settle_or_advance(bool checked);        // the phase after the step: settled? done?
  // The phases' arguments on this World's arrays (pair_kernel_args: the records not set).
  PairKernelArgs pair_kernel_args();
  IntegrateArgs integrate_args(bool check_settled);
  IntegratePath integrate_path() const;

  // bytes held by the state's arrays (their capacity), for `decm bench`
  std::size_t bytes() const;

  // diagnostics (diagnostics.cpp)
  Metrics metrics() const;
  double mechanical_energy() const;  // kinetic + potential + elastic [J]
  double measure_interval() const;   // [m]
  const MeasureTracker::Reference* measure_reference() const;
};

}  // namespace decm
