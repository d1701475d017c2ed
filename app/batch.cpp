#include "app/batch.h"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <thread>

#include "app/cli.h"
#include "app/runner.h"
#include "app/summary.h"

namespace decm::app {

namespace {
namespace fs = std::filesystem;
std::atomic<bool> g_batch_stop{false};
void on_batch_signal(int) { g_batch_stop.store(true); }

// One run as a `decm run` child process; returns its exit status (130 when SIGINT or
// SIGTERM ended it, 1 for another signal). When the batch is asked to stop, the child gets
// SIGTERM: it checkpoints and exits 130, as an interrupted `decm run` does.
//
// Why a process and not a thread: on this project's VMs two runs side by side as threads of
// one process took 7.2-7.3 s each where the same two as processes took 4.6-5.0 s
// (table1-paper, settling and 6,000 steps, one engine thread each; docs/PERFORMANCE.md,
// "One process or two"): a World whose memory its own thread allocated ran at 0.6-0.9 of its
// speed alone while another such World ran in the same process, and at full speed beside
// another process.
int run_child(const RunOptions& o) {
  std::vector<std::string> args = {"decm", "run", o.preset, "--out", o.out_dir, "--threads", std::to_string(o.threads)};
  if (o.max_steps >= 0) args.insert(args.end(), {"--steps", std::to_string(o.max_steps)});
  // a run with a snapshot goes on from it; one without starts again over whatever an
  // earlier attempt left (a run that failed before its first snapshot)
  args.push_back(o.resume ? "--resume" : "--force");
  if (o.quiet) args.push_back("--quiet");
  for (const std::string& kv : o.overrides) args.insert(args.end(), {"--set", kv});
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (const int e = posix_spawn(&pid, "/proc/self/exe", nullptr, nullptr, argv.data(), environ); e != 0)
    throw std::runtime_error("cannot start decm run for " + o.out_dir + ": " + std::strerror(e));
  bool told = false;
  for (int st = 0;;) {
    const pid_t got = waitpid(pid, &st, WNOHANG);
    if (got == pid)
      return WIFEXITED(st)                                                            ? WEXITSTATUS(st)
             : WIFSIGNALED(st) && (WTERMSIG(st) == SIGINT || WTERMSIG(st) == SIGTERM) ? 130
                                                                                      : 1;
    if (got < 0 && errno != EINTR) throw std::runtime_error("lost decm run for " + o.out_dir);
    if (g_batch_stop.load() && !told) {
      kill(pid, SIGTERM);
      told = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}
}  // namespace

std::string summary_field(const std::string& path, const std::string& key) {
  try {
    return summary_text(read_summary(path), key);
  } catch (const std::exception&) {
    return "";  // a damaged summary is a run to do again
  }
}

bool run_finished(const BatchRun& r, const std::string& out_dir) {
  const std::string summary = (fs::path(out_dir) / r.name / "summary.json").string();
  const std::string was = summary_field(summary, "status");
  const bool enough =
      was == "stopped" && r.max_steps >= 0 && std::atoll(summary_field(summary, "steps").c_str()) >= r.max_steps;
  return was == "done" || enough;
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
        if (run_finished(r, out_dir)) {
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
        {
          std::lock_guard<std::mutex> l(print);
          std::fprintf(stderr, "decm %s: %s %s\n", who, o.resume ? "resuming" : "starting", r.name.c_str());
        }
        r.status = guarded(who, [&] { return run_child(o); });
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
