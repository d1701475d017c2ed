#pragma once
// Config: one experiment, completely, as plain data. Made by engine/preset.cpp from a
// TOML preset (plus --set overrides); read by the World when it is built. Units SI, per
// metre of thickness (2-D).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace decm {

struct PackConfig {
  double radius_m = 38.0;         // disc radius R [m]
  double density_kg_m2 = 2500.0;  // areal density rho [kg/m^2]; mass = rho pi R^2
  int rows = 15;                  // layers of the triangular lattice
  int bottom_row = 600;           // discs in the bottom row; rows alternate n, n-1
  std::vector<int> layer_steps;   // Fig. 17: rows per equal-width segment, left to right
  double length_m = 0;            // length between left wall and backstop (0: 2 R bottom_row)
  double perturbation = 0.0;      // random displacement of each disc, fraction of R
  double radius_spread = 0.0;     // random relative radius variation (0: one size)
  std::uint64_t seed = 1;         // for perturbation and radius spread
};

struct MaterialConfig {
  double kn_N_m = 1e10;     // normal stiffness [N/m]
  double ks_N_m = 1e10;     // shear stiffness [N/m]
  double mu = 0.5;          // inter-element friction mu_e
  double cohesion_N = 0.0;  // inter-element cohesion c [N]
  double damping = 0.01;    // contact dashpots, fraction of critical 2 sqrt(k m)
};

// One rigid wall. A wall acts like a contact neighbour moving with the wall's velocity.
struct WallConfig {
  bool enabled = true;
  double mu = 0.5;  // element-wall friction
  double cohesion_N = 0.0;
};

struct BackstopConfig {
  // exactly one of these is set in a preset; resolved into speed_m_s by the World
  double strain_per_step = 0.0;  // delta epsilon per step, relative to L0
  double step_m = 0.0;           // displacement per step [m]
  double speed_m_s = 0.0;        // [m/s]
  double shortening = 0.5;       // total shortening, fraction of L0
  // Start-up: the speed rises from rest to full along a half cosine,
  // v(t) = v (1 - cos(pi t / T)) / 2 for t < T, while the backstop moves ramp_m; after it
  // the backstop lags a backstop that jumped to full speed by ramp_m [m] (0: a jump).
  double ramp_m = 0.0;
  // The backstop's foot: a quarter circle of this radius joining the base to the backstop
  // and moving with it (0: the sharp corner of two planes). In a sharp corner an element
  // touching both walls is held by friction on both (locked for mu >= 1 on both) and the
  // bottom row, pushed straight into it, can only be bulldozed along the base; the
  // rounded foot turns it up the backstop (docs/PHYSICS.md, "The corner").
  double foot_radius_m = 0.0;
};

// The shear box of Fig. 1b: a constant stress on the elements at the top, and a right
// wall whose upper part moves left. When enabled the backstop is replaced by it.
struct ShearBoxConfig {
  bool enabled = false;
  double top_stress_Pa = 1e6;  // on elements reaching above the top plate
  double split_height = 0.5;   // where the right wall is cut, fraction of pack height
  double strain = 0.2;         // total displacement of the upper wall / length
};

struct TimeConfig {
  double dt_over_period = 0.01 / 6.283185307179586;  // dt / (2 pi sqrt(m/k))
  std::string integrator = "paper";                  // "paper" (A8-A13) or "verlet"
  double gravity_m_s2 = 9.80;
};

struct SettleConfig {
  bool enabled = true;        // false: compression starts from the packed state
  double force_ratio = 0.01;  // settled when max |net force| < this * weight
  double damping = 0.15;      // extra global damping while settling, fraction of
                              // sqrt(k/m) [-]; removed for compression
  std::int64_t max_steps = 400000;
  std::int64_t check_every = 200;
};

struct OutputConfig {
  double metrics_every_m = 91.2;     // convergence between metrics rows [m]
  double stage_every_m = 182.4;      // convergence between stage records [m]
  double checkpoint_every_s = 60.0;  // wall-clock time between snapshots [s]
  double shift_interval_m = 1824.0;  // live shift/uplift interval [m] (paper: ~1.8 km)
  // convergence over which metrics.csv takes uplift (mode) and shift (faults) [m];
  // 0: 4 x metrics_every_m (load_preset writes the resolved value)
  double measure_interval_m = 0.0;
};

struct Config {
  std::string name;    // preset name (file stem)
  std::string source;  // the preset file it came from
  std::string description;
  PackConfig pack;
  MaterialConfig material;
  WallConfig base, left, backstop;
  BackstopConfig motion;
  ShearBoxConfig shear_box;
  TimeConfig time;
  SettleConfig settle;
  OutputConfig output;
};

// The largest stable time step of the integrator for a pack of these elements [s]; the
// preset loader refuses a larger one (exit 2) and the World reports dt against it.
// - Velocity Verlet (central differences) is stable while dt < (2 / omega_max)
//   (sqrt(1 + z^2) - z), z the damping ratio of the fastest mode. In a pack that mode is
//   not a single contact's (omega^2 = 6 ks/m, translation and rotation of a pair) but
//   the spin of an element with six contacts (the most an element of equal discs has),
//   all turning one way: each contact slips by R (theta_i + theta_j), so omega^2 =
//   4 * 6 * ks / m; translation is bounded (Gershgorin) by 2 * 3 (kn + ks) / m. The
//   contact dashpots are stiffness-proportional, so that mode's damping ratio is
//   zeta omega_max / omega_0, and the settling drag adds gamma / (2 omega_max).
//   Measured (docs/PERFORMANCE.md, "Hard cases"): just above this limit the classroom
//   pack buzzes under the settling drag and never settles.
// - The paper's scheme (A8-A13) multiplies an oscillator's energy by
//   1 - 2 zeta omega dt + (omega dt)^2 / 2 per step: with dashpots of a fixed fraction
//   zeta of critical it is stable only while dt < 4 zeta sqrt(m/k) for every mode of the
//   pack (= 2 c/k), and never without damping.
// m is the mass of the smallest element (radius_spread shrinks radii by up to that
// fraction).
inline double stability_limit_s(const Config& c) {
  const double r_min = c.pack.radius_m * (1.0 - std::clamp(c.pack.radius_spread, 0.0, 1.0));
  const double m = c.pack.density_kg_m2 * 3.141592653589793 * r_min * r_min;
  const double kn = c.material.kn_N_m, ks = c.material.ks_N_m, k = std::max(kn, ks);
  const double omega = std::sqrt(std::max(24.0 * ks, 6.0 * (kn + ks)) / m);
  const double z = c.material.damping * omega / std::sqrt(k / m) +
                   (c.settle.enabled ? c.settle.damping * std::sqrt(kn / m) / (2.0 * omega) : 0.0);
  const double verlet = 2.0 / omega * (std::sqrt(1.0 + z * z) - z);
  if (c.time.integrator == "verlet") return verlet;
  return std::min(verlet, 4.0 * c.material.damping * std::sqrt(m / k));
}

}  // namespace decm
