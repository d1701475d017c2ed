// decm bench: engine throughput during compression, in element-steps per second. The
// pack is settled once; every thread count then starts from the same settled state.
#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "app/cli.h"
#include "app/commands.h"
#include "app/lammps.h"
#include "engine/preset.h"
#include "engine/world.h"
#include "engine/world_impl.h"

namespace decm::app {

namespace {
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
std::vector<int> parse_threads(const std::string& s) {
  std::vector<int> t;
  std::stringstream ss(s);
  std::string part;
  while (std::getline(ss, part, ','))
    if (!part.empty()) t.push_back(std::stoi(part));
  return t;
}
}  // namespace

int cmd_bench(int argc, char** argv) {
  return guarded("bench", [&] {
    Args a("bench", "PRESET [options]", "Measures the engine alone (no output) on a settled pack during compression.");
    a.positional("PRESET", "a preset file or name")
        .option("set", "KEY=VALUE", "override a preset key (repeatable)")
        .option("steps", "N", "compression steps timed per thread count", "2000")
        .option("warmup", "N", "compression steps before timing", "200")
        .option("threads", "T[,T...]", "thread counts to measure", "1,2")
        .option("json", "", "one JSON object per line")
        .option("lammps", "DIR", "also run LAMMPS on the same pack and work in DIR, 1 rank per thread");
    if (!a.parse(argc, argv)) return 0;
    const std::string path = resolve_preset(a.pos(0));
    const Config c = load_preset(path, a.all("set"));
    const std::int64_t steps = a.get_int("steps"), warm = a.get_int("warmup");
    const auto threads = parse_threads(a.get("threads"));
    const bool json = a.has("json");

    const auto t0 = std::chrono::steady_clock::now();
    World w(c);
    while (w.phase() == Phase::Settling) w.step();
    const double settle_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::string snap =
        (std::filesystem::temp_directory_path() / ("decm-bench-" + std::to_string(::getpid()) + ".bin")).string();
    w.save(snap);
    if (!json)
      std::printf(
          "%s: %zu elements, settled in %lld steps (%.1f s); timing %lld steps after %lld warm-up\n"
          "machine: %s, %d cores\n",
          c.name.c_str(), w.size(), static_cast<long long>(w.settle_steps()), settle_s, static_cast<long long>(steps),
          static_cast<long long>(warm), cpu_model().c_str(), omp_get_num_procs());
    double base_rate = 0;
    std::vector<double> decm_rate;
    for (int t : threads) {
      omp_set_num_threads(t);
      World b = World::load(snap, c);
      b.run(warm);
      const StepProfile p0 = b.profile();
      const auto s0 = std::chrono::steady_clock::now();
      const std::int64_t done = b.run(steps);
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
      const StepProfile& p = b.profile();
      const double rate = double(done) * double(b.size()) / el;
      if (base_rate == 0) base_rate = rate;
      decm_rate.push_back(rate);
      if (json) {
        std::printf(
            "{\"preset\":\"%s\",\"elements\":%zu,\"threads\":%d,\"steps\":%lld,\"wall_s\":%.6f,"
            "\"steps_per_s\":%.2f,\"element_steps_per_s\":%.1f,\"neighbour_s\":%.6f,\"pairs_s\":%.6f,"
            "\"elements_walls_s\":%.6f,\"integrate_s\":%.6f,\"rebuilds\":%lld,\"integrator\":\"%s\","
            "\"dt_s\":%.6g,\"machine\":\"%s\"}\n",
            c.name.c_str(), b.size(), t, static_cast<long long>(done), el, double(done) / el, rate,
            p.neighbour_s - p0.neighbour_s, p.pairs_s - p0.pairs_s, p.gather_walls_s - p0.gather_walls_s,
            p.integrate_s - p0.integrate_s, static_cast<long long>(p.rebuilds - p0.rebuilds), c.time.integrator.c_str(),
            b.dt_s(), cpu_model().c_str());
      } else {
        const double tot = el > 0 ? el : 1;
        std::printf(
            "threads %d: %8.1f steps/s  %7.2f M element-steps/s  (x%.2f)  phases: neighbours %.0f%%, "
            "pairs %.0f%%, elements+walls %.0f%%, integrate %.0f%%; %lld rebuilds\n",
            t, double(done) / el, rate / 1e6, rate / base_rate, 100 * (p.neighbour_s - p0.neighbour_s) / tot,
            100 * (p.pairs_s - p0.pairs_s) / tot, 100 * (p.gather_walls_s - p0.gather_walls_s) / tot,
            100 * (p.integrate_s - p0.integrate_s) / tot, static_cast<long long>(p.rebuilds - p0.rebuilds));
      }
      std::fflush(stdout);
    }
    std::remove(snap.c_str());
    if (a.has("lammps")) {
      // the same elements (unsettled), settled as DECM settled them, then the same steps
      const World fresh(c);
      const long long damped = w.state().settle_free_since >= 0 ? w.state().settle_free_since : w.settle_steps();
      const long long free_steps = w.settle_steps() - damped;
      const Metrics m0 = w.metrics();
      write_lammps_input(fresh, a.get("lammps"), damped, free_steps, steps);
      for (std::size_t q = 0; q < threads.size(); ++q) {
        const int t = threads[q];
        const LammpsRun lr = run_lammps(a.get("lammps"), t);
        const double rate = double(lr.steps) * double(lr.atoms) / lr.loop_s;
        const double ours = decm_rate[q];
        if (json) {
          std::printf(
              "{\"engine\":\"lammps\",\"preset\":\"%s\",\"elements\":%lld,\"threads\":%d,\"steps\":%lld,"
              "\"wall_s\":%.6f,\"element_steps_per_s\":%.1f,\"decm_over_lammps\":%.3f,"
              "\"settled_base_over_weight\":%.6f,\"decm_settled_base_over_weight\":%.6f}\n",
              c.name.c_str(), lr.atoms, t, lr.steps, lr.loop_s, rate, ours / rate, lr.base_over_weight,
              m0.base_force_N / m0.weight_N);
        } else {
          std::printf(
              "LAMMPS %d rank%s: %7.2f M element-steps/s; DECM / LAMMPS = %.2f; settled base force / weight: "
              "LAMMPS %.5f, DECM %.5f\n",
              t, t > 1 ? "s" : "", rate / 1e6, ours / rate, lr.base_over_weight, m0.base_force_N / m0.weight_N);
        }
        std::fflush(stdout);
      }
    }
    return 0;
  });
}

}  // namespace decm::app
