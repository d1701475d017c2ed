// engine/parallel/scheduler.h: the World's threads. A phase must run on every thread of
// the team, with the scheduler's barrier between its parts, however the team was resized,
// copied, left idle or called; the partition must cover every pair, element and wall
// candidate once, for any thread count.
#include <omp.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <thread>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "engine/parallel/scheduler.h"
#include "tests/scenes.h"

using namespace decm;

TEST_CASE("a team runs each phase on all its threads, the barrier between its parts", "[team]") {
  for (const int size : {1, 2, 3}) {
    Scheduler sched(size);
    int team_size = 0;
    std::vector<int> seen(static_cast<std::size_t>(size), 0), other(static_cast<std::size_t>(size), -1);
    for (int round = 1; round <= 50; ++round) {
      sched.run([&](int me, int nt) {
        if (me == 0) team_size = nt;
        seen[static_cast<std::size_t>(me)] = round;
        sched.barrier();
        // after the barrier each thread sees the next thread's write of this round
        other[static_cast<std::size_t>(me)] = seen[static_cast<std::size_t>((me + 1) % nt)];
      });
      for (int t = 0; t < team_size; ++t) REQUIRE(other[static_cast<std::size_t>(t)] == round);
    }
    CHECK(team_size == size);
  }
}

TEST_CASE("a team resized, copied, idle or inside an OpenMP region still runs every thread", "[team]") {
  Scheduler sched(2);
  std::vector<int> part(4, 0);
  sched.run([&](int me, int) { part[static_cast<std::size_t>(me)] = me + 1; });
  CHECK(part[0] + part[1] == 3);
  // resized between phases: the team is rebuilt
  sched.set_threads(4);
  part.assign(4, 0);
  sched.run([&](int me, int) { part[static_cast<std::size_t>(me)] = me + 1; });
  CHECK(std::accumulate(part.begin(), part.end(), 0) == 10);
  // a copy has a team of its own, of the same size
  Scheduler copy = sched;
  int copied = 0;
  copy.run([&](int me, int nt) {
    if (me == 0) copied = nt;
  });
  CHECK(copied == 4);
  // idle long enough for the waiting threads to sleep: the next phase wakes them
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  part.assign(4, 0);
  sched.run([&](int me, int) { part[static_cast<std::size_t>(me)] = me + 1; });
  CHECK(std::accumulate(part.begin(), part.end(), 0) == 10);
  // called from inside an OpenMP region the team is still the Scheduler's own
  int inside = 0;
#pragma omp parallel num_threads(2)
  {
#pragma omp single
    sched.run([&](int me, int nt) {
      if (me == 0) inside = nt;
    });
  }
  CHECK(inside == 4);
}

TEST_CASE("the partition gives every pair, element and wall candidate to one thread", "[team]") {
  // pairs sorted by i, as the contact table lists them
  std::vector<std::int32_t> pair_i;
  for (std::int32_t e = 0; e < 3000; ++e)
    for (int k = 0; k < (e % 7); ++k) pair_i.push_back(e);
  std::vector<std::int32_t> cand;
  for (std::int32_t e = 0; e < 3000; e += 13) cand.push_back(e);
  for (const int threads : {1, 2, 3, 4, 7}) {
    Partition part;
    std::vector<double> busy(static_cast<std::size_t>(threads));
    for (int step = 0; step < 20; ++step) {
      part.split(threads, pair_i.data(), static_cast<std::int64_t>(pair_i.size()), 3000, cand.data(),
                 static_cast<std::int64_t>(cand.size()));
      std::int64_t pairs = 0, elements = 0, cands = 0;
      for (int t = 0; t < threads; ++t) {
        if (t > 0) {
          CHECK(part.pairs(t).begin == part.pairs(t - 1).end);
          CHECK(part.elements(t).begin == part.elements(t - 1).end);
          CHECK(part.candidates(t).begin == part.candidates(t - 1).end);
        }
        pairs += part.pairs(t).size();
        elements += part.elements(t).size();
        cands += part.candidates(t).size();
        // thread 0 slower: the shares move towards the others
        busy[static_cast<std::size_t>(t)] = t == 0 ? 2.0 : 1.0;
      }
      CHECK(pairs == static_cast<std::int64_t>(pair_i.size()));
      CHECK(elements == 3000);
      CHECK(cands == static_cast<std::int64_t>(cand.size()));
      part.rebalance(busy);
    }
    if (threads > 1) CHECK(part.pairs(0).size() < part.pairs(1).size());
  }
}

TEST_CASE("a run that goes unstable on two threads stops with Unstable from run()", "[team][stability]") {
  omp_set_num_threads(2);
  Config c = test::small_wedge(5, 80);
  World w(c);
  while (w.phase() == Phase::Settling) w.step();
  w.run(10);
  // a kick no time step survives: the elements run away within a few steps
  auto& s = testing::particles(w);
  for (std::size_t k = 0; k < s.n; ++k) s.vx[k] += 1e6;
  CHECK_THROWS_AS(w.run(100), Unstable);
  omp_set_num_threads(omp_get_num_procs());
}
