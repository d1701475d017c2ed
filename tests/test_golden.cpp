// Golden hashes: the state_hash of the World after a fixed number of steps (settling
// included) of each kind of experiment the presets run, on 1, 2, 3 and 4 threads. The
// expected hashes were computed with the engine as it stood before its redesign (issue
// 25) and must never change: any change to the engine that moves one bit of one element
// fails here. More threads than cores is fine: the bits do not depend on the count.
//
// The packs are reduced (pack.rows, pack.bottom_row, fewer discs in fig17's layer
// steps) so that the whole test takes seconds; each case keeps its preset's integrator,
// walls and kind of backstop motion (fig17 at table1's step, which its hash was taken at). A case that fails prints the hash it got.
#include <omp.h>

#include <catch2/catch.hpp>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "engine/preset.h"
#include "engine/world.h"

using namespace decm;

namespace {

// How a case drives its World through its steps.
enum class Drive {
  OneRun,  // one run(steps) call, settling and compression in it
  Pieces,  // run(n) in calls of uneven length and step() singly, the same steps in all
};

struct GoldenCase {
  const char* name;
  const char* preset;
  std::vector<std::string> overrides;
  std::int64_t steps;  // from construction, settling included
  Drive drive;
  std::uint64_t hash;  // the state_hash after them
};

std::string hex(std::uint64_t h) {
  char b[32];
  std::snprintf(b, sizeof b, "0x%016llx", static_cast<unsigned long long>(h));
  return b;
}

// The steps of a Pieces drive: calls of run(n) of these lengths with single step()s
// between them, then run() for the rest.
void drive_in_pieces(World& w, std::int64_t steps) {
  std::int64_t done = 0;
  const auto run = [&](std::int64_t n) { done += w.run(std::min(n, steps - done)); };
  const auto singly = [&](int k) {
    for (int i = 0; i < k && done < steps; ++i, ++done) w.step();
  };
  run(1);
  singly(3);
  run(700);
  singly(50);
  run(2);
  run(300);
  singly(1);
  run(257);
  singly(20);
  run(steps);
}

std::uint64_t hash_of(const GoldenCase& g, int threads) {
  // the threads as OpenMP's default while the World is made and stepped
  omp_set_num_threads(threads);
  World w(load_preset(resolve_preset(g.preset), g.overrides));
  if (g.drive == Drive::OneRun)
    REQUIRE(w.run(g.steps) == g.steps);
  else
    drive_in_pieces(w, g.steps);
  REQUIRE(w.settle_steps() + w.step_count() == g.steps);
  REQUIRE(w.phase() == Phase::Compressing);  // every case reaches compression
  return w.state_hash();
}

// The reduced packs. Settling checks its criterion every 50 steps (not 200), and the
// paper's integrator, with its smaller time step, settles under more drag to a looser
// criterion: settling takes hundreds of steps, not thousands.
const std::vector<std::string> kTable1{"pack.rows=5", "pack.bottom_row=250", "settle.check_every=50"};
const std::vector<std::string> kClassroom{"pack.rows=5", "pack.bottom_row=100", "settle.check_every=50"};
const std::vector<std::string> kPaperSettle{"settle.check_every=50", "settle.force_ratio=0.1"};
const std::vector<std::string> kTable1Paper{"pack.rows=4", "pack.bottom_row=120", "settle.damping=1"};

std::vector<std::string> plus(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

const std::vector<GoldenCase>& cases() {
  static const std::vector<GoldenCase> all{
      {"table1 (Verlet, 33 x dt)", "table1", kTable1, 1200, Drive::OneRun, 0x9d18dacee64b2c85},
      {"table1 in pieces", "table1", kTable1, 1200, Drive::Pieces, 0x9d18dacee64b2c85},
      {"table1-paper (A8-A13)", "table1-paper", plus(kTable1Paper, kPaperSettle), 2400, Drive::OneRun,
       0x974c9ac7d94db8f3},
      {"table1-paper in pieces", "table1-paper", plus(kTable1Paper, kPaperSettle), 2400, Drive::Pieces,
       0x974c9ac7d94db8f3},
      {"classroom-weak-base", "classroom-weak-base", kClassroom, 1800, Drive::OneRun, 0x73a46f3cdb1e27eb},
      {"classroom-strong-base", "classroom-strong-base", kClassroom, 1800, Drive::OneRun, 0xfd2ef597060f5d03},
      {"fig17-stepped", "fig17-stepped",
       plus({"pack.bottom_row=80", "pack.layer_steps=[3,4,5,6]", "settle.damping=0.4", "backstop.step_m=0.1188"},
            kPaperSettle), 2200,
       Drive::OneRun, 0x9734cd03378a7ba9},
      {"fig3-shear-box", "fig3-shear-box",
       plus({"pack.rows=6", "pack.bottom_row=30", "settle.damping=0.4"}, kPaperSettle), 2800, Drive::OneRun,
       0x59e9935c18949306},
      {"backstop start-up ramp", "classroom-weak-base", plus(kClassroom, {"backstop.ramp_m=20"}), 1900, Drive::OneRun,
       0xcf77759e7ce7f201},
      {"rounded foot, mu 1.5", "classroom-strong-base",
       plus(kClassroom, {"backstop.foot_radius_m=76", "base.mu=1.5", "backstop.mu=1.5"}), 1900, Drive::OneRun,
       0x7e8df68bb81dfbac},
  };
  return all;
}

}  // namespace

TEST_CASE("golden state hashes of every kind of experiment on 1 to 4 threads", "[golden][determinism]") {
  for (const GoldenCase& g : cases())
    for (const int threads : {1, 2, 3, 4}) {
      const std::uint64_t h = hash_of(g, threads);
      INFO(g.name << " on " << threads << " threads: state_hash " << hex(h) << ", expected " << hex(g.hash));
      CHECK(h == g.hash);
    }
  omp_set_num_threads(omp_get_num_procs());
}
