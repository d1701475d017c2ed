#pragma once
// Batch: many experiments, several side by side (each a single- or few-threaded
// `decm run` in a process of its own, app/batch.cpp says why), each into DIR/<name>/. A run whose summary.json says
// "done" (or "stopped" at or beyond the steps asked) is skipped; one with a snapshot is
// resumed. SIGINT/SIGTERM checkpoint every running experiment and return 130. Used by
// `decm sweep` and `decm validate`.
#include <cstdint>
#include <string>
#include <vector>

namespace decm::app {

struct BatchRun {
  std::string name;                    // directory under the batch's out dir
  std::string preset;                  // path or name
  std::vector<std::string> overrides;  // key=value
  std::int64_t max_steps = -1;         // compression steps (-1: all)
  int status = -1;                     // after run_batch: 0 done, 2, 3, 130, -1 not run
  bool skipped = false;                // already finished before this batch
};

// Runs every run (jobs at once, `threads` engine threads each) and returns the worst
// status: 0 all done, 3 one went unstable, 130 interrupted, 1/2 failed. `who` prefixes
// the progress lines on stderr.
int run_batch(std::vector<BatchRun>& runs, const std::string& out_dir, int jobs, int threads, const char* who);

// Whether run r in out_dir/<name> is finished: its summary.json says "done", or
// "stopped" at or beyond the steps asked (run_batch skips it).
bool run_finished(const BatchRun& r, const std::string& out_dir);

// The value of "key" in a run's summary.json as text ("" when absent, null, or the file
// is missing or damaged).
std::string summary_field(const std::string& path, const std::string& key);

}  // namespace decm::app
