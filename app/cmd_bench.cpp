// decm bench: engine throughput during compression, in element-steps per second, with
// the time of each phase of a step, the bytes of state per element and, with --scale,
// how the cost per step grows with the number of elements. The pack is settled once;
// every thread count then starts from the same state. The machine probes (--probe) are in
// app/bench_probe.cpp.
#include <omp.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numeric>
#include <sstream>
#include <string>

#include "app/bench_probe.h"
#include "app/cli.h"
#include "app/commands.h"
#include "app/cpus.h"
#include "app/lammps.h"
#include "app/runner.h"
#include "engine/pair_kernel.h"
#include "engine/preset.h"
#include "engine/world.h"

namespace decm::app {

namespace {
using Clock = std::chrono::steady_clock;
constexpr int kPageRounds = 3;  // page-probe rounds: each layout's time is the median over them
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const auto c = line.find(':');
      return c == std::string::npos ? line : line.substr(c + 2);
    }
  return "unknown";
}
std::vector<double> parse_list(const std::string& s) {
  std::vector<double> t;
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, ','))
    if (!part.empty()) t.push_back(std::stod(part));
  return t;
}
double load_average() {
  double l = -1;
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &l) != 1) l = -1;
    std::fclose(f);
  }
  return l;
}
// The process's peak resident set so far [bytes].
double peak_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) * 1024.0;  // ru_maxrss is in KiB on Linux
}

// The same pack at s times the resolution: radius R/s, s times the rows and the row
// length (so the same wedge in metres), and the same backstop speed in m/s (the step's
// displacement scales with dt, which scales with R).
Config scaled(Config c, double s) {
  if (s == 1.0) return c;
  if (!c.pack.layer_steps.empty())
    throw ConfigError(c.source, 0, "pack.layer_steps", "--scale needs a pack of equal rows (no layer steps)");
  c.pack.radius_m /= s;
  c.pack.rows = std::max(1, static_cast<int>(std::lround(c.pack.rows * s)));
  c.pack.bottom_row = std::max(2, static_cast<int>(std::lround(c.pack.bottom_row * s)));
  c.motion.step_m /= s;
  c.motion.strain_per_step /= s;
  return c;
}

// One measurement: a thread count on one state.
struct Result {
  double scale = 1;
  std::size_t elements = 0;
  int threads = 1;
  std::int64_t settle_steps = 0;
  bool settled = true;
  std::int64_t steps = 0;
  double wall_s = 0, rate = 0;
  double core_ns = 0, core_ns_after = 0;  // core_to_core_ns() just before and just after the timing
  StepProfile prof;                       // of the timed steps only
  // what a run's outputs cost at the preset's intervals, amortised over the steps [s]: a
  // metrics row (metrics() and the fault finder) at every metrics or stage step, a frame
  // at every stage
  double diagnostics_s = 0;
  double metrics_call_s = 0, faults_call_s = 0, frame_call_s = 0;
  std::int64_t metrics_every = 0, stage_every = 0;
  std::size_t state_bytes = 0;
  double dt_s = 0;
  double load = -1;
  int cpu = -1;  // the CPU a one-thread timing was pinned to (-1: not pinned)
};

StepProfile minus(const StepProfile& a, const StepProfile& b) {
  StepProfile d;
  d.neighbour_s = a.neighbour_s - b.neighbour_s;
  d.pairs_s = a.pairs_s - b.pairs_s;
  d.walls_s = a.walls_s - b.walls_s;
  d.integrate_s = a.integrate_s - b.integrate_s;
  d.steps = a.steps - b.steps;
  d.rebuilds = a.rebuilds - b.rebuilds;
  return d;
}

// The cheapest of three calls [s] (the least disturbed by the machine's other load).
template <class F>
double time_call(F&& f) {
  double best = 1e300;
  for (int k = 0; k < 3; ++k) {
    const auto t0 = Clock::now();
    f();
    best = std::min(best, since(t0));
  }
  return best;
}

// Times `steps` compression steps (after `warm`) for each thread count, each from the
// state saved in `snap`. The diagnostics are timed as single calls and charged at the
// intervals a run makes them (a short timing window would otherwise hold none or one).
// A one-thread timing runs on CPU one_cpu when that is 0 or more.
std::vector<Result> time_threads(const Config& c, const std::string& snap, const std::vector<double>& threads,
                                 std::int64_t steps, std::int64_t warm, bool probe, int one_cpu = -1) {
  std::vector<Result> out;
  for (double tf : threads) {
    const int t = static_cast<int>(tf);
    const PinnedTo pin(t == 1 ? one_cpu : -1);
    omp_set_num_threads(t);
    World b = World::load(snap, c);
    Result r;
    r.threads = t;
    r.elements = b.size();
    r.settle_steps = b.settle_steps();
    b.run(warm);
    r.core_ns = probe && t > 1 ? core_to_core_ns() : std::nan("");
    const StepProfile p0 = b.profile();
    const auto s0 = Clock::now();
    r.steps = b.run(steps);
    r.wall_s = since(s0);
    r.core_ns_after = probe && t > 1 ? core_to_core_ns() : std::nan("");
    r.load = load_average();
    r.prof = minus(b.profile(), p0);
    const double step_conv = b.speed_m_s() * b.dt_s();
    const auto every = [&](double metres) {
      return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(metres / std::max(step_conv, 1e-300))));
    };
    r.metrics_every = every(c.output.metrics_every_m);
    r.stage_every = every(c.output.stage_every_m);
    r.metrics_call_s = time_call([&] { (void)b.metrics(); });
    // the faults over the bench's measure interval (from the start of compression, the
    // only reference it keeps): a short window holds fewer and smaller faults than a grown
    // wedge, whose rows cost more (docs/PERFORMANCE.md)
    r.faults_call_s = time_call([&] { (void)active_faults(b); });
    r.frame_call_s = time_call([&] { (void)b.make_frame(); });
    // the runner writes a row at every step that is a metrics or a stage step (once where
    // both fall), and a frame at every stage
    const double rows_per_step = 1.0 / double(r.metrics_every) + 1.0 / double(r.stage_every) -
                                 1.0 / double(std::lcm(r.metrics_every, r.stage_every));
    r.diagnostics_s = double(r.steps) *
                      (rows_per_step * (r.metrics_call_s + r.faults_call_s) + r.frame_call_s / double(r.stage_every));
    r.state_bytes = b.state_bytes();
    r.dt_s = b.dt_s();
    r.cpu = pin.pinned() ? one_cpu : -1;
    // the engine's own rate (comparable with LAMMPS's loop time); the diagnostics are
    // reported as their share beside it
    r.rate = double(r.steps) * double(r.elements) / r.wall_s;
    out.push_back(r);
  }
  return out;
}

std::string json_number(double v) { return std::isfinite(v) ? std::to_string(v) : "null"; }

// how far apart the cores were during a timing (empty without --probe)
std::string cores_apart_of(const Result& r) { return cores_apart(r.core_ns, r.core_ns_after); }

void print_json(const Config& c, const Result& r, const std::string& machine) {
  const StepProfile& p = r.prof;
  std::printf(
      "{\"preset\":\"%s\",\"scale\":%g,\"elements\":%zu,\"threads\":%d,\"steps\":%lld,\"settle_steps\":%lld,"
      "\"settled\":%s,\"wall_s\":%.6f,\"steps_per_s\":%.2f,\"element_steps_per_s\":%.1f,"
      "\"ns_per_element_step\":%.3f,\"neighbour_s\":%.6f,\"pairs_s\":%.6f,\"walls_s\":%.6f,\"integrate_s\":%.6f,"
      "\"elements_walls_s\":%.6f,\"diagnostics_s\":%.6f,\"metrics_call_s\":%.6f,\"faults_call_s\":%.6f,"
      "\"frame_call_s\":%.6f,"
      "\"rebuilds\":%lld,\"state_bytes_per_element\":%.1f,\"integrator\":\"%s\",\"dt_s\":%.6g,"
      "\"load_average\":%.2f,\"core_to_core_ns\":%s,\"core_to_core_after_ns\":%s,\"machine\":\"%s\","
      "\"pair_kernel\":\"%s\",\"cpu\":%d}\n",
      c.name.c_str(), r.scale, r.elements, r.threads, static_cast<long long>(r.steps),
      static_cast<long long>(r.settle_steps), r.settled ? "true" : "false", r.wall_s, double(r.steps) / r.wall_s,
      r.rate, 1e9 / r.rate, p.neighbour_s, p.pairs_s, p.walls_s, p.integrate_s, p.walls_s + p.integrate_s,
      r.diagnostics_s, r.metrics_call_s, r.faults_call_s, r.frame_call_s, static_cast<long long>(p.rebuilds),
      double(r.state_bytes) / double(r.elements), c.time.integrator.c_str(), r.dt_s, r.load,
      json_number(r.core_ns).c_str(), json_number(r.core_ns_after).c_str(), machine.c_str(), pair_kernel_name(), r.cpu);
}

void print_human(const Result& r, double base_rate) {
  const StepProfile& p = r.prof;
  const double tot = std::max(r.wall_s + r.diagnostics_s, 1e-300);
  const double other = std::max(0.0, r.wall_s - p.neighbour_s - p.pairs_s - p.walls_s - p.integrate_s);
  std::printf(
      "threads %d: %8.1f steps/s  %7.2f M element-steps/s  (x%.2f)  load %.1f  pair kernel %s%s%s\n"
      "  phases: neighbour list %.1f%% (%lld rebuilds), pair contacts %.1f%%, walls %.1f%%, integration %.1f%%, "
      "diagnostics %.2f%%, other %.1f%%\n",
      r.threads, double(r.steps) / r.wall_s, r.rate / 1e6, r.rate / base_rate, r.load, pair_kernel_name(),
      cores_apart_of(r).c_str(), r.cpu >= 0 ? ("  on CPU " + std::to_string(r.cpu)).c_str() : "",
      100 * p.neighbour_s / tot, static_cast<long long>(p.rebuilds), 100 * p.pairs_s / tot, 100 * p.walls_s / tot,
      100 * p.integrate_s / tot, 100 * r.diagnostics_s / tot, 100 * other / tot);
}
// DECM against LAMMPS over a short compression (app/lammps.h), printed as text or JSON.
void print_comparison(const World& settled, const std::string& dir, double conv, bool json) {
  const ShortCompression r = compare_short_compression(settled, dir, conv, 20);
  const double fd = r.force_decm.back(), fl = r.force_lammps.empty() ? NAN : r.force_lammps.back();
  const double td = r.top_decm.back(), tl = r.top_lammps.empty() ? NAN : r.top_lammps.back();
  if (json) {
    std::printf(
        "{\"comparison\":\"lammps\",\"convergence_m\":%.3f,\"steps\":%lld,\"backstop_force_decm_N\":%.6e,"
        "\"backstop_force_lammps_N\":%.6e,\"force_diff_lammps\":%.4f,\"force_diff_no_history\":%.4f,"
        "\"top_decm_m\":%.3f,\"top_lammps_m\":%.3f,\"ans_decm_m\":%.4f,\"ans_lammps_m\":%.4f,"
        "\"ans_no_history_m\":%.4f,\"rms_displacement_m\":%.4f,\"rms_diff_lammps_m\":%.4f,"
        "\"rms_diff_no_history_m\":%.4f,\"decm_s\":%.3f,\"lammps_s\":%.3f}\n",
        r.convergence_m, r.steps, fd, fl, r.force_diff_lammps, r.force_diff_fresh, td, tl, r.ans_decm, r.ans_lammps,
        r.ans_fresh, r.rms_disp_decm, r.rms_diff_lammps, r.rms_diff_fresh, r.decm_s, r.lammps_s);
    return;
  }
  std::printf("short compression, %.0f m in %lld steps from DECM's settled pack (LAMMPS without shear history):\n",
              r.convergence_m, r.steps);
  std::printf("  %10s %16s %16s %12s %12s\n", "conv [m]", "F DECM [N]", "F LAMMPS [N]", "top DECM", "top LAMMPS");
  for (std::size_t k = 0; k < r.conv_m.size(); k += std::max<std::size_t>(1, r.conv_m.size() / 5))
    std::printf("  %10.1f %16.5e %16.5e %12.2f %12.2f\n", r.conv_m[k], r.force_decm[k],
                k < r.force_lammps.size() ? r.force_lammps[k] : NAN, r.top_decm[k],
                k < r.top_lammps.size() ? r.top_lammps[k] : NAN);
  std::printf("  backstop force, mean |F - F_DECM| / mean F_DECM: LAMMPS %.3f, DECM without history %.3f\n",
              r.force_diff_lammps, r.force_diff_fresh);
  std::printf("  highest centre + R at the end: DECM %.2f m, LAMMPS %.2f m\n", td, tl);
  std::printf("  ANS at the end: DECM %.4f m, LAMMPS %.4f m, DECM without history %.4f m\n", r.ans_decm, r.ans_lammps,
              r.ans_fresh);
  std::printf(
      "  element positions at the end, RMS difference from DECM's: LAMMPS %.4f m, DECM without history %.4f m "
      "(RMS displacement %.4f m)\n",
      r.rms_diff_lammps, r.rms_diff_fresh, r.rms_disp_decm);
  std::printf("  wall time: DECM %.2f s, LAMMPS %.2f s\n", r.decm_s, r.lammps_s);
  std::fflush(stdout);
}
// A snapshot file of this bench's own in the temporary directory.
std::string scratch_snapshot(const std::string& tag) {
  return (std::filesystem::temp_directory_path() / ("decm-bench-" + std::to_string(::getpid()) + tag + ".bin"))
      .string();
}

// decm bench --kernel: the pair kernel alone, per path, on one thread and on `most`
// threads, in shared arrays and in per-thread copies (World::time_pair_kernel).
void time_kernel_paths(World& w, const std::string& preset, int passes, int most, bool json) {
  const std::size_t pairs = w.pair_count();
  if (!json)
    std::printf("\npair kernel alone: %d passes over %zu pairs, ns per pair (each thread its own range)\n", passes,
                pairs);
  for (const char* path : pair_kernel_paths()) {
    if (!set_pair_kernel(path)) continue;  // not on this CPU
    struct Case {
      int threads;
      bool copies;
    };
    std::vector<Case> cases{{1, false}};
    if (most > 1) cases.insert(cases.end(), {{most, false}, {most, true}});
    std::string line;
    for (const Case& k : cases) {
      const std::vector<double> ns = w.time_pair_kernel(k.threads, passes, k.copies);
      std::string list;
      for (double v : ns) {
        char num[32];
        std::snprintf(num, sizeof num, "%.2f", v);
        if (!list.empty()) list += json ? "," : " ";
        list += num;
      }
      // the keys every bench line has; element-steps per second as if the kernel were the
      // whole step (a pass takes the slowest thread's share of the pairs)
      const double pass_ns = *std::max_element(ns.begin(), ns.end()) * double(pairs) / double(k.threads);
      if (json)
        std::printf(
            "{\"engine\":\"decm pair kernel\",\"preset\":\"%s\",\"elements\":%zu,\"threads\":%d,"
            "\"steps\":%d,\"element_steps_per_s\":%.1f,\"kernel\":\"%s\",\"arrays\":\"%s\","
            "\"pairs\":%zu,\"ns_per_pair\":[%s]}\n",
            preset.c_str(), w.size(), k.threads, passes, pass_ns > 0 ? 1e9 * double(w.size()) / pass_ns : 0.0, path,
            k.copies ? "per-thread copies" : "shared", pairs, list.c_str());
      else
        line += "  " + std::string(k.threads == 1 ? "1 thread " : k.copies ? "| copies " : "| shared ") + list;
    }
    if (!json) std::printf("  %-12s%s\n", path, line.c_str());
  }
  set_pair_kernel(nullptr);  // back to the CPU's choice (or DECM_PAIR_KERNEL's)
  std::fflush(stdout);
}

// decm bench's options, read and checked once; cmd_bench keeps the Args they come from.
// Owned by cmd_bench's thread.
struct BenchOptions {
  std::string preset_arg;  // PRESET as given (the CSV's header)
  Config c0;               // the preset with its --set overrides, at scale 1
  std::int64_t steps = 0;  // compression steps timed per thread count
  std::int64_t warm = 0;   // compression steps before each timing
  std::vector<double> threads, scales;
  bool json = false, scaling = false, probe = false;
  double budget = 0;             // with --scale: element-steps per timing and at most per settling
  std::int64_t settle_cap = -1;  // -1: settle until settled
  int repeat = 1;                // rounds of DECM against LAMMPS
  int kernel_passes = 0;         // 0: the pair kernel is not timed alone
  std::string lammps_dir;        // "": no LAMMPS
  double compare_m = 0;          // with --lammps: convergence of the short comparison [m] (0: none)
  std::string csv;               // with --scale: the scaling table's file ("": none)
  std::string scale_text, threads_text, budget_text;  // as given, for the CSV's header
  std::string machine;                                // the CPU's model name
  std::vector<int> cpus;                              // the CPUs this process may use

  // one thread against one rank: both on one CPU, round k on the k-th in turn (-1: not
  // pinned, without --lammps)
  int cpu_of_round(int round) const {
    return !lammps_dir.empty() && !cpus.empty() ? cpus[static_cast<std::size_t>(round - 1) % cpus.size()] : -1;
  }
};

void declare_options(Args& a) {
  a.positional("PRESET", "a preset file or name")
      .option("set", "KEY=VALUE", "override a preset key (repeatable)")
      .option("steps", "N", "compression steps timed per thread count", "2000")
      .option("warmup", "N", "compression steps before timing", "200")
      .option("threads", "T[,T...]", "thread counts to measure", "1,2")
      .option("json", "", "one JSON object per line")
      .option("lammps", "DIR",
              "also run LAMMPS on the same pack and work in DIR, 1 rank per thread; one thread and one rank run "
              "on the same CPU (round k on the k-th CPU in turn: a host's virtual CPUs need not be equally fast)")
      .option("compare-m", "M",
              "with --lammps: convergence [m] over which DECM and LAMMPS are compared from DECM's settled pack "
              "(0: none)",
              "300")
      .option("scale", "S[,S...]",
              "scaling with N: the pack at S times the resolution (radius R/S, S times the rows and the row "
              "length); steps and settling bounded by --budget")
      .option("budget", "E", "with --scale: element-steps per timing and at most per settling", "1.5e8")
      .option("settle-steps", "N", "settle at most N steps, then compress from there (-1: until settled)", "-1")
      .option("csv", "FILE", "with --scale: write the scaling table as CSV")
      .option("repeat", "K",
              "with --lammps: K rounds in all, each timing DECM and then LAMMPS on each thread count one right "
              "after the other (on a noisy machine, or one whose cores move, a ratio is of two timings made "
              "together); prints the median ratio",
              "1")
      .option("kernel", "N",
              "also time the pair kernel alone on the settled pack: N passes over its pairs for each kernel path "
              "the CPU has, on 1 thread and on the most threads asked for, in one set of arrays (as a step) and in "
              "copies each thread makes for itself",
              "0")
      .option("probe", "",
              "also probe the machine (app/bench_probe.h): how far apart the first two cores are (ns a cache "
              "line takes between them, before and after each timing on two threads or more, and around "
              "LAMMPS's), one copy of the pack per CPU in this one process (each alone, then all at once), and "
              "what 4 kB pages that two threads both write cost them");
}

// The options in the order they were always read and checked (a bad one is named before
// any pack is built). --compare-m is read only with --lammps, where it is used.
BenchOptions read_options(const Args& a) {
  BenchOptions o;
  o.preset_arg = a.pos(0);
  o.c0 = load_preset(resolve_preset(o.preset_arg), a.all("set"));
  o.steps = a.get_int("steps");
  o.threads_text = a.get("threads");
  o.threads = parse_list(o.threads_text);
  o.warm = a.get_int("warmup");
  o.json = a.has("json");
  o.machine = cpu_model();
  o.scaling = a.has("scale");
  o.scale_text = a.get("scale");
  o.scales = o.scaling ? parse_list(o.scale_text) : std::vector<double>{1.0};
  o.budget_text = a.get("budget");
  o.budget = a.get_double("budget");
  o.settle_cap = a.get_int("settle-steps");
  if (o.threads.empty() || o.scales.empty()) throw ConfigError("", 0, "--threads/--scale", "an empty list");
  if (a.get_int("repeat") < 1) throw ConfigError("", 0, "--repeat", "at least 1 round");
  if (a.get_int("repeat") > 1 && !a.has("lammps"))
    throw ConfigError("", 0, "--repeat", "rounds of DECM against LAMMPS: needs --lammps DIR");
  if (a.get_int("kernel") < 0) throw ConfigError("", 0, "--kernel", "a number of passes, 0 or more");
  o.probe = a.has("probe");
  if (a.get_int("kernel") > 0 && o.scaling)
    throw ConfigError("", 0, "--kernel", "times the pack as it is, not with --scale");
  o.repeat = static_cast<int>(a.get_int("repeat"));
  o.kernel_passes = static_cast<int>(a.get_int("kernel"));
  if (a.has("lammps")) {
    o.lammps_dir = a.get("lammps");
    o.compare_m = a.get_double("compare-m");
  }
  if (a.has("csv")) o.csv = a.get("csv");
  o.cpus = process_cpus();
  return o;
}

// What the timings of every pack leave for the summaries after them. Owned by
// cmd_bench's thread.
struct Timings {
  std::vector<Result> all;         // every timing, in order
  std::vector<double> decm_rate;   // the rate per thread count at scale 1 (LAMMPS's reference)
  double rss_per_element = 0;      // peak RSS of the largest pack, per element [bytes]
  std::size_t largest = 0;         // the largest pack's elements
  std::unique_ptr<World> settled;  // the pack at scale 1 after settling (the kernel's and LAMMPS's)
};

// Settles w to the paper's criterion, or bounded (--settle-steps, or the budget with
// --scale: a 576k pack would take hours to settle; the cost per step is what is
// measured); an unsettled pack starts compression where it is. True when it settled.
bool settle_for_bench(World& w, const BenchOptions& o) {
  std::int64_t cap = o.settle_cap;
  if (o.scaling && cap < 0) cap = std::max<std::int64_t>(20, static_cast<std::int64_t>(o.budget / double(w.size())));
  while (w.phase() == Phase::Settling && (cap < 0 || w.settle_steps() < cap))
    w.settle(cap < 0 ? 1000 : std::min<std::int64_t>(1000, cap - w.settle_steps()));
  const bool settled = w.phase() != Phase::Settling;
  if (!settled) w.begin_compression();
  return settled;
}

// The pack's state and diagnostics line (text only), from its first timing.
void print_state(const Result& r) {
  std::printf(
      "  state: %.0f bytes per element (arrays' capacity); diagnostics: a metrics row %.3g ms (metrics() %.3g, "
      "faults %.3g) every %lld steps, a frame %.3g ms every %lld steps\n",
      double(r.state_bytes) / double(r.elements), 1e3 * (r.metrics_call_s + r.faults_call_s), 1e3 * r.metrics_call_s,
      1e3 * r.faults_call_s, static_cast<long long>(r.metrics_every), 1e3 * r.frame_call_s,
      static_cast<long long>(r.stage_every));
}

// One pack at scale s: settled, saved, then timed on each thread count from the same
// state (and, with --probe, as copies and the page probe), each timing printed as made.
void time_pack(const BenchOptions& o, double s, Timings& t) {
  const Config c = scaled(o.c0, s);
  const auto t0 = Clock::now();
  auto w = std::make_unique<World>(c);
  const double n = double(w->size());
  const bool settled = settle_for_bench(*w, o);
  const double settle_s = since(t0);
  if (w->size() >= t.largest) {
    t.largest = w->size();
    t.rss_per_element = peak_rss_bytes() / n;  // one World alive, before the snapshot's copy
  }
  const std::int64_t nsteps = o.scaling ? std::clamp<std::int64_t>(static_cast<std::int64_t>(o.budget / n), 20,
                                                                   std::max<std::int64_t>(o.steps, 20))
                                        : o.steps;
  const std::int64_t nwarm =
      o.scaling ? std::min<std::int64_t>(o.warm, std::max<std::int64_t>(nsteps / 10, 5)) : o.warm;
  const std::string snap = scratch_snapshot("");
  w->save(snap);
  if (!o.json)
    std::printf(
        "%s%s: %zu elements, %s %lld steps (%.1f s); timing %lld compression steps after %lld warm-up\n"
        "machine: %s, %d cores\n",
        c.name.c_str(), o.scaling ? (" x" + std::to_string(s).substr(0, 4)).c_str() : "", w->size(),
        settled ? "settled in" : "NOT settled: compression starts after", static_cast<long long>(w->settle_steps()),
        settle_s, static_cast<long long>(nsteps), static_cast<long long>(nwarm), o.machine.c_str(),
        omp_get_num_procs());
  auto rs = time_threads(c, snap, o.threads, nsteps, nwarm, o.probe, o.cpu_of_round(1));
  // one copy of the pack per CPU (at least two), as the probe's last timing of this pack
  const std::vector<CopyRates> copies =
      o.probe && !o.scaling
          ? time_copies(c, snap, std::max<int>(2, static_cast<int>(process_cpus().size())), nsteps, nwarm)
          : std::vector<CopyRates>{};
  std::remove(snap.c_str());
  for (auto& r : rs) {
    r.scale = s;
    r.settled = settled;
    r.settle_steps = w->settle_steps();
    if (o.json)
      print_json(c, r, o.machine);
    else
      print_human(r, rs.front().rate);
    t.all.push_back(r);
    if (!o.scaling) t.decm_rate.push_back(r.rate);
  }
  if (!copies.empty()) print_copies(copies, c.name, w->size(), nsteps, o.json);
  if (!o.json) print_state(rs.front());
  if (o.probe && s == o.scales.front()) print_page_probe(kPageRounds, o.json);
  std::fflush(stdout);
  if (!o.scaling) t.settled = std::move(w);
}

// With --scale: the scaling table (text, or the largest pack's line in JSON).
void print_scaling(const BenchOptions& o, const Timings& t) {
  if (o.json) {
    std::printf("{\"largest_elements\":%zu,\"peak_rss_bytes_per_element\":%.1f}\n", t.largest, t.rss_per_element);
    return;
  }
  std::printf("\nscaling (peak RSS %.0f bytes per element for the largest pack, %zu elements):\n", t.rss_per_element,
              t.largest);
  std::printf("%6s %9s %7s %8s %7s %14s %12s %10s\n", "scale", "elements", "threads", "settled", "steps",
              "M el-steps/s", "ns/el-step", "bytes/el");
  for (const auto& r : t.all)
    std::printf("%6.2f %9zu %7d %8s %7lld %14.2f %12.2f %10.0f\n", r.scale, r.elements, r.threads,
                r.settled ? "yes" : "no", static_cast<long long>(r.steps), r.rate / 1e6, 1e9 / r.rate,
                double(r.state_bytes) / double(r.elements));
}

// With --scale --csv FILE: the scaling table as CSV, the command and machine in its header.
void write_scaling_csv(const BenchOptions& o, const Timings& t) {
  std::ofstream f(o.csv);
  if (!f) throw std::runtime_error(o.csv + ": cannot write");
  f << "# decm bench " << o.preset_arg << " --scale " << o.scale_text << " --threads " << o.threads_text << " --budget "
    << o.budget_text << "; machine: " << o.machine << ", " << omp_get_num_procs()
    << " cores; peak RSS per element of the largest pack: " << std::llround(t.rss_per_element) << " bytes\n";
  f << "scale,elements,threads,settled,settle_steps,steps,element_steps_per_s,ns_per_element_step,"
       "neighbour_share,pairs_share,walls_share,integrate_share,diagnostics_share,rebuilds,"
       "state_bytes_per_element,load_average\n";
  for (const auto& r : t.all) {
    const double tot = r.wall_s + r.diagnostics_s;
    char row[512];
    std::snprintf(row, sizeof row, "%g,%zu,%d,%d,%lld,%lld,%.0f,%.2f,%.4f,%.4f,%.4f,%.4f,%.5f,%lld,%.0f,%.2f\n",
                  r.scale, r.elements, r.threads, r.settled ? 1 : 0, static_cast<long long>(r.settle_steps),
                  static_cast<long long>(r.steps), r.rate, 1e9 / r.rate, r.prof.neighbour_s / tot, r.prof.pairs_s / tot,
                  r.prof.walls_s / tot, r.prof.integrate_s / tot, r.diagnostics_s / tot,
                  static_cast<long long>(r.prof.rebuilds), double(r.state_bytes) / double(r.elements), r.load);
    f << row;
  }
}

// LAMMPS on t ranks in o.lammps_dir (one rank on `cpu` when that is 0 or more), printed
// beside DECM's rate `ours` [element-steps/s]; returns DECM / LAMMPS.
// decm_base_over_weight: DECM's settled base force / weight.
double time_lammps(const BenchOptions& o, int t, int cpu, int round, double ours, double decm_base_over_weight) {
  // how far apart the cores were for LAMMPS's ranks too (the host may move them
  // between DECM's timing and LAMMPS's)
  const double core_ns = o.probe && t > 1 ? core_to_core_ns() : std::nan("");
  LammpsRun lr;
  {
    const PinnedTo pin(cpu);  // the rank inherits the CPU
    lr = run_lammps(o.lammps_dir, t);
  }
  const double core_ns_after = o.probe && t > 1 ? core_to_core_ns() : std::nan("");
  const double rate = double(lr.steps) * double(lr.atoms) / lr.loop_s;
  if (o.json) {
    std::printf(
        "{\"engine\":\"lammps\",\"preset\":\"%s\",\"elements\":%lld,\"threads\":%d,\"steps\":%lld,"
        "\"wall_s\":%.6f,\"element_steps_per_s\":%.1f,\"decm_over_lammps\":%.3f,"
        "\"settled_base_over_weight\":%.6f,\"decm_settled_base_over_weight\":%.6f,\"round\":%d,"
        "\"cpu\":%d,\"core_to_core_ns\":%s,\"core_to_core_after_ns\":%s}\n",
        o.c0.name.c_str(), lr.atoms, t, lr.steps, lr.loop_s, rate, ours / rate, lr.base_over_weight,
        decm_base_over_weight, round, cpu, json_number(core_ns).c_str(), json_number(core_ns_after).c_str());
  } else {
    std::string where;  // its CPU, or how far apart its cores were
    if (cpu >= 0) where.append("; both on CPU ").append(std::to_string(cpu));
    if (const std::string apart = cores_apart(core_ns, core_ns_after); !apart.empty())
      where.append(";").append(apart.substr(1));
    std::printf(
        "LAMMPS %d rank%s: %7.2f M element-steps/s; DECM / LAMMPS = %.2f; settled base force / weight: "
        "LAMMPS %.5f, DECM %.5f%s\n",
        t, t > 1 ? "s" : "", rate / 1e6, ours / rate, lr.base_over_weight, decm_base_over_weight, where.c_str());
  }
  std::fflush(stdout);
  return ours / rate;
}

// With --repeat (text only): the median DECM / LAMMPS ratio per thread count over the
// rounds, and the one-against-one ratios CPU by CPU.
void print_round_ratios(const BenchOptions& o, const std::vector<std::vector<double>>& ratios,
                        const std::vector<std::vector<std::pair<int, double>>>& one_cpu_ratios) {
  for (std::size_t q = 0; q < o.threads.size(); ++q) {
    std::vector<double> v = ratios[q];
    std::sort(v.begin(), v.end());
    const double med = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
    std::printf("DECM / LAMMPS on %d thread%s over %d rounds: median %.2f (%.2f-%.2f)\n",
                static_cast<int>(o.threads[q]), o.threads[q] > 1 ? "s" : "", o.repeat, med, v.front(), v.back());
    // one against one, CPU by CPU
    for (int cpu : o.cpus) {
      std::vector<double> on;
      for (const auto& [c_, ratio] : one_cpu_ratios[q])
        if (c_ == cpu) on.push_back(ratio);
      if (on.empty() || on.size() == one_cpu_ratios[q].size()) continue;
      std::sort(on.begin(), on.end());
      std::printf("  on CPU %d: %zu round%s, %.2f-%.2f\n", cpu, on.size(), on.size() > 1 ? "s" : "", on.front(),
                  on.back());
    }
  }
}

// DECM against LAMMPS on the settled pack w: the same elements (unsettled), settled as
// DECM settled them, then the same steps. Round 1 takes DECM's timings already made
// (decm_rate) and times LAMMPS on each thread count; further rounds (--repeat) time DECM
// and LAMMPS on one thread count right after each other. Then the short comparison.
void bench_lammps(const BenchOptions& o, const World& w, const std::vector<double>& decm_rate) {
  const Config& c = o.c0;
  const World fresh(c);
  const long long damped = w.damped_settle_steps();
  const long long free_steps = w.settle_steps() - damped;
  const Metrics m0 = w.metrics();
  write_lammps_input(fresh, o.lammps_dir, damped, free_steps, o.steps);
  std::vector<std::vector<double>> ratios(o.threads.size());
  std::vector<std::vector<std::pair<int, double>>> one_cpu_ratios(o.threads.size());  // (CPU, ratio) of 1 v 1
  const std::string snap = scratch_snapshot("-r");
  if (o.repeat > 1) w.save(snap);
  for (int round = 1; round <= o.repeat; ++round) {
    double round_base = 0;  // this round's rate on the first thread count
    for (std::size_t q = 0; q < o.threads.size(); ++q) {
      const int t = static_cast<int>(o.threads[q]);
      double ours = decm_rate[q];
      if (round > 1) {
        Result r = time_threads(c, snap, {o.threads[q]}, o.steps, o.warm, o.probe, o.cpu_of_round(round)).front();
        r.settled = w.phase() != Phase::Settling;
        r.settle_steps = w.settle_steps();
        if (q == 0) round_base = r.rate;
        if (o.json)
          print_json(c, r, o.machine);
        else
          print_human(r, round_base);
        ours = r.rate;
      }
      const int cpu = t == 1 ? o.cpu_of_round(round) : -1;
      const double ratio = time_lammps(o, t, cpu, round, ours, m0.base_force_N / m0.weight_N);
      ratios[q].push_back(ratio);
      if (cpu >= 0) one_cpu_ratios[q].emplace_back(cpu, ratio);
    }
  }
  if (o.repeat > 1) {
    std::remove(snap.c_str());
    if (!o.json) print_round_ratios(o, ratios, one_cpu_ratios);
  }
  if (o.compare_m > 0) print_comparison(w, o.lammps_dir, o.compare_m, o.json);
}
}  // namespace

// The packs in turn (one per --scale), the scaling summary, then the pair kernel alone
// and LAMMPS on the pack at scale 1.
int cmd_bench(int argc, char** argv) {
  return guarded("bench", [&] {
    Args a("bench", "PRESET [options]",
           "Measures the engine alone on a settled pack during compression: element-steps per second, the share of "
           "each phase of a step, bytes of state per element, and with --scale the cost per step against the "
           "number of elements.");
    declare_options(a);
    if (!a.parse(argc, argv)) return 0;
    const BenchOptions o = read_options(a);
    Timings t;
    for (double s : o.scales) time_pack(o, s, t);
    if (o.scaling) {
      print_scaling(o, t);
      if (!o.csv.empty()) write_scaling_csv(o, t);
    }
    if (o.kernel_passes > 0 && t.settled) {
      const int most = static_cast<int>(*std::max_element(o.threads.begin(), o.threads.end()));
      time_kernel_paths(*t.settled, o.c0.name, o.kernel_passes, most, o.json);
    }
    if (!o.lammps_dir.empty() && t.settled) bench_lammps(o, *t.settled, t.decm_rate);
    return 0;
  });
}

}  // namespace decm::app
