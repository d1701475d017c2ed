#pragma once
// Scheduler: the one way the engine runs work on threads. A World owns one, sized by the
// World's thread count; every parallel phase is a run() of it: each thread of the team
// runs the phase on its own ranges (the step's Partition, or an even split), and run()
// returns when all have. No path depends on the thread count: a team of one runs the
// same code without a region, and any thread count gives the same bits (the phases
// write only their own elements, pairs or slots, and reduce in thread order).
//
// Hosting: a phase needs a team of OpenMP threads. host(main) opens one OpenMP region for
// many phases (World::run's steps) and its threads wait for each phase between two spin
// barriers (engine/parallel/spin_barrier.h) instead of being forked and joined for it; a
// run() outside host() hosts itself for that one call. A region inside another OpenMP
// region gets one thread (OpenMP's nesting), and the team is then one thread.
//
// Thread safety: the thread that steps the World calls everything here; the phases run
// by run() must not throw.
#include <omp.h>

#include <algorithm>
#include <exception>
#include <type_traits>
#include <vector>

#include "engine/parallel/partition.h"
#include "engine/parallel/spin_barrier.h"

namespace decm {

class Scheduler {
 public:
  explicit Scheduler(int threads = 1) : size_(std::max(1, threads)) {}
  Scheduler(const Scheduler& o) : size_(o.size_), split_(o.split_) {}  // the team is not copied: it is rebuilt
  Scheduler& operator=(const Scheduler& o) {
    size_ = o.size_;
    split_ = o.split_;
    return *this;
  }

  int threads() const { return size_; }  // asked for
  void set_threads(int threads) { size_ = std::max(1, threads); }
  // Threads of the team running now (1 outside host()).
  int team() const { return n_ > 0 ? n_ : 1; }

  // Runs main() on the calling thread as thread 0 of a team that serves its run() calls
  // until main returns. Rethrows what main throws (once the team is dissolved).
  template <class Main>
  void host(Main&& main);

  // The step's split for the team running now (Partition::split): inside host(), so that
  // the run() calls that use it run on that team.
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
    if (n_ > 1) work_.wait();
  }

 private:
  int size_ = 1;
  Partition split_;
  // the hosted team (n_ = 0: none)
  int n_ = 0;
  SpinBarrier go_, done_, work_;
  void (*call_)(const void*, int, int) = nullptr;
  const void* job_ = nullptr;
  bool quit_ = false;
};

template <class Main>
void Scheduler::host(Main&& main) {
  if (n_ > 0) {  // hosting already
    main();
    return;
  }
  if (size_ == 1 || omp_in_parallel()) {
    n_ = 1;
    try {
      main();
    } catch (...) {
      n_ = 0;
      throw;
    }
    n_ = 0;
    return;
  }
  std::exception_ptr error;
#pragma omp parallel num_threads(size_)
  {
#pragma omp single
    {
      n_ = omp_get_num_threads();  // the region may have fewer threads than asked for
      go_.reset(n_);
      done_.reset(n_);
      work_.reset(n_);
      quit_ = false;
    }
    if (omp_get_thread_num() == 0) {
      try {
        main();
      } catch (...) {
        error = std::current_exception();
      }
      quit_ = true;
      go_.wait();
    } else {
      for (const int me = omp_get_thread_num();;) {
        go_.wait();
        if (quit_) break;
        call_(job_, n_, me);
        done_.wait();
      }
    }
  }
  n_ = 0;
  if (error) std::rethrow_exception(error);
}

template <class F>
void Scheduler::run(F&& f) {
  if (n_ == 0) {
    host([&] { run(f); });
    return;
  }
  if (n_ == 1) {
    f(0, 1);
    return;
  }
  using Fn = std::remove_reference_t<F>;
  job_ = static_cast<const void*>(&f);
  call_ = [](const void* job, int n, int me) { (*static_cast<Fn*>(const_cast<void*>(job)))(me, n); };
  go_.wait();
  f(0, n_);
  done_.wait();
}

}  // namespace decm
