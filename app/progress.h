#pragma once
// Progress reporting for long runs: a one-line bar on a terminal (steps/s, convergence,
// ETA), plain periodic lines otherwise (logs, CI). Owned by the command that runs.
#include <chrono>
#include <cstdint>
#include <string>

namespace decm::app {

class Progress {
 public:
  Progress(std::string label, std::int64_t total, bool quiet);
  // done: steps so far; extra: text after the numbers (e.g. "conv 7.80 km")
  void update(std::int64_t done, const std::string& extra);
  void finish(std::int64_t done, const std::string& extra);

 private:
  std::string label_;
  std::int64_t total_;
  bool quiet_, tty_;
  std::chrono::steady_clock::time_point start_, last_print_;
  std::int64_t start_done_ = -1;
  int last_decile_ = -1;
  std::string line(std::int64_t done, const std::string& extra) const;
};

std::string format_duration(double seconds);

}  // namespace decm::app
