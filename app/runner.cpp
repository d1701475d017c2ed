#include "app/runner.h"

#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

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
         "ratio\n";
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

std::string metrics_row(const Metrics& m, const FaultCounts& fc) {
  char b[1536];
  std::snprintf(
      b, sizeof b,
      "%lld,%.6f,%.4f,%.4f,%.5f,%.4f,%.2f,%.9e,%.12e,%.9e,%.9e,%.9e,%.9e,%.6e,%.9e,%.9e,%.9e,%.6e,%.4f,"
      "%.6f,%.6e,%.6e,%.5f,%.4f,%.4f,%.2f,%.2f,%.2f,%.2f,%d,%s,%s,%d,%.9e,%.9e,%.9e,%d,%d,%d,%d,%.2f,%.2f,%.6e\n",
      static_cast<long long>(m.step), m.time_s, m.convergence_m, m.max_height_m, m.ans_m, m.surface_slope_deg,
      m.toe_x_m, m.kinetic_energy_J, m.potential_energy_J, m.elastic_energy_J, m.backstop_work_J,
      m.friction_dissipation_J, m.damping_dissipation_J, m.energy_residual_J, m.base_force_N, m.weight_N,
      m.backstop_force_N, m.max_overlap_ratio, m.contacts_per_element, m.shear_strain, m.mid_shear_stress_Pa,
      m.mid_normal_stress_Pa, m.bulk_friction, m.h0_m, m.h1_m, m.crest_x_m, m.x_w_m, m.x_t_m, m.uplift_x_m, m.mode,
      optional_num(m.mub_crit_eq12).c_str(), optional_num(m.mub_crit_eq19).c_str(), m.mode_predicted,
      m.basal_friction_J, m.internal_friction_J, m.wall_friction_J, fc.faults, fc.pro_thrusts, fc.retro_thrusts,
      fc.normal_faults, fc.pro_dip_deg, fc.retro_dip_deg, m.mean_overlap_ratio);
  return b;
}

// Keeps the header and the rows with step <= keep (none if keep < 0).
void truncate_csv(const std::string& path, const std::string& header, std::int64_t keep) {
  std::ifstream in(path);
  std::string line, out;
  bool first = true;
  while (std::getline(in, line)) {
    if (first) {
      first = false;
      continue;
    }
    if (line.empty()) continue;
    const long long s = std::atoll(line.c_str());
    if (keep >= 0 && s <= keep) out += line + "\n";
  }
  std::ofstream o(path, std::ios::trunc);
  o << header << out;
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

  fs::create_directories(o.out_dir);
  const std::string snap = (fs::path(o.out_dir) / "snapshot.bin").string();
  const std::string metrics_path = (fs::path(o.out_dir) / "metrics.csv").string();
  const std::string stages_path = (fs::path(o.out_dir) / "stages.bin").string();
  const std::string faults_path = (fs::path(o.out_dir) / "faults.csv").string();
  const std::string summary_path = (fs::path(o.out_dir) / "summary.json").string();

  std::unique_ptr<World> world;
  bool resumed = false;
  if (o.resume && fs::exists(snap)) {
    world = std::make_unique<World>(World::load(snap, cfg));
    resumed = true;
    if (!o.quiet)
      std::fprintf(
          stderr, "decm run: resuming %s from step %lld (%s)\n", cfg.name.c_str(),
          static_cast<long long>(world->phase() == Phase::Settling ? world->settle_steps() : world->step_count()),
          world->phase() == Phase::Settling ? "settling" : "compressing");
  } else {
    if (o.resume && !o.quiet) std::fprintf(stderr, "decm run: no snapshot in %s, starting afresh\n", o.out_dir.c_str());
    world = std::make_unique<World>(cfg);
  }
  write_text_atomic((fs::path(o.out_dir) / "config.toml").string(), to_toml(cfg));

  const double step_conv = world->speed_m_s() * world->dt_s();  // convergence per step [m]
  const auto every = [&](double metres) {
    return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(metres / std::max(step_conv, 1e-300))));
  };
  const std::int64_t metrics_every = every(cfg.output.metrics_every_m);
  const std::int64_t stage_every = every(cfg.output.stage_every_m);
  // On resume keep what an uninterrupted run would have written by the snapshot's step:
  // the rows at regular intervals (not the extra row written where --steps stopped).
  const bool was_compressing = world->phase() != Phase::Settling;
  const std::int64_t at = was_compressing ? world->step_count() : -1;
  const auto kept = [&](std::int64_t every_steps) { return at < 0 || at % every_steps == 0 ? at : at - 1; };
  const std::int64_t keep = kept(stage_every);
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

  const std::int64_t total = world->total_steps();
  const std::int64_t stop_at = o.max_steps >= 0 ? std::min(total, o.max_steps) : total;

  auto last_checkpoint = std::chrono::steady_clock::now();
  int status = 0;
  std::string status_text = "done", unstable_msg;

  auto write_summary = [&](const std::string& state) {
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    const Metrics m = world->metrics();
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
    j["dt_s"] = json_num(world->dt_s());
    j["backstop_speed_m_s"] = json_num(world->speed_m_s());
    j["integrator"] = cfg.time.integrator;
    j["threads"] = max_threads;
    j["threads_chosen"] = tune ? "by rate" : "as given";
    j["wall_s"] = json_num(wall);
    char hash[24];
    std::snprintf(hash, sizeof hash, "%llx", static_cast<unsigned long long>(world->state_hash()));
    j["state_hash"] = hash;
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
  // stopped); only those become references for the measure interval, so that a resumed
  // run measures from the same ones
  auto record = [&](bool stage_too, bool regular) {
    const Metrics m = world->metrics();
    const std::vector<FaultSegment> segments = active_faults(*world);
    std::fputs(metrics_row(m, count_faults(segments)).c_str(), metrics);
    std::fputs(faults_csv_rows(m.step, m.convergence_m, segments).c_str(), faults);
    if (regular) world->keep_measure_reference();
    if (stage_too) {
      auto f = world->make_frame();
      if (!stages) open_stages(resumed);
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
        const Metrics m = world->metrics();
        if (!o.quiet)
          std::fprintf(stderr, "settled in %lld steps: base force / weight = %.5f, largest net force %.3g of weight\n",
                       static_cast<long long>(world->settle_steps()), m.base_force_N / m.weight_N, m.max_force_ratio);
        record(true, true);
        checkpoint();
      }
    } else if (!stages && fs::exists(stages_path)) {
      open_stages(true);
    }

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
      if (at_metrics || at_stage) record(at_stage, now % metrics_every == 0);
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
  return status;
}

}  // namespace decm::app
