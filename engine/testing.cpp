// Test and tooling access to a World's parts (testing.h).
#include "engine/testing.h"

#include "engine/world_impl.h"

namespace decm {

struct TestingAccess {
  static World::Impl& of(World& w) { return *w.impl_; }
  static const World::Impl& of(const World& w) { return *w.impl_; }
};

namespace testing {

Particles& particles(World& w) { return TestingAccess::of(w).particles; }
const Particles& particles(const World& w) { return TestingAccess::of(w).particles; }
ContactTable& contacts(World& w) { return TestingAccess::of(w).contacts; }
const ContactTable& contacts(const World& w) { return TestingAccess::of(w).contacts; }
Walls& walls(World& w) { return TestingAccess::of(w).walls; }
const Walls& walls(const World& w) { return TestingAccess::of(w).walls; }
Measures& measures(World& w) { return TestingAccess::of(w).measures; }
const Measures& measures(const World& w) { return TestingAccess::of(w).measures; }

void set_phase(World& w, Phase p) { TestingAccess::of(w).clock.phase = p; }
void set_dt(World& w, double dt_s) { TestingAccess::of(w).clock.dt = dt_s; }
void set_threads(World& w, int threads) { TestingAccess::of(w).sched.set_threads(threads); }
void rebuild(World& w) { TestingAccess::of(w).rebuild(); }

}  // namespace testing
}  // namespace decm
