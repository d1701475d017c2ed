// The World as a whole: the Table 1 pack, settling, determinism across threads,
// bitwise resume, and instability reported rather than exploding.
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "engine/pair_kernel.h"
#include "engine/parallel/scheduler.h"
#include "engine/preset.h"
#include "engine/testing.h"
#include "tests/scenes.h"

using namespace decm;
using namespace decm::test;

TEST_CASE("the Table 1 pack has 8,993 elements and is about 998 m high", "[world][pack]") {
  const Config c = load_preset(resolve_preset("table1-paper"));
  const Pack p = make_pack(c);
  CHECK(p.x.size() == 8993);
  CHECK(p.height_m == Approx(2 * 38 + 14 * 38 * std::sqrt(3.0)).epsilon(1e-12));
  CHECK(p.height_m == Approx(997.5).margin(0.5));
  CHECK(p.length_m == Approx(45600.0));
  const World w(c);
  CHECK(w.dt_s() == Approx(0.01 * std::sqrt(w.element_mass_kg() / 1e10)).epsilon(1e-12));
  CHECK(w.dt_s() == Approx(3.3677e-4).epsilon(1e-4));
  CHECK(w.speed_m_s() * w.dt_s() == Approx(0.018).epsilon(1e-12));
}

TEST_CASE("a settled pack rests on the base: base force equals the weight within 0.5%", "[world][settle]") {
  Config c = small_wedge(6, 60);
  World w(c);
  while (w.phase() == Phase::Settling) w.step();
  const Metrics m = w.metrics();
  INFO("settled in " << w.settle_steps() << " steps, base/weight " << m.base_force_N / m.weight_N);
  CHECK(m.max_force_ratio < 0.01);
  CHECK(m.base_force_N / m.weight_N == Approx(1.0).epsilon(0.005));
}

static std::uint64_t hash_after(const Config& c, int threads, int steps) {
  omp_set_num_threads(threads);
  World w(c);
  while (w.phase() == Phase::Settling) w.step();
  w.run(steps);
  return w.state_hash();
}

TEST_CASE("the same state hash for 1 and 2 threads", "[world][determinism]") {
  Config c = small_wedge(5, 80);
  c.motion.step_m = 0.05;  // a fast backstop (150 m/s): something happens in few steps
  const auto h1 = hash_after(c, 1, 3000);
  const auto h2 = hash_after(c, 2, 3000);
  CHECK(h1 == h2);
  c.time.integrator = "verlet";
  CHECK(hash_after(c, 1, 1000) == hash_after(c, 2, 1000));
  omp_set_num_threads(omp_get_num_procs());
}

TEST_CASE("velocity Verlet: one run of N steps, N single steps and uneven runs end in the same bits",
          "[world][determinism]") {
  // run(n) and step() run the same step, and each step makes its own first half kick and
  // drift: a drift made twice or not at all at a call's end changes the bits.
  Config c = small_wedge(5, 80);
  c.motion.step_m = 0.05;
  c.time.integrator = "verlet";
  const auto snap =
      (std::filesystem::temp_directory_path() / ("decm-test-verlet-" + std::to_string(getpid()) + ".bin")).string();
  {
    World w(c);
    while (w.phase() == Phase::Settling) w.step();
    w.save(snap);
  }
  const auto settled = [&] { return World::load(snap, c); };
  for (const char* path : {"", "generic"}) {
    REQUIRE(set_pair_kernel(path));
    for (int threads : {1, 2}) {
      INFO("pair kernel " << pair_kernel_name() << ", " << threads << " threads");
      omp_set_num_threads(threads);
      World one = settled(), single = settled(), chunks = settled();
      one.run(600);
      for (int k = 0; k < 600; ++k) single.step();
      std::vector<double> ke;
      for (int n : {1, 250, 2, 347}) {
        chunks.run(n);
        ke.push_back(chunks.metrics().kinetic_energy_J);
      }
      CHECK(one.step_count() == chunks.step_count());
      CHECK(one.state_hash() == single.state_hash());
      CHECK(one.state_hash() == chunks.state_hash());
      CHECK(one.metrics().kinetic_energy_J == ke.back());
      CHECK(single.metrics().kinetic_energy_J == ke.back());
    }
  }
  REQUIRE(set_pair_kernel(""));
  std::filesystem::remove(snap);
  omp_set_num_threads(omp_get_num_procs());
}

TEST_CASE("settle() stops at the step that ends settling, with the bits of single steps", "[world][settle]") {
  Config c = small_wedge(5, 80);
  for (int threads : {1, 2}) {
    INFO(threads << " threads");
    omp_set_num_threads(threads);
    World single(c), chunks(c);
    while (single.phase() == Phase::Settling) single.step();
    std::int64_t calls = 0, steps = 0;
    while (chunks.phase() == Phase::Settling) {
      const std::int64_t k = chunks.settle(37);
      CHECK(k >= 1);
      CHECK(k <= 37);
      steps += k;
      ++calls;
    }
    CHECK(calls > 1);
    CHECK(steps == single.settle_steps());
    CHECK(chunks.settle_steps() == single.settle_steps());
    CHECK(chunks.step_count() == 0);  // not one step of compression
    CHECK(chunks.settle(10) == 0);    // nothing to settle any more
    CHECK(chunks.state_hash() == single.state_hash());
  }
  omp_set_num_threads(omp_get_num_procs());
}

TEST_CASE("timing the pair kernel alone leaves the World as it was", "[world][bench]") {
  Config c = small_wedge(5, 80);
  c.motion.step_m = 0.05;
  const auto settled_then_50 = [&] {
    World x(c);
    while (x.phase() == Phase::Settling) x.step();
    x.run(50);
    return x;
  };
  World w = settled_then_50();
  const auto before = w.state_hash();
  for (const bool copies : {false, true}) {
    const std::vector<double> ns = w.time_pair_kernel(2, 3, copies);
    REQUIRE(ns.size() == 2);
    for (double v : ns) CHECK((v > 0 && v < 1e6));
  }
  CHECK(w.state_hash() == before);
  // and it steps on as an untimed copy does
  World u = settled_then_50();
  w.run(100);
  u.run(100);
  CHECK(w.state_hash() == u.state_hash());
}

// A classroom-size pack (2,995 elements: the OpenMP paths of the neighbour list, metrics()
// and frames) settled and compressed 1,500 steps on two threads, fast (0.05 m a step).
static World compressed_classroom_pack() {
  Config c = small_wedge(10, 300);
  c.motion.step_m = 0.05;
  omp_set_num_threads(2);
  World w(c);
  while (w.phase() == Phase::Settling) w.step();
  w.run(1500);
  return w;
}

TEST_CASE("a rebuild of the neighbour list is the same for 1 and 2 threads and as the serial merge defines it",
          "[world][neighbours][determinism]") {
  // pairs slide (tallies), vanish and appear between two builds
  World w = compressed_classroom_pack();
  const Particles& s = testing::particles(w);
  const ContactTable& table = testing::contacts(w);
  const NeighbourList old = table.pairs;
  w.run(3000);
  const std::size_t n = s.n;
  std::vector<NeighbourList> built;
  std::vector<std::pair<double, double>> totals;
  std::vector<std::vector<std::uint8_t>> masks;
  for (int threads : {1, 2}) {
    Scheduler sched(threads);
    built.push_back(old);
    totals.emplace_back(0.5, 0.25);
    built.back().build(s.x, s.y, s.r, table.skin, table.law.ks, &totals.back().first, &totals.back().second, sched);
    testing::set_threads(w, threads);
    testing::rebuild(w);
    masks.push_back(testing::walls(w).mask);
  }
  const NeighbourList &l1 = built[0], &l2 = built[1];
  CHECK(l1.i == l2.i);
  CHECK(l1.j == l2.j);
  CHECK(l1.shear == l2.shear);
  CHECK(l1.friction_J == l2.friction_J);
  CHECK(l1.damping_J == l2.damping_J);
  CHECK(l1.slot_i == l2.slot_i);
  CHECK(l1.slot_j == l2.slot_j);
  CHECK(l1.slot_cols == l2.slot_cols);
  CHECK(l1.inc_start == l2.inc_start);
  CHECK(l1.inc == l2.inc);
  CHECK(totals[0].first == totals[1].first);
  CHECK(totals[0].second == totals[1].second);
  CHECK(masks[0] == masks[1]);
  CHECK(std::count(masks[0].begin(), masks[0].end(), 0) < static_cast<std::ptrdiff_t>(n));
  // the cell grid each thread binned its block into is the serial counting sort's
  const CellGrid<double> serial(std::span<const double>(s.x), std::span<const double>(s.y), l2.grid.cell);
  for (const NeighbourList* l : {&l1, &l2}) {
    CHECK(l->grid.nx == serial.nx);
    CHECK(l->grid.ny == serial.ny);
    CHECK(l->grid.start == serial.start);
    CHECK(l->grid.order == serial.order);
    CHECK(l->grid.cell_x == serial.cell_x);
    CHECK(l->grid.cell_y == serial.cell_y);
  }

  // the pairs of the cell-grid search; a pair's history from the old pair (i, j), if any;
  // the tallies of the old pairs that are gone added in their order
  std::vector<std::pair<std::int32_t, std::int32_t>> expect;
  for_each_close_pair(
      std::span<const double>(s.x), std::span<const double>(s.y), l1.grid.cell,
      [&](std::size_t a, std::size_t b) { return s.r[a] + s.r[b] + table.skin; },
      [&](std::size_t a, std::size_t b, double) {
        expect.emplace_back(static_cast<std::int32_t>(a), static_cast<std::int32_t>(b));
      });
  REQUIRE(l1.size() == expect.size());
  std::map<std::pair<std::int32_t, std::int32_t>, std::size_t> now;
  std::size_t wrong = 0;
  for (std::size_t p = 0; p < l1.size(); ++p) {
    wrong += std::make_pair(l1.i[p], l1.j[p]) != expect[p];
    now[expect[p]] = p;
  }
  double friction = 0.5, damping = 0.25;
  std::size_t kept = 0, gone = 0, sliding = 0;
  for (std::size_t o = 0; o < old.size(); ++o) {
    const auto it = now.find({old.i[o], old.j[o]});
    if (it == now.end()) {
      friction += old.friction_J[o] + 0.5 * old.shear[o] * old.shear[o] * (1.0 / table.law.ks);
      damping += old.damping_J[o];
      ++gone;
    } else {
      const std::size_t p = it->second;
      wrong +=
          l1.shear[p] != old.shear[o] || l1.friction_J[p] != old.friction_J[o] || l1.damping_J[p] != old.damping_J[o];
      sliding += old.friction_J[o] > 0;
      ++kept;
    }
  }
  std::set<std::pair<std::int32_t, std::int32_t>> was;
  for (std::size_t o = 0; o < old.size(); ++o) was.insert({old.i[o], old.j[o]});
  for (std::size_t p = 0; p < l1.size(); ++p)
    if (!was.count(expect[p])) wrong += l1.shear[p] != 0.0 || l1.friction_J[p] != 0.0 || l1.damping_J[p] != 0.0;
  INFO(kept << " pairs kept, " << gone << " gone, " << l1.size() - kept << " new, " << sliding << " sliding");
  CHECK(wrong == 0);
  CHECK(gone > 0);
  CHECK(l1.size() > kept);
  CHECK(sliding > 0);
  CHECK(totals[0].first == friction);
  CHECK(totals[0].second == damping);

  // slots: element e's q-th incidence in pair order writes slot q * n + e; the slots past
  // its pairs hold +0
  std::vector<std::int32_t> fill(n, 0);
  std::size_t misnumbered = 0;
  for (std::size_t p = 0; p < l1.size(); ++p)
    for (const int side : {0, 1}) {
      const auto e = static_cast<std::size_t>(side ? l1.j[p] : l1.i[p]);
      const std::int32_t q = fill[e]++, at = l1.inc_start[e] + q;
      misnumbered += l1.inc[static_cast<std::size_t>(at)] != static_cast<std::int32_t>(2 * p) + side;
      misnumbered +=
          (side ? l1.slot_j[p] : l1.slot_i[p]) != q * static_cast<std::int32_t>(n) + static_cast<std::int32_t>(e);
    }
  std::int32_t cols = 0;
  const auto plus_zero = [](double v) { return v == 0.0 && !std::signbit(v); };
  std::size_t unset = 0;
  for (std::size_t e = 0; e < n; ++e) {
    misnumbered += l1.inc_start[e + 1] - l1.inc_start[e] != fill[e];
    cols = std::max(cols, fill[e]);
    for (auto q = static_cast<std::size_t>(fill[e]); q < static_cast<std::size_t>(l1.slot_cols); ++q)
      for (const NeighbourList* l : {&l1, &l2})
        unset += !plus_zero(l->sfx[q * n + e]) || !plus_zero(l->sfy[q * n + e]) || !plus_zero(l->st[q * n + e]);
  }
  CHECK(misnumbered == 0);
  CHECK(unset == 0);
  CHECK(l1.slot_cols == cols);
}

TEST_CASE("the neighbour list's skin changes no bit of the motion, only how often the list is rebuilt",
          "[world][neighbours][determinism]") {
  // A pair the list holds but that does not touch adds +0 to each slot sum, and the pairs
  // of an element keep their order whatever else is listed, so a wider skin (more pairs,
  // fewer rebuilds) must give the same positions and velocities to the bit. A list that
  // misses contacts does not (a search reaching a tenth of the skin fails here).
  Config c = small_wedge(8, 120);
  c.motion.step_m = 0.05;  // fast: elements move a skin in tens of steps
  c.time.integrator = "verlet";
  omp_set_num_threads(2);
  std::vector<World> worlds;
  for (const double skin_r : {0.25, 1.25}) {
    World& w = worlds.emplace_back(c);
    testing::contacts(w).skin = skin_r * c.pack.radius_m;
    testing::rebuild(w);
    while (w.phase() == Phase::Settling) w.step();
    w.run(2000);
  }
  omp_set_num_threads(omp_get_num_procs());
  const NeighbourList &la = testing::contacts(worlds[0]).pairs, &lb = testing::contacts(worlds[1]).pairs;
  const Particles &a = testing::particles(worlds[0]), &b = testing::particles(worlds[1]);
  INFO("rebuilds " << la.builds << " and " << lb.builds << ", pairs " << la.size() << " and " << lb.size());
  CHECK(la.builds > 2 * lb.builds);  // the narrow skin is rebuilt far more often
  CHECK(la.size() < lb.size());      // the wide one lists more pairs
  CHECK(worlds[0].settle_steps() == worlds[1].settle_steps());
  CHECK(a.x == b.x);
  CHECK(a.y == b.y);
  CHECK(a.th == b.th);
  CHECK(a.vx == b.vx);
  CHECK(a.vy == b.vy);
  CHECK(a.w == b.w);
  // the energy tallies are folded at rebuilds, which come at other steps: the same to
  // rounding only
  const Metrics ma = worlds[0].metrics(), mb = worlds[1].metrics();
  CHECK(ma.friction_dissipation_J == Approx(mb.friction_dissipation_J).epsilon(1e-12));
  CHECK(ma.damping_dissipation_J == Approx(mb.damping_dissipation_J).epsilon(1e-12));
  CHECK(ma.friction_dissipation_J > 0);
}

TEST_CASE("a run resumed from a snapshot ends bitwise identical", "[world][resume]") {
  for (const char* integ : {"paper", "verlet"}) {
    Config c = small_wedge(4, 50);
    c.motion.step_m = 0.05;
    c.time.integrator = integ;
    const auto snap =
        (std::filesystem::temp_directory_path() / ("decm-test-resume-" + std::to_string(getpid()) + ".bin")).string();
    World a(c);
    a.run(800);  // part settling, part compression
    a.save(snap);
    a.run(1500);
    World b = World::load(snap, c);
    b.run(1500);
    CHECK(a.state_hash() == b.state_hash());
    CHECK(a.step_count() == b.step_count());
    std::filesystem::remove(snap);
  }
}

TEST_CASE("a snapshot made with another configuration is refused", "[world][resume]") {
  Config c = small_wedge(3, 20);
  const auto snap =
      (std::filesystem::temp_directory_path() / ("decm-test-other-" + std::to_string(getpid()) + ".bin")).string();
  World a(c);
  a.run(10);
  a.save(snap);
  Config d = c;
  d.base.mu = 0.9;
  CHECK_THROWS_WITH(World::load(snap, d), Catch::Contains("different configuration"));
  std::filesystem::remove(snap);
}

TEST_CASE("an unstable run stops with a message saying what, when and where", "[world][stability]") {
  Config c = small_wedge(4, 30);
  c.time.integrator = "verlet";
  c.time.dt_over_period = 0.3;  // past the limit (the World does not check; presets do)
  World w(c);
  try {
    for (int k = 0; k < 20000; ++k) w.step();
    FAIL("no instability detected");
  } catch (const Unstable& e) {
    const std::string msg = e.what();
    CHECK_THAT(msg, Catch::Contains("step"));
    CHECK_THAT(msg, Catch::Contains("x ="));
  }
}

TEST_CASE("energy budget of a short compression closes", "[world][energy]") {
  Config c = small_wedge(5, 60);
  c.motion.step_m = 0.02;
  World w(c);
  while (w.phase() == Phase::Settling) w.step();
  w.run(20000);
  const Metrics m = w.metrics();
  INFO("work " << m.backstop_work_J << " residual " << m.energy_residual_J << " friction " << m.friction_dissipation_J
               << " damping " << m.damping_dissipation_J);
  REQUIRE(m.backstop_work_J > 0);
  CHECK(std::abs(m.energy_residual_J) < 0.02 * m.backstop_work_J);
}

TEST_CASE("max height and the surface count only elements resting on the pile", "[world][metrics]") {
  Config c = bare_config();
  c.base.enabled = true;
  c.time.gravity_m_s2 = 9.8;
  // a row resting on the base, a second row on it, and one element in flight far above
  Pack p = pack_of({{38, 37.99, 38}, {114, 37.99, 38}, {76, 37.99 + 38 * std::sqrt(3.0) - 0.01, 38}, {76, 5000, 38}});
  World w(c, p);
  const Metrics m = w.metrics();
  CHECK(m.max_height_m == Approx(37.99 + 38 * std::sqrt(3.0) - 0.01 + 38).epsilon(1e-9));
}

TEST_CASE("mean and max overlap over the contacts of a hand-made scene", "[world][metrics]") {
  Config c = bare_config();
  c.base.enabled = true;
  // two discs pressed 0.01 m into the base and 0.38 m (0.01 R) into each other, and one
  // far away touching nothing: three contacts, overlaps 0.01/38, 0.01/38 and 0.01 of R
  Pack p = pack_of({{38, 37.99, 38}, {38 + 76 - 0.38, 37.99, 38}, {5000, 5000, 38}});
  World w(c, p);
  const Metrics m = w.metrics();
  CHECK(m.max_overlap_ratio == Approx(0.01).epsilon(1e-9));
  CHECK(m.mean_overlap_ratio == Approx((2 * 0.01 / 38 + 0.01) / 3).epsilon(1e-9));
  CHECK(m.contacts_per_element == Approx(4.0 / 3.0).epsilon(1e-12));
}

TEST_CASE("metrics and frames are the same bits for 1 and 2 threads; a frame's force sums each element's contacts",
          "[world][metrics][determinism]") {
  // over 4,096 pairs: metrics() and the frame take their OpenMP paths; contacts at the
  // walls and a wedge
  World w = compressed_classroom_pack();
  w.keep_measure_references();
  w.run(500);
  const Particles& s = testing::particles(w);
  const ContactTable& table = testing::contacts(w);
  const Walls& walls = testing::walls(w);
  REQUIRE(table.pairs.size() >= 4096);
  omp_set_num_threads(1);
  const Metrics m1 = w.metrics();
  const auto f1 = w.make_frame();
  omp_set_num_threads(2);
  const Metrics m2 = w.metrics();
  const auto f2 = w.make_frame();
  omp_set_num_threads(omp_get_num_procs());
  const std::vector<std::pair<double, double>> same{{m1.kinetic_energy_J, m2.kinetic_energy_J},
                                                    {m1.potential_energy_J, m2.potential_energy_J},
                                                    {m1.elastic_energy_J, m2.elastic_energy_J},
                                                    {m1.energy_residual_J, m2.energy_residual_J},
                                                    {m1.base_force_N, m2.base_force_N},
                                                    {m1.backstop_force_N, m2.backstop_force_N},
                                                    {m1.max_overlap_ratio, m2.max_overlap_ratio},
                                                    {m1.mean_overlap_ratio, m2.mean_overlap_ratio},
                                                    {m1.contacts_per_element, m2.contacts_per_element},
                                                    {m1.ans_m, m2.ans_m},
                                                    {m1.max_height_m, m2.max_height_m},
                                                    {m1.surface_slope_deg, m2.surface_slope_deg},
                                                    {m1.uplift_x_m, m2.uplift_x_m}};
  for (std::size_t q = 0; q < same.size(); ++q) {
    INFO("field " << q);
    CHECK(same[q].first == same[q].second);
  }
  CHECK(m1.backstop_force_N > 0);
  CHECK(m1.base_force_N > 0);
  CHECK(f1->force == f2->force);
  CHECK(f1->speed == f2->speed);
  CHECK(f1->x == f2->x);
  // the force on an element: |force| of each of its pairs, added in pair order
  std::vector<float> force(w.size(), 0.0f);
  for (std::size_t p = 0; p < table.pairs.size(); ++p) {
    const auto fm = static_cast<float>(std::hypot(table.pairs.fx(p), table.pairs.fy(p)));
    force[static_cast<std::size_t>(table.pairs.i[p])] += fm;
    force[static_cast<std::size_t>(table.pairs.j[p])] += fm;
  }
  // and each wall's contact: its spring's normal and shear force
  for (std::size_t k = 0; k < w.size(); ++k)
    for (std::size_t q = 0; q < walls.list.size(); ++q) {
      const Wall& wa = walls.list[q];
      const double d = wa.side * ((wa.vertical ? s.x[k] : s.y[k]) - wa.pos);
      if (walls.mask[k] != 0 && d < s.r[k])
        force[k] += static_cast<float>(std::hypot(wa.law.kn * (s.r[k] - d), walls.shear[q * w.size() + k]));
    }
  CHECK(f2->force == force);
  // ANS: the mean over the initial neighbour pairs of |separation now - then|, in pair order
  double sum = 0;
  for (const auto& p : testing::measures(w).initial_pairs)
    sum += std::abs(std::hypot(s.x[static_cast<std::size_t>(p.j)] - s.x[static_cast<std::size_t>(p.i)],
                               s.y[static_cast<std::size_t>(p.j)] - s.y[static_cast<std::size_t>(p.i)]) -
                    double(p.d0));
  CHECK(m2.ans_m == Approx(sum / double(testing::measures(w).initial_pairs.size())).epsilon(1e-12));
  CHECK(m2.ans_m > 0);
}
