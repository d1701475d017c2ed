#pragma once
// A barrier for the threads of one team that spins before it sleeps.
//
// Why not `#pragma omp barrier`: libgomp's barrier makes a futex wake system call at every
// barrier, whether or not a thread sleeps on it, and that call sits on the critical path
// of every step (docs/PERFORMANCE.md, "Barriers"). Here the last thread to arrive only
// stores the new generation; the others spin on it, and only a thread that has waited
// long (a preempted partner, a machine with more threads than cores) sleeps in
// std::atomic::wait, which the last thread's notify_all then wakes (cheap when nobody
// sleeps). The generation is 32 bits: libstdc++ waits on such an atomic's own futex,
// while a 64-bit one shares a process-wide counter that every notify writes.
#include <atomic>
#include <cstdint>
#include <thread>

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
      count_.store(0, std::memory_order_relaxed);  // before the store below releases the others
      gen_.store(gen + 1);                         // seq_cst: ordered before notify_all's look for sleepers
      gen_.notify_all();
      return;
    }
    // no thread can be a generation ahead: the next one needs this thread's arrival
    for (int i = 0; i < kSpinsBeforeYield; ++i) {
      if (gen_.load(std::memory_order_acquire) != gen) return;
      pause();
    }
    // a partner that is not running (more threads than cores) gets the core at once
    for (int i = 0; i < kYieldsBeforeSleep; ++i) {
      if (gen_.load(std::memory_order_acquire) != gen) return;
      std::this_thread::yield();
    }
    for (std::uint32_t now = gen_.load(std::memory_order_acquire); now == gen;
         now = gen_.load(std::memory_order_acquire))
      gen_.wait(now, std::memory_order_acquire);
  }

 private:
  // Pauses a waiting thread spins, then yields before it sleeps: the spin covers the
  // waits of a step on cores of its own; the yields hand the core to a partner that is
  // runnable but not running; past both (a partner preempted for long, an idle team) the
  // thread sleeps and gives its core up.
  static constexpr int kSpinsBeforeYield = 4096;
  static constexpr int kYieldsBeforeSleep = 64;
  static void pause() {
#if defined(__x86_64__) || defined(__i386__)
    _mm_pause();
#endif
  }
  alignas(64) std::atomic<int> count_{0};
  alignas(64) std::atomic<std::uint32_t> gen_{0};
  int n_ = 1;
};

}  // namespace decm
