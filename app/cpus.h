#pragma once
// The CPUs this process may use, and a thread pinned to one of them for a while.
#include <omp.h>
#include <pthread.h>
#include <sched.h>

#include <vector>

namespace decm::app {

// The CPUs this process may run on, in order. With OpenMP places (OMP_PLACES or
// OMP_PROC_BIND set) libgomp binds the initial thread to the first place at start-up, so
// that thread's mask is not the process's: then it is every place's CPUs.
inline std::vector<int> process_cpus() {
  cpu_set_t mask;
  CPU_ZERO(&mask);
  if (const int places = omp_get_num_places(); places > 0) {
    for (int p = 0; p < places; ++p) {
      std::vector<int> ids(static_cast<std::size_t>(omp_get_place_num_procs(p)));
      omp_get_place_proc_ids(p, ids.data());
      for (const int id : ids)
        if (id >= 0 && id < CPU_SETSIZE) CPU_SET(id, &mask);
    }
  } else if (sched_getaffinity(0, sizeof mask, &mask) != 0) {
    return {};
  }
  std::vector<int> cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c)
    if (CPU_ISSET(c, &mask)) cpus.push_back(c);
  return cpus;
}

// The calling thread on one CPU for the scope's life (none for cpu < 0), then given its
// mask back. Threads and processes it starts meanwhile inherit the one CPU.
class PinnedTo {
 public:
  explicit PinnedTo(int cpu) {
    if (cpu < 0 || pthread_getaffinity_np(pthread_self(), sizeof before_, &before_) != 0) return;
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(cpu, &one);
    pinned_ = pthread_setaffinity_np(pthread_self(), sizeof one, &one) == 0;
  }
  ~PinnedTo() {
    if (pinned_) pthread_setaffinity_np(pthread_self(), sizeof before_, &before_);
  }
  PinnedTo(const PinnedTo&) = delete;
  PinnedTo& operator=(const PinnedTo&) = delete;
  bool pinned() const { return pinned_; }

 private:
  cpu_set_t before_{};
  bool pinned_ = false;
};

}  // namespace decm::app
