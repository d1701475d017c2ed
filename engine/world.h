#pragma once
// World: the DEM of the paper's Appendix A. Owns all element, contact and wall state.
// One thread drives it (step() is not re-entrant); inside a step the phases run on
// the World's own team of threads (engine/parallel/scheduler.h) in a fixed partition,
// so the result is bitwise the same for any thread count. Everything else here is const and may be called between steps by the
// thread that steps it.
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/config.h"
#include "engine/frame.h"
#include "engine/run_clock.h"
#include "engine/step_profile.h"
#include "engine/wedge.h"

namespace decm {

struct TestingAccess;

// Raised by step() when the run goes unstable (NaN, runaway speed, overlap beyond the
// limit); the message says what, when and where. The World is then not to be stepped.
struct Unstable : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Diagnostics at one instant (a metrics.csv row). Computed on request, never per step.
struct Metrics {
  static constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();
  std::int64_t step = 0;
  double time_s = 0, convergence_m = 0;
  double max_height_m = 0, ans_m = 0, surface_slope_deg = 0;
  double kinetic_energy_J = 0, potential_energy_J = 0, elastic_energy_J = 0;
  double backstop_work_J = 0, friction_dissipation_J = 0, damping_dissipation_J = 0;
  double energy_residual_J = 0;  // E(now) - E(start) - work in + dissipated
  double base_force_N = 0, weight_N = 0, backstop_force_N = 0;
  double max_overlap_ratio = 0;   // largest overlap / smaller radius
  double mean_overlap_ratio = 0;  // mean of overlap / smaller radius over the contacts now
                                  // (elements and walls): how far the pack is from rigid
  double contacts_per_element = 0;
  double max_force_ratio = 0;  // max |net force| / weight of that element
  double toe_x_m = 0;          // leftmost point where the surface rises above h0 [m]
  // the wedge (engine/wedge.h): its shape now, and where it uplifted over the measure
  // interval (the last output.measure_interval_m of convergence)
  double h0_m = 0;                     // initial pack height [m]
  double h1_m = 0;                     // crest above h0 [m]
  double crest_x_m = 0;                // x of the crest [m]
  double x_w_m = 0;                    // width of the uplifting zone, from the backstop [m]
  double x_t_m = 0;                    // width of the wedge that does not uplift [m]
  double uplift_x_m = 0;               // uplift-weighted mean x of the positive uplift [m]
  int mode = 0;                        // 1 frontal accretion, 2 underthrusting, 0 undetermined
  double mub_crit_eq12 = 0;            // critical basal friction, eq. (12) (NaN if undefined)
  double mub_crit_eq19 = 0;            // critical basal friction, eq. (19) (NaN if undefined)
  int mode_predicted = 0;              // 2 if mu_b > mub_crit_eq19, 1 if not, 0 if undefined
  double measure_interval_used_m = 0;  // convergence since the reference measured from [m]
  // friction_dissipation_J split by where it was dissipated [J]
  double basal_friction_J = 0, internal_friction_J = 0, wall_friction_J = 0;
  // How quasi-static the compression is (NaN while settling, or where undefined):
  // - ke_ratio: the kinetic energy over the potential energy gained since compression
  //   began, the paper's criterion (section 2.2: under 1 %), in the frame of the base (the
  //   incoming plate's), so the wedge's translation with the backstop counts;
  // - fluct_ke_ratio: the same for each element's velocity relative to the mean velocity
  //   of it and its contacts (walls with their own; an element touching nothing counts
  //   whole): the vibration, the fast slip and the flights, without the smooth flow;
  // - inertial_number: I = strain rate x d x sqrt(rho / P) of the wedge from the toe to
  //   the backstop (at least h0 wide): strain rate = backstop speed now / that width, d the
  //   mean element diameter, rho the elements' density, P wedge_pressure_Pa, the mean
  //   pressure of its elements from their contacts' normal forces (virial). Granular
  //   flow is quasi-static well below 1e-3.
  double ke_ratio = kNoValue, fluct_ke_ratio = kNoValue, inertial_number = kNoValue, wedge_pressure_Pa = kNoValue;
  // shear box only: stresses on the mid plane (the right wall's cut), as in Fig. 3
  double shear_strain = 0;  // upper wall displacement / box length
  double mid_shear_stress_Pa = 0, mid_normal_stress_Pa = 0, bulk_friction = 0;
};

class World {
 public:
  explicit World(const Config& c);  // builds the pack; throws ConfigError if it cannot
  // A world of given elements (positions, radii, layers in `pack`) instead of the
  // config's lattice: for tests and hand-made scenes.
  World(const Config& c, const struct Pack& pack);
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;

  const Config& config() const;
  Phase phase() const;
  std::size_t size() const;
  double dt_s() const;
  double speed_m_s() const;           // backstop speed
  double length0_m() const;           // L0 [m]
  double height0_m() const;           // initial pack height [m]
  double element_mass_kg() const;     // mass of an element of radius R
  double stability_limit_s() const;   // single-contact limit of the integrator [s]
  std::int64_t step_count() const;    // compression steps done
  std::int64_t settle_steps() const;  // steps spent settling
  std::int64_t total_steps() const;   // compression steps for the full shortening
  double convergence_m() const;

  // Advances by one step (settling until settled, then compression). Returns the phase
  // after the step.
  Phase step();
  // Runs n steps or until Done. Returns the steps done.
  std::int64_t run(std::int64_t n);
  // Runs at most n steps while the pack settles (the last one the step that ends
  // settling): run()'s steps, stopped where the phase changes. Returns the steps done.
  std::int64_t settle(std::int64_t n);

  Metrics metrics() const;
  // The output cadence: a metrics row every this many compression steps
  // (output.metrics_every_m of convergence, at least 1).
  std::int64_t metrics_every_steps() const;
  // From now on, the World keeps the positions at every output row (each
  // metrics_every_steps()-th compression step) as references for uplift and neighbour
  // shift over the measure interval; compression starts with one in any case. `decm run`
  // and the viewer switch it on. Off by default, and after load(): a World stepped for
  // itself (tests, benchmarks) keeps only the start's reference, the state its golden
  // hashes hold.
  void keep_measure_references(bool on = true);
  // The reference metrics() measures the interval from (nullptr: none yet), and the
  // interval asked for [m] (output.measure_interval_m, or 4 x metrics_every_m).
  const MeasureTracker::Reference* measure_reference() const;
  double measure_interval_m() const;
  // A frame with positions, radii, walls and speed/force fields; shift and uplift empty.
  std::shared_ptr<Frame> make_frame() const;
  const StepProfile& profile() const;
  // The pair kernel alone (decm bench --kernel): `reps` passes over the current pairs,
  // split in equal ranges over `threads` threads, each thread timing its own range. The
  // kernel writes into copies of the shear springs, tallies and force slots, so the
  // World is left as it was. With private_copies each thread makes its own copies of
  // every array the kernel reads or writes; otherwise all threads work in one set, as
  // a step does. Returns each thread's time per pair [ns].
  std::vector<double> time_pair_kernel(int threads, int reps, bool private_copies);

  // Read-only views for diagnostics and the viewer's element inspector.
  const std::vector<double>& x() const;       // [m]
  const std::vector<double>& y() const;       // [m]
  const std::vector<double>& radius() const;  // [m]
  const std::vector<double>& vx() const;      // [m/s]
  const std::vector<double>& vy() const;      // [m/s]
  const std::vector<double>& spin() const;    // [rad/s]
  std::size_t pair_count() const;             // neighbour pairs listed now
  std::size_t state_bytes() const;            // held by the state's arrays (their capacity)
  // Settling steps taken with the extra damping (settle.damping), the rest without it.
  std::int64_t damped_settle_steps() const;

  // Between steps, for initial conditions and comparisons:
  // element i's velocity [m/s] and spin [rad/s];
  void set_velocity(std::size_t i, double vx_m_s, double vy_m_s, double spin_rad_s);
  // every contact's shear spring (pairs and walls) back to zero: a run without history;
  void clear_shear_history();
  // the end of settling now, whether or not the pack has settled (no effect once
  // compressing): compression starts from the state as it is.
  void begin_compression();
  // contacts of element i: (other element or -1-wall index, normal force, shear force)
  struct ContactInfo {
    std::int32_t other;
    double fn_N, fs_N;
  };
  std::vector<ContactInfo> contacts_of(std::size_t i) const;

  // Complete state, for checkpoints: bitwise resume.
  void save(const std::string& path) const;                     // atomic (write, fsync, rename)
  static World load(const std::string& path, const Config& c);  // throws std::runtime_error
  std::uint64_t state_hash() const;

  // The state, as its parts (engine/world_impl.h): private to engine/*.cpp; tests and
  // tools reach the parts through engine/testing.h.
  struct Impl;

 private:
  friend struct TestingAccess;
  std::int64_t run_steps(std::int64_t n, bool settling_only);  // run() and settle()
  std::unique_ptr<Impl> impl_;
  explicit World(std::unique_ptr<Impl> p);
};

}  // namespace decm
