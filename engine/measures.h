#pragma once
// Measures: what the World keeps to measure a change over an interval of convergence:
// the positions at past output rows (uplift, neighbour shift, the growth mode) and the
// neighbours at the start of compression (the average neighbour shift, ANS). Owned by
// World::Impl and saved in its snapshot, so that a resumed run measures from the same
// references as an uninterrupted one. The engine thread only.
#include <cstdint>
#include <vector>

#include "engine/fields.h"
#include "engine/wedge.h"

namespace decm {

struct Measures {
  MeasureTracker tracker;                    // positions at past output rows
  std::vector<NeighbourPair> initial_pairs;  // neighbours at the start of compression (ANS)
};

}  // namespace decm
