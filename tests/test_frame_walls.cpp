// engine/frame.h and engine/stages.h: a frame holds each wall as far as it reaches, the
// backstop's foot and each element's velocity, and a stage file gives them back as
// written (ends at infinity included).
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include "engine/stages.h"
#include "tests/scenes.h"

using namespace decm;

namespace {
const WallSegment* wall_of(const Frame& f, WallKind kind) {
  for (const WallSegment& w : f.walls)
    if (w.kind == kind) return &w;
  return nullptr;
}
}  // namespace

TEST_CASE("a frame holds the walls as far as they reach, the foot and the velocities", "[frame][stages]") {
  Config c = test::small_wedge(4, 40);
  c.motion.foot_radius_m = 2.0 * c.pack.radius_m;
  World w(c);
  w.settle(100000);
  w.run(50);
  const auto f = w.make_frame();
  const float inf = std::numeric_limits<float>::infinity();
  const WallSegment* base = wall_of(*f, WallKind::Base);
  const WallSegment* back = wall_of(*f, WallKind::Backstop);
  REQUIRE(base != nullptr);
  REQUIRE(back != nullptr);
  CHECK(base->x0 == -inf);
  CHECK(base->x1 == inf);
  CHECK(base->y0 == 0.0f);
  CHECK(back->y0 == -inf);
  CHECK(back->y1 == inf);
  CHECK(back->x0 == static_cast<float>(f->backstop_x_m));
  // the foot where the walls have it: its centre one radius left of the backstop's plane
  CHECK(f->foot_radius_m == Approx(c.motion.foot_radius_m));
  CHECK(f->foot_x_m == Approx(f->backstop_x_m - c.motion.foot_radius_m));
  // the velocities the speeds are made from
  REQUIRE(f->vx.size() == f->size());
  REQUIRE(f->vy.size() == f->size());
  for (std::size_t k = 0; k < f->size(); ++k)
    REQUIRE(f->speed[k] == Approx(std::hypot(f->vx[k], f->vy[k])).epsilon(1e-6).margin(1e-12));

  const std::string path =
      (std::filesystem::temp_directory_path() / ("decm-frame-walls-" + std::to_string(getpid()) + ".bin")).string();
  {
    StageWriter sw(path, StageHeader::of(*f), false, 0);
    sw.append(*f);
  }
  const StageReader rd(path);
  REQUIRE(rd.version() == 3);
  REQUIRE(rd.count() == 1);
  const Frame g = rd.read(0);
  std::filesystem::remove(path);
  REQUIRE(g.walls.size() == f->walls.size());
  for (std::size_t q = 0; q < g.walls.size(); ++q) {
    CHECK(g.walls[q].kind == f->walls[q].kind);
    CHECK(g.walls[q].x0 == f->walls[q].x0);
    CHECK(g.walls[q].y0 == f->walls[q].y0);
    CHECK(g.walls[q].x1 == f->walls[q].x1);
    CHECK(g.walls[q].y1 == f->walls[q].y1);
  }
  CHECK(g.foot_radius_m == Approx(f->foot_radius_m));
  CHECK(g.foot_x_m == Approx(f->foot_x_m));
  CHECK(g.vx == f->vx);
  CHECK(g.vy == f->vy);
  CHECK(g.speed == f->speed);
}
