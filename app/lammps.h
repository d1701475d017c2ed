#pragma once
// LAMMPS side by side: the input that makes LAMMPS (GRANULAR: gran/hooke/history,
// fix wall/gran) do the same work as a DECM preset, so that `decm bench --lammps` can
// time both on one machine. Used by the bench command on its own thread.
#include <string>
#include <vector>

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

// Behaviour over a short compression: LAMMPS starts from DECM's settled state (positions,
// velocities and spins; not the shear springs' history, which LAMMPS cannot read) and the
// backstop moves by the same amount per step for `steps` steps.
struct LammpsTrack {
  std::vector<long long> step;     // samples every `every` steps, from 0
  std::vector<double> backstop_N;  // normal force of the backstop on the elements [N]
  std::vector<double> top_m;       // highest element top, max (y + R) [m]
  std::vector<double> x, y;        // element centres after the last step, by element [m]
  double loop_s = 0;
};

// Writes DIR/settled.data (the settled World, with velocities) and DIR/in.compare.
void write_lammps_compare(const World& settled, const std::string& dir, long long steps, long long every);

// Runs in.compare on one rank in DIR and reads the track and the final positions.
LammpsTrack run_lammps_compare(const std::string& dir, std::size_t n);

// DECM against LAMMPS over `convergence_m` of compression from DECM's settled World, and
// DECM against itself started without the shear springs' history (what LAMMPS starts
// from): if the two engines do the same physics, LAMMPS differs from DECM by about as much
// as DECM without its history does. Element displacements from the settled state.
struct ShortCompression {
  double convergence_m = 0;
  long long steps = 0, every = 0;
  std::vector<double> conv_m;                          // at each sample [m]
  std::vector<double> force_decm, force_lammps;        // backstop normal force [N]
  std::vector<double> top_decm, top_lammps;            // highest centre + R [m]
  double ans_decm = 0, ans_lammps = 0, ans_fresh = 0;  // ANS at the end [m]
  double rms_disp_decm = 0;                            // RMS element displacement in DECM [m]
  double rms_diff_lammps = 0, rms_diff_fresh = 0;      // RMS difference of the end positions from DECM's [m]
  double force_diff_lammps = 0, force_diff_fresh = 0;  // mean |F - F_decm| / mean F_decm over the samples
  double decm_s = 0, lammps_s = 0;                     // wall time of the runs [s]
};
ShortCompression compare_short_compression(const World& settled, const std::string& dir, double convergence_m,
                                           int samples);

}  // namespace decm::app
