// How quasi-static a compression is, and how the backstop starts: the kinetic-energy
// ratios and the inertial number of Metrics against hand-made states with known answers,
// and the backstop's start-up ramp against its closed form.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "tests/scenes.h"

using namespace decm;
using namespace decm::test;

namespace {
// Table 1's material, the walls that `walls` names, compression from the start (no
// settling), and a backstop at `speed` with a start-up over `ramp_m`.
Config compressing(double speed, double ramp_m = 0) {
  Config c = bare_config();
  c.motion.speed_m_s = speed;
  c.motion.ramp_m = ramp_m;
  c.motion.shortening = 0.5;
  return c;
}
}  // namespace

TEST_CASE("the backstop's start-up follows the half-cosine ramp and then lags by ramp_m", "[quasistatic][ramp]") {
  // One disc far from every wall, so that nothing but the clock moves the backstop.
  for (const char* integrator : {"paper", "verlet"}) {
    Config c = compressing(50.0, 20.0);
    c.backstop.enabled = true;
    c.time.integrator = integrator;
    Pack p = pack_of({{100, 100, 38}});
    p.length_m = 2000;
    p.height_m = 200;
    World w(c, p);
    const double v = 50.0, T = 2 * 20.0 / v, dt = w.dt_s();
    // the exact travel of a half-cosine rise: v (t/2 - T/(2 pi) sin(pi t / T)) for t < T
    const auto travel = [&](double t) {
      return t < T ? v * (0.5 * t - T / (2 * std::numbers::pi) * std::sin(std::numbers::pi * t / T)) : v * (t - 0.5 * T);
    };
    INFO(integrator);
    for (std::int64_t k = 0; k < 400; ++k) {
      w.step();
      const double t = double(w.step_count()) * dt;
      REQUIRE(w.convergence_m() == Approx(travel(t)).margin(1e-9));
    }
    // the backstop ends at the shortening: the ramp's 20 m lag is made up at the end
    CHECK(w.total_steps() == static_cast<std::int64_t>(std::ceil((0.5 * 2000 + 20.0) / (v * dt) - 1e-9)));
    CHECK(travel(double(w.total_steps()) * dt) == Approx(1000.0).margin(v * dt));
  }
}

TEST_CASE("without a ramp the backstop moves at full speed from the first step", "[quasistatic][ramp]") {
  Config c = compressing(50.0);
  c.backstop.enabled = true;
  Pack p = pack_of({{100, 100, 38}});
  p.length_m = 2000;
  p.height_m = 200;
  World w(c, p);
  w.step();
  CHECK(w.convergence_m() == 50.0 * w.dt_s());  // to the bit
  w.run(9);
  CHECK(w.convergence_m() == Approx(50.0 * 10 * w.dt_s()).epsilon(1e-14));
}

TEST_CASE("a ramped backstop's work closes the energy budget of a compression", "[quasistatic][ramp][energy]") {
  // If the walls' contacts saw the full speed while the wall moved at the ramp's, the work
  // the backstop did would not be what the pack received.
  Config c = small_wedge(5, 60);
  c.motion.step_m = 0.02;
  c.motion.ramp_m = 40.0;  // a ramp over most of the run
  World w(c);
  while (w.phase() == Phase::Settling) w.step();
  w.run(4000);
  const Metrics m = w.metrics();
  INFO("work " << m.backstop_work_J << " residual " << m.energy_residual_J);
  REQUIRE(m.convergence_m < 40.0);
  REQUIRE(m.backstop_work_J > 0);
  CHECK(std::abs(m.energy_residual_J) < 0.02 * m.backstop_work_J);
}

TEST_CASE("the kinetic-energy ratio is the kinetic energy over the potential energy gained", "[quasistatic][ke]") {
  // A disc thrown up in free flight: both energies are known at every step.
  Config c = compressing(0.0);
  c.time.gravity_m_s2 = 9.8;
  c.time.integrator = "verlet";
  World w(c, pack_of({{100, 100, 38}}));
  testing::particles(w).vy[0] = 10.0;
  w.run(200);
  const Metrics m = w.metrics();
  const double vy = testing::particles(w).vy[0], rise = w.y()[0] - 100.0;
  REQUIRE(rise > 0);
  CHECK(m.ke_ratio == Approx(0.5 * vy * vy / (9.8 * rise)).epsilon(1e-9));
  // one disc touching nothing, in flight: all of its motion counts
  CHECK(m.fluct_ke_ratio == Approx(m.ke_ratio).epsilon(1e-12));
}

TEST_CASE("the fluctuating kinetic energy is that of the motion relative to the contacts' mean",
          "[quasistatic][ke]") {
  Config c = compressing(0.0);
  c.time.gravity_m_s2 = 9.8;
  // two discs touching, raised 10 m above where compression started
  World w(c, pack_of({{100, 100, 38}, {175.9, 100, 38}}));
  auto& s = testing::particles(w);
  s.y[0] += 10.0, s.y[1] += 10.0;
  const double m = s.mass[0], pe = 2 * m * 9.8 * 10.0;
  SECTION("moving together: no fluctuation") {
    s.vx[0] = s.vx[1] = 3.0;
    const Metrics mt = w.metrics();
    CHECK(mt.ke_ratio == Approx(2 * 0.5 * m * 9.0 / pe).epsilon(1e-12));
    CHECK(mt.fluct_ke_ratio == Approx(0.0).margin(1e-15));
  }
  SECTION("moving apart: all of it") {
    s.vx[0] = -3.0, s.vx[1] = 3.0;
    const Metrics mt = w.metrics();
    CHECK(mt.fluct_ke_ratio == Approx(mt.ke_ratio).epsilon(1e-12));
  }
  SECTION("one at rest and one moving: each deviates by half the difference") {
    s.vx[1] = 4.0;
    const Metrics mt = w.metrics();
    CHECK(mt.ke_ratio == Approx(0.5 * m * 16.0 / pe).epsilon(1e-12));
    CHECK(mt.fluct_ke_ratio == Approx(2 * 0.5 * m * 4.0 / pe).epsilon(1e-12));
  }
}

TEST_CASE("the wedge's pressure is its contacts' virial over its area; the inertial number follows",
          "[quasistatic][inertial]") {
  // Two discs of radius R squeezed in a row between the left wall and the backstop, every
  // contact a mm deep: force kn * delta at each, branch R - delta to a wall and R - delta/2
  // to the other disc. The wedge is at least h0 = 2R wide, so it holds the disc next to
  // the backstop only (centre 3R - 2 delta from the left wall, the backstop at 4R - 3 delta).
  const double R = 38, delta = 1e-3, v = 10.0;
  Config c = compressing(v);
  c.left.enabled = c.backstop.enabled = true;
  Pack p = pack_of({{R - delta, R, R}, {3 * R - 2 * delta, R, R}});  // no higher than h0: no toe
  p.length_m = 4 * R - 3 * delta;
  p.height_m = 2 * R;
  World w(c, p);
  const Metrics m = w.metrics();
  const double kn = c.material.kn_N_m, f = kn * delta;
  const double area = std::numbers::pi * R * R / (std::numbers::pi / (2 * std::sqrt(3.0)));
  const double pressure = (f * (R - delta) + f * (R - 0.5 * delta)) / (2 * area);
  CHECK(m.wedge_pressure_Pa == Approx(pressure).epsilon(1e-9));
  const double rate = v / (2 * R);
  CHECK(m.inertial_number == Approx(rate * 2 * R * std::sqrt(c.pack.density_kg_m2 / pressure)).epsilon(1e-9));
}

TEST_CASE("while the pack settles there is no quasi-static measure", "[quasistatic]") {
  Config c = small_wedge(3, 20);
  World w(c);
  w.step();
  REQUIRE(w.phase() == Phase::Settling);
  const Metrics m = w.metrics();
  CHECK(std::isnan(m.ke_ratio));
  CHECK(std::isnan(m.fluct_ke_ratio));
  CHECK(std::isnan(m.inertial_number));
}
