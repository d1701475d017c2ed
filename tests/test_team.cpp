// engine/team.h: World::run's one OpenMP region for many steps. The parallel phases
// handed to the hosted team must run on every thread, with `omp barrier` and `omp single`
// inside them binding as they would in a region of their own, and what the hosting code
// throws must come out of host_team.
#include <omp.h>

#include <catch2/catch.hpp>
#include <stdexcept>
#include <vector>

#include "engine/team.h"
#include "tests/scenes.h"

using namespace decm;

TEST_CASE("a hosted team runs each parallel region on all its threads", "[team]") {
  int team_size = 0;
  std::vector<int> seen(2, 0), other(2, -1);
  int singles = 0;
  host_team(2, [&] {
    for (int round = 1; round <= 50; ++round) {
      parallel_region(true, [&](int nt, int me) {
        if (me == 0) team_size = nt;
        seen[static_cast<std::size_t>(me)] = round;
#pragma omp barrier
        // after the barrier each thread sees the other's write of this round
        other[static_cast<std::size_t>(me)] = seen[static_cast<std::size_t>(1 - me)];
#pragma omp single
        ++singles;
      });
      REQUIRE(other[0] == round);
      REQUIRE(other[1] == round);
    }
  });
  CHECK(team_size == 2);
  CHECK(singles == 50);
  // outside a host the same call opens a region of its own, or none
  int outside = 0;
  parallel_region(false, [&](int nt, int me) { outside = nt * 10 + me; });
  CHECK(outside == 10);
}

TEST_CASE("what the hosting code throws comes out of host_team, and a team can be hosted again", "[team]") {
  int ran = 0;
  CHECK_THROWS_AS(host_team(2,
                            [&] {
                              parallel_region(true, [&](int, int me) {
                                if (me == 1) ran = 1;
                              });
                              throw std::runtime_error("stop");
                            }),
                  std::runtime_error);
  CHECK(ran == 1);
  int sum = 0;
  host_team(2, [&] {
    std::vector<int> part(2, 0);
    parallel_region(true, [&](int, int me) { part[static_cast<std::size_t>(me)] = me + 1; });
    sum = part[0] + part[1];
  });
  CHECK(sum == 3);
}

TEST_CASE("a run that goes unstable on two threads stops with Unstable from run()", "[team][stability]") {
  omp_set_num_threads(2);
  Config c = test::small_wedge(5, 80);
  World w(c);
  while (w.phase() == Phase::Settling) w.step();
  w.run(10);
  // a kick no time step survives: the elements run away within a few steps
  auto& s = w.state();
  for (std::size_t k = 0; k < s.n; ++k) s.vx[k] += 1e6;
  CHECK_THROWS_AS(w.run(100), Unstable);
  omp_set_num_threads(omp_get_num_procs());
}
