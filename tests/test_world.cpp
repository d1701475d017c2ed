// The World as a whole: the Table 1 pack, settling, determinism across threads,
// bitwise resume, and instability reported rather than exploding.
#include <omp.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>

#include "engine/preset.h"
#include "engine/world_impl.h"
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

TEST_CASE("metrics and frames are the same bits for 1 and 2 threads; a frame's force sums each element's pairs",
          "[world][metrics][determinism]") {
  // a classroom-size pack (2,995 elements, over 4,096 pairs: metrics() and the frame take
  // their OpenMP paths) compressed fast enough to have contacts at the walls and a wedge
  Config c = small_wedge(10, 300);
  c.motion.step_m = 0.05;
  omp_set_num_threads(2);
  World w(c);
  while (w.phase() == Phase::Settling) w.step();
  w.run(1500);
  w.keep_measure_reference();
  w.run(500);
  const World::Impl& s = w.state();
  REQUIRE(s.pairs.size() >= 4096);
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
  for (std::size_t p = 0; p < s.pairs.size(); ++p) {
    const auto fm = static_cast<float>(std::hypot(s.pairs.fx(p), s.pairs.fy(p)));
    force[static_cast<std::size_t>(s.pairs.i[p])] += fm;
    force[static_cast<std::size_t>(s.pairs.j[p])] += fm;
  }
  CHECK(f2->force == force);
  // ANS: the mean over the initial neighbour pairs of |separation now - then|, in pair order
  double sum = 0;
  for (const auto& p : s.initial_pairs)
    sum += std::abs(std::hypot(s.x[static_cast<std::size_t>(p.j)] - s.x[static_cast<std::size_t>(p.i)],
                               s.y[static_cast<std::size_t>(p.j)] - s.y[static_cast<std::size_t>(p.i)]) -
                    double(p.d0));
  CHECK(m2.ans_m == Approx(sum / double(s.initial_pairs.size())).epsilon(1e-12));
  CHECK(m2.ans_m > 0);
}
