// Wedge measures (engine/wedge.h) on hand-made surfaces and uplift fields, the paper's
// critical basal friction (eqs 12, 17, 19) against its limits, Dahlen's critical taper,
// the measure-interval references, and the friction split of the World.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>

#include "engine/wedge.h"
#include "tests/scenes.h"

using namespace decm;
using namespace decm::test;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

// A hand-made pack for uplift fields: elements of radius R on a square grid of spacing 2R
// from x = 0 to the backstop, nrows high.
struct GridPack {
  std::vector<double> x, y, r;
};
GridPack grid(double R, double backstop, int nrows) {
  GridPack g;
  for (int j = 0; j < nrows; ++j)
    for (double xc = R; xc < backstop; xc += 2 * R) {
      g.x.push_back(xc);
      g.y.push_back(R + 2 * R * j);
      g.r.push_back(R);
    }
  return g;
}
// uplift u where lo <= x < hi, 0 elsewhere
std::vector<double> block_uplift(const GridPack& g, double lo, double hi, double u) {
  std::vector<double> up(g.x.size(), 0.0);
  for (std::size_t k = 0; k < g.x.size(); ++k)
    if (g.x[k] >= lo && g.x[k] < hi) up[k] = u;
  return up;
}
}  // namespace

TEST_CASE("surface profile and wedge shape of a hand-made 20 degree slope", "[wedge][shape]") {
  // one element per 2 m column; flat at h0 = 10 m left of x = 60 m, then rising at 20 deg
  // to the backstop at 100 m; one element in flight (not resting) high above column 10
  const double R = 1, h0 = 10, xb = 100, ta = std::tan(20 * kDeg);
  std::vector<double> x, y, r;
  std::vector<std::uint8_t> resting;
  for (int c = 0; c < 50; ++c) {
    const double xc = (c + 0.5) * 2 * R;
    const double top = h0 + std::max(0.0, xc - 60) * ta;
    x.push_back(xc);
    y.push_back(top - R);
    r.push_back(R);
    resting.push_back(1);
  }
  x.push_back(21);
  y.push_back(500);
  r.push_back(R);
  resting.push_back(0);
  const SurfaceProfile p = surface_profile(x, y, r, resting, xb, R);
  REQUIRE(p.top_m.size() == 50);
  CHECK(p.top_m[10] == Approx(h0).epsilon(1e-12));  // the element in flight does not count
  const WedgeShape w = wedge_shape(p, h0, R, xb);
  CHECK(w.exists);
  // first column whose top is above h0 + R: centre x > 60 + R / tan 20 = 62.75 -> column 31
  CHECK(w.toe_x_m == Approx(62.0).epsilon(1e-12));
  CHECK(w.crest_x_m == Approx(99.0).epsilon(1e-12));
  CHECK(w.h1_m == Approx(39.0 * ta).epsilon(1e-12));
  CHECK(w.alpha_deg == Approx(20.0).epsilon(1e-9));  // least squares of exact line
  // counting the element in flight would make column 10 the crest
  const WedgeShape all = wedge_shape(surface_profile(x, y, r, {}, xb, R), h0, R, xb);
  CHECK(all.crest_x_m == Approx(21.0).epsilon(1e-12));

  SECTION("a flat pack has no wedge: toe at the backstop, no slope") {
    std::vector<double> yf(50, h0 - R), xf(x.begin(), x.begin() + 50), rf(50, R);
    const WedgeShape f = wedge_shape(surface_profile(xf, yf, rf, {}, xb, R), h0, R, xb);
    CHECK_FALSE(f.exists);
    CHECK(f.toe_x_m == xb);
    CHECK(f.alpha_deg == 0.0);
    CHECK(f.h1_m == Approx(0.0).margin(1e-12));
  }
}

TEST_CASE("growth mode on hand-made uplift fields", "[wedge][mode]") {
  // R = 1 m, pack 10 m high (5 rows), backstop at 100 m, the wedge's toe at 60 m; the
  // interval's convergence D = 10 m asks for h0 D = 100 m^2 of uplifted area
  const double R = 1, h0 = 10, xb = 100, toe = 60, D = 10;
  const GridPack g = grid(R, xb, 5);
  SECTION("a pop-up block ahead of the toe: frontal accretion") {
    const auto up = block_uplift(g, 40, 50, 5.0);  // 10 m wide, up 5 m: 50 m^2
    const GrowthMode m = growth_mode(g.x, up, g.r, toe, xb, h0, R, D);
    CHECK(m.mode == 1);
    CHECK(m.uplift_area_m2 == Approx(50.0).epsilon(1e-9));
    CHECK(m.uplift_x_m == Approx(45.0).epsilon(1e-9));
    CHECK(m.x_w_m == Approx(xb - 41.0).margin(1e-9));  // 10 % of the block lies left of 41 m
    CHECK(m.x_t_m == 0.0);
  }
  SECTION("a pop-up just behind the toe (joined to the wedge) is frontal too") {
    const auto up = block_uplift(g, 58, 68, 5.0);
    CHECK(growth_mode(g.x, up, g.r, toe, xb, h0, R, D).mode == 1);
  }
  SECTION("a pop-up at the left wall, far ahead of the toe: frontal (section 4.2)") {
    const auto up = block_uplift(g, 0, 10, 5.0);
    CHECK(growth_mode(g.x, up, g.r, toe, xb, h0, R, D).mode == 1);
  }
  SECTION("a block rising against the backstop: underthrusting") {
    const auto up = block_uplift(g, 84, 100, 5.0);  // 16 m wide: 80 m^2
    const GrowthMode m = growth_mode(g.x, up, g.r, toe, xb, h0, R, D);
    CHECK(m.mode == 2);
    CHECK(m.uplift_x_m == Approx(92.0).epsilon(1e-9));
    CHECK(m.x_w_m == Approx(xb - 85.6).margin(1e-9));
    CHECK(m.x_t_m == Approx((xb - toe) - (xb - 85.6)).margin(1e-9));
  }
  SECTION("uplift inside the wedge, touching neither toe nor backstop: undetermined") {
    const auto up = block_uplift(g, 72, 80, 8.0);
    const GrowthMode m = growth_mode(g.x, up, g.r, toe, xb, h0, R, D);
    CHECK(m.mode == 0);
    CHECK(m.uplift_x_m == Approx(76.0).epsilon(1e-9));
  }
  SECTION("a field of pure noise below the threshold: undetermined") {
    // +-0.24 R everywhere; over D = 1 m (h0 D = 10 m^2) unclipped it would add up to
    // about 0.06 m x 100 m = 6 m^2, more than the quarter of h0 D the rule asks for
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-0.24 * R, 0.24 * R);
    std::vector<double> up(g.x.size());
    double raw = 0;
    for (auto& v : up) {
      v = u(rng);
      raw += std::max(v, 0.0);
    }
    REQUIRE(raw / 5 * 2 * R > 0.25 * h0 * 1.0);  // the noise itself would pass the area test
    const GrowthMode m = growth_mode(g.x, up, g.r, toe, xb, h0, R, 1.0);
    CHECK(m.mode == 0);
    CHECK(m.uplift_area_m2 == 0.0);
  }
  SECTION("too little uplift for the convergence: undetermined") {
    const auto up = block_uplift(g, 84, 100, 5.0);  // 80 m^2 against h0 D = 1000 m^2
    const GrowthMode m = growth_mode(g.x, up, g.r, toe, xb, h0, R, 100.0);
    CHECK(m.mode == 0);
    CHECK(m.x_w_m == 0.0);
    CHECK(m.x_t_m == Approx(xb - toe));
  }
  SECTION("an empty wedge: no elements, or a flat pack that does not move") {
    CHECK(growth_mode({}, {}, {}, xb, xb, h0, R, D).mode == 0);
    const std::vector<double> none(g.x.size(), 0.0);
    const GrowthMode m = growth_mode(g.x, none, g.r, xb, xb, h0, R, D);
    CHECK(m.mode == 0);
    CHECK(m.x_t_m == 0.0);
    CHECK(growth_mode(g.x, block_uplift(g, 84, 100, 5.0), g.r, toe, xb, h0, R, 0.0).mode == 0);  // no convergence
  }
}

TEST_CASE("critical basal friction, eq. (12): the paper's limits and its 20 degree range", "[wedge][theory]") {
  const double ta = std::tan(20 * kDeg);
  CHECK(mub_crit_eq12(20, 1000, 0) == Approx(1.5 * ta).epsilon(1e-12));  // h1/h0 -> 0
  CHECK(mub_crit_eq12(20, 1000, 1e12) == Approx(ta).epsilon(1e-8));      // h1/h0 -> inf
  CHECK(mub_crit_eq12(20, 1000, 1000) == Approx(ta * 4.0 / 3.0).epsilon(1e-12));
  // "alpha increases to a maximum of about 20 deg ... mu_b^crit varies from about 0.36 to 0.55"
  CHECK(mub_crit_eq12(20, 1000, 1e12) == Approx(0.36).margin(0.005));
  CHECK(mub_crit_eq12(20, 1000, 0) == Approx(0.55).margin(0.005));
  // it decreases as the wedge grows
  double last = 1e9;
  for (double h1 = 0; h1 < 1e4; h1 += 250) {
    const double v = mub_crit_eq12(20, 1000, h1);
    CHECK(v < last);
    last = v;
  }
  CHECK(std::isnan(mub_crit_eq12(20, 0, 100)));
}

TEST_CASE("critical basal friction, eq. (19): equals eq. (12) for x_t = 0 and eq. (17) for consistent input",
          "[wedge][theory]") {
  for (double alpha : {5.0, 12.0, 20.0, 30.0})
    for (double h1 : {10.0, 500.0, 3000.0})
      CHECK(mub_crit_eq19(alpha, 1000, h1, 4000, 0) == Approx(mub_crit_eq12(alpha, 1000, h1)).epsilon(1e-12));
  // eq. (17) in lengths; eq. (19) after tan(alpha) = h1 / (x_w + x_t)
  for (double h1 : {200.0, 1500.0, 4000.0})
    for (double xw : {1000.0, 5000.0})
      for (double xt : {0.0, 700.0, 6000.0}) {
        const double alpha = std::atan(h1 / (xw + xt)) / kDeg;
        INFO("h1 " << h1 << " x_w " << xw << " x_t " << xt);
        CHECK(mub_crit_eq19(alpha, 1000, h1, xw, xt) == Approx(mub_crit_eq17(alpha, 1000, h1, xw, xt)).epsilon(1e-12));
      }
  // large h1/h0 at fixed alpha: (1 + x_t/x_w (1 - x_t tan(alpha)/h1)) tan(alpha)
  const double ta = std::tan(15 * kDeg);
  CHECK(mub_crit_eq19(15, 1, 1e9, 4000, 2000) == Approx((1 + 0.5 * (1 - 2000 * ta / 1e9)) * ta).epsilon(1e-7));
  CHECK(std::isnan(mub_crit_eq19(15, 1000, 500, 0, 100)));  // no uplifting zone
  CHECK(predicted_mode(0.5, mub_crit_eq12(20, 1000, 0)) == 1);
  CHECK(predicted_mode(0.6, mub_crit_eq12(20, 1000, 0)) == 2);
  CHECK(predicted_mode(0.6, std::nan("")) == 0);
}

TEST_CASE("Dahlen's exact critical taper", "[wedge][theory][dahlen]") {
  // the equation, written out here independently of the solver [rad]
  const auto residual = [](double mu, double mub, double alpha_deg, double beta_deg) {
    const double phi = std::atan(mu), phib = std::atan(mub), a = alpha_deg * kDeg;
    const double psib = 0.5 * std::asin(std::sin(phib) / std::sin(phi)) - 0.5 * phib;
    const double psi0 = 0.5 * std::asin(std::sin(a) / std::sin(phi)) - 0.5 * a;
    return a + beta_deg * kDeg - (psib - psi0);
  };
  SECTION("the solution satisfies the equation to 1e-10") {
    for (double mu : {0.3, 0.5, 0.6, 1.0})
      for (double f : {0.05, 0.3, 0.6, 0.9})
        for (double beta : {0.0, 3.0}) {
          const double a = critical_taper_deg(mu, f * mu, beta);
          INFO("mu " << mu << " mu_b " << f * mu << " beta " << beta << " alpha " << a);
          REQUIRE(std::isfinite(a));
          CHECK(std::abs(residual(mu, f * mu, a, beta)) < 1e-10);
        }
  }
  SECTION("small angles: alpha ~ mu_b (1 - sin phi) / (1 + sin phi), within 0.1 %") {
    // linearising both asin terms (Dahlen 1984, the small-taper form with K = 2 sin phi /
    // (1 - sin phi)); the neglected terms are of order (mu_b / sin phi)^2 / 6 ~ 5e-5
    const double mu = 0.6, s = std::sin(std::atan(mu));
    for (double mub : {0.005, 0.01, 0.02}) {
      const double approx = mub * (1 - s) / (1 + s) / kDeg;
      CHECK(critical_taper_deg(mu, mub) == Approx(approx).epsilon(1e-3));
    }
  }
  SECTION("alpha increases with mu_b") {
    double last = -1;
    for (int i = 0; i <= 11; ++i) {
      const double a = critical_taper_deg(0.6, 0.05 * i);
      CHECK(a > last);
      last = a;
    }
    CHECK(critical_taper_deg(0.6, 0.0) == Approx(0.0).margin(1e-12));
  }
  SECTION("by hand: at mu_b = mu, tan(alpha) = sin(phi) cos(phi) / (1 + sin^2(phi))") {
    // psi_b = pi/4 - phi/2, and asin(sin(alpha)/sin(phi)) = pi/2 - phi - alpha gives
    // sin(alpha) = sin(phi) cos(phi + alpha); for phi = 30 deg, alpha = atan(0.4330/1.25)
    const double mu = std::tan(30 * kDeg);
    const double want = std::atan(std::sin(30 * kDeg) * std::cos(30 * kDeg) / 1.25) / kDeg;
    CHECK(want == Approx(19.1066).margin(1e-4));
    CHECK(critical_taper_deg(mu, mu) == Approx(want).epsilon(1e-9));
  }
  SECTION("a base stronger than the wedge: no critical taper (NaN)") {
    CHECK(std::isnan(critical_taper_deg(0.5, 0.6)));
    CHECK(std::isnan(critical_taper_deg(0.0, 0.1)));
    CHECK(std::isnan(critical_taper_deg(0.5, 0.2, 0, 1.0)));
  }
  SECTION("pore pressure lowers the taper") {
    CHECK(critical_taper_deg(0.6, 0.3, 0, 0.4) < critical_taper_deg(0.6, 0.3));
  }
}

TEST_CASE("measure references: the one nearest an interval back, and no more kept than needed", "[wedge][tracker]") {
  MeasureTracker t;
  const std::vector<double> x{1.0}, y0{0.0};
  // a reference every 10 m of convergence (one per metrics row), interval 40 m
  for (int row = 0; row <= 20; ++row) {
    std::vector<double> y{static_cast<double>(row)};
    const MeasureTracker::Reference* r = t.reference(row * 100, row * 10.0, 40.0);
    if (row == 0) {
      CHECK(r == nullptr);  // nothing before the first row
    } else {
      REQUIRE(r != nullptr);
      // the earliest while younger than the interval, then exactly 4 rows back
      CHECK(r->step == std::max(0, row - 4) * 100);
      CHECK(r->y[0] == std::max(0, row - 4));
    }
    t.keep(row * 100, row * 10.0, x, y, 40.0);
    CHECK(t.references().size() <= 5);
  }
  // the same step twice is kept once; the current step is never its own reference
  t.keep(2000, 200.0, x, y0, 40.0);
  const MeasureTracker::Reference* r = t.reference(2000, 200.0, 40.0);
  REQUIRE(r != nullptr);
  CHECK(r->step == 1600);
}

TEST_CASE("a block sliding on the base dissipates mu m g times the slid distance, all of it basal",
          "[wedge][friction]") {
  Config c = bare_config();
  c.base.enabled = true;
  c.base.mu = 0.3;
  c.time.gravity_m_s2 = 9.8;
  const double R = 38, m = element_mass(c, R);
  const double eq = R - m * 9.8 / c.material.kn_N_m;  // resting height
  World w(c, pack_of({{0, eq, R}}));
  auto& s = testing::particles(w);
  s.inv_i[0] = 1e-30;  // a block: practically no rotation, so it slides until it stops
  const double v0 = 2.0;
  s.vx[0] = v0;
  const double x_start = s.x[0];
  // it stops after v0 / (mu g) = 0.68 s = 2,020 steps; then it rocks on the shear spring
  // (amplitude mu m g / ks = 3 mm) until the dashpot has damped it
  w.run(20000);
  const Metrics mt = w.metrics();
  const double slid = s.x[0] - x_start;
  INFO("slid " << slid << " m, basal " << mt.basal_friction_J << " J");
  CHECK(slid == Approx(v0 * v0 / (2 * 0.3 * 9.8)).epsilon(0.01));
  // the shear spring keeps about (mu m g)^2 / (2 ks) of it at the end: 2e-3 of the total
  CHECK(mt.basal_friction_J == Approx(0.3 * m * 9.8 * slid).epsilon(0.005));
  CHECK(mt.basal_friction_J == Approx(0.5 * m * v0 * v0).epsilon(0.005));
  CHECK(mt.internal_friction_J == 0.0);
  CHECK(mt.wall_friction_J == 0.0);
  CHECK(mt.friction_dissipation_J == mt.basal_friction_J);
}

TEST_CASE("friction split of a short compression: base, pairs and other walls sum to the total", "[wedge][friction]") {
  Config c = small_wedge(5, 60);
  c.motion.step_m = 0.02;
  World w(c);
  while (w.phase() == Phase::Settling) w.step();
  w.run(8000);
  const Metrics m = w.metrics();
  INFO("basal " << m.basal_friction_J << " internal " << m.internal_friction_J << " walls " << m.wall_friction_J);
  CHECK(m.basal_friction_J > 0);
  CHECK(m.internal_friction_J > 0);
  CHECK(m.wall_friction_J > 0);
  CHECK(m.basal_friction_J + m.internal_friction_J + m.wall_friction_J ==
        Approx(m.friction_dissipation_J).epsilon(1e-12));
  // the energy budget still closes with the split tallies
  CHECK(std::abs(m.energy_residual_J) < 0.02 * m.backstop_work_J);
  // the wall part is that of the left wall and the backstop: with frictionless walls it
  // vanishes while the other two remain
  Config c0 = c;
  c0.left.mu = c0.backstop.mu = 0.0;
  World w0(c0);
  while (w0.phase() == Phase::Settling) w0.step();
  w0.run(8000);
  const Metrics m0 = w0.metrics();
  // With mu = 0 the Coulomb cap is 0: the shear spring holds minus the dashpot force and
  // the tally, Coulomb work minus the energy the spring stored, is then minus what the
  // walls' springs hold now (telescoping), a few 1e-5 of the total here
  const Walls& st = testing::walls(w0);
  const std::size_t n = w0.size();
  double stored = 0;
  for (std::size_t q = 0; q < st.list.size(); ++q)
    if (st.list[q].kind != WallKind::Base)
      for (std::size_t k = 0; k < n; ++k)
        stored += 0.5 * st.shear[q * n + k] * st.shear[q * n + k] / c0.material.ks_N_m;
  INFO("walls " << m0.wall_friction_J << " stored " << stored << " total " << m0.friction_dissipation_J);
  CHECK(m0.wall_friction_J == Approx(-stored).margin(1e-9 * m0.friction_dissipation_J));
  CHECK(std::abs(m0.wall_friction_J) < 1e-4 * m0.friction_dissipation_J);
  CHECK(m0.basal_friction_J > 0);
}

TEST_CASE("metrics measure uplift from the reference one interval back, and a snapshot keeps it",
          "[wedge][tracker][resume]") {
  Config c = small_wedge(5, 60);
  c.motion.step_m = 0.05;
  c.output.metrics_every_m = 20;
  c.output.measure_interval_m = 80;
  World w(c);
  w.keep_measure_references();
  while (w.phase() == Phase::Settling) w.step();
  const std::int64_t every = 400;  // 20 m / 0.05 m per step
  REQUIRE(w.metrics_every_steps() == every);
  const auto advance = [&](World& wd, int rows, std::vector<Metrics>& out) {
    for (int k = 0; k < rows; ++k) {
      wd.run(every);
      out.push_back(wd.metrics());
    }
  };
  std::vector<Metrics> a;
  advance(w, 6, a);
  const MeasureTracker::Reference* ref = w.measure_reference();
  REQUIRE(ref != nullptr);
  CHECK(ref->step == 2 * every);  // 6 rows done: the reference 4 rows back
  CHECK(a.back().measure_interval_used_m == Approx(80.0).epsilon(1e-6));
  const std::string snap = (std::filesystem::temp_directory_path() / "decm-wedge-snap.bin").string();
  w.save(snap);
  advance(w, 4, a);
  World r = World::load(snap, c);
  r.keep_measure_references();
  std::vector<Metrics> b;
  advance(r, 4, b);
  for (int k = 0; k < 4; ++k) {
    CHECK(b[k].mode == a[6 + k].mode);
    CHECK(b[k].x_w_m == a[6 + k].x_w_m);
    CHECK(b[k].uplift_x_m == a[6 + k].uplift_x_m);
    CHECK(b[k].measure_interval_used_m == a[6 + k].measure_interval_used_m);
  }
  std::filesystem::remove(snap);
}
