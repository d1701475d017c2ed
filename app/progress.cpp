#include "app/progress.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace decm::app {

std::string format_duration(double s) {
  char b[64];
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 60)
    std::snprintf(b, sizeof b, "%.0fs", s);
  else if (s < 3600)
    std::snprintf(b, sizeof b, "%dm%02ds", int(s) / 60, int(s) % 60);
  else
    std::snprintf(b, sizeof b, "%dh%02dm", int(s) / 3600, (int(s) % 3600) / 60);
  return b;
}

Progress::Progress(std::string label, std::int64_t total, bool quiet)
    : label_(std::move(label)), total_(total), quiet_(quiet), tty_(::isatty(2) != 0) {
  start_ = last_print_ = std::chrono::steady_clock::now();
}

std::string Progress::line(std::int64_t done, const std::string& extra) const {
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = el > 0 ? double(done - start_done_) / el : 0.0;
  const double frac = total_ > 0 ? std::min(1.0, double(done) / double(total_)) : 0.0;
  const double eta = rate > 0 ? double(total_ - done) / rate : NAN;
  char b[512];
  if (tty_) {
    const int width = 24, fill = int(frac * width + 0.5);
    std::string bar(static_cast<std::size_t>(fill), '#');
    bar += std::string(static_cast<std::size_t>(width - fill), '.');
    std::snprintf(b, sizeof b, "\r%s [%s] %5.1f%%  %8.0f steps/s  %s  ETA %s   ", label_.c_str(), bar.c_str(),
                  100 * frac, rate, extra.c_str(), format_duration(eta).c_str());
  } else {
    std::snprintf(b, sizeof b, "%s: %lld/%lld steps (%.1f%%), %.0f steps/s, %s, ETA %s\n", label_.c_str(),
                  static_cast<long long>(done), static_cast<long long>(total_), 100 * frac, rate, extra.c_str(),
                  format_duration(eta).c_str());
  }
  return b;
}

void Progress::update(std::int64_t done, const std::string& extra) {
  if (quiet_) return;
  if (start_done_ < 0) {
    start_done_ = done;
    start_ = std::chrono::steady_clock::now();
    return;
  }
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_print_).count();
  if (tty_) {
    if (since < 0.25) return;
  } else {
    const int decile = total_ > 0 ? int(10.0 * double(done) / double(total_)) : 0;
    if (decile == last_decile_ && since < 30.0) return;
    last_decile_ = decile;
  }
  last_print_ = now;
  std::fputs(line(done, extra).c_str(), stderr);
  std::fflush(stderr);
}

void Progress::finish(std::int64_t done, const std::string& extra) {
  if (quiet_) return;
  if (start_done_ < 0) start_done_ = 0;
  std::fputs(line(done, extra).c_str(), stderr);
  if (tty_) std::fputs("\n", stderr);
  std::fflush(stderr);
}

}  // namespace decm::app
