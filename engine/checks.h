#pragma once
// Checks: the diagnosis of a step that went wrong. A step ends in Unstable when a pair or
// a wall contact is deeper than its limit, an element runs away, the backstop is too fast
// for the pack to follow, or the pack does not settle; the message says what, when and
// where, and what most likely caused it. Rare paths, serial, on the World's state as the
// failing step left it (no element moves once a contact is too deep).
#include "engine/world_impl.h"

namespace decm {

// A backstop faster than this fraction of the pack's response speed 2R sqrt(kn/m) strikes
// faster than the pack can get out of the way: no run is quasi-static
// (docs/PERFORMANCE.md, "Hard cases").
constexpr double kMaxBackstopFraction = 0.1;

// The speed at which the pack responds: one element's width per response time
// 1 / sqrt(kn / m) [m/s].
double response_speed(const Config& c);

// Before a compression step: throws Unstable if the backstop is too fast.
void check_backstop_speed(const World::Impl& w);
// After the forces: throws Unstable naming the deepest pair.
[[noreturn]] void throw_pair_too_deep(const World::Impl& w);
// After the update: throws Unstable naming the first element too fast.
[[noreturn]] void throw_runaway(const World::Impl& w);
// After the forces: throws Unstable naming the element pressed deepest into a wall.
[[noreturn]] void throw_wall_too_deep(const World::Impl& w);
// When settling has run settle.max_steps steps.
[[noreturn]] void throw_not_settled(const World::Impl& w);

}  // namespace decm
