#pragma once
// A barrier for the threads of one OpenMP team that spins before it sleeps, and a
// one-way hand-over between two threads.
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
#include <thread>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace decm {

inline void cpu_pause() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}

// Returns once a holds v (acquire): spins, then yields the core (a preempted or
// oversubscribed partner). For one thread's hand-over to another within a step.
inline void wait_for_value(const std::atomic<std::uint64_t>& a, std::uint64_t v) {
  for (int i = 0; a.load(std::memory_order_acquire) != v; ++i) {
    if (i < (1 << 16))
      cpu_pause();
    else
      std::this_thread::yield();
  }
}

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
      cpu_pause();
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
