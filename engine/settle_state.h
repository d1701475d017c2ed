#pragma once
// SettleState: where the pack is in settling under its weight before compression (the
// paper's criterion, section 2.2: every element's net force a small fraction of its
// weight). Owned by World::Impl; the engine thread, and the update's threads each on its
// own elements of force_ratio.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace decm {

struct SettleState {
  std::int64_t steps = 0;           // settling steps done
  double gamma_per_s = 0;           // extra damping while settling [1/s]
  std::int64_t free_since = -1;     // the step the extra damping was removed at (-1: not yet)
  double last_max_force_ratio = 0;  // largest |net force| / weight at the last check
  std::vector<double> force_ratio;  // per element: |net force| / weight at a checked step

  // The drag the update applies now [1/s]: the extra damping until it is removed.
  double drag_per_s(bool settling) const { return settling && free_since < 0 ? gamma_per_s : 0.0; }
  std::size_t bytes() const { return force_ratio.capacity() * sizeof(double); }
};

}  // namespace decm
