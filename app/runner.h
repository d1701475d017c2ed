#pragma once
// Runner: one experiment into one run directory (metrics.csv, stages.bin, snapshot.bin,
// config.toml, summary.json), resumable. Used by `decm run` and by sweeps. Runs on the
// calling thread.
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "engine/faults.h"

namespace decm {
struct Frame;
class World;
}  // namespace decm

namespace decm::app {

struct RunOptions {
  std::string preset;                  // path or name
  std::vector<std::string> overrides;  // --set key=value
  std::string out_dir;
  std::int64_t max_steps = -1;  // stop after this many compression steps (-1: all)
  bool resume = false;          // continue from out_dir/snapshot.bin
  bool force = false;           // replace the run out_dir holds (without: refused, exit 2)
  bool quiet = false;
  int threads = 0;  // 0: all cores
  // called with every stage frame (e.g. to write PNGs); may be empty
  std::function<void(const Frame&)> on_stage;
  const std::atomic<bool>* stop = nullptr;  // checkpoint and return when set
  // printed when the run is interrupted: the command line that continues it (empty: one
  // made from the options above)
  std::string resume_command;
};

// Exit codes as documented: 0 done, 2 bad input, 3 unstable, 130 interrupted.
int run_experiment(const RunOptions& o);

// A shell word: as it is when it is plain, else in single quotes.
std::string shell_word(const std::string& s);

// metrics.csv columns (header) and one row.
std::string metrics_header();
// Whether a metrics.csv column is left empty on rows where its measure has no value (the
// theory's critical frictions, the quasi-static measures while undefined).
bool metrics_column_optional(const std::string& name);

// The active faults over the measure interval: from the World's reference (positions at
// the metrics row an interval back) to now; none before the first reference. A run
// finds them at every metrics row (faults.csv and the fault columns of metrics.csv), and
// `decm bench` charges them with the row.
std::vector<FaultSegment> active_faults(const World& w);

}  // namespace decm::app
