#pragma once
// Scheduler: the one way the engine runs work on threads. A World owns one, sized by the
// World's thread count; every parallel phase is a run() of it: each thread of the team
// runs the phase on its own ranges (the step's Partition, or an even split), and run()
// returns when all have. No path depends on the thread count: a team of one runs the
// same code on the calling thread, and any thread count gives the same bits (the phases
// write only their own elements, pairs or slots, and reduce in thread order).
//
// The team: the calling thread is thread 0; threads 1..n-1 are the Scheduler's own,
// started at its first run() and kept until it is destroyed or resized. Between phases
// they wait on a barrier that spins briefly and then sleeps (engine/parallel/spin_barrier.h),
// so an idle World, or a machine with more threads than cores, costs no core. The team
// does not depend on OpenMP's state: not on its wait policy (libgomp's idle threads spin
// for about a millisecond between regions, which on a shared machine takes the core
// from the other processes' threads), nor on whether the caller is inside a region.
//
// Thread safety: the thread that steps the World calls everything here; the phases run
// by run() must not throw.
#include <algorithm>
#include <thread>
#include <type_traits>
#include <vector>

#include "engine/parallel/partition.h"
#include "engine/parallel/spin_barrier.h"

namespace decm {

class Scheduler {
 public:
  explicit Scheduler(int threads = 1) : size_(std::max(1, threads)) {}
  // the team is not copied: a copy starts its own at its first run()
  Scheduler(const Scheduler& o) : size_(o.size_), split_(o.split_) {}
  Scheduler& operator=(const Scheduler& o) {
    if (this != &o) {
      set_threads(o.size_);
      split_ = o.split_;
    }
    return *this;
  }
  ~Scheduler() { stop(); }

  int threads() const { return size_; }
  // Only between phases; the team is rebuilt at the next run().
  void set_threads(int threads) {
    threads = std::max(1, threads);
    if (threads != size_) stop();
    size_ = threads;
  }
  // Threads a run() runs on.
  int team() const { return size_; }

  // The step's split for the team (Partition::split).
  void split(const std::int32_t* pair_i, std::int64_t pairs, std::int64_t elements, const std::int32_t* cand,
             std::int64_t n_cand) {
    split_.split(team(), pair_i, pairs, elements, cand, n_cand);
  }
  const Partition& partition() const { return split_; }
  // After a step on the split: each thread's busy time [s] (Partition::rebalance).
  void rebalance(const std::vector<double>& busy_s) { split_.rebalance(busy_s); }

  // Runs f(thread, threads) on every thread of the team; returns when all have returned.
  template <class F>
  void run(F&& f);
  // Runs f(thread, threads, range) with [0, n) split evenly in thread order.
  template <class F>
  void run_even(std::int64_t n, F&& f) {
    run([&](int t, int nt) { f(t, nt, Range{n * t / nt, n * (t + 1) / nt}); });
  }
  // Inside run(): returns when every thread of the team has called it.
  void barrier() {
    if (size_ > 1) work_.wait();
  }

 private:
  int size_ = 1;
  Partition split_;
  std::vector<std::thread> workers_;  // threads 1..size_-1 once started
  SpinBarrier go_, done_, work_;
  void (*call_)(const void*, int, int) = nullptr;
  const void* job_ = nullptr;
  bool quit_ = false;  // written before go_ releases the workers

  void start() {
    go_.reset(size_);
    done_.reset(size_);
    work_.reset(size_);
    quit_ = false;
    for (int me = 1; me < size_; ++me)
      workers_.emplace_back([this, me] {
        for (;;) {
          go_.wait();
          if (quit_) return;
          call_(job_, size_, me);
          done_.wait();
        }
      });
  }
  void stop() {
    if (workers_.empty()) return;
    quit_ = true;
    go_.wait();
    for (std::thread& t : workers_) t.join();
    workers_.clear();
  }
};

template <class F>
void Scheduler::run(F&& f) {
  if (size_ == 1) {
    f(0, 1);
    return;
  }
  if (workers_.empty()) start();
  using Fn = std::remove_reference_t<F>;
  job_ = static_cast<const void*>(&f);
  call_ = [](const void* job, int n, int me) { (*static_cast<Fn*>(const_cast<void*>(job)))(me, n); };
  go_.wait();
  f(0, size_);
  done_.wait();
}

}  // namespace decm
