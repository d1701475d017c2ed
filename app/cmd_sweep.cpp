// decm sweep: a base preset and the keys to vary; several runs go at once, finished
// runs are skipped, interrupted ones resumed, and one table of per-run results is
// written. Runs side by side on one thread each finish sooner than one after another on
// all threads, and as processes sooner than as threads of one (docs/PERFORMANCE.md,
// "One process or two"): hence jobs = cores, threads = 1 by default.
//
// SWEEP.toml:
//   preset = "table1"                     # base preset (name or path, relative to this file)
//   jobs = 2                              # runs at once (default: cores)
//   threads = 1                           # engine threads per run
//   steps = -1                            # compression steps per run (-1: all)
//   set = ["output.checkpoint_every_s=30"]  # fixed overrides
//   [vary]
//   "base.mu,left.mu,backstop.mu" = [0.2, 0.5, 1.0]   # keys joined by commas share a value
//   "material.mu" = [0.5, 0.8]                        # several entries: every combination
//   preset = ["mue0.5-mub0.2", "mue0.5-mub1.5"]       # or whole presets (names or paths),
//                                                     # each in place of the base preset
//
// DIR/sweep.csv, one row per run: run, the varied values, then from summary.json status,
// steps, convergence_m, max_height_m, ans_m, surface_slope_deg, wall_s, then the wedge at
// the end from the last row of metrics.csv (h0_m, h1_m, x_w_m, x_t_m, mode, faults,
// pro_thrusts, retro_thrusts, normal_faults, basal/internal/wall_friction_J,
// mub_crit_eq12, mub_crit_eq19; empty where metrics.csv has none), and mode2_fraction,
// the fraction of the metrics rows with a mode that are in mode 2, and how quasi-static
// the run was (summary.json's ke_ratio_median, ke_ratio_max, inertial_number_median;
// empty for a run that stopped before its first pack height of convergence).
#include <omp.h>
#include <sys/wait.h>
#include <toml++/toml.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "app/batch.h"
#include "app/cli.h"
#include "app/commands.h"
#include "app/figure_runs.h"
#include "app/commands.h"
#include "app/runner.h"
#include "engine/preset.h"
#include "engine/toml_file.h"

namespace decm::app {

namespace {
namespace fs = std::filesystem;

struct SweepRun {
  std::string name;                    // directory name, e.g. "base.mu=0.2_material.mu=0.5"
  std::string preset;                  // the base preset, or the varied one
  std::vector<std::string> overrides;  // key=value
  std::vector<std::string> values;     // one per varied entry, for the table
};

std::string value_text(const toml::node& n) {
  std::ostringstream s;
  if (n.is_string())
    s << n.value<std::string>().value();
  else if (n.is_floating_point())
    s << n.value<double>().value();
  else if (n.is_integer())
    s << n.value<std::int64_t>().value();
  else if (n.is_boolean())
    s << (n.value<bool>().value() ? "true" : "false");
  return s.str();
}

// The wedge results of a run, copied as written from the last row of its metrics.csv
// (the state at the end, as summary.json has it, plus the fault counts, which only
// metrics.csv has), in the order of kWedgeColumns, then the fraction of its rows with a
// mode (1 or 2; 0 is a wedge too small to tell) in mode 2 (underthrusting), as
// `decm accuracy` and `decm validate` count it. A critical friction the theory leaves undefined is an empty
// field there and here; a run with no metrics.csv (it failed to start) or an older one
// without a column has those fields empty.
constexpr const char* kWedgeColumns[] = {"h0_m",
                                         "h1_m",
                                         "x_w_m",
                                         "x_t_m",
                                         "mode",
                                         "faults",
                                         "pro_thrusts",
                                         "retro_thrusts",
                                         "normal_faults",
                                         "basal_friction_J",
                                         "internal_friction_J",
                                         "wall_friction_J",
                                         "mub_crit_eq12",
                                         "mub_crit_eq19"};
// How quasi-static a run was, from its summary.json (docs/PHYSICS.md, "How quasi-static").
constexpr const char* kQuasiStaticFields[] = {"ke_ratio_median", "ke_ratio_max", "inertial_number_median"};


std::string wedge_fields(const std::string& metrics_csv) {
  std::ifstream in(metrics_csv);
  std::string line;
  std::vector<std::string> header, last;
  std::size_t rows = 0, mode2 = 0, mode_col = SIZE_MAX;  // rows: those with a mode
  if (std::getline(in, line)) {
    header = split_csv_line(line);
    mode_col = static_cast<std::size_t>(std::find(header.begin(), header.end(), "mode") - header.begin());
  }
  while (std::getline(in, line)) {
    std::vector<std::string> cells = split_csv_line(line);
    if (cells.size() != header.size()) continue;  // a line cut short by a crash
    if (mode_col < cells.size() && (cells[mode_col] == "1" || cells[mode_col] == "2")) {
      ++rows;
      mode2 += cells[mode_col] == "2";
    }
    last = std::move(cells);
  }
  std::string out;
  for (const char* name : kWedgeColumns) {
    out += ',';
    const auto c = static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
    if (c < last.size()) out += last[c];
  }
  out += ',';
  if (rows > 0 && mode_col < header.size()) {
    char b[32];
    std::snprintf(b, sizeof b, "%.4f", static_cast<double>(mode2) / static_cast<double>(rows));
    out += b;
  }
  return out;
}

}  // namespace

// DIR/members.txt: member k's run directory on line k, the numbering --task takes.
void write_members(const std::string& out, const std::vector<BatchRun>& batch) {
  std::ostringstream m;
  for (const auto& r : batch) m << r.name << '\n';
  std::ofstream(fs::path(out) / "members.txt") << m.str();
}

// A shell word in single quotes.
std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// DIR/sweep.sbatch: a job array whose task i runs member todo[i] with `decm sweep --task`.
// 120 s before the time limit Slurm sends the batch shell USR1; it passes SIGTERM on to
// decm, which checkpoints and exits 130, and requeues the task, which then resumes from
// the snapshot. Submitted with sbatch unless --no-submit.
int submit_array(const Args& a, const std::string& file, const std::string& out, const std::vector<std::size_t>& todo,
                 std::size_t members) {
  const long long cpus = a.get_int("cpus");
  if (cpus < 1) throw UsageError("decm sweep: --cpus must be >= 1");
  std::ostringstream list;
  for (std::size_t i = 0; i < todo.size(); ++i) list << (i ? " " : "") << todo[i];
  const auto full = [](const std::string& p) { return fs::absolute(p).lexically_normal().string(); };
  const std::string decm = full(program_path()), sweep = full(file), dir = full(out);
  std::ostringstream sh;
  sh << "#!/bin/bash\n"
     << "# decm sweep " << quoted(sweep) << ": " << todo.size() << " of " << members
     << " members, one per array task (written by decm sweep --slurm; submit with sbatch)\n"
     << "#SBATCH --job-name=decm-sweep\n"
     << "#SBATCH --array=0-" << todo.size() - 1 << "\n"
     << "#SBATCH --cpus-per-task=" << cpus << "\n"
     << "#SBATCH --ntasks=1\n"
     << "#SBATCH --requeue\n"
     << "#SBATCH --signal=B:USR1@120\n"
     << "#SBATCH --output=" << dir << "/slurm-%A_%a.out\n";
  if (a.has("partition")) sh << "#SBATCH --partition=" << a.get("partition") << "\n";
  if (a.has("time")) sh << "#SBATCH --time=" << a.get("time") << "\n";
  sh << "members=(" << list.str() << ")\n"
     << "member=${members[${SLURM_ARRAY_TASK_ID:?run as a Slurm array task}]}\n"
     << quoted(decm) << " sweep " << quoted(sweep) << " --out " << quoted(dir)
     << " --task \"$member\" --threads " << cpus << " &\n"
     << "pid=$!\n"
     << "# warned before the time limit: decm checkpoints and exits 130, the task is requeued\n"
     << "trap 'kill -TERM $pid; wait $pid; status=$?; scontrol requeue "
        "\"${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}\"; exit $status' USR1\n"
     << "wait $pid\n"
     << "exit $?\n";
  const std::string script = (fs::path(out) / "sweep.sbatch").string();
  std::ofstream(script) << sh.str();
  std::printf("%s: %zu of %zu members to run\n", script.c_str(), todo.size(), members);
  if (a.has("no-submit")) return 0;
  if (std::system("command -v sbatch > /dev/null 2>&1") != 0)
    throw std::runtime_error("no sbatch on PATH (not a Slurm submit host?): " + script +
                             " is written; submit it there, or use --no-submit");
  const std::string cmd = "sbatch " + quoted(script);
  std::fflush(stdout);
  const int rc = std::system(cmd.c_str());
  if (rc != 0)
    throw std::runtime_error("`" + cmd + "` failed (exit " +
                             std::to_string(WIFEXITED(rc) ? WEXITSTATUS(rc) : rc) + ")");
  std::printf("decm sweep: submitted; when every task has finished, run the same command again to gather %s/sweep.csv\n",
              out.c_str());
  return 0;
}

int cmd_sweep(int argc, char** argv) {
  return guarded("sweep", [&] {
    Args a("sweep", "SWEEP.toml --out DIR [--task N | --slurm [options]]",
           "Runs a base preset over every combination of the values in [vary], several runs at once,\n"
           "into DIR/<run>/, skipping finished runs and resuming interrupted ones; writes DIR/sweep.csv.\n"
           "On a cluster: --slurm submits the unfinished members as a Slurm job array (each task runs\n"
           "--task N), and once all are finished the same command gathers DIR/sweep.csv.");
    a.positional("SWEEP.toml", "the sweep description")
        .option("out", "DIR", "where the runs go")
        .option("task", "N", "run member N alone (0-based, in the order of DIR/members.txt): for a job array")
        .option("threads", "T", "engine threads per run (default: the file's threads)")
        .option("slurm", "", "submit the unfinished members as an sbatch job array, or gather when all are done")
        .option("partition", "P", "with --slurm: the partition")
        .option("time", "T", "with --slurm: each task's time limit (Slurm's format, e.g. 2:00:00)")
        .option("cpus", "C", "with --slurm: CPUs per task, the engine threads of each run", "1")
        .option("no-submit", "", "with --slurm: write DIR/sweep.sbatch, do not call sbatch");
    if (!a.parse(argc, argv)) return 0;
    if (!a.has("out")) throw UsageError("decm sweep: --out DIR is required");
    if (a.has("task") && a.has("slurm")) throw UsageError("decm sweep: --task and --slurm: give one");
    for (const char* k : {"partition", "time", "no-submit"})
      if (a.has(k) && !a.has("slurm")) throw UsageError(std::string("decm sweep: --") + k + " needs --slurm");
    const std::string file = a.pos(0), out = a.get("out");
    const toml::table t = parse_toml_file(file, "sweep file");
    for (const auto& [k, v] : t) {
      const std::string key(k.str());
      if (key != "preset" && key != "jobs" && key != "threads" && key != "steps" && key != "set" && key != "vary")
        throw ConfigError(file, static_cast<int>(v.source().begin.line), key,
                          "unknown key (preset, jobs, threads, steps, set, vary)");
    }
    // a preset named in the sweep file: relative to the file, else found as the command line finds it
    const auto find_preset = [&](const std::string& name) {
      const std::string here = (fs::path(file).parent_path() / name).string();
      return fs::exists(here) ? here : resolve_preset(name);
    };
    const bool vary_preset = t["vary"]["preset"].is_array();
    const auto preset_name = t["preset"].value<std::string>();
    if (!preset_name && !vary_preset)
      throw ConfigError(file, 0, "preset", "the sweep needs a base preset (preset = \"NAME\") or [vary] preset = [...]");
    if (preset_name && vary_preset)
      throw ConfigError(file, static_cast<int>(t["preset"].node()->source().begin.line), "preset",
                        "give a base preset or [vary] preset = [...], not both");
    const std::string preset = preset_name ? find_preset(*preset_name) : std::string();
    const int jobs = static_cast<int>(t["jobs"].value_or<std::int64_t>(omp_get_num_procs()));
    const int threads =
        a.has("threads") ? static_cast<int>(a.get_int("threads")) : static_cast<int>(t["threads"].value_or<std::int64_t>(1));
    const long long steps = t["steps"].value_or<std::int64_t>(-1);
    if (a.has("threads") && threads < 1) throw UsageError("decm sweep: --threads must be >= 1");
    if (jobs < 1 || threads < 1) throw ConfigError(file, 0, "jobs", "jobs and threads must be >= 1");
    std::vector<std::string> fixed;
    if (const auto* arr = t["set"].as_array())
      for (const auto& e : *arr) fixed.push_back(e.value<std::string>().value_or(""));

    // every combination of the [vary] entries, in the order of their keys (toml++ keeps a table sorted)
    std::vector<SweepRun> runs{SweepRun{"", preset, {}, {}}};
    std::vector<std::string> columns;
    if (const auto* vary = t["vary"].as_table()) {
      for (const auto& [k, v] : *vary) {
        const auto* values = v.as_array();
        if (!values || values->empty())
          throw ConfigError(file, static_cast<int>(v.source().begin.line), std::string(k.str()),
                            "must be an array of values");
        std::vector<std::string> keys;
        std::stringstream ks{std::string(k.str())};
        for (std::string one; std::getline(ks, one, ',');) keys.push_back(one);
        columns.push_back(keys.front());
        std::vector<SweepRun> next;
        for (const auto& r : runs)
          for (const auto& val : *values) {
            SweepRun n = r;
            std::string txt = value_text(val);
            if (keys.front() == "preset") {
              if (keys.size() != 1 || !val.is_string())
                throw ConfigError(file, static_cast<int>(val.source().begin.line), std::string(k.str()),
                                  "preset takes names of presets, alone: preset = [\"table1\", ...]");
              n.preset = find_preset(txt);
              txt = fs::path(txt).stem().string();  // the preset's name, for the table and the directory
            } else {
              for (const auto& key : keys) n.overrides.push_back(key + "=" + txt);
            }
            n.values.push_back(txt);
            n.name += (n.name.empty() ? "" : "_") + keys.front() + "=" + txt;
            next.push_back(std::move(n));
          }
        runs = std::move(next);
      }
    }
    for (auto& r : runs) {
      if (r.name.empty()) r.name = "run";
      r.overrides.insert(r.overrides.begin(), fixed.begin(), fixed.end());
      load_preset(r.preset, r.overrides);  // every run's configuration is checked before any starts
    }

    std::vector<BatchRun> batch;
    for (const auto& r : runs) batch.push_back(BatchRun{r.name, r.preset, r.overrides, steps});
    fs::create_directories(out);
    write_members(out, batch);
    if (a.has("task")) {
      // one member, as a job array's task runs it; resumed from its snapshot when requeued
      const long long k = a.get_int("task");
      if (k < 0 || k >= static_cast<long long>(batch.size()))
        throw UsageError("decm sweep: --task " + std::to_string(k) + ": the sweep has members 0 to " +
                         std::to_string(batch.size() - 1));
      std::vector<BatchRun> one{batch[static_cast<std::size_t>(k)]};
      return run_batch(one, out, 1, threads, "sweep");
    }
    if (a.has("slurm")) {
      std::vector<std::size_t> todo;
      for (std::size_t k = 0; k < batch.size(); ++k)
        if (!run_finished(batch[k], out)) todo.push_back(k);
      if (!todo.empty()) return submit_array(a, file, out, todo, batch.size());
      std::fprintf(stderr, "decm sweep: all %zu members are finished: gathering\n", batch.size());
    }
    const auto t0 = std::chrono::steady_clock::now();
    const int status = a.has("slurm") ? 0 : run_batch(batch, out, jobs, threads, "sweep");

    std::ostringstream csv;
    csv << "run";
    for (const auto& c : columns) csv << ',' << c;
    csv << ",status,steps,convergence_m,max_height_m,ans_m,surface_slope_deg,wall_s";
    for (const char* c : kWedgeColumns) csv << ',' << c;
    csv << ",mode2_fraction";
    for (const char* c : kQuasiStaticFields) csv << ',' << c;
    csv << '\n';
    for (const auto& r : runs) {
      const std::string s = (fs::path(out) / r.name / "summary.json").string();
      csv << r.name;
      for (const auto& v : r.values) csv << ',' << v;
      for (const char* f : {"status", "steps", "convergence_m", "max_height_m", "ans_m", "surface_slope_deg", "wall_s"})
        csv << ',' << summary_field(s, f);
      csv << wedge_fields((fs::path(out) / r.name / "metrics.csv").string());
      for (const char* f : kQuasiStaticFields) csv << ',' << summary_field(s, f);
      csv << '\n';
    }
    std::ofstream(fs::path(out) / "sweep.csv") << csv.str();
    std::printf("%s/sweep.csv: %zu runs in %.1f s\n", out.c_str(), runs.size(),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return status;
  });
}

}  // namespace decm::app
