#pragma once
// EnergyLedger: the work done on the pack and the energy it dissipated since compression
// began, apart from the per-pair tallies the contact table carries with its pairs (which
// fold into it when pairs vanish). Owned by World::Impl; inside a step each thread
// writes only its own elements' entries.
#include <cstddef>
#include <vector>

namespace decm {

struct EnergyLedger {
  std::vector<double> work_J;           // per element: work done by moving walls and the top stress [J]
  std::vector<double> damping_J;        // per element: wall-contact damping [J]
  std::vector<double> wall_friction_J;  // [wall * n + element] friction at the walls [J]
  double folded_friction_J = 0;         // friction of pairs that vanished at rebuilds [J]
  double folded_damping_J = 0;          // damping of pairs that vanished at rebuilds [J]
  double energy0_J = 0;                 // mechanical energy at the start of compression [J]

  void init(std::size_t n, std::size_t walls);
  // The budget starts again (compression begins): every tally to zero.
  void clear();
  std::size_t bytes() const;
};

}  // namespace decm
