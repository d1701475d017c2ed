// The viewer's engine thread (app/viewer/engine_thread.h) with a real World: it runs to
// --run-steps and pauses there, single-steps, answers an inspection, resets, keeps
// stepping while nobody reads its snapshots, and stops promptly when destroyed.
#include <catch2/catch.hpp>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <memory>
#include <thread>

#include "app/viewer/engine_thread.h"
#include "app/viewer/mode_caption.h"
#include "engine/preset.h"

using decm::Phase;
using decm::app::EngineThread;
using decm::app::Snapshot;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

namespace {
decm::Config small_pack() {
  // Table 1's material on a pack of 4 rows of 20 (78 discs): settles in well under a second.
  return decm::load_preset(decm::resolve_preset("table1-paper"), {"pack.rows=4", "pack.bottom_row=20"});
}

// Waits (up to 60 s) for a snapshot that satisfies pred; returns it or null.
std::shared_ptr<const Snapshot> wait_for(const EngineThread& e, const std::function<bool(const Snapshot&)>& pred) {
  const auto t0 = Clock::now();
  while (Clock::now() - t0 < 60s) {
    auto s = e.latest();
    if (s && pred(*s)) return s;
    std::this_thread::sleep_for(1ms);
  }
  return nullptr;
}
}  // namespace

TEST_CASE("engine thread: runs to --run-steps, pauses, single-steps, inspects, resets") {
  EngineThread::Options o;
  o.threads = 1;
  o.run_steps = 50;
  EngineThread e(small_pack(), o);

  auto s = wait_for(e, [](const Snapshot& x) { return x.status.target_reached; });
  REQUIRE(s);
  CHECK(s->status.step == 50);
  CHECK(s->status.phase == Phase::Compressing);
  CHECK(s->status.paused);
  REQUIRE(s->frame);
  CHECK(s->frame->size() == 78);
  CHECK(s->frame->r.size() == 78);
  CHECK(s->frame->uplift.size() == 78);  // the interval tracker ran on the engine thread
  CHECK(s->history->size() >= 1);
  CHECK(s->config->pack.rows == 4);
  const auto run_id = s->status.run_id;

  // paused: nothing moves until asked
  std::this_thread::sleep_for(50ms);
  CHECK(e.latest()->status.step == 50);
  e.single_step(5);
  s = wait_for(e, [](const Snapshot& x) { return x.status.step == 55; });
  REQUIRE(s);
  std::this_thread::sleep_for(30ms);
  CHECK(e.latest()->status.step == 55);

  // the inspector's contacts come from the engine thread
  e.inspect(40);
  s = wait_for(e, [](const Snapshot& x) { return x.inspection.id == 40; });
  REQUIRE(s);
  CHECK(!s->inspection.contacts.empty());

  // the caption rule works on what the engine published
  CHECK(!decm::app::classify_mode(*s->frame, s->metrics).text.empty());

  // reset: a new World (new run id), back to the start, still paused
  e.reset();
  s = wait_for(e, [&](const Snapshot& x) { return x.status.run_id != run_id && !x.status.building; });
  REQUIRE(s);
  CHECK(s->status.step == 0);
  CHECK(!s->status.target_reached);
}

TEST_CASE("engine thread: the snapshot's metrics measure over the run's measure interval, as a run's rows do") {
  // references every 0.9 m of convergence (50 steps of 0.018 m), interval 3.6 m
  decm::Config c = decm::load_preset(decm::resolve_preset("table1-paper"),
                                     {"pack.rows=4", "pack.bottom_row=20", "output.metrics_every_m=0.9"});
  EngineThread::Options o;
  o.threads = 1;
  o.run_steps = 1000;  // 18 m
  EngineThread e(c, o);
  auto s = wait_for(e, [](const Snapshot& x) { return x.status.target_reached && x.metrics.step == 1000; });
  REQUIRE(s);
  // from the reference kept 200 steps back, not from the start of compression
  CHECK(s->metrics.measure_interval_used_m == Approx(3.6).epsilon(1e-9));
  // the same World stepped as `decm run` steps it, keeping a reference at each regular row
  decm::World w(c);
  w.keep_measure_references();
  REQUIRE(w.metrics_every_steps() == 50);
  while (w.phase() == Phase::Settling) w.step();
  for (int k = 0; k < 1000; ++k) w.step();
  const decm::Metrics m = w.metrics();
  CHECK(s->metrics.measure_interval_used_m == m.measure_interval_used_m);
  CHECK(s->metrics.mode == m.mode);
  CHECK(s->metrics.uplift_x_m == m.uplift_x_m);
  CHECK(s->metrics.x_w_m == m.x_w_m);
  CHECK(decm::app::classify_mode(*s->frame, s->metrics).text == decm::app::classify_mode(*s->frame, m).text);
}

TEST_CASE("engine thread: keeps stepping while the UI reads nothing, stops promptly") {
  EngineThread::Options o;
  o.threads = 1;
  // ten times small_pack()'s length (780 discs): small_pack() compresses to the end in
  // 0.06 s on one thread, before the stalled UI below looks again
  auto e = std::make_unique<EngineThread>(
      decm::load_preset(decm::resolve_preset("table1-paper"), {"pack.rows=4", "pack.bottom_row=200"}), o);
  auto s = wait_for(*e, [](const Snapshot& x) { return x.status.phase == Phase::Compressing; });
  REQUIRE(s);
  const auto before = s->status.step;
  std::this_thread::sleep_for(300ms);  // a stalled UI: no latest() calls
  s = e->latest();
  CHECK(s->status.step > before);
  CHECK(s->status.phase == Phase::Compressing);
  CHECK(s->status.steps_per_s > 0);
  const auto t0 = Clock::now();
  e.reset();  // joins the engine thread mid-run
  CHECK(Clock::now() - t0 < 2s);
}

TEST_CASE("engine thread: a restart with an edited Config rebuilds the World with it") {
  EngineThread::Options o;
  o.threads = 1;
  o.start_paused = true;
  EngineThread e(small_pack(), o);
  auto s = wait_for(e, [](const Snapshot& x) { return !x.status.building && x.frame; });
  REQUIRE(s);
  decm::Config c = *s->config;
  c.material.mu = 0.8;
  c.base.mu = 0.3;
  e.restart(c);
  s = wait_for(e, [](const Snapshot& x) { return !x.status.building && x.frame && x.config->material.mu == 0.8; });
  REQUIRE(s);
  CHECK(s->frame->mu_e == Approx(0.8));
  CHECK(s->frame->mu_b == Approx(0.3));
}

TEST_CASE("engine thread: its batches of steps (two threads where it may) end in the bits of single steps") {
  // The engine thread runs World::run / World::settle batches between its looks (plot
  // samples, reference rows, --run-steps); the state must be that of one step() at a time.
  for (const char* integrator : {"paper", "verlet"}) {
    INFO(integrator);
    const decm::Config c =
        decm::load_preset(decm::resolve_preset("table1-paper"),
                          {"pack.rows=4", "pack.bottom_row=20", std::string("time.integrator=") + integrator});
    const std::string path = std::string("viewer_batches_") + integrator + ".snap";
    {
      EngineThread::Options o;
      // two threads where OpenMP may use them: the batches then run on one hosted team.
      // Under ThreadSanitizer CI runs with OMP_NUM_THREADS=1, since Debian's libgomp is not
      // built for it and its barriers look like races (.ci/run), and this takes one.
      o.threads = std::min(2, omp_get_max_threads());
      o.run_steps = 700;
      o.final_snapshot = path;
      EngineThread e(c, o);
      auto s = wait_for(e, [](const Snapshot& x) { return x.status.target_reached; });
      REQUIRE(s);
      CHECK(s->status.step == 700);
    }  // the thread stops and saves the World
    decm::World w(c);
    while (w.phase() == Phase::Settling) w.step();
    for (int k = 0; k < 700; ++k) w.step();
    const decm::World batched = decm::World::load(path, c);
    CHECK(batched.settle_steps() == w.settle_steps());
    CHECK(batched.step_count() == 700);
    CHECK(batched.state_hash() == w.state_hash());
    std::remove(path.c_str());
  }
}
