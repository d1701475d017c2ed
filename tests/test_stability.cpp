// The integrators' stability limit for a pack (engine/config.h, stability_limit_s): a
// settled pile whose elements are given random spins must stay bounded just below the
// limit and run away just above it.
#include <catch2/catch.hpp>
#include <cmath>

#include "tests/scenes.h"

namespace decm::test {

namespace {
// A settled pile (6 layers of 30 discs: its interior elements have six contacts), then
// the time step set to `fraction` of the limit and every element given a random spin of
// about 1e-3 rad/s: the largest spin after `steps` steps over the largest at the start
// (infinite if the run went unstable).
double spin_growth(double fraction, int steps) {
  Config c = small_wedge(6, 30);
  c.material.mu = 1e6;  // no sliding: the springs stay linear
  c.time.integrator = "verlet";
  c.time.dt_over_period = 0.01;
  World w(c);
  while (w.phase() == Phase::Settling) w.step();
  testing::set_dt(w, fraction * stability_limit_s(c));
  for (auto& wall : testing::walls(w).list) wall.speed = 0.0;  // a pile at rest: nothing drives it but the spins
  Particles& s = testing::particles(w);
  std::uint64_t seed = 12345;
  auto uniform = [&seed] {  // a small LCG: the same start on every machine
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    return double(seed >> 11) / double(1ULL << 53) - 0.5;
  };
  double w0 = 0;
  for (std::size_t k = 0; k < w.size(); ++k) {
    s.w[k] += 2e-3 * uniform();
    w0 = std::max(w0, std::abs(s.w[k]));
  }
  try {
    for (int k = 0; k < steps; ++k) w.step();
  } catch (const Unstable&) {
    return INFINITY;  // ran away faster than an elastic wave crosses two elements
  }
  double wmax = 0;
  for (std::size_t k = 0; k < w.size(); ++k) wmax = std::max(wmax, std::abs(s.w[k]));
  return wmax / w0;
}
}  // namespace

TEST_CASE("Verlet's limit for a pack: spins in a settled pile die down at 0.9 of it and grow at 1.1", "[stability]") {
  // 3,000 steps are about 500 periods of the fastest mode
  const double below = spin_growth(0.9, 3000);
  const double above = spin_growth(1.1, 3000);
  INFO("spin growth at 0.9 of the limit " << below << ", at 1.1 " << above);
  // measured: 0.047 and 62 (the pile's fastest mode is a little slower than the
  // bulk's, whose six contacts every element would have, so the growth at 1.1 is slow)
  CHECK(below < 1.0);
  CHECK(above > 10.0);
}

}  // namespace decm::test
