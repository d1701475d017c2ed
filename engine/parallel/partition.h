#pragma once
// Partition: which pairs, elements and wall candidates each thread of a team takes in a
// step. The pairs go in blocks, thread t taking the fraction share[t] of them; each
// thread's elements start at the first element i of its pairs (the pairs are sorted by
// i), so that the slots an element sums were mostly written on its own core, and its wall
// candidates are those of its elements. The shares are learnt from each thread's busy
// time (rebalance): which part of the pack costs more per pair, or which core another
// program is using, is not known ahead. Which thread takes what changes no bit. Plain
// value; the thread that steps the World.
#include <cstdint>
#include <vector>

namespace decm {

// A half-open range [begin, end) of indices.
struct Range {
  std::int64_t begin = 0, end = 0;
  std::int64_t size() const { return end - begin; }
};

class Partition {
 public:
  // pairs per block: the unit of the split, and of one call of the pair kernel (so that
  // its dispatch costs nothing per pair)
  static constexpr std::int64_t kBlock = 256;

  // The split for `threads` threads of `pairs` pairs whose first elements are pair_i
  // (sorted), `elements` elements and the wall candidates cand (sorted).
  void split(int threads, const std::int32_t* pair_i, std::int64_t pairs, std::int64_t elements,
             const std::int32_t* cand, std::int64_t n_cand);
  int threads() const { return static_cast<int>(share_.size()); }
  Range pairs(int t) const;
  Range elements(int t) const;
  Range candidates(int t) const;
  // After a step on this split: busy_s[t] is the time thread t worked [s]. Each share
  // moves a tenth of the way towards the split at which every thread takes the same time
  // (a tenth, so that one step disturbed by the system shifts little); a thread that
  // did not work (0) leaves the split as it is.
  void rebalance(const std::vector<double>& busy_s);

 private:
  std::vector<double> share_;
  std::vector<std::int64_t> block_start_, elem_start_, cand_start_;
  std::int64_t pairs_ = 0;
};

}  // namespace decm
