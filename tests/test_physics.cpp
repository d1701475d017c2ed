// The DEM against analytic answers: impacts, friction, rolling, balances, drift.
// Each test states its tolerance; the numbers it checks come from the formulas in the
// comments, not from earlier runs.
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "tests/scenes.h"

using namespace decm;
using namespace decm::test;

namespace {

// Linear spring-dashpot whose contact ends when the force (not the overlap) reaches
// zero, as ours does (no attraction): delta = v0/w e^{-bt} sin wt, b = c/2m, w^2 = w0^2 - b^2;
// F = 0 when tan wt = -2bw/(w0^2 - 2b^2) (Schwager & Poeschel 2007).
struct Impact {
  double duration, restitution;
};
Impact spring_dashpot(double k, double c, double m_eff) {
  const double w0 = std::sqrt(k / m_eff), b = c / (2 * m_eff), w = std::sqrt(w0 * w0 - b * b);
  const double tc = (std::numbers::pi - std::atan(2 * b * w / (w0 * w0 - 2 * b * b))) / w;
  const double e = -std::exp(-b * tc) * (std::cos(w * tc) - b / w * std::sin(w * tc));
  return {tc, e};
}

// The paper's scheme (Euler velocity, trapezoid position) multiplies the energy of an
// oscillator by 1 + (w0 h)^2 / 2 every step (the determinant of its update): over a
// contact of duration tc the rebound speed gains that factor to the power tc / 2h.
// Velocity Verlet has none of it.
double heating(const std::string& integ, double k, double m_eff, double h, double tc) {
  if (integ != "paper") return 1.0;
  const double wh = std::sqrt(k / m_eff) * h;
  return std::pow(1.0 + 0.5 * wh * wh, tc / (2.0 * h));
}

}  // namespace

TEST_CASE("head-on impact of two discs: duration and restitution of the spring-dashpot", "[physics][impact]") {
  for (const char* integ : {"paper", "verlet"}) {
    Config c = bare_config();
    c.time.integrator = integ;
    const double R = 38, m = element_mass(c, R);
    World w(c, pack_of({{0, 500, R}, {2 * R + 0.5, 500, R}}));
    auto& s = testing::particles(w);
    s.vx[0] = 1.0;
    s.vx[1] = -1.0;
    std::int64_t in_contact = 0;
    for (int k = 0; k < 4000; ++k) {
      w.step();
      if (testing::contacts(w).pairs.size() > 0 && testing::contacts(w).pairs.fx(0) != 0.0) ++in_contact;
    }
    const double e = (s.vx[1] - s.vx[0]) / 2.0;
    const double c_pair = 2 * c.material.damping * std::sqrt(c.material.kn_N_m * m);
    const Impact th = spring_dashpot(c.material.kn_N_m, c_pair, m / 2);
    INFO(integ << ": e " << e << " vs " << th.restitution << ", duration " << in_contact * w.dt_s() << " vs "
               << th.duration);
    CHECK(e == Approx(th.restitution * heating(integ, c.material.kn_N_m, m / 2, w.dt_s(), th.duration))
                   .epsilon(0.002));                                    // 0.2 %
    CHECK(in_contact * w.dt_s() == Approx(th.duration).epsilon(0.01));  // 1 % (about 220 steps)
    CHECK(std::abs(s.vy[0]) < 1e-12);                                   // head-on stays head-on
  }
}

TEST_CASE("impact on the base: duration and restitution with the wall's dashpot", "[physics][impact][wall]") {
  for (const char* integ : {"paper", "verlet"}) {
    Config c = bare_config();
    c.base.enabled = true;
    c.time.integrator = integ;
    const double R = 38, m = element_mass(c, R);
    World w(c, pack_of({{0, R + 0.5, R}}));
    auto& s = testing::particles(w);
    s.vy[0] = -1.0;
    std::int64_t in_contact = 0;
    for (int k = 0; k < 4000; ++k) {
      w.step();
      if (s.y[0] < R && s.fy[0] != 0.0) ++in_contact;
    }
    const double c_wall = 2 * c.material.damping * std::sqrt(c.material.kn_N_m * m);
    const Impact th = spring_dashpot(c.material.kn_N_m, c_wall, m);
    INFO(integ << ": e " << s.vy[0] << " vs " << th.restitution);
    CHECK(s.vy[0] ==
          Approx(th.restitution * heating(integ, c.material.kn_N_m, m, w.dt_s(), th.duration)).epsilon(0.002));
    CHECK(in_contact * w.dt_s() == Approx(th.duration).epsilon(0.01));
    // with zeta = 0.01 this is 0.969, the LAMMPS peer's wall value (its contact ends at
    // zero overlap, ours when the force vanishes: 0.3 % apart)
    CHECK(th.restitution == Approx(0.96907).epsilon(0.005));
  }
}

TEST_CASE("oblique impact that slides: tangential impulse is mu times the normal one", "[physics][friction]") {
  Config c = bare_config();
  c.base.enabled = true;
  c.base.mu = 0.1;
  const double R = 38;
  World w(c, pack_of({{0, R + 0.2, R}}));
  auto& s = testing::particles(w);
  const double vn0 = 1.0, vt0 = 2.0;
  s.vy[0] = -vn0;
  s.vx[0] = vt0;
  for (int k = 0; k < 3000; ++k) w.step();
  const double e = s.vy[0] / vn0;
  const double jn = (1 + e) * vn0;  // normal impulse per unit mass
  // slides throughout (vt0 is far above what mu can stop): dvx = -mu jn, dw = -2 mu jn / R
  CHECK(s.vx[0] == Approx(vt0 - 0.1 * jn).epsilon(1e-3));
  CHECK(s.w[0] == Approx(-2.0 * 0.1 * jn / R).epsilon(3e-3));  // lever R - overlap: 0.1 %
}

TEST_CASE("oblique impact that sticks: the shear spring throws the contact point back", "[physics][friction]") {
  Config c = bare_config();
  c.base.enabled = true;
  c.base.mu = 10.0;
  c.material.damping = 0.0;
  c.time.integrator = "verlet";
  const double R = 38;
  World w(c, pack_of({{0, R + 0.2, R}}));
  auto& s = testing::particles(w);
  const double vn0 = 1.0, u0 = 0.3;
  s.vy[0] = -vn0;
  s.vx[0] = u0;
  for (int k = 0; k < 3000; ++k) w.step();
  const double u = s.vx[0] + s.w[0] * R;  // contact point velocity after
  // Coulomb friction alone would stop the contact point (u = 0) and roll. A stuck
  // tangential spring (translation and rotation: effective mass m/3, frequency
  // sqrt(3 ks/m)) oscillates for the normal contact time pi sqrt(m/kn):
  // u = u0 cos(sqrt(3 ks/kn) pi) = 0.666 u0, less what slips as the contact unloads.
  CHECK(u / u0 == Approx(std::cos(std::sqrt(3.0) * std::numbers::pi)).epsilon(0.04));
  CHECK(s.vy[0] == Approx(1.0).epsilon(2e-3));  // no damping: elastic
}

TEST_CASE("a disc launched without spin rolls at 2/3 of its speed after v0/(3 mu g)", "[physics][rolling]") {
  for (const char* integ : {"paper", "verlet"}) {
    Config c = bare_config();
    c.base.enabled = true;
    c.base.mu = 0.3;
    c.time.gravity_m_s2 = 9.8;
    c.time.integrator = integ;
    const double R = 38, m = element_mass(c, R);
    const double eq = R - m * 9.8 / c.material.kn_N_m;  // resting height
    World w(c, pack_of({{0, eq, R}}));
    auto& s = testing::particles(w);
    const double v0 = 2.0;
    s.vx[0] = v0;
    const double t_roll = v0 / (3 * 0.3 * 9.8);
    double t_found = -1;
    // once it sticks, the shear spring (loaded to mu m g) rocks the disc about the
    // rolling speed with period 2 pi / sqrt(3 ks / m); run until the dashpot has damped it
    for (int k = 0; k < 20000; ++k) {
      w.step();
      const double slip = s.vx[0] + s.w[0] * s.y[0];  // lever arm: centre to the base
      if (t_found < 0 && std::abs(slip) < 1e-3 * v0) t_found = (k + 1) * w.dt_s();
    }
    INFO(integ);
    CHECK(t_found == Approx(t_roll).epsilon(0.01));           // 1 %
    CHECK(s.vx[0] == Approx(2.0 / 3.0 * v0).epsilon(0.002));  // 0.2 %
    CHECK(std::abs(s.vy[0]) < 1e-4);
  }
}

TEST_CASE("momentum is conserved in a free cloud of colliding discs", "[physics][balance]") {
  Config c = bare_config();
  Pack p;
  Rng rng(7);
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b) {
      p.x.push_back(a * 80.0 + 5 * rng.uniform());
      p.y.push_back(b * 80.0 + 5 * rng.uniform());
      p.r.push_back(30 + 8 * rng.uniform());
      p.layer.push_back(0);
    }
  World w(c, p);
  auto& s = testing::particles(w);
  for (std::size_t k = 0; k < s.n; ++k) {
    s.vx[k] = 4 * (rng.uniform() - 0.5);
    s.vy[k] = 4 * (rng.uniform() - 0.5);
    s.w[k] = 0.05 * (rng.uniform() - 0.5);
  }
  auto momentum = [&](double& px, double& py, double& L, double& scale) {
    px = py = L = scale = 0;
    for (std::size_t k = 0; k < s.n; ++k) {
      px += s.mass[k] * s.vx[k];
      py += s.mass[k] * s.vy[k];
      L += s.mass[k] * (s.x[k] * s.vy[k] - s.y[k] * s.vx[k]) + s.w[k] / s.inv_i[k];
      scale += s.mass[k] * std::hypot(s.vx[k], s.vy[k]);
    }
  };
  double px0, py0, L0, sc0;
  momentum(px0, py0, L0, sc0);
  std::int64_t contacts = 0;
  for (int k = 0; k < 20000; ++k) {
    w.step();
    if (k % 100 == 0) contacts += static_cast<std::int64_t>(w.metrics().contacts_per_element * double(s.n));
  }
  double px, py, L, sc;
  momentum(px, py, L, sc);
  REQUIRE(contacts > 50);  // they did collide
  CHECK(std::abs(px - px0) < 1e-12 * sc0);
  CHECK(std::abs(py - py0) < 1e-12 * sc0);
  CHECK(std::abs(L - L0) < 1e-6 * std::abs(sc0 * 500));  // angular: to O(dt^2) of the position update
}

TEST_CASE("energy with no damping and no friction: Verlet holds it, the paper's scheme heats", "[physics][energy]") {
  // one disc resting on the base, oscillating vertically: omega = sqrt(k/m), h = dt
  for (const char* integ : {"paper", "verlet"}) {
    Config c = bare_config();
    c.base.enabled = true;
    c.base.mu = 0;
    c.material.damping = 0;
    c.time.gravity_m_s2 = 9.8;
    c.time.integrator = integ;
    const double R = 38, m = element_mass(c, R), k = c.material.kn_N_m;
    const double eq = R - m * 9.8 / k;
    World w(c, pack_of({{0, eq - 0.001, R}}));
    auto& s = testing::particles(w);
    auto e_osc = [&] { return 0.5 * m * s.vy[0] * s.vy[0] + 0.5 * k * (s.y[0] - eq) * (s.y[0] - eq); };
    const double e0 = e_osc();
    const int steps = 20000;
    double e_max = 0;
    for (int q = 0; q < steps; ++q) {
      w.step();
      if (q >= steps - 700) e_max = std::max(e_max, e_osc());  // over more than a period
    }
    const double oh = w.dt_s() * std::sqrt(k / m);
    INFO(integ << ": energy ratio " << e_max / e0);
    if (std::string(integ) == "verlet") {
      CHECK(e_max / e0 == Approx(1.0).epsilon(2e-4));
    } else {
      // per step the determinant of the update is 1 + (omega h)^2 / 2 (numerical heating)
      CHECK(e_max / e0 == Approx(std::pow(1 + 0.5 * oh * oh, steps)).epsilon(0.02));
    }
  }
}

TEST_CASE("free cloud energy: frictionless and undamped, Verlet drifts by less than 1e-4", "[physics][energy]") {
  Config c = bare_config();
  c.material.damping = 0;
  c.material.mu = 0;
  c.time.integrator = "verlet";
  Pack p;
  Rng rng(3);
  for (int a = 0; a < 5; ++a)
    for (int b = 0; b < 5; ++b) {
      p.x.push_back(a * 78.0);
      p.y.push_back(b * 78.0);
      p.r.push_back(38);
      p.layer.push_back(0);
    }
  World w(c, p);
  auto& s = testing::particles(w);
  for (std::size_t k = 0; k < s.n; ++k) {
    s.vx[k] = 2 * (rng.uniform() - 0.5);
    s.vy[k] = 2 * (rng.uniform() - 0.5);
  }
  const double e0 = w.metrics().kinetic_energy_J;
  double worst = 0;
  for (int q = 0; q < 10000; ++q) {
    w.step();
    if (q % 50 == 0) {
      const Metrics mm = w.metrics();
      worst = std::max(worst, std::abs(mm.kinetic_energy_J + mm.elastic_energy_J - e0));
    }
  }
  CHECK(worst / e0 < 1e-4);
}
