#pragma once
// One OpenMP region for many steps: World::run hosts a team whose threads wait for the
// work of each parallel phase instead of being forked and joined by libgomp for it.
//
// Why: a libgomp fork and join cost 2-5 us each on this project's VMs with the two
// virtual cores far apart (a futex wake system call at each, and the team's bookkeeping
// lines crossing between the cores), several per cent of a 190 us step. Inside host_team(),
// parallel_region() called on the hosting thread hands its function to the team through
// two spin barriers (engine/spin_barrier.h); called anywhere else, it opens an OpenMP
// region as before. Code that runs inside a region's function may use `omp barrier` and
// `omp single`: every thread of the team runs the function, so they bind to the host's
// region as they would to a region of its own. OpenMP regions opened inside host_team() by
// other code are nested and run on one thread.
#include <omp.h>

#include <exception>
#include <type_traits>

#include "engine/spin_barrier.h"

namespace decm {

namespace team_detail {
struct State {
  SpinBarrier go, done;
  void (*call)(const void*, int, int) = nullptr;
  const void* job = nullptr;
  bool quit = false;
  int n = 1;
};
// the team hosted by this thread (host_team()'s caller), if any
inline thread_local State* hosted = nullptr;
}  // namespace team_detail

// Runs f(nthreads, me) on each thread of a team: the hosted team when the calling
// thread hosts one, else an OpenMP region of the default size (or, when !parallel, the
// calling thread alone, without a region). Returns when every thread has returned.
template <class F>
void parallel_region(bool parallel, F&& f) {
  if (team_detail::State* st = team_detail::hosted) {
    using Fn = std::remove_reference_t<F>;
    st->job = static_cast<const void*>(&f);
    st->call = [](const void* job, int n, int me) { (*static_cast<const Fn*>(job))(n, me); };
    st->go.wait();
    f(st->n, 0);
    st->done.wait();
    return;
  }
  if (!parallel) {
    f(1, 0);
    return;
  }
#pragma omp parallel
  f(omp_get_num_threads(), omp_get_thread_num());
}

// Runs main() on the calling thread as thread 0 of one OpenMP region of `threads`
// threads, the others serving its parallel_region() calls until main returns. Rethrows
// what main throws (after the team is dissolved).
template <class Main>
void host_team(int threads, Main&& main) {
  team_detail::State st;
  std::exception_ptr error;
#pragma omp parallel num_threads(threads)
  {
#pragma omp single
    {
      st.n = omp_get_num_threads();  // the region may have fewer threads than asked for
      st.go.reset(st.n);
      st.done.reset(st.n);
    }
    if (omp_get_thread_num() == 0) {
      team_detail::hosted = &st;
      try {
        main();
      } catch (...) {
        error = std::current_exception();
      }
      team_detail::hosted = nullptr;
      st.quit = true;
      st.go.wait();
    } else {
      for (const int me = omp_get_thread_num();;) {
        st.go.wait();
        if (st.quit) break;
        st.call(st.job, st.n, me);
        st.done.wait();
      }
    }
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace decm
