#pragma once
// Test and tooling access to a World's parts: for tests that set up a state no preset
// makes (a kicked element, a corrupt snapshot, another skin), and for tools that compare
// with another program. Not an API for runs: a change made here bypasses the checks a
// preset passes, and must be made between steps only, by the thread that steps the
// World. The parts are the plain value types of engine/particles.h, contact_table.h,
// walls.h and measures.h.
#include "engine/contact_table.h"
#include "engine/measures.h"
#include "engine/particles.h"
#include "engine/walls.h"
#include "engine/world.h"

namespace decm::testing {

Particles& particles(World& w);
const Particles& particles(const World& w);
ContactTable& contacts(World& w);
const ContactTable& contacts(const World& w);
Walls& walls(World& w);
const Walls& walls(const World& w);
Measures& measures(World& w);
const Measures& measures(const World& w);

void set_phase(World& w, Phase p);
void set_dt(World& w, double dt_s);
// The World's threads from now on (its scheduler's team).
void set_threads(World& w, int threads);
// Rebuilds the neighbour list and the wall candidates now, from the positions as they are.
void rebuild(World& w);

}  // namespace decm::testing
