#pragma once
// ThreadTuner: picks the engine's OpenMP thread count from the rates it measures, for a
// run that was not told how many threads to use. All cores is the fastest on an idle
// machine, but when another program keeps one core busy the threads wait for each other at
// every barrier: on this project's 2-core machine two threads then did 5.4 M
// element-steps/s against one thread's 21.8 M (docs/PERFORMANCE.md). Any thread count
// gives the same bits, so switching changes nothing but the speed. Plain value, one thread.
#include <cstdint>
#include <vector>

namespace decm::app {

class ThreadTuner {
 public:
  // Candidates: all cores and one thread.
  explicit ThreadTuner(int max_threads) {
    counts_.push_back(max_threads > 1 ? max_threads : 1);
    if (max_threads > 1) counts_.push_back(1);
    rate_.assign(counts_.size(), -1);
  }

  // The thread count for the next chunk of steps.
  int threads() const { return counts_[current_]; }

  // After a chunk of `steps` steps on threads() that took `seconds`: keeps the rate and
  // chooses the next count. An untried count is tried; then the fastest runs, and the
  // other is tried again after retry_s_ seconds, or at once when the rate falls to half of
  // what it was (another program has started: the new rate replaces the old). A trial that
  // loses doubles the wait for the next (on a loaded machine a trial of all cores costs
  // several chunks' time), up to kMaxRetryS; one that wins starts it again at kRetryS.
  void record(std::int64_t steps, double seconds) {
    if (steps <= 0 || !(seconds > 0)) return;
    const double r = double(steps) / seconds;
    double& kept = rate_[current_];
    const bool dropped = kept > 0 && r < 0.5 * kept;
    kept = kept > 0 && !dropped ? 0.5 * (kept + r) : r;
    for (std::size_t k = 0; k < counts_.size(); ++k)
      if (rate_[k] < 0) {
        current_ = k;
        return;
      }
    std::size_t best = 0;
    for (std::size_t k = 1; k < counts_.size(); ++k)
      if (rate_[k] > rate_[best]) best = k;
    since_trial_s_ += seconds;
    if (trial_) {
      trial_ = false;
      retry_s_ = best == current_ ? kRetryS : std::min(2 * retry_s_, kMaxRetryS);
      since_trial_s_ = 0;
    } else if (best == current_ && counts_.size() > 1 && (dropped || since_trial_s_ >= retry_s_)) {
      current_ = best == 0 ? 1 : 0;  // try the other
      trial_ = true;
      return;
    }
    current_ = best;  // (the other, at once, when this count's rate has just fallen below it)
  }

  // Steps per second last measured for a count (-1: not yet).
  double rate(int threads) const {
    for (std::size_t k = 0; k < counts_.size(); ++k)
      if (counts_[k] == threads) return rate_[k];
    return -1;
  }

 private:
  static constexpr double kRetryS = 2, kMaxRetryS = 32;
  std::vector<int> counts_;
  std::vector<double> rate_;
  std::size_t current_ = 0;
  bool trial_ = false;
  double retry_s_ = kRetryS, since_trial_s_ = 0;
};

}  // namespace decm::app
