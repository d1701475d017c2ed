#pragma once
// World::Impl: the engine's state, as the plain value types it is made of, and the phases
// of a step. Private to engine/*.cpp (world.cpp steps it, world_build.cpp builds it,
// diagnostics.cpp measures it, snapshot.cpp saves it); engine/testing.h reaches its
// parts for tests and tooling.
#include <cstdint>
#include <vector>

#include "engine/config.h"
#include "engine/contact_table.h"
#include "engine/energy_ledger.h"
#include "engine/integrate.h"
#include "engine/measures.h"
#include "engine/pair_kernel.h"
#include "engine/parallel/scheduler.h"
#include "engine/particles.h"
#include "engine/rng.h"
#include "engine/run_clock.h"
#include "engine/settle_state.h"
#include "engine/step_profile.h"
#include "engine/walls.h"
#include "engine/world.h"

namespace decm {

// Overlap limits, fractions of the (smaller) radius: the point where a centre is about
// to enter the other disc or pass through the wall, past which a contact's geometry is
// meaningless. A linear spring carries any load at overlap F/kn, so these are not
// accuracy limits: how rigid the pack stays is measured (max and mean overlap in
// metrics.csv). The corner of the base and the backstop under a strong base takes
// contacts to 0.3-0.5 R at 4 x Table 1's kn (docs/PHYSICS.md, "The corner").
// Set from the config when the World is built; never saved.
struct StabilityLimits {
  double max_overlap = 0.9;      // between elements
  double wall_overlap = 0.9;     // into a wall
  double speed_m_s = 0;          // runaway above this [m/s]
  double backstop_fraction = 0;  // backstop speed / the pack's response speed 2R sqrt(kn/m)
};

struct World::Impl {
  Config cfg;
  bool verlet = false;              // velocity Verlet (else the paper's scheme)
  double length0 = 0, height0 = 0;  // the pack as built: L0 and its height [m]
  StabilityLimits limits;
  Rng rng;  // the pack's generator, as it was left by the packing (saved)

  RunClock clock;
  Particles particles;
  ParticleOrigins origins;
  ContactTable contacts;
  Walls walls;
  EnergyLedger energy;
  SettleState settle;
  Measures measures;
  StepProfile profile;

  // The threads a step runs on (engine/parallel/scheduler.h), and what each thread of the
  // last parallel phase hands back, a cache line each: its time at work [s], its pairs'
  // largest overlap excess [m], and its share of the step's maxima and runaway flag,
  // combined in thread order after the phase. Never saved.
  mutable Scheduler sched;
  struct alignas(64) ThreadTally {
    double busy_s = 0, excess = 0, maxd2 = 0, max_ratio = 0;
    int runaway = 0;
    double pairs_s = 0, walls_s = 0, update_s = 0, wait_s = 0;  // the phases as this thread saw them
  };
  std::vector<ThreadTally> tally;
  std::vector<double> busy_s;

  // building (world_build.cpp)
  void init(const Config& c);
  void init(const Config& c, struct Pack pk);
  void begin_compression();
  void rebuild();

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
  void keep_measure_reference();  // the positions now, as the reference of this step
};

}  // namespace decm
