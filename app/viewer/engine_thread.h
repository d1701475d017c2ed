#pragma once
// The viewer's engine thread: steps one World at full speed, in batches of about 5 ms
// (World::run, the bits of single steps), and publishes immutable snapshots (frame +
// status + plot history) at about 60 Hz of wall time. The UI thread reads the latest
// snapshot and sends requests; neither waits for the other.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "app/viewer/snapshot_channel.h"
#include "engine/config.h"
#include "engine/frame.h"
#include "engine/world.h"

namespace decm::app {

// Live plot data: one sample per `sample_every_m` of convergence, as columns. Made by the
// engine thread; published immutable (a new copy when a sample is added), read by the UI.
struct PlotHistory {
  std::vector<float> convergence_km;
  std::vector<float> max_height_m, ans_m, kinetic_J;
  std::vector<float> backstop_MN, base_MN;  // forces on the walls [MN per m]
  // energy budget since compression started [J per m]
  std::vector<float> work_J, potential_J, elastic_J, friction_J, damping_J, residual_J;
  std::size_t size() const { return convergence_km.size(); }
};

// What the engine thread is doing, for the status line. Plain value.
struct EngineStatus {
  Phase phase = Phase::Settling;
  bool building = true;            // the World is being built (packing)
  bool paused = false;
  bool target_reached = false;     // --run-steps: the requested compression steps are done
  std::int64_t step = 0;           // compression steps done
  std::int64_t settle_steps = 0;   // steps spent settling so far
  std::int64_t total_steps = 0;    // compression steps for the full shortening
  double convergence_m = 0;        // [m]
  double steps_per_s = 0;          // recent engine rate (settling or compression) [1/s]
  double mean_steps_per_s = 0;     // compression steps / wall time spent stepping them [1/s]
  double eta_s = -1;               // wall time to the end of compression, -1 unknown [s]
  double dt_s = 0;                 // time step [s]
  double speed_m_s = 0;            // backstop speed [m/s]
  int threads = 0;                 // OpenMP threads stepping this World
  std::string error;               // a failed build or step, shown in the UI
  std::uint64_t run_id = 0;        // bumps on every reset/restart
};

// The element under inspection: what World::contacts_of gives (engine-thread data),
// copied into the snapshot because the UI may not call the World.
struct Inspection {
  std::int32_t id = -1;
  std::vector<World::ContactInfo> contacts;
  double fx_sum_N = 0;  // sum over contacts of |Fn| (for the inspector's headline) [N]
};

// One published picture of the engine. Immutable once published; any thread reads it.
struct Snapshot {
  std::uint64_t seq = 0;
  std::shared_ptr<const Frame> frame;          // null while building
  std::shared_ptr<const PlotHistory> history;  // never null
  std::shared_ptr<const Config> config;        // the Config the current World was built from
  Metrics metrics;                             // the latest metrics sample (~10 Hz)
  EngineStatus status;
  Inspection inspection;
};

// Owns the World and the thread that steps it. Made and destroyed by the UI thread; the
// request methods below may be called from any thread (they set atomics or push to a
// queue); the World itself is touched only by the engine thread.
class EngineThread {
 public:
  struct Options {
    int threads = 0;                  // OpenMP threads, 0 = the runtime's default
    std::int64_t run_steps = -1;      // pause after this many compression steps (-1: run on)
    bool start_paused = false;
    std::string final_snapshot;       // World::save() here when the thread stops ("" none)
  };
  EngineThread(Config c, Options o);
  ~EngineThread();  // requests quit and joins
  EngineThread(const EngineThread&) = delete;
  EngineThread& operator=(const EngineThread&) = delete;

  // The latest snapshot; also tells the engine that the UI has taken it (the engine makes
  // a new frame only for a UI that is keeping up, or every 0.25 s otherwise).
  std::shared_ptr<const Snapshot> latest() const {
    auto s = channel_.latest();
    if (s) taken_seq_.store(s->seq, std::memory_order_relaxed);
    return s;
  }
  std::uint64_t seq() const { return channel_.seq(); }

  // One-shot requests (atomics).
  void set_paused(bool p) { paused_.store(p); }
  bool paused() const { return paused_.load(); }
  void single_step(int n = 1) { step_requests_.fetch_add(n); }
  void reset() { reset_.store(true); }
  void set_max_steps_per_s(double s) { max_steps_per_s_.store(s); }  // 0 = unlimited
  void set_interval(double m) { interval_m_.store(m); }               // shift/uplift [m]
  void inspect(std::int32_t id) { inspect_id_.store(id); }
  void request_stop() { quit_.store(true); }

  // Requests with data (queued, applied between steps).
  void restart(Config c);         // rebuilds the World from c
  void save(std::string path);    // World::save(path) on the engine thread

 private:
  struct Command {
    enum Kind { Restart, Save } kind;
    Config config;
    std::string path;
  };
  void main();
  Options opt_;
  Config initial_;
  SnapshotChannel<Snapshot> channel_;
  CommandQueue<Command> queue_;
  std::atomic<bool> quit_{false}, paused_{false}, reset_{false};
  std::atomic<int> step_requests_{0};
  std::atomic<double> max_steps_per_s_{0}, interval_m_{0};
  std::atomic<std::int32_t> inspect_id_{-1};
  mutable std::atomic<std::uint64_t> taken_seq_{0};  // the last seq the UI took
  std::thread thread_;  // last: starts after everything above is constructed
};

}  // namespace decm::app
