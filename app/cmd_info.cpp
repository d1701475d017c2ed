// decm info: what a preset describes, before running it.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>

#include "app/cli.h"
#include "app/runner.h"
#include "app/commands.h"
#include "app/progress.h"
#include "app/summary.h"
#include "engine/preset.h"
#include "engine/snapshot.h"
#include "engine/stages.h"
#include "engine/world.h"

namespace decm::app {

namespace {

namespace fs = std::filesystem;

// One file of a run directory as `decm info RUN_DIR` found it.
struct FileCheck {
  std::string name;
  bool ok = true;
  std::string what;  // what was found, or what is wrong
};

// metrics.csv: a header, then rows with as many cells as the header, every cell a finite
// number (the critical frictions may be empty: no value where the theory has none).
FileCheck check_metrics(const std::string& path) {
  FileCheck c{"metrics.csv", true, ""};
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return {"metrics.csv", false, "empty (no header)"};
  std::vector<std::string> names;
  {
    std::stringstream h(line);
    for (std::string n; std::getline(h, n, ',');) names.push_back(n);
  }
  long long rows = 0, lineno = 1;
  std::string last_step = "-";
  while (std::getline(in, line)) {
    ++lineno;
    std::vector<std::string> cells;
    std::stringstream r(line);
    for (std::string cell; std::getline(r, cell, ',');) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    if (cells.size() != names.size())
      return {"metrics.csv", false,
              "line " + std::to_string(lineno) + " has " + std::to_string(cells.size()) + " cells, the header " +
                  std::to_string(names.size()) + " (cut short by a kill? --resume rewrites it)"};
    for (std::size_t k = 0; k < cells.size(); ++k) {
      if (cells[k].empty() && metrics_column_optional(names[k])) continue;
      char* end = nullptr;
      const double v = std::strtod(cells[k].c_str(), &end);
      if (cells[k].empty() || *end != '\0' || !std::isfinite(v))
        return {
            "metrics.csv", false,
            "line " + std::to_string(lineno) + ", column " + names[k] + ": '" + cells[k] + "' is not a finite number"};
    }
    ++rows;
    last_step = cells[0];
  }
  c.what = std::to_string(rows) + " rows of " + std::to_string(names.size()) +
           " columns, every value finite, last at step " + last_step;
  return c;
}

// A run directory: every file the run writes, checked as far as it can be without
// running anything. Returns the exit code: 0 sound, 1 damaged or incomplete.
int check_run_dir(const std::string& dir) {
  std::vector<FileCheck> found;
  const auto file = [&](const char* f) { return (fs::path(dir) / f).string(); };
  const auto missing = [&](const char* f, const std::string& why) { found.push_back({f, false, "missing" + why}); };
  std::optional<Config> cfg;
  if (fs::exists(file("config.toml"))) {
    try {
      cfg = load_preset(file("config.toml"));
      std::ifstream in(file("config.toml"));
      std::string first;
      std::getline(in, first);
      found.push_back({"config.toml", true,
                       "a valid preset" + (first.rfind("# written by ", 0) == 0 ? " (" + first.substr(13) + ")" : "")});
    } catch (const std::exception& e) {
      found.push_back({"config.toml", false, e.what()});
    }
  } else {
    missing("config.toml", "");
  }
  std::int64_t snap_step = -1;
  std::string snap_hash;
  if (fs::exists(file("snapshot.bin"))) {
    try {
      const std::string payload = read_snapshot_payload(file("snapshot.bin"));
      std::string what = "checksum matches";
      if (cfg) {
        const World w = World::load(file("snapshot.bin"), *cfg);
        snap_step = w.step_count();
        char h[24];
        std::snprintf(h, sizeof h, "%llx", static_cast<unsigned long long>(w.state_hash()));
        snap_hash = h;
        what += ", made with config.toml, " +
                std::string(w.phase() == Phase::Settling ? "settling"
                            : w.phase() == Phase::Done   ? "finished"
                                                         : "compressing") +
                " at step " + std::to_string(w.phase() == Phase::Settling ? w.settle_steps() : w.step_count());
      }
      found.push_back({"snapshot.bin", true, what});
    } catch (const std::exception& e) {
      found.push_back({"snapshot.bin", false, e.what()});
    }
  } else {
    missing("snapshot.bin", "");
  }
  if (fs::exists(file("stages.bin"))) {
    try {
      const StageReader st(file("stages.bin"));
      char what[200];
      std::snprintf(what, sizeof what, "format %u, %zu records of %zu elements%s, last at %.1f m of convergence",
                    st.version(), st.count(), st.header().size(),
                    st.version() >= 2 ? ", every checksum matches" : " (format 1: no checksums)",
                    st.count() ? st.convergence().back() : 0.0);
      if (st.tail_bytes() > 0)
        found.push_back({"stages.bin", false,
                         std::string(what) + "; record " + std::to_string(st.count()) + " is cut short (" +
                             std::to_string(st.tail_bytes()) + " bytes of it)"});
      else
        found.push_back({"stages.bin", true, what});
    } catch (const std::exception& e) {
      found.push_back({"stages.bin", false, e.what()});
    }
  } else {
    missing("stages.bin", "");
  }
  if (fs::exists(file("metrics.csv")))
    found.push_back(check_metrics(file("metrics.csv")));
  else
    missing("metrics.csv", "");
  if (fs::exists(file("faults.csv"))) {
    std::ifstream in(file("faults.csv"));
    std::string line;
    long long rows = 0, cut = 0;
    std::getline(in, line);
    const auto cells = std::count(line.begin(), line.end(), ',');
    while (std::getline(in, line)) (std::count(line.begin(), line.end(), ',') == cells ? rows : cut) += 1;
    found.push_back({"faults.csv", cut == 0 && cells > 0,
                     cells == 0 ? "no header"
                                : std::to_string(rows) + " fault segments" +
                                      (cut ? ", " + std::to_string(cut) + " rows cut short" : "")});
  } else {
    missing("faults.csv", "");
  }
  if (fs::exists(file("summary.json"))) {
    try {
      const nlohmann::json j = read_summary(file("summary.json"));
      std::string what = "status " + summary_text(j, "status") + " at step " + summary_text(j, "steps") + " of " +
                         summary_text(j, "total_steps");
      if (j.contains("program_version"))
        what += ", written by decm " + summary_text(j, "program_version") + " (git " +
                summary_text(j, "program_commit") + ")";
      const bool same_step = snap_step >= 0 && summary_text(j, "steps") == std::to_string(snap_step);
      if (same_step && summary_text(j, "state_hash") != snap_hash)
        found.push_back({"summary.json", false, what + "; its state_hash is not the snapshot's (" + snap_hash + ")"});
      else
        found.push_back({"summary.json", true, what});
    } catch (const std::exception& e) {
      found.push_back({"summary.json", false, e.what()});
    }
  } else {
    found.push_back({"summary.json", true, "not written yet: the run has not ended (running, or killed)"});
  }
  int bad = 0;
  std::printf("run directory %s\n", dir.c_str());
  for (const auto& c : found) {
    std::printf("  %-13s %s  %s\n", c.name.c_str(), c.ok ? "ok     " : "DAMAGED", c.what.c_str());
    bad += !c.ok;
  }
  if (bad) std::printf("%d of %zu files damaged or missing\n", bad, found.size());
  return bad ? 1 : 0;
}

// Every key of the preset format, from the schema in engine/preset.cpp.
void print_keys() {
  std::printf("%-28s %-8s %-9s %-22s %-14s %s\n", "key", "type", "unit", "range", "default", "meaning");
  for (const auto& k : preset_keys())
    std::printf("%-28s %-8s %-9s %-22s %-14s %s\n", k.path.c_str(), k.type.c_str(), k.unit.c_str(), k.range.c_str(),
                k.default_value.c_str(), k.meaning.c_str());
}

}  // namespace

int cmd_info(int argc, char** argv) {
  return guarded("info", [&] {
    Args a("info", "PRESET [options] | RUN_DIR | RUN_DIR/stages.bin | --list | --keys",
           "Prints what a preset describes and what running it costs; checks a run directory\n"
           "(every file it holds: exit 1 if one is damaged or missing); lists the presets\n"
           "or every key a preset may set.");
    a.positional("PRESET", "a preset file or name, a run directory, or a run's stages.bin", false)
        .option("set", "KEY=VALUE", "override a preset key (repeatable)")
        .option("config", "", "print the complete configuration as TOML")
        .option("list", "", "list the presets found")
        .option("keys", "", "every preset key with its type, unit, range, default and meaning");
    if (!a.parse(argc, argv)) return 0;
    if (a.pos(0) == "list" || a.has("list")) {
      for (const auto& n : list_presets()) std::printf("%s\n", n.c_str());
      return 0;
    }
    if (a.has("keys")) {
      print_keys();
      return 0;
    }
    if (a.npos() == 0) throw UsageError("decm info: give a preset, a run directory, --list or --keys");
    if (fs::is_directory(a.pos(0))) {
      if (a.has("set") || a.has("config"))
        throw UsageError("decm info: " + a.pos(0) + " is a run directory: --set and --config are for presets");
      return check_run_dir(a.pos(0));
    }
    // a run's stage file: what it holds, and whether every stored value is finite (the
    // hard-case tests check that no run writes NaN or inf, tests/cli/hard_cases.sh)
    if (const std::string& f = a.pos(0); f.size() > 4 && f.ends_with(".bin") && std::filesystem::exists(f)) {
      const StageReader st(f);
      const StageHeader& h = st.header();
      long long bad = 0;
      auto count = [&](const std::vector<float>& v) {
        for (float q : v) bad += !std::isfinite(q);
      };
      count(h.r);
      count(h.x0);
      count(h.y0);
      for (std::size_t k = 0; k < st.count(); ++k) {
        const Frame fr = st.read(k);
        bad += !std::isfinite(fr.time_s) + !std::isfinite(fr.convergence_m) + !std::isfinite(fr.backstop_x_m);
        for (const auto* v : {&fr.x, &fr.y, &fr.theta, &fr.speed, &fr.force}) count(*v);
      }
      std::printf("stages %s: %zu records of %zu elements, last at %.1f m of convergence, %lld non-finite values%s\n",
                  f.c_str(), st.count(), h.size(), st.count() ? st.convergence().back() : 0.0, bad,
                  st.tail_bytes() ? ", the last record cut short" : "");
      return bad == 0 && st.tail_bytes() == 0 ? 0 : 1;
    }
    const std::string path = resolve_preset(a.pos(0));
    const Config c = load_preset(path, a.all("set"));
    if (a.has("config")) {
      std::fputs(to_toml(c).c_str(), stdout);
      return 0;
    }
    World w(c);
    // a short measurement for the time estimate (settling steps cost the same)
    const auto t0 = std::chrono::steady_clock::now();
    const std::int64_t probe = std::max<std::int64_t>(20, 2000000 / static_cast<std::int64_t>(w.size() + 1));
    w.run(probe);
    const double per_step =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / double(probe);
    const double m = w.element_mass_kg();
    const double period = 2.0 * std::numbers::pi * std::sqrt(m / c.material.kn_N_m);
    const double heating = 4.0 * c.material.damping * std::sqrt(m / c.material.kn_N_m);
    std::printf("experiment        %s\n", c.name.c_str());
    if (!c.description.empty()) std::printf("description       %s\n", c.description.c_str());
    std::printf("preset            %s\n", path.c_str());
    std::printf("elements          %zu\n", w.size());
    std::printf("pack              %.1f m long (L0), %.1f m high (h0)\n", w.length0_m(), w.height0_m());
    std::printf("element           R = %g m, mass %.6g kg per metre of thickness\n", c.pack.radius_m, m);
    std::printf("friction          mu_e = %g, mu_b = %g (left wall %g, backstop %g)\n", c.material.mu, c.base.mu,
                c.left.mu, c.backstop.mu);
    std::printf(
        "time step         %.6g s = %.6g of the oscillator period, %.4g of the %s integrator's stability limit "
        "for this pack (%.4g s)\n",
        w.dt_s(), w.dt_s() / period, w.dt_s() / w.stability_limit_s(), c.time.integrator.c_str(),
        w.stability_limit_s());
    if (c.time.integrator == "paper")
      std::printf(
          "                  paper scheme: stable against numerical heating while dt < 4 zeta sqrt(m/k) = %.4g s"
          " (%.3g of it)\n",
          heating, heating > 0 ? w.dt_s() / heating : INFINITY);
    std::printf("integrator        %s\n", c.time.integrator.c_str());
    // The paper's delta epsilon is per step of its own time step (0.01 sqrt(m/k)): the speed
    // in those units, whatever this preset's step, is what compares with Table 1's range.
    const double paper_dt = 0.01 * std::sqrt(m / c.material.kn_N_m);
    std::printf("backstop          %.6g m/s, %.6g m per step, delta epsilon %.4g per step\n", w.speed_m_s(),
                w.speed_m_s() * w.dt_s(), w.speed_m_s() * w.dt_s() / w.length0_m());
    std::printf("                  at Table 1's time step (%.4g s) delta epsilon %.3g per step (Table 1: 1e-7 to 2e-7, "
                "%.3g to %.3g m/s here)\n",
                paper_dt, w.speed_m_s() * paper_dt / w.length0_m(), 1e-7 * w.length0_m() / paper_dt,
                2e-7 * w.length0_m() / paper_dt);
    if (c.motion.ramp_m > 0)
      std::printf("                  starts from rest: full speed after %.4g m of convergence (backstop.ramp_m)\n",
                  c.motion.ramp_m);
    std::printf("compression       %lld steps to %.0f%% shortening (%.1f km)\n",
                static_cast<long long>(w.total_steps()), 100 * c.motion.shortening,
                c.motion.shortening * w.length0_m() / 1000);
    std::printf("estimate          %.3g ms per step on %d threads: about %s for the compression\n", 1e3 * per_step,
                omp_get_max_threads(), format_duration(per_step * double(w.total_steps())).c_str());
    return 0;
  });
}

}  // namespace decm::app
