#pragma once
// A barrier for the threads of one OpenMP team that spins before it sleeps.
//
// Why not `#pragma omp barrier`: libgomp's barrier makes a futex wake system call on
// every barrier, whether or not a thread sleeps on it, and on this project's VMs that
// call costs 1.4 us (docs/PERFORMANCE.md), on the critical path of every step. Here the
// last thread to arrive only stores the new generation; the others spin on it, and only
// a thread that has waited long (a preempted partner, an oversubscribed machine) sleeps
// in std::atomic::wait, which the last thread's notify_all then wakes (that call is
// cheap when nobody sleeps).
#include <atomic>
#include <cstdint>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace decm {

class SpinBarrier {
 public:
  int size() const { return n_; }
  // Re-arms the barrier for n threads; only while no thread is inside wait().
  void reset(int n) {
    n_ = n;
    count_.store(0, std::memory_order_relaxed);
  }

  // Returns when all n threads have called wait() (in this generation). Orders memory
  // like a barrier: what a thread wrote before wait() is visible to all after it.
  void wait() {
    const std::uint32_t gen = gen_.load(std::memory_order_acquire);
    if (count_.fetch_add(1, std::memory_order_acq_rel) + 1 == n_) {
      count_.store(0, std::memory_order_relaxed);  // before the release below
      gen_.store(gen + 1, std::memory_order_release);
      gen_.notify_all();
      return;
    }
    for (int i = 0; i < kSpins; ++i) {
      if (gen_.load(std::memory_order_acquire) != gen) return;
#if defined(__x86_64__) || defined(__i386__)
      _mm_pause();
#endif
    }
    for (std::uint32_t g = gen; g == gen; g = gen_.load(std::memory_order_acquire)) gen_.wait(gen, std::memory_order_acquire);
  }

 private:
  static constexpr int kSpins = 1 << 16;  // pauses before sleeping: a few ms at most
  alignas(64) std::atomic<int> count_{0};
  alignas(64) std::atomic<std::uint32_t> gen_{0};
  int n_ = 1;
};

}  // namespace decm
