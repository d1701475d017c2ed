#pragma once
// Walls: the rigid walls of a scene (base, left wall, backstop or the shear box's split
// right wall, the backstop's rounded foot, the shear box's top stress), the elements
// that may touch each one before the next rebuild, and each wall contact's history.
// Owned by World::Impl; inside a step each thread writes only its own candidates.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/config.h"
#include "engine/wall_contact.h"
#include "engine/wall_forces.h"

namespace decm {

struct Particles;
struct EnergyLedger;
class Scheduler;

struct Walls {
  std::vector<Wall> list;    // in the order place() makes them
  double foot_radius = 0;    // the backstop's rounded foot (backstop.foot_radius_m) [m]; 0: none
  double top_stress_Pa = 0;  // the shear box's normal stress on the top row [Pa]; 0: none
  double top_y_m = 0;        // where the top stress applies from [m]
  // the moving walls' speed now over their full speed, set with their positions at each
  // step (derived from the time: not saved)
  double rate = 1;
  // wall contacts: the elastic shear force of each [N], [wall * n + element]
  std::vector<double> shear;
  // the walls each element may touch before the next rebuild (bit q: wall q), and where
  // the walls were at that rebuild [m]
  std::vector<std::uint8_t> mask;
  std::vector<double> pos_ref;
  // the elements with a nonzero mask, in index order (derived from mask at rebuilds and
  // loads, not saved), and their summed wall force [N] and torque [N m] of the last
  // evaluation (meaningful only where mask is set)
  std::vector<std::int32_t> candidates;
  std::vector<double> fx, fy, tq;

  // The config's walls for a pack of length0 x height0 [m] whose backstop moves at
  // speed [m/s]; the arrays for n elements.
  void place(const Config& c, std::size_t n, double length0, double height0, double speed);
  // Where the walls are at backstop time tau [s] (standing still while settling).
  void move(double tau, bool settling);
  // A wall has moved more than half the skin since the last rebuild.
  bool moved_half_skin(double skin) const;
  // The candidates from the elements' positions, at a rebuild (on the scheduler's team).
  void find_candidates(const Particles& p, double skin, Scheduler& sched);
  void refresh_candidates();  // the candidate list from mask
  // The backstop's rounded foot where it is now (radius 0: none).
  Foot foot() const;
  // The wall phase's arguments on these walls, the elements and the ledger.
  WallForceArgs force_args(const Particles& p, EnergyLedger& e, const Config& c, double dt, bool settling);
  std::size_t bytes() const;
};

}  // namespace decm
