#pragma once
// Fields of the paper's section 2.5, computed from positions alone so that the engine
// (live frames, metrics) and the renderer (stages read back from disc) share one code.
// Pure functions, no state: any thread.
#include <cstdint>
#include <span>
#include <vector>

namespace decm {

// A pair of neighbours i < j: centres within factor * (ri + rj) (the paper: 1.5).
struct NeighbourPair {
  std::int32_t i, j;
  float d0;  // separation when the pair was found [m]
};

// All neighbour pairs, O(N) with a cell grid. Sorted by (i, j).
std::vector<NeighbourPair> find_neighbours(std::span<const float> x, std::span<const float> y, std::span<const float> r,
                                           double factor = 1.5);

// Recent neighbour shift: for each element, the largest change of separation,
// (d_now - d_then), over the pairs that were neighbours "then" (pairs carry d0). Signed:
// an element all of whose neighbours came closer has a negative shift (the paper's light
// grey). Elements with no neighbour get 0.
std::vector<float> neighbour_shift(std::span<const NeighbourPair> pairs, std::span<const float> x,
                                   std::span<const float> y, std::size_t n);

// Uplift: y_now - y_then per element [m], in the frame of the base.
std::vector<float> uplift(std::span<const float> y_then, std::span<const float> y_now);

// Average neighbour shift (Fig. 11): mean over the pairs of |d_now - d0| [m].
double average_neighbour_shift(std::span<const NeighbourPair> pairs, std::span<const float> x,
                               std::span<const float> y);
double average_neighbour_shift(std::span<const NeighbourPair> pairs, std::span<const double> x,
                               std::span<const double> y);

// Keeps references from the past few intervals so that a stream of frames (a live run,
// a movie) can be coloured by shift and uplift over the last `interval_m` of
// convergence. Owned by whoever consumes the frames; one thread.
struct Frame;
class IntervalTracker {
 public:
  explicit IntervalTracker(double interval_m = 1824.0) : interval_m_(interval_m) {}
  void set_interval(double interval_m);
  double interval() const { return interval_m_; }
  // Fills f.shift, f.uplift and f.interval_m against the reference nearest to
  // f.convergence_m - interval (the earliest one while the run is younger), and keeps f
  // as a future reference when enough convergence has passed since the last one.
  void apply(Frame& f);
  void clear() { refs_.clear(); }

 private:
  struct Ref {
    double convergence_m;
    std::vector<float> x, y;
    std::vector<NeighbourPair> pairs;
  };
  double interval_m_;
  std::vector<Ref> refs_;
};

}  // namespace decm
