#include "app/runner.h"

#include <omp.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/build_info.h"
#include "app/cli.h"
#include "app/figure_runs.h"
#include "app/progress.h"
#include "app/thread_tuner.h"
#include "engine/faults.h"
#include "engine/preset.h"
#include "engine/stages.h"
#include "engine/world.h"

namespace decm::app {

namespace fs = std::filesystem;

std::string metrics_header() {
  return "step,time_s,convergence_m,max_height_m,ans_m,surface_slope_deg,toe_x_m,kinetic_energy_J,"
         "potential_energy_J,elastic_energy_J,backstop_work_J,friction_dissipation_J,damping_dissipation_J,"
         "energy_residual_J,base_force_N,weight_N,backstop_force_N,max_overlap_ratio,contacts_per_element,"
         "shear_strain,mid_shear_stress_Pa,mid_normal_stress_Pa,bulk_friction,h0_m,h1_m,crest_x_m,x_w_m,x_t_m,"
         "uplift_x_m,mode,mub_crit_eq12,mub_crit_eq19,mode_predicted,basal_friction_J,internal_friction_J,"
         "wall_friction_J,faults,pro_thrusts,retro_thrusts,normal_faults,pro_dip_deg,retro_dip_deg,mean_overlap_"
         "ratio,ke_ratio,fluct_ke_ratio,inertial_number,wedge_pressure_Pa\n";
}

bool metrics_column_optional(const std::string& name) {
  for (const char* c : {"mub_crit_eq12", "mub_crit_eq19", "ke_ratio", "fluct_ke_ratio", "inertial_number",
                        "wedge_pressure_Pa"})
    if (name == c) return true;
  return false;
}

namespace {

// A measure with no value (a critical friction where the theory has none) is an empty
// field: readers of CSV take it as missing, and "nan" in the output is kept for a run
// gone wrong (the tests look for it).
std::string optional_num(double v) {
  char b[32] = "";
  if (std::isfinite(v)) std::snprintf(b, sizeof b, "%.5f", v);
  return b;
}

std::string optional_sci(double v) {
  char b[32] = "";
  if (std::isfinite(v)) std::snprintf(b, sizeof b, "%.6e", v);
  return b;
}

std::string metrics_row(const decm::Metrics& m, const FaultCounts& fc) {
  char b[1536];
  std::snprintf(
      b, sizeof b,
      "%lld,%.6f,%.4f,%.4f,%.5f,%.4f,%.2f,%.9e,%.12e,%.9e,%.9e,%.9e,%.9e,%.6e,%.9e,%.9e,%.9e,%.6e,%.4f,"
      "%.6f,%.6e,%.6e,%.5f,%.4f,%.4f,%.2f,%.2f,%.2f,%.2f,%d,%s,%s,%d,%.9e,%.9e,%.9e,%d,%d,%d,%d,%.2f,%.2f,%.6e,%s,%s,%s,"
      "%s\n",
      static_cast<long long>(m.step), m.time_s, m.convergence_m, m.max_height_m, m.ans_m, m.surface_slope_deg,
      m.toe_x_m, m.kinetic_energy_J, m.potential_energy_J, m.elastic_energy_J, m.backstop_work_J,
      m.friction_dissipation_J, m.damping_dissipation_J, m.energy_residual_J, m.base_force_N, m.weight_N,
      m.backstop_force_N, m.max_overlap_ratio, m.contacts_per_element, m.shear_strain, m.mid_shear_stress_Pa,
      m.mid_normal_stress_Pa, m.bulk_friction, m.h0_m, m.h1_m, m.crest_x_m, m.x_w_m, m.x_t_m, m.uplift_x_m, m.mode,
      optional_num(m.mub_crit_eq12).c_str(), optional_num(m.mub_crit_eq19).c_str(), m.mode_predicted,
      m.basal_friction_J, m.internal_friction_J, m.wall_friction_J, fc.faults, fc.pro_thrusts, fc.retro_thrusts,
      fc.normal_faults, fc.pro_dip_deg, fc.retro_dip_deg, m.mean_overlap_ratio, optional_sci(m.ke_ratio).c_str(),
      optional_sci(m.fluct_ke_ratio).c_str(), optional_sci(m.inertial_number).c_str(),
      optional_sci(m.wedge_pressure_Pa).c_str());
  return b;
}

// The files a run writes into its directory.
constexpr const char* kRunFiles[] = {"snapshot.bin", "metrics.csv",  "stages.bin",
                                     "faults.csv",   "summary.json", "config.toml"};

std::string join(const std::vector<std::string>& v) {
  std::string o;
  for (const auto& s : v) o += (o.empty() ? "" : ", ") + s;
  return o;
}

std::size_t count_char(const std::string& s, char c) {
  return static_cast<std::size_t>(std::count(s.begin(), s.end(), c));
}

// Calls row(step, line) for each complete row of a CSV the runner wrote: one with as many
// cells as the header (a row cut short by a kill has fewer, or a step cut to fewer digits).
template <class Row>
void for_each_row(const std::string& path, Row&& row) {
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return;
  const std::size_t commas = count_char(line, ',');
  while (std::getline(in, line))
    if (!line.empty() && count_char(line, ',') == commas) row(std::atoll(line.c_str()), line);
}

std::int64_t csv_rows(const std::string& path) {
  std::int64_t n = 0;
  for_each_row(path, [&](long long, const std::string&) { ++n; });
  return n;
}

// The last step <= keep that has a row (-1: none).
std::int64_t last_csv_step(const std::string& path, std::int64_t keep) {
  std::int64_t last = -1;
  for_each_row(path, [&](long long s, const std::string&) {
    if (s <= keep) last = std::max<std::int64_t>(last, s);
  });
  return last;
}

void write_text_atomic(const std::string& path, const std::string& text);

// Keeps the header and the complete rows with step <= keep (none if keep < 0), replacing
// the file atomically: a kill while it is rewritten leaves the old file or the new.
void truncate_csv(const std::string& path, const std::string& header, std::int64_t keep) {
  std::string out = header;
  for_each_row(path, [&](long long s, const std::string& line) {
    if (keep >= 0 && s <= keep) out += line + "\n";
  });
  write_text_atomic(path, out);
}

// The first lines of config.toml: which program wrote it (comments, so that the file is
// still a preset).
std::string program_comment() {
  return std::string("# written by decm ") + program_version() + " (git " + program_commit() + ", " +
         program_build_type() + " build)\n";
}

void write_text_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream o(tmp, std::ios::trunc);
    o << text;
    if (!o) throw std::runtime_error(path + ": cannot write");
  }
  fs::rename(tmp, path);
}

// A number for summary.json: ten significant digits (as many as the file has always
// carried), NaN and infinity as null.
nlohmann::json json_num(double v) {
  if (!std::isfinite(v)) return nullptr;
  char b[64];
  std::snprintf(b, sizeof b, "%.10g", v);
  return std::strtod(b, nullptr);
}

std::string human_bytes(std::uintmax_t b) {
  char t[32];
  if (b < 10000)
    std::snprintf(t, sizeof t, "%ju B", b);
  else if (b < 1000000)
    std::snprintf(t, sizeof t, "%.1f kB", double(b) / 1e3);
  else if (b < 1000000000ULL)
    std::snprintf(t, sizeof t, "%.1f MB", double(b) / 1e6);
  else
    std::snprintf(t, sizeof t, "%.2f GB", double(b) / 1e9);
  return t;
}

// What a run left in its directory, and the wedge at its end, on stderr.
void report_outputs(const std::string& dir, const std::string& name, const std::string& status, const World& w,
                    std::int64_t total) {
  std::fprintf(stderr, "decm run: %s %s at step %lld of %lld; %s holds\n", name.c_str(), status.c_str(),
               static_cast<long long>(w.step_count()), static_cast<long long>(total), dir.c_str());
  for (const char* f : kRunFiles) {
    const fs::path p = fs::path(dir) / f;
    std::error_code ec;
    const std::uintmax_t size = fs::file_size(p, ec);
    if (ec) continue;
    std::string what;
    if (std::string(f) == "metrics.csv") what = ", " + std::to_string(csv_rows(p.string())) + " rows";
    if (std::string(f) == "stages.bin") {
      try {
        what = ", " + std::to_string(StageReader(p.string()).count()) + " stages";
      } catch (const std::exception&) {
      }
    }
    std::fprintf(stderr, "  %-13s %10s%s\n", f, human_bytes(size).c_str(), what.c_str());
  }
  const decm::Metrics m = w.metrics();
  static const char* kMode[] = {"undetermined", "frontal accretion", "underthrusting"};
  std::fprintf(stderr,
               "  at %.3f km of convergence: max height %.1f m, ANS %.2f m, surface slope %.1f deg, mode %d (%s)\n",
               w.convergence_m() / 1000.0, m.max_height_m, m.ans_m, m.surface_slope_deg, m.mode,
               m.mode >= 0 && m.mode <= 2 ? kMode[m.mode] : "?");
}

}  // namespace

std::string shell_word(const std::string& s) {
  const bool plain = !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || std::string("-_./=,:@%+").find(c) != std::string::npos;
  });
  if (plain) return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

namespace {

// The command that continues this run, when the caller did not give one.
std::string resume_command_of(const RunOptions& o) {
  std::string c = "decm run " + shell_word(o.preset) + " --out " + shell_word(o.out_dir);
  for (const auto& kv : o.overrides) c += " --set " + shell_word(kv);
  if (o.max_steps >= 0) c += " --steps " + std::to_string(o.max_steps);
  return c + " --resume";
}

// The median and largest value of a metrics.csv column over the rows after the first
// `from_m` of convergence (NaN where it has no value on those rows).
struct ColumnStats {
  double median = decm::Metrics::kNoValue, max = decm::Metrics::kNoValue;
};
ColumnStats column_stats(const decm::app::Metrics& csv, const std::string& name, double from_m) {
  const auto* col = csv.column(name);
  const auto* conv = csv.column("convergence_m");
  ColumnStats st;
  if (!col || !conv) return st;
  std::vector<double> v;
  for (std::size_t k = 0; k < col->size(); ++k)
    if ((*conv)[k] > from_m && std::isfinite((*col)[k])) v.push_back((*col)[k]);
  if (v.empty()) return st;
  std::sort(v.begin(), v.end());
  const std::size_t h = v.size() / 2;
  st.median = v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
  st.max = v.back();
  return st;
}

}  // namespace

std::vector<FaultSegment> active_faults(const World& w) {
  const MeasureTracker::Reference* ref = w.measure_reference();
  const std::size_t n = w.size();
  if (!ref || ref->x.size() != n) return {};
  std::vector<float> x0(n), y0(n), x(n), y(n), r(n);
  for (std::size_t k = 0; k < n; ++k) {
    x0[k] = static_cast<float>(ref->x[k]);
    y0[k] = static_cast<float>(ref->y[k]);
    x[k] = static_cast<float>(w.x()[k]);
    y[k] = static_cast<float>(w.y()[k]);
    r[k] = static_cast<float>(w.radius()[k]);
  }
  // the backstop moves left from L0 at constant speed
  return faults_between(x0, y0, x, y, r, w.convergence_m() - ref->convergence_m, w.height0_m(),
                        w.length0_m() - w.convergence_m());
}

int run_experiment(const RunOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  if (o.threads > 0) omp_set_num_threads(o.threads);
  // without --threads: all cores, or one thread while that is faster (app/thread_tuner.h)
  const int max_threads = omp_get_max_threads();
  const bool tune = o.threads <= 0 && max_threads > 1;
  ThreadTuner tuner(max_threads);
  const auto timed_run = [&](auto&& steps_of_chunk) {
    if (tune) omp_set_num_threads(tuner.threads());
    const auto t0 = std::chrono::steady_clock::now();
    const std::int64_t done = steps_of_chunk();
    if (tune) tuner.record(done, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  };
  const std::string preset_path = resolve_preset(o.preset);
  const Config cfg = load_preset(preset_path, o.overrides);  // throws ConfigError (exit 2)

  if (o.resume && o.force)
    throw UsageError("decm run: --resume continues the run in " + o.out_dir + ", --force replaces it: give one");
  const std::string snap = (fs::path(o.out_dir) / "snapshot.bin").string();
  const std::string metrics_path = (fs::path(o.out_dir) / "metrics.csv").string();
  const std::string stages_path = (fs::path(o.out_dir) / "stages.bin").string();
  const std::string faults_path = (fs::path(o.out_dir) / "faults.csv").string();
  const std::string summary_path = (fs::path(o.out_dir) / "summary.json").string();
  const std::string config_path = (fs::path(o.out_dir) / "config.toml").string();

  // Never replace a run without being told: a directory that holds one is continued
  // (--resume) or replaced (--force), and a refusal changes nothing in it.
  std::vector<std::string> held;
  for (const char* f : kRunFiles)
    if (fs::exists(fs::path(o.out_dir) / f)) held.emplace_back(f);
  if (!o.resume && !o.force && !held.empty())
    throw UsageError("decm run: " + o.out_dir + " already holds a run (" + join(held) +
                     "): add --resume to continue it, or --force to replace it");
  if (o.resume && !fs::exists(snap) && (fs::exists(summary_path) || csv_rows(metrics_path) > 0))
    throw UsageError("decm run: " + o.out_dir + " has no snapshot.bin to resume from, but holds results (" +
                     join(held) + "): --force starts the run again and replaces them");
  if (o.force)
    for (const std::string& f : held) fs::remove(fs::path(o.out_dir) / f);
  fs::create_directories(o.out_dir);

  std::unique_ptr<World> world;
  bool resumed = false;
  if (o.resume && fs::exists(snap)) {
    world = std::make_unique<World>(World::load(snap, cfg));
    resumed = true;
  } else {
    if (o.resume && !o.quiet) std::fprintf(stderr, "decm run: no snapshot in %s, starting afresh\n", o.out_dir.c_str());
    world = std::make_unique<World>(cfg);
  }
  world->keep_measure_references();  // at each regular metrics row, so a resumed run measures alike

  const double step_conv = world->speed_m_s() * world->dt_s();  // convergence per step [m]
  const auto every = [&](double metres) {
    return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(metres / std::max(step_conv, 1e-300))));
  };
  const std::int64_t metrics_every = world->metrics_every_steps();
  const std::int64_t stage_every = every(cfg.output.stage_every_m);
  const std::int64_t total = world->total_steps();
  const std::int64_t stop_at = o.max_steps >= 0 ? std::min(total, o.max_steps) : total;
  // On resume keep what the run had written by the snapshot's step. A run that goes on
  // keeps only the rows at regular intervals, as an uninterrupted run has them (not the
  // extra row written where --steps stopped: it comes again where this run stops). A run
  // that ends where its snapshot is (finished, or stopped at the steps asked) keeps its
  // last row and stage, which no step of this run will write again.
  const bool was_compressing = world->phase() != Phase::Settling;
  const std::int64_t at = was_compressing ? world->step_count() : -1;
  const bool ends_here = at >= 0 && (world->phase() == Phase::Done || stop_at <= at);
  const auto kept = [&](std::int64_t every_steps) {
    return at < 0 || at % every_steps == 0 || ends_here ? at : at - 1;
  };
  const std::int64_t keep = kept(stage_every);
  // rows and stages the snapshot's step needs that the files lack: the final ones of a
  // run that ends here, written again below from the snapshot's state
  bool final_row_missing = false, final_stage_missing = false;
  if (resumed && at >= 0) {
    // the regular rows and stages up to the snapshot must all be there: they cannot be
    // made again from the snapshot (it holds the state now, not the past)
    const auto refuse = [&](const std::string& file, const std::string& what) {
      throw UsageError("decm run: cannot resume " + o.out_dir + ": " + file + " " + what +
                       " (snapshot.bin is at step " + std::to_string(at) +
                       "); the rows before it cannot be rebuilt from the snapshot: restore the "
                       "file, or start again with --force");
    };
    for (const std::string& f : {metrics_path, faults_path, stages_path})
      if (!fs::exists(f)) refuse(f, "is missing");
    const std::int64_t want_m = kept(metrics_every) / metrics_every * metrics_every;
    const std::int64_t last_m = last_csv_step(metrics_path, kept(metrics_every));
    if (last_m < want_m) refuse(metrics_path, last_m < 0 ? "has no rows" : "ends at step " + std::to_string(last_m));
    const std::int64_t want_s = keep / stage_every * stage_every;
    std::int64_t last_s = -1;
    {
      const StageReader rd(stages_path);  // throws naming the file and record if damaged
      for (std::size_t k = 0; k < rd.count() && rd.steps()[k] <= keep; ++k) last_s = rd.steps()[k];
    }
    if (last_s < want_s) refuse(stages_path, last_s < 0 ? "has no stages" : "ends at step " + std::to_string(last_s));
    final_row_missing = ends_here && last_m < at;
    final_stage_missing = ends_here && last_s < at;
  }
  if (resumed && !o.quiet)
    std::fprintf(
        stderr, "decm run: resuming %s from step %lld (%s)\n", cfg.name.c_str(),
        static_cast<long long>(world->phase() == Phase::Settling ? world->settle_steps() : world->step_count()),
        world->phase() == Phase::Settling ? "settling"
        : world->phase() == Phase::Done   ? "finished"
                                          : "compressing");
  write_text_atomic(config_path, program_comment() + to_toml(cfg));
  if (resumed) {
    truncate_csv(metrics_path, metrics_header(), kept(metrics_every));
    truncate_csv(faults_path, faults_csv_header(), kept(metrics_every));
  } else {
    write_text_atomic(metrics_path, metrics_header());
    write_text_atomic(faults_path, faults_csv_header());
  }
  std::FILE* metrics = std::fopen(metrics_path.c_str(), "ab");
  if (!metrics) throw std::runtime_error(metrics_path + ": cannot open");
  std::FILE* faults = std::fopen(faults_path.c_str(), "ab");
  if (!faults) throw std::runtime_error(faults_path + ": cannot open");

  std::unique_ptr<StageWriter> stages;
  auto open_stages = [&](bool append) {
    stages =
        std::make_unique<StageWriter>(stages_path, StageHeader::of(*world->make_frame(), preset_path), append, keep);
  };

  auto last_checkpoint = std::chrono::steady_clock::now();
  int status = 0;
  std::string status_text = "done", unstable_msg;

  auto write_summary = [&](const std::string& state) {
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    const decm::Metrics m = world->metrics();
    nlohmann::ordered_json j;
    j["experiment"] = cfg.name;
    j["status"] = state;
    j["elements"] = world->size();
    j["steps"] = world->step_count();
    j["total_steps"] = total;
    j["settle_steps"] = world->settle_steps();
    j["convergence_m"] = json_num(world->convergence_m());
    j["shortening"] = json_num(world->convergence_m() / world->length0_m());
    j["max_height_m"] = json_num(m.max_height_m);
    j["ans_m"] = json_num(m.ans_m);
    j["surface_slope_deg"] = json_num(m.surface_slope_deg);
    j["toe_x_m"] = json_num(m.toe_x_m);
    j["h0_m"] = json_num(m.h0_m);
    j["h1_m"] = json_num(m.h1_m);
    j["crest_x_m"] = json_num(m.crest_x_m);
    j["x_w_m"] = json_num(m.x_w_m);
    j["x_t_m"] = json_num(m.x_t_m);
    j["uplift_x_m"] = json_num(m.uplift_x_m);
    j["mode"] = m.mode;
    j["mub_crit_eq12"] = json_num(m.mub_crit_eq12);
    j["mub_crit_eq19"] = json_num(m.mub_crit_eq19);
    j["mode_predicted"] = m.mode_predicted;
    j["max_overlap_ratio"] = json_num(m.max_overlap_ratio);
    j["mean_overlap_ratio"] = json_num(m.mean_overlap_ratio);
    j["measure_interval_m"] = json_num(world->measure_interval_m());
    j["friction_dissipation_J"] = json_num(m.friction_dissipation_J);
    j["basal_friction_J"] = json_num(m.basal_friction_J);
    j["internal_friction_J"] = json_num(m.internal_friction_J);
    j["wall_friction_J"] = json_num(m.wall_friction_J);
    j["potential_energy_J"] = json_num(m.potential_energy_J);
    j["energy_residual_J"] = json_num(m.energy_residual_J);
    j["backstop_work_J"] = json_num(m.backstop_work_J);
    // how quasi-static the run was, over its rows after the first h0 of convergence
    j["quasi_static_from_m"] = json_num(world->height0_m());
    try {
      const auto csv = read_metrics(metrics_path);
      for (const char* col : {"ke_ratio", "fluct_ke_ratio", "inertial_number"}) {
        const ColumnStats st = column_stats(csv, col, world->height0_m());
        j[std::string(col) + "_median"] = json_num(st.median);
        j[std::string(col) + "_max"] = json_num(st.max);
      }
    } catch (const std::runtime_error&) {
      // no metrics.csv to read: the summary says what the state says
    }
    j["backstop_ramp_m"] = json_num(cfg.motion.ramp_m);
    j["backstop_foot_radius_m"] = json_num(cfg.motion.foot_radius_m);
    j["dt_s"] = json_num(world->dt_s());
    j["backstop_speed_m_s"] = json_num(world->speed_m_s());
    j["integrator"] = cfg.time.integrator;
    j["threads"] = max_threads;
    j["threads_chosen"] = tune ? "by rate" : "as given";
    j["wall_s"] = json_num(wall);
    char hash[24];
    std::snprintf(hash, sizeof hash, "%llx", static_cast<unsigned long long>(world->state_hash()));
    j["state_hash"] = hash;
    j["program_version"] = program_version();
    j["program_commit"] = program_commit();
    j["build_type"] = program_build_type();
    if (!unstable_msg.empty()) j["message"] = unstable_msg;
    write_text_atomic(summary_path, j.dump(2) + "\n");
  };
  auto checkpoint = [&]() {
    std::fflush(metrics);
    std::fflush(faults);
    if (stages) stages->flush();
    world->save(snap);
    last_checkpoint = std::chrono::steady_clock::now();
  };
  // regular: a row an uninterrupted run writes too (not the extra one where --steps
  // stopped); the World keeps the references for the measure interval at those alone
  // (World::keep_measure_references), so that a resumed run measures from the same ones
  auto record = [&](bool stage_too, bool metrics_too = true) {
    if (metrics_too) {
      const decm::Metrics m = world->metrics();
      const std::vector<FaultSegment> segments = active_faults(*world);
      std::fputs(metrics_row(m, count_faults(segments)).c_str(), metrics);
      std::fputs(faults_csv_rows(m.step, m.convergence_m, segments).c_str(), faults);
    }
    if (stage_too) {
      auto f = world->make_frame();
      // a run resumed while settling has written no stage yet: it may have no file
      if (!stages) open_stages(resumed && fs::exists(stages_path));
      stages->append(*f);
      if (o.on_stage) o.on_stage(*f);
    }
  };

  try {
    // settling
    if (world->phase() == Phase::Settling) {
      Progress pr("settling " + cfg.name, cfg.settle.max_steps, o.quiet);
      for (std::int64_t chunk = 1; world->phase() == Phase::Settling; ++chunk) {
        // in chunks of 250 steps, for the thread count's timing
        timed_run([&] { return o.stop && o.stop->load() ? std::int64_t{0} : world->settle(250); });
        if (world->phase() != Phase::Settling || chunk % 4 == 0) {
          char ex[96];
          std::snprintf(ex, sizeof ex, "max force/weight %.3g", world->metrics().max_force_ratio);
          pr.update(world->settle_steps(), ex);
        }
        if (o.stop && o.stop->load()) break;
        if (std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint).count() >
            cfg.output.checkpoint_every_s)
          checkpoint();
      }
      if (world->phase() != Phase::Settling) {
        const decm::Metrics m = world->metrics();
        if (!o.quiet)
          std::fprintf(stderr, "settled in %lld steps: base force / weight = %.5f, largest net force %.3g of weight\n",
                       static_cast<long long>(world->settle_steps()), m.base_force_N / m.weight_N, m.max_force_ratio);
        record(true);
        checkpoint();
      }
    } else if (!stages && fs::exists(stages_path)) {
      open_stages(true);
    }
    // resumed where it ends, without the rows of its last step (it was resumed with fewer
    // --steps than its snapshot has): they are the snapshot's state, written now
    if (final_row_missing || final_stage_missing) record(final_stage_missing, final_row_missing);

    // compression
    Progress pr("compressing " + cfg.name, total, o.quiet);
    while (world->phase() == Phase::Compressing && world->step_count() < stop_at && !(o.stop && o.stop->load())) {
      const std::int64_t s = world->step_count();
      // run to the next event: a metrics row, a stage, the stop, or a progress tick (500
      // steps: also the thread count's longest trial)
      std::int64_t next =
          std::min({(s / metrics_every + 1) * metrics_every, (s / stage_every + 1) * stage_every, stop_at, s + 500});
      timed_run([&] { return world->run(next - s); });
      const std::int64_t now = world->step_count();
      const bool at_metrics = now % metrics_every == 0 || world->phase() == Phase::Done || now == stop_at;
      const bool at_stage = now % stage_every == 0 || world->phase() == Phase::Done || now == stop_at;
      if (at_metrics || at_stage) record(at_stage);
      char ex[96];
      std::snprintf(ex, sizeof ex, "conv %.2f km", world->convergence_m() / 1000.0);
      pr.update(now, ex);
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint).count() >
          cfg.output.checkpoint_every_s)
        checkpoint();
    }
    char ex[96];
    std::snprintf(ex, sizeof ex, "conv %.2f km", world->convergence_m() / 1000.0);
    pr.finish(world->step_count(), ex);
    if (o.stop && o.stop->load()) {
      status = 130;
      status_text = "interrupted";
    } else if (world->phase() != Phase::Done) {
      status_text = "stopped";
    }
    checkpoint();
  } catch (const Unstable& e) {
    // keep the last good snapshot: do not overwrite it with the broken state
    std::fflush(metrics);
    std::fflush(faults);
    if (stages) stages->flush();
    unstable_msg = e.what();
    std::fprintf(stderr, "\ndecm run: %s: the run went unstable: %s\n", cfg.name.c_str(), e.what());
    std::fprintf(stderr, "decm run: the last good snapshot is %s\n", snap.c_str());
    status = 3;
    status_text = "unstable";
  }
  std::fclose(metrics);
  std::fclose(faults);
  write_summary(status_text);
  if (!o.quiet) report_outputs(o.out_dir, cfg.name, status_text, *world, total);
  if (status == 130)
    std::fprintf(stderr, "decm run: interrupted at step %lld of %lld; the snapshot is saved, continue with\n  %s\n",
                 static_cast<long long>(world->step_count()), static_cast<long long>(total),
                 (o.resume_command.empty() ? resume_command_of(o) : o.resume_command).c_str());
  return status;
}

}  // namespace decm::app
