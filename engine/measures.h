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
  // The output cadence: a metrics row every this many compression steps
  // (output.metrics_every_m of convergence, at least 1); from the config, not saved.
  std::int64_t every_steps = 1;
  // Whether the steps at that cadence keep their positions in the tracker (World::
  // keep_measure_references); not saved.
  bool keep_at_rows = false;
};

}  // namespace decm
