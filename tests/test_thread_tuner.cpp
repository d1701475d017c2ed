// The run's choice of thread count from measured rates (app/thread_tuner.h), on made-up
// timings: it tries all cores and one thread, keeps the faster, tries the other again
// after 2 s (up to 32 s, longer each time it loses), and at once when the rate halves.
#include <catch2/catch.hpp>

#include "app/thread_tuner.h"

using decm::app::ThreadTuner;

namespace {
// One chunk of 100 steps at `rate` steps/s for whatever count the tuner asks for.
void chunk(ThreadTuner& t, double rate_two, double rate_one) {
  t.record(100, 100.0 / (t.threads() == 2 ? rate_two : rate_one));
}
// A two-core tuner after `chunks` chunks at these rates.
ThreadTuner after(int chunks, double rate_two, double rate_one) {
  ThreadTuner t(2);
  for (int k = 0; k < chunks; ++k) chunk(t, rate_two, rate_one);
  return t;
}
}  // namespace

TEST_CASE("the thread tuner keeps the faster count and tries the other now and then", "[runner][threads]") {
  SECTION("one core: one thread, nothing to try") {
    ThreadTuner t(1);
    CHECK(t.threads() == 1);
    for (int k = 0; k < 100; ++k) {
      chunk(t, 1000, 1000);
      CHECK(t.threads() == 1);
    }
  }
  SECTION("an idle machine: two threads, one thread tried once in 2 s") {
    ThreadTuner t(2);
    CHECK(t.threads() == 2);  // all cores first
    chunk(t, 2000, 1000);
    CHECK(t.threads() == 1);  // then the untried count
    chunk(t, 2000, 1000);
    int on_one = 0;
    for (int k = 0; k < 1000; ++k) {
      on_one += t.threads() == 1;
      chunk(t, 2000, 1000);
    }
    // 1,000 chunks of 0.05 s (50 s): losing trials after 2, 4, 8 and 16 s more
    CHECK(on_one >= 3);
    CHECK(on_one <= 5);
    CHECK(t.rate(2) == Approx(2000).epsilon(1e-12));
    CHECK(t.rate(1) == Approx(1000).epsilon(1e-12));
  }
  SECTION("a busy core: one thread, and losing trials of two threads grow rarer") {
    ThreadTuner t = after(2, 250, 1000);
    int on_two = 0, first_half = 0;
    for (int k = 0; k < 3000; ++k) {
      on_two += t.threads() == 2;
      if (k == 1499) first_half = on_two;
      chunk(t, 250, 1000);
    }
    // 3,000 chunks of 0.1 s: trials after 2, 4, 8, 16, 32, 32, ... s
    CHECK(on_two >= 8);
    CHECK(on_two <= 14);
    CHECK(on_two - first_half < first_half);  // rarer later
  }
  SECTION("the other program stops: two threads again within one trial") {
    ThreadTuner t = after(402, 250, 1000);
    REQUIRE(t.threads() == 1);
    int k = 0;
    while (t.threads() == 1 && k < 1000) {
      chunk(t, 2000, 1000);
      ++k;
    }
    CHECK(k <= 330);  // the longest wait, 32 s of 0.1 s chunks
    chunk(t, 2000, 1000);
    CHECK(t.threads() == 2);
    for (int j = 0; j < 20; ++j) {
      chunk(t, 2000, 1000);
      CHECK(t.threads() == 2);  // stays (the next trial of one thread is 2 s on)
    }
  }
  SECTION("a sudden halving of the rate tries the other count at once") {
    ThreadTuner t = after(12, 2000, 1000);
    REQUIRE(t.threads() == 2);
    chunk(t, 400, 1000);  // another program takes a core
    CHECK(t.threads() == 1);  // its last rate is above two threads' new one
    for (int k = 0; k < 10; ++k) {
      chunk(t, 400, 1000);
      CHECK(t.threads() == 1);
    }
  }
}
