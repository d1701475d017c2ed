#include "app/batch.h"

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "app/cli.h"
#include "app/runner.h"

namespace decm::app {

namespace {
namespace fs = std::filesystem;
std::atomic<bool> g_batch_stop{false};
void on_batch_signal(int) { g_batch_stop.store(true); }
}  // namespace

std::string summary_field(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    const auto k = line.find("\"" + key + "\": ");
    if (k == std::string::npos) continue;
    std::string v = line.substr(k + key.size() + 4);
    while (!v.empty() && (v.back() == ',' || v.back() == ' ')) v.pop_back();
    if (v.size() >= 2 && v.front() == '"') v = v.substr(1, v.size() - 2);
    return v;
  }
  return "";
}

int run_batch(std::vector<BatchRun>& runs, const std::string& out_dir, int jobs, int threads, const char* who) {
  fs::create_directories(out_dir);
  g_batch_stop.store(false);
  std::signal(SIGINT, on_batch_signal);
  std::signal(SIGTERM, on_batch_signal);
  std::atomic<std::size_t> next{0};
  std::mutex print;
  std::vector<std::thread> pool;
  for (int j = 0; j < std::min<int>(jobs, static_cast<int>(runs.size())); ++j)
    pool.emplace_back([&] {
      for (std::size_t k; (k = next++) < runs.size() && !g_batch_stop.load();) {
        BatchRun& r = runs[k];
        const std::string dir = (fs::path(out_dir) / r.name).string();
        const std::string summary = dir + "/summary.json";
        const std::string was = summary_field(summary, "status");
        const bool enough =
            was == "stopped" && r.max_steps >= 0 && std::atoll(summary_field(summary, "steps").c_str()) >= r.max_steps;
        if (was == "done" || enough) {
          r.status = 0;
          r.skipped = true;
          continue;
        }
        RunOptions o;
        o.preset = r.preset;
        o.overrides = r.overrides;
        o.out_dir = dir;
        o.max_steps = r.max_steps;
        o.resume = fs::exists(dir + "/snapshot.bin");
        o.quiet = true;
        o.threads = threads;
        o.stop = &g_batch_stop;
        {
          std::lock_guard<std::mutex> l(print);
          std::fprintf(stderr, "decm %s: %s %s\n", who, o.resume ? "resuming" : "starting", r.name.c_str());
        }
        r.status = guarded(who, [&] { return run_experiment(o); });
        std::lock_guard<std::mutex> l(print);
        std::fprintf(stderr, "decm %s: %s: %s\n", who, r.name.c_str(),
                     r.status == 0     ? "done"
                     : r.status == 3   ? "unstable"
                     : r.status == 130 ? "interrupted"
                                       : "failed");
      }
    });
  for (auto& th : pool) th.join();
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  int worst = 0;
  for (const auto& r : runs)
    if (r.status != 0) worst = std::max(worst, r.status < 0 ? 130 : r.status);
  return g_batch_stop.load() ? 130 : worst;
}

}  // namespace decm::app
