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

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace decm {

inline void cpu_pause() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}

// Pauses a waiting thread spins before it sleeps: tens of microseconds (a pause is
// 10-140 cycles, by CPU), several times the waits of a step but short of a scheduler's
// time slice, so that a waiter whose partner was preempted (another program on its core)
// gives its own core up and the partner can be moved there.
constexpr int kSpinsBeforeSleep = 4096;

// Returns once a holds v (acquire): spins, then sleeps in std::atomic::wait. The
// thread that stores v must call a.notify_all() after the store. For one thread's
// hand-over to another within a step. 32 bits, as the barrier's generation: libstdc++
// waits on such an atomic's own futex, and its notify_all only reads whether anyone
// sleeps; on a 64-bit atomic it also increments a counter shared by all waits of the
// process, a cache line that then crosses between the cores at every notify (2-3 % of
// a step at 250 ns between them).
inline void wait_for_value(const std::atomic<std::uint32_t>& a, std::uint32_t v) {
  for (int i = 0; i < kSpinsBeforeSleep; ++i) {
    if (a.load(std::memory_order_acquire) == v) return;
    cpu_pause();
  }
  for (std::uint32_t now = a.load(std::memory_order_acquire); now != v; now = a.load(std::memory_order_acquire))
    a.wait(now, std::memory_order_acquire);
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
      count_.store(0, std::memory_order_relaxed);  // before the store below releases the others
      gen_.store(gen + 1);  // seq_cst: ordered before notify_all's look for sleepers
      gen_.notify_all();
      return;
    }
    // no thread can be a generation ahead: the next one needs this thread's arrival
    wait_for_value(gen_, gen + 1);
  }

 private:
  alignas(64) std::atomic<int> count_{0};
  alignas(64) std::atomic<std::uint32_t> gen_{0};
  int n_ = 1;
};

}  // namespace decm
