#pragma once
// StepProfile: time spent in each phase of World::step, accumulated since construction.
// Written by the engine thread (the step's thread 0 times its phases), read between steps.
#include <cstdint>

namespace decm {

// Neighbour list (the rebuild test and rebuilds), pair contacts, wall contacts (as
// thread 0 saw them: each thread evaluates its share of the pairs, then its share of the
// wall contacts; the wait for the other threads counts with the pairs), integration
// (velocity Verlet's drift, the sum of each element's forces and the update).
// Diagnostics are not part of a step.
struct StepProfile {
  double neighbour_s = 0, pairs_s = 0, walls_s = 0, integrate_s = 0;  // [s]
  std::int64_t steps = 0, rebuilds = 0;
};

}  // namespace decm
