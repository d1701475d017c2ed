#pragma once
// LAMMPS side by side: the input that makes LAMMPS (GRANULAR: gran/hooke/history,
// fix wall/gran) do the same work as a DECM preset, so that `decm bench --lammps` can
// time both on one machine. Used by the bench command on its own thread.
#include <string>

#include "engine/world.h"

namespace decm::app {

struct LammpsRun {
  double loop_s = 0;  // LAMMPS's "Loop time" of the timed compression run [s]
  long long steps = 0;
  long long atoms = 0;
  double base_over_weight = 0;  // settled base force / weight
  double ymax_m = 0;            // highest centre after the timed run [m]
};

// Writes DIR/decm.data (the World's elements, unsettled) and DIR/in.decm: settling with
// the same extra damping for settle_damped steps and settle_free steps without, then
// `steps` timed compression steps.
void write_lammps_input(const World& fresh, const std::string& dir, long long settle_damped, long long settle_free,
                        long long steps);

// Runs LAMMPS on `ranks` MPI ranks in DIR and reads its log; throws with LAMMPS's output
// when it fails.
LammpsRun run_lammps(const std::string& dir, int ranks);

}  // namespace decm::app
