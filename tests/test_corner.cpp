// The corner of the base and the backstop: a disc held by friction on both walls is
// locked in a sharp corner once mu >= 1 on both, and the backstop's rounded foot
// (backstop.foot_radius_m) takes the lock away; the foot's arc meets the base and the
// backstop's plane without a jump in overlap or normal.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "engine/preset.h"
#include "engine/wall_contact.h"
#include "tests/scenes.h"

using namespace decm;
using namespace decm::test;

namespace {
constexpr double kR = 38.0, kLength = 2000.0;
}  // namespace

TEST_CASE("the foot's arc meets the base and the backstop's plane without a jump", "[corner]") {
  Wall base, backstop;
  base.kind = WallKind::Base;
  base.vertical = false;
  base.pos = 0;
  base.side = +1;
  backstop.kind = WallKind::Backstop;
  backstop.vertical = true;
  backstop.pos = kLength;
  backstop.side = -1;
  const Foot foot{76.0, kLength - 76.0};
  const double eps = 1e-9;
  // left edge of the quadrant: the base's contact just outside, the arc's just inside
  const WallGeometry on_base = wall_contact(base, foot, foot.x - eps, 30.0, kR);
  const WallGeometry on_arc_low = wall_contact(backstop, foot, foot.x + eps, 30.0, kR);
  REQUIRE(on_base.touching);
  REQUIRE(on_arc_low.touching);
  CHECK(on_arc_low.dist == Approx(on_base.dist).margin(1e-6));
  CHECK(on_arc_low.ny == Approx(on_base.ny).margin(1e-6));
  CHECK(on_arc_low.nx == Approx(on_base.nx).margin(1e-6));
  // inside the quadrant the base is not touched at all
  CHECK_FALSE(wall_contact(base, foot, foot.x + eps, 30.0, kR).touching);
  // top edge: the backstop's plane just above, the arc just below
  const WallGeometry on_plane = wall_contact(backstop, foot, kLength - 30.0, 76.0 + eps, kR);
  const WallGeometry on_arc_high = wall_contact(backstop, foot, kLength - 30.0, 76.0 - eps, kR);
  REQUIRE(on_plane.touching);
  REQUIRE(on_arc_high.touching);
  CHECK(on_arc_high.dist == Approx(on_plane.dist).margin(1e-6));
  CHECK(on_arc_high.nx == Approx(on_plane.nx).margin(1e-6));
  // on the diagonal the normal points along it, the arc as far as the radius allows
  const double d = 50.0 / std::sqrt(2.0);
  const WallGeometry diag = wall_contact(backstop, foot, foot.x + d, 76.0 - d, kR);
  REQUIRE(diag.touching);
  CHECK(diag.dist == Approx(76.0 - 50.0).epsilon(1e-12));
  CHECK(diag.nx == Approx(1 / std::sqrt(2.0)).epsilon(1e-12));
  CHECK(diag.ny == Approx(-1 / std::sqrt(2.0)).epsilon(1e-12));
}

TEST_CASE("a strong base and backstop lock the sharp corner; the rounded foot frees it", "[corner]") {
  // A small pack (6 layers of 80) at mu = 1.5 on every wall: the element in the corner can
  // neither slide on the base (its turning would need the backstop's friction below 1) nor
  // roll (it would have to slip up the backstop), so in a sharp corner it is pressed into
  // the walls until the run stops, within 0.5 km; with the rounded foot it rides up the
  // arc and the run goes on with contacts under 0.3 R.
  const auto config = [](double foot_radius) {
    return load_preset(resolve_preset("table1"),
                       {"pack.rows=6", "pack.bottom_row=80", "base.mu=1.5", "left.mu=1.5", "backstop.mu=1.5",
                        "backstop.step_m=0.1485", "backstop.ramp_m=76", "backstop.shortening=0.3",
                        "backstop.foot_radius_m=" + std::to_string(foot_radius)});
  };
  const auto run = [](World& w, double& deepest) {
    while (w.phase() == Phase::Settling) w.step();
    deepest = 0;
    while (w.phase() != Phase::Done) {
      w.run(200);
      deepest = std::max(deepest, w.metrics().max_overlap_ratio);
    }
  };
  SECTION("sharp corner") {
    World w(config(0.0));
    double deepest = 0;
    std::string msg;
    try {
      run(w, deepest);
    } catch (const Unstable& e) {
      msg = e.what();
    }
    INFO(msg);
    CHECK_THAT(msg, Catch::Contains("corner"));
    CHECK(w.convergence_m() < 500.0);
  }
  SECTION("rounded foot of 2R") {
    World w(config(2 * kR));
    // the disc of the bottom row in the corner, which the arc would overlap, is left out
    CHECK(w.size() + 1 == World(config(0.0)).size());
    double deepest = 1;
    REQUIRE_NOTHROW(run(w, deepest));
    CHECK(w.convergence_m() == Approx(0.3 * w.length0_m()).margin(1.0));
    CHECK(deepest < 0.3);  // (0.21 measured; the sharp corner reaches 0.9)
  }
}
