// The contact law alone (engine/contact_law.h): Coulomb cap, no attraction, friction
// threshold, and the kinematics that make it objective.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <random>

#include "engine/contact_law.h"

using namespace decm;

namespace {
const ContactLaw kLaw{1e10, 1e10, 0.0, 0.0, 0.5, 0.0};
constexpr double kDt = 3.3677e-4;
}  // namespace

TEST_CASE("normal force is kn times the current overlap, repulsive only", "[contact]") {
  double s = 0;
  auto f = contact_force(kLaw, 0.01, 0.0, 0.0, 0.0, s, kDt);
  CHECK(f.fn == Approx(1e8).epsilon(1e-12));
  // a dashpot pulling harder than the spring pushes: the contact carries nothing
  const ContactLaw damped{1e10, 1e10, 1e9, 1e9, 0.5, 0.0};
  s = 1e6;
  f = contact_force(damped, 0.001, -1.0, 0.0, 0.0, s, kDt);  // separating at 1 m/s
  CHECK(f.fn == 0.0);
  CHECK(f.ft == 0.0);  // cap mu * 0 + c = 0
}

TEST_CASE("shear below the Coulomb cap sticks, above it slides at exactly mu Fn", "[contact][friction]") {
  const double overlap = 0.01;  // Fn = 1e8 N, cap = 5e7 N
  SECTION("below the threshold") {
    double s = 0;
    const double slip = 4.9e7 / kLaw.ks;  // asks for 4.9e7 N
    const auto f = contact_force(kLaw, overlap, 0.0, 0.0, slip, s, kDt);
    CHECK_FALSE(f.sliding);
    CHECK(f.ft == Approx(-4.9e7).epsilon(1e-12));
    CHECK(f.friction_J == 0.0);
  }
  SECTION("above the threshold") {
    double s = 0;
    const double slip = 5.1e7 / kLaw.ks;
    const auto f = contact_force(kLaw, overlap, 0.0, 0.0, slip, s, kDt);
    CHECK(f.sliding);
    CHECK(f.ft == Approx(-5e7).epsilon(1e-12));
    CHECK(s == Approx(-5e7).epsilon(1e-12));
    // dissipated: the cap times the slip beyond what the spring holds
    CHECK(f.friction_J == Approx(5e7 * slip - 0.5 * 5e7 * 5e7 / kLaw.ks).epsilon(1e-9));
  }
  SECTION("with a dashpot the total is still capped") {
    const ContactLaw damped{1e10, 1e10, 1e8, 1e8, 0.5, 0.0};
    double s = -4e7;
    const auto f = contact_force(damped, overlap, 0.0, 2.0, 2.0 * kDt, s, kDt);
    CHECK(f.sliding);
    CHECK(std::abs(f.ft) == Approx(0.5 * f.fn).epsilon(1e-12));
  }
  SECTION("cohesion adds to the cap") {
    const ContactLaw coh{1e10, 1e10, 0.0, 0.0, 0.5, 1e7};
    double s = 0;
    const auto f = contact_force(coh, overlap, 0.0, 0.0, 1.0, s, kDt);
    CHECK(std::abs(f.ft) == Approx(6e7).epsilon(1e-12));
  }
}

// Surface slip of disc a over disc b, as the engine computes it (engine/world.cpp).
static double slip_rate(double xa, double ya, double vxa, double vya, double wa, double ra, double xb, double yb,
                        double vxb, double vyb, double wb, double rb) {
  const double ex = xb - xa, ey = yb - ya, d = std::hypot(ex, ey);
  const double nx = ex / d, ny = ey / d, tx = -ny, ty = nx;
  const double ov = ra + rb - d;
  return (vxa - vxb) * tx + (vya - vyb) * ty + wa * (ra - 0.5 * ov) + wb * (rb - 0.5 * ov);
}

TEST_CASE("pure rolling of one disc on another gives no slip, eq. (A4) as printed would", "[contact][rolling]") {
  // disc a rolls on a fixed disc b: the contact point of a is at rest, so a's centre
  // moves with speed w_a * a_a along the tangent (a_a = lever arm to the contact)
  const double ra = 38, rb = 50, ov = 0.02, d = ra + rb - ov;
  const double wa = 0.3, la = ra - 0.5 * ov;
  const double ang = 0.7;
  const double xa = 0, ya = 0, xb = d * std::cos(ang), yb = d * std::sin(ang);
  const double nx = std::cos(ang), ny = std::sin(ang), tx = -ny, ty = nx;
  // contact point velocity of a: v_a + w_a la t = 0
  const double vxa = -wa * la * tx, vya = -wa * la * ty;
  CHECK(std::abs(slip_rate(xa, ya, vxa, vya, wa, ra, xb, yb, 0, 0, 0, rb)) < 1e-12);
  // eq. (A4) as printed: X_s = dX . t - R (dth_a - dth_b), here with R = ra
  const double printed = (vxa * tx + vya * ty) - ra * (wa - 0.0);
  CHECK(std::abs(printed) > 0.5 * wa * ra);  // it would load the spring at twice the rolling speed
  // two free discs counter-rotating like gears, centres at rest: no slip
  CHECK(std::abs(slip_rate(0, 0, 0, 0, 0.2, 38, 2 * 38 - 0.01, 0, 0, 0, -0.2 * (38 - 0.005) / (38 - 0.005), 38)) <
        1e-12);
}

TEST_CASE("a rigid rotation or translation of a touching pair causes no slip or compression",
          "[contact][objectivity]") {
  const double ra = 38, rb = 30, d = ra + rb - 0.05;
  for (double ang : {0.0, 0.4, 1.9, -2.5}) {
    const double xa = 100, ya = -20;
    const double xb = xa + d * std::cos(ang), yb = ya + d * std::sin(ang);
    const double W = 0.013;  // rigid rotation about (cx, cy) [rad/s]
    const double cx = 120, cy = 45;
    const double vxa = -W * (ya - cy), vya = W * (xa - cx);
    const double vxb = -W * (yb - cy), vyb = W * (xb - cx);
    CHECK(std::abs(slip_rate(xa, ya, vxa, vya, W, ra, xb, yb, vxb, vyb, W, rb)) < 1e-12);
    const double nx = (xb - xa) / d, ny = (yb - ya) / d;
    CHECK(std::abs((vxa - vxb) * nx + (vya - vyb) * ny) < 1e-12);  // no approach rate
    // translation
    CHECK(std::abs(slip_rate(xa, ya, 3.0, -1.0, 0, ra, xb, yb, 3.0, -1.0, 0, rb)) < 1e-12);
  }
}

namespace {
// The law as it was written with branches before its selects (contact_law.h): the
// oracle that the select form keeps every bit.
ContactForce branching_law(const ContactLaw& law, double overlap, double vn, double vt, double slip_t, double& s,
                           double dt) {
  ContactForce r;
  const double fn_el = law.kn * overlap;
  double fn = fn_el + law.cn * vn;
  if (fn < 0) fn = 0;
  r.fn = fn;
  r.damping_J = (fn - fn_el) * vn * dt;
  const double s_old = s;
  double s_new = s_old - law.ks * slip_t;
  const double ft_damp = -law.cs * vt;
  double ft = s_new + ft_damp;
  const double cap = law.mu * fn + law.cohesion;
  if (std::abs(ft) > cap) {
    r.sliding = true;
    ft = std::copysign(cap, ft);
    s_new = ft - ft_damp;
  }
  r.ft = ft;
  s = s_new;
  if (r.sliding) {
    const double ks_inv = law.ks > 0 ? 1.0 / law.ks : 0.0;
    r.friction_J = -ft * slip_t - 0.5 * (s_new * s_new - s_old * s_old) * ks_inv;
  } else {
    r.damping_J += -ft_damp * slip_t;
  }
  return r;
}
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
}  // namespace

TEST_CASE("the law's select form gives the bits of its branching form", "[contact]") {
  std::mt19937_64 rng(97531);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int sliding = 0, tension = 0, stuck = 0;
  for (const ContactLaw& law : {ContactLaw{1e10, 1e10, 3e9, 2e8, 0.5, 1e5}, ContactLaw{1e10, 0.0, 0.0, 0.0, 0.3, 0.0}})
    for (int k = 0; k < 20000; ++k) {
      const double overlap = 0.5 * (1.0 + u(rng)), vn = 2.0 * u(rng), vt = 2.0 * u(rng);
      const double slip = vt * kDt + 1e-3 * u(rng);
      const double s0 = 4e8 * u(rng);
      double s_want = s0, s_got = s0;
      const ContactForce want = branching_law(law, overlap, vn, vt, slip, s_want, kDt);
      const ContactForce got = contact_force(law, overlap, vn, vt, slip, s_got, kDt);
      REQUIRE(same_bits(got.fn, want.fn));
      REQUIRE(same_bits(got.ft, want.ft));
      REQUIRE(same_bits(got.damping_J, want.damping_J));
      REQUIRE(same_bits(got.friction_J, want.friction_J));
      REQUIRE(same_bits(s_got, s_want));
      REQUIRE(got.sliding == want.sliding);
      sliding += want.sliding;
      tension += want.fn == 0.0;
      stuck += !want.sliding && want.fn > 0.0;
    }
  // every branch taken many times
  CHECK(sliding > 1000);
  CHECK(tension > 1000);
  CHECK(stuck > 1000);
}
