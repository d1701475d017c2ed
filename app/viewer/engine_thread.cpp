#include "app/viewer/engine_thread.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>

#include "engine/fields.h"

namespace decm::app {

namespace {
using Clock = std::chrono::steady_clock;
double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

constexpr double kPublishPeriod_s = 1.0 / 60.0;  // frames to the UI, at most
constexpr double kUnreadPeriod_s = 0.25;         // ... and this often if it does not take them
constexpr double kMetricsPeriod_s = 0.1;         // status-line metrics
constexpr double kPlotSamples = 1000;            // plot points over a full run
constexpr std::size_t kMaxSamples = 4000;        // more are thinned
constexpr double kBatch_s = 0.005;               // the engine's steps between looks, about

void append(PlotHistory& h, const Metrics& m) {
  h.convergence_km.push_back(static_cast<float>(m.convergence_m / 1000));
  h.max_height_m.push_back(static_cast<float>(m.max_height_m));
  h.ans_m.push_back(static_cast<float>(m.ans_m));
  h.kinetic_J.push_back(static_cast<float>(m.kinetic_energy_J));
  h.backstop_MN.push_back(static_cast<float>(m.backstop_force_N / 1e6));
  h.base_MN.push_back(static_cast<float>(m.base_force_N / 1e6));
  h.work_J.push_back(static_cast<float>(m.backstop_work_J));
  h.potential_J.push_back(static_cast<float>(m.potential_energy_J));
  h.elastic_J.push_back(static_cast<float>(m.elastic_energy_J));
  h.friction_J.push_back(static_cast<float>(m.friction_dissipation_J));
  h.damping_J.push_back(static_cast<float>(m.damping_dissipation_J));
  h.residual_J.push_back(static_cast<float>(m.energy_residual_J));
}
// Keeps every other sample (the first and the latest always).
void thin(PlotHistory& h) {
  for (auto* col : {&h.convergence_km, &h.max_height_m, &h.ans_m, &h.kinetic_J, &h.backstop_MN, &h.base_MN,
                    &h.work_J, &h.potential_J, &h.elastic_J, &h.friction_J, &h.damping_J, &h.residual_J}) {
    std::vector<float> kept;
    kept.reserve(col->size() / 2 + 2);
    for (std::size_t i = 0; i < col->size(); i += 2) kept.push_back((*col)[i]);
    if (col->size() % 2 == 0) kept.push_back(col->back());
    col->swap(kept);
  }
}
}  // namespace

EngineThread::EngineThread(Config c, Options o) : opt_(std::move(o)), initial_(std::move(c)) {
  paused_.store(opt_.start_paused);
  interval_m_.store(initial_.output.shift_interval_m);
  thread_ = std::thread([this] { main(); });
}

EngineThread::~EngineThread() {
  quit_.store(true);
  if (thread_.joinable()) thread_.join();
}

void EngineThread::restart(Config c) { queue_.push(Command{Command::Restart, std::move(c), {}}); }
void EngineThread::save(std::string path) { queue_.push(Command{Command::Save, {}, std::move(path)}); }

// The engine loop. Everything named here is local to the engine thread except the
// atomics, the queue and the channel.
void EngineThread::main() {
  if (opt_.threads > 0) omp_set_num_threads(opt_.threads);  // per-thread ICV: this World only

  std::unique_ptr<World> world;
  auto config = std::make_shared<const Config>(initial_);
  IntervalTracker tracker(interval_m_.load());
  auto history = std::make_shared<const PlotHistory>();
  EngineStatus status;
  status.threads = opt_.threads > 0 ? opt_.threads : omp_get_max_threads();
  Metrics metrics;
  std::uint64_t seq = 0;
  double sample_every_m = 1, next_sample_m = 0;
  Phase last_phase = Phase::Settling;

  // rate measurement (running time only)
  std::int64_t steps_total = 0, steps_at_rate = 0;
  auto rate_t0 = Clock::now();
  auto last_publish = Clock::now() - std::chrono::seconds(1);
  auto last_metrics = last_publish, last_sample = last_publish;
  // speed cap window
  auto cap_t0 = Clock::now();
  std::int64_t cap_steps = 0;
  double cap_last = 0;
  std::int32_t inspected = -1;
  double compress_wall_s = 0;  // wall time spent in compression batches [s]
  std::int64_t compress_steps = 0;
  double step_s = 0;  // wall time per step of the last batch [s]
  bool dirty = true;

  // A frame costs the engine ~0.8 ms for Table 1 (copy + shift field): make one only
  // when the UI took the last, so a slow UI (software GL) does not slow the engine too.
  auto publish_due = [&] {
    const double since = seconds(Clock::now() - last_publish);
    return (since >= kPublishPeriod_s && taken_seq_.load(std::memory_order_relaxed) >= seq) ||
           since >= kUnreadPeriod_s;
  };
  bool phase_changed = false;

  auto publish = [&](bool fresh_metrics) {
    auto s = std::make_shared<Snapshot>();
    s->seq = ++seq;
    s->config = config;
    s->history = history;
    if (world) {
      if (fresh_metrics) {
        metrics = world->metrics();
        last_metrics = Clock::now();
      }
      auto f = world->make_frame();
      if (world->phase() != Phase::Settling) tracker.apply(*f);
      s->frame = std::move(f);
      status.phase = world->phase();
      status.step = world->step_count();
      status.settle_steps = world->settle_steps();
      status.total_steps = world->total_steps();
      status.convergence_m = world->convergence_m();
      status.dt_s = world->dt_s();
      status.speed_m_s = world->speed_m_s();
      const std::int32_t id = inspect_id_.load();
      if (id >= 0 && static_cast<std::size_t>(id) < world->size()) {
        s->inspection.id = id;
        s->inspection.contacts = world->contacts_of(static_cast<std::size_t>(id));
        for (const auto& c : s->inspection.contacts) s->inspection.fx_sum_N += std::fabs(c.fn_N);
      }
      inspected = id;
    }
    status.paused = paused_.load();
    if (status.phase == Phase::Compressing && status.steps_per_s > 0)
      status.eta_s = static_cast<double>(status.total_steps - status.step) / status.steps_per_s;
    else
      status.eta_s = -1;
    s->metrics = metrics;
    s->status = status;
    channel_.publish(std::move(s));
    last_publish = Clock::now();
    dirty = false;
  };

  auto build = [&](const Config& c) {
    world.reset();
    status = EngineStatus{};
    status.threads = opt_.threads > 0 ? opt_.threads : omp_get_max_threads();
    status.run_id = ++seq;
    status.building = true;
    config = std::make_shared<const Config>(c);
    history = std::make_shared<const PlotHistory>();
    metrics = Metrics{};
    tracker.clear();
    compress_wall_s = 0;
    compress_steps = 0;
    publish(false);  // "building" for the UI while the pack is made
    try {
      world = std::make_unique<World>(c);
      status.building = false;
      const double total_m = world->speed_m_s() * world->dt_s() * static_cast<double>(world->total_steps());
      sample_every_m = std::max(total_m / kPlotSamples, 1e-3);
      // the World keeps the measure references at its metrics rows, as in `decm run`, so
      // that the metrics' uplift, mode and critical friction are taken over the measure
      // interval exactly as in metrics.csv
      world->keep_measure_references();
      next_sample_m = 0;
      last_phase = world->phase();
    } catch (const std::exception& e) {
      status.building = false;
      status.error = std::string("cannot build the experiment: ") + e.what();
      std::fprintf(stderr, "decm view: %s\n", status.error.c_str());
    }
    steps_at_rate = steps_total;
    rate_t0 = Clock::now();
    publish(world != nullptr);
  };

  build(initial_);

  while (!quit_.load()) {
    // 1. requests, between steps
    for (auto& cmd : queue_.drain()) {
      if (cmd.kind == Command::Restart) {
        build(cmd.config);
      } else if (cmd.kind == Command::Save && world) {
        try {
          world->save(cmd.path);
          std::fprintf(stderr, "decm view: saved %s\n", cmd.path.c_str());
        } catch (const std::exception& e) {
          std::fprintf(stderr, "decm view: cannot save %s: %s\n", cmd.path.c_str(), e.what());
        }
      }
    }
    if (reset_.exchange(false)) build(*config);
    if (const double iv = interval_m_.load(); iv > 0 && iv != tracker.interval()) {
      tracker.set_interval(iv);
      dirty = true;
    }
    if (inspect_id_.load() != inspected) dirty = true;
    if (paused_.load() != status.paused) dirty = true;

    // 2. decide how far to go
    const bool can_step = world && world->phase() != Phase::Done && status.error.empty();
    int requested = step_requests_.exchange(0);
    const bool running = can_step && !paused_.load();
    if (!can_step || (!running && requested == 0)) {
      if (dirty) publish(true);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      rate_t0 = Clock::now();
      steps_at_rate = steps_total;
      status.steps_per_s = running ? status.steps_per_s : 0;
      continue;
    }

    // 3. step until it is time to publish (or the single steps are done)
    const double cap = max_steps_per_s_.load();
    if (cap != cap_last) {
      cap_last = cap;
      cap_t0 = Clock::now();
      cap_steps = 0;
    }
    const auto batch_t0 = Clock::now();
    const std::int64_t batch_c0 = world->step_count();
    const bool batch_compressing = world->phase() == Phase::Compressing;
    try {
      while (!quit_.load()) {
        if (!running && requested <= 0) break;
        if (cap > 0 && static_cast<double>(cap_steps) >= cap * seconds(Clock::now() - cap_t0)) {
          std::this_thread::sleep_for(std::chrono::microseconds(500));
          if (publish_due()) break;
          continue;
        }
        // A batch of steps on one hosted team (World::run), the same bits as single steps:
        // up to the next step at which this loop must look (--run-steps, the next plot
        // sample, the single steps asked for, the speed cap), and about
        // kBatch_s of steps at the last batch's pace, so that publishing, pausing and
        // quitting wait no longer than that. At one engine thread a batch and single steps
        // run equally fast; at two, a region per step costs a libgomp fork and join each.
        std::int64_t n = step_s > 0 ? std::max<std::int64_t>(1, static_cast<std::int64_t>(kBatch_s / step_s)) : 1;
        const Phase before = world->phase();
        if (before == Phase::Compressing) {
          if (opt_.run_steps > world->step_count()) n = std::min(n, opt_.run_steps - world->step_count());
          const double step_m = world->speed_m_s() * world->dt_s();
          if (step_m > 0)
            n = std::min(n, std::max<std::int64_t>(
                                1, static_cast<std::int64_t>((next_sample_m - world->convergence_m()) / step_m)));
        }
        if (!running) n = std::min<std::int64_t>(n, requested);
        if (cap > 0)
          n = std::min(n, std::max<std::int64_t>(
                              1, static_cast<std::int64_t>(cap * seconds(Clock::now() - cap_t0)) - cap_steps));
        const auto t_batch = Clock::now();
        const std::int64_t ran = before == Phase::Settling ? world->settle(n) : world->run(n);
        if (ran > 0) step_s = seconds(Clock::now() - t_batch) / static_cast<double>(ran);
        const Phase ph = world->phase();
        steps_total += ran;
        cap_steps += ran;
        if (!running) requested -= static_cast<int>(ran);
        if (ph != last_phase) {
          if (last_phase == Phase::Settling) {
            tracker.clear();
            next_sample_m = 0;
          }
          last_phase = ph;
          phase_changed = true;
          break;  // publish a phase change at once
        }
        if (ph == Phase::Done) break;
        if (opt_.run_steps >= 0 && ph == Phase::Compressing && world->step_count() >= opt_.run_steps &&
            !status.target_reached) {
          status.target_reached = true;
          paused_.store(true);
          break;
        }
        if (ph == Phase::Compressing && world->convergence_m() >= next_sample_m) break;
        if (publish_due()) break;
      }
    } catch (const std::exception& e) {
      status.error = std::string("the step failed: ") + e.what();
      std::fprintf(stderr, "decm view: %s\n", status.error.c_str());
      paused_.store(true);
    }
    if (!running && requested > 0) step_requests_.fetch_add(requested);  // the rest next time
    if (opt_.run_steps == 0 && world->phase() == Phase::Compressing && !status.target_reached) {
      status.target_reached = true;
      paused_.store(true);
    }

    // 4. rate, plot sample, publish
    const double dt_wall = seconds(Clock::now() - rate_t0);
    if (dt_wall >= 0.25) {
      const double rate = static_cast<double>(steps_total - steps_at_rate) / dt_wall;
      status.steps_per_s = status.steps_per_s > 0 ? 0.5 * status.steps_per_s + 0.5 * rate : rate;
      rate_t0 = Clock::now();
      steps_at_rate = steps_total;
    }
    // fresh metrics also when the engine has just paused (--run-steps reached): the
    // caption and the status line then describe the state on screen
    bool fresh = seconds(Clock::now() - last_metrics) >= kMetricsPeriod_s || !running || paused_.load();
    // A plot sample every sample_every_m of convergence, and at least every 0.25 s while
    // the run is young (slow runs, short --run-steps); x is convergence, so uneven spacing
    // is harmless. Past kMaxSamples every other sample goes and the spacing doubles.
    const bool due_by_time = seconds(Clock::now() - last_sample) >= 0.25 && history->size() < 200 &&
                             (history->size() == 0 || world->convergence_m() / 1000 > history->convergence_km.back());
    if (world->phase() != Phase::Settling && (world->convergence_m() >= next_sample_m || due_by_time)) {
      metrics = world->metrics();
      last_metrics = last_sample = Clock::now();
      fresh = false;
      auto h = std::make_shared<PlotHistory>(*history);
      append(*h, metrics);
      if (h->size() > kMaxSamples) {
        thin(*h);
        sample_every_m *= 2;
      }
      history = std::move(h);
      // finer at first, so that a short run has a curve to show
      while (next_sample_m <= world->convergence_m())
        next_sample_m += history->size() < 100 ? sample_every_m / 20 : sample_every_m;
    }
    if (publish_due() || !running || paused_.load() || phase_changed || world->phase() == Phase::Done) {
      publish(fresh);
      phase_changed = false;
    }
    // the engine's own throughput, publishing included (what `decm bench` compares with)
    if (batch_compressing) {
      compress_wall_s += seconds(Clock::now() - batch_t0);
      compress_steps += world->step_count() - batch_c0;
      if (compress_wall_s > 0) status.mean_steps_per_s = static_cast<double>(compress_steps) / compress_wall_s;
    }
  }

  if (world && !opt_.final_snapshot.empty()) {
    try {
      world->save(opt_.final_snapshot);
      std::fprintf(stderr, "decm view: final snapshot %s\n", opt_.final_snapshot.c_str());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "decm view: cannot write the final snapshot %s: %s\n", opt_.final_snapshot.c_str(),
                   e.what());
    }
  }
}

}  // namespace decm::app
