// decm accuracy: speed against error. Runs a base preset at several settings
// (integrator, time step as a fraction of the stability limit, backstop speed), each
// on an ensemble of slightly perturbed packs, and a reference setting on its own
// ensemble; measures every member against the reference ensemble's mean, and the
// reference members against their own mean (the spread that chaos alone gives). A
// setting is acceptable when its bias, the distance of its ensemble's mean from the
// reference ensemble's mean, is within the spread of one reference member: the setting
// changes the answer by less than a 0.1 % change of the pack does.
//
// STUDY.toml (paths relative to the study file):
//   preset = "../table1.toml"            # base preset (name or path)
//   set = ["pack.bottom_row=150"]         # fixed overrides (e.g. a reduced pack)
//   jobs = 2                              # runs at once
//   threads = 1                           # engine threads per run
//   perturbation = 0.005                  # pack.perturbation of every member (fraction of R)
//   seeds = [1, 2, 3, 4]                  # one member per seed
//   impact_dt_over_limit = [0.025, 0.25]  # two-disc impact check (optional)
//   [reference]                           # the converged setting
//   integrator = "paper"
//   dt_over_limit = 0.25                  # dt / the integrator's limit (or dt_factor)
//   speed_factor = 1.0                    # backstop speed / the base preset's
//   seeds = [1, 2, 3, 4]                  # (optional, default: seeds)
//   [[setting]]                           # as many as wanted
//   integrator = "verlet"
//   dt_over_limit = 0.3
//   speed_factor = 1.0
//   against = "verlet_dt0.3_v2"           # also measured against that setting (optional)
//   set = ["backstop.foot_radius_m=76"]   # overrides of its own (optional; then name it)
//   name = "foot76_v1"                    # its label (default: from integrator, dt, speed)
//
// "The limit" is everywhere the one of engine/config.h, stability_limit_s: the base
// preset's pack with the setting's (or the impact row's) integrator. For Table 1's
// material, Table 1's dt = 0.01 sqrt(m/k) is 0.25 of the paper scheme's limit
// (4 zeta sqrt(m/k)) and 0.0261 of velocity Verlet's.
//
// Measures, all from DIR/<run>/stages.bin so that runs made by other versions of the
// program (--reference) are measured the same way: maximum height of the resting
// elements (touching two or more) and ANS against convergence, the final surface
// profile and its slope, with the engine's measures (engine/wedge.h: surface_profile,
// wedge_shape), as World::metrics() takes them. Settling (base force over weight,
// largest overlap) from the first row of metrics.csv. The parts are in app/accuracy/.
#include <toml++/toml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <tuple>

#include "app/accuracy/accuracy.h"
#include "app/batch.h"
#include "app/cli.h"
#include "app/commands.h"
#include "app/figure_runs.h"
#include "engine/packing.h"
#include "engine/preset.h"
#include "engine/toml_file.h"
#include "engine/world.h"

namespace decm::app {

namespace {
namespace fs = std::filesystem;
using namespace accuracy;

struct Setting {
  std::string integrator;
  double dt_over_limit = 0, speed_factor = 1;
  std::vector<std::int64_t> seeds;
  bool reference = false;
  std::vector<std::string> dirs;  // member run directories
  double dt_factor = 0;           // or: dt as a multiple of the base preset's (exact, e.g. 1)
  std::string against;            // the label of the setting its bias is also measured against ("reference")
  std::string name;               // the label, if the study gives one (a setting with `set`)
  std::vector<std::string> set;   // overrides of this setting's own, after the study's
  std::string label() const {
    if (!name.empty()) return name;
    std::ostringstream s;
    s << integrator << "_dt";
    if (dt_factor > 0)
      s << 'x' << dt_factor;
    else
      s << dt_over_limit;
    s << "_v" << speed_factor;
    return s.str();
  }
};

// Two discs meeting head-on at 1 m/s each, with the base preset's material: the
// rebound against the linear spring-dashpot's exact answer (the contact ends when the
// force, not the overlap, reaches zero: Schwager & Poeschel 2007).
struct ImpactRow {
  double restitution, restitution_exact, duration_s, duration_exact_s, dt_s;
  std::int64_t steps;
};
// dt_over_limit is a fraction of stability_limit_s for the base preset's pack with this
// integrator, so that an impact row has the time step of the runs with that setting.
ImpactRow impact(const Config& base, const std::string& integrator, double dt_over_limit) {
  Config limit_cfg = base;
  limit_cfg.time.integrator = integrator;
  const double dt = dt_over_limit * stability_limit_s(limit_cfg);
  Config c;
  c.name = "impact";
  c.material = base.material;
  c.pack.radius_m = base.pack.radius_m;
  c.pack.density_kg_m2 = base.pack.density_kg_m2;
  c.base.enabled = c.left.enabled = c.backstop.enabled = false;
  c.time.gravity_m_s2 = 0.0;
  c.settle.enabled = false;
  c.motion.speed_m_s = 0.0;
  c.time.integrator = integrator;
  const double R = c.pack.radius_m, m = c.pack.density_kg_m2 * std::numbers::pi * R * R;
  c.time.dt_over_period = dt / (2.0 * std::numbers::pi * std::sqrt(m / c.material.kn_N_m));
  Pack p;
  p.x = {0.0, 2 * R + 1e-3};
  p.y = {500.0, 500.0};
  p.r = {R, R};
  p.layer = {0, 0};
  World w(c, p);
  w.set_velocity(0, 1.0, 0.0, 0.0);  // no gravity, no walls: nothing else moves them
  w.set_velocity(1, -1.0, 0.0, 0.0);
  std::int64_t in_contact = 0;
  bool seen = false;
  for (std::int64_t k = 0; k < 10'000'000; ++k) {
    w.step();
    const bool on = !w.contacts_of(0).empty();  // the pair, pressed
    in_contact += on;
    seen |= on;
    if (seen && !on) break;
  }
  const double k = c.material.kn_N_m, me = m / 2, cd = 2 * c.material.damping * std::sqrt(k * m);
  const double w0 = std::sqrt(k / me), b = cd / (2 * me), wd = std::sqrt(w0 * w0 - b * b);
  const double tc = (std::numbers::pi - std::atan(2 * b * wd / (w0 * w0 - 2 * b * b))) / wd;
  const double e = -std::exp(-b * tc) * (std::cos(wd * tc) - b / wd * std::sin(wd * tc));
  return {(w.vx()[1] - w.vx()[0]) / 2.0, e, double(in_contact) * w.dt_s(), tc, w.dt_s(), in_contact};
}

std::string g(double v) {
  if (!std::isfinite(v)) return "";
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

// All the digits, for overrides (a factor of 1 gives back the preset's own value).
std::string exact(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

// A study file, parsed: the base preset, how to run its members, and the settings
// (the reference first).
struct Study {
  std::string file, preset;
  toml::table table;  // kept for the keys read after the runs (impact_dt_over_limit)
  int jobs = 2, threads = 1;
  double perturbation = 0;
  std::vector<std::string> fixed;  // the study's overrides of the base preset
  std::vector<Setting> settings;
};

int line(const toml::node& n) { return static_cast<int>(n.source().begin.line); }

// The study's [reference] and [[setting]] tables, each checked.
std::vector<Setting> settings_of(const toml::table& t, const std::string& file) {
  auto seeds_of = [&](const toml::node* n, const std::string& key) {
    std::vector<std::int64_t> s;
    if (!n) return s;
    const auto* arr = n->as_array();
    if (!arr) throw ConfigError(file, line(*n), key, "must be an array of integers");
    for (const auto& e : *arr) {
      const auto v = e.value<std::int64_t>();
      if (!v || *v < 0) throw ConfigError(file, line(e), key, "seeds are integers >= 0");
      s.push_back(*v);
    }
    return s;
  };
  const auto seeds = seeds_of(t.get("seeds"), "seeds");
  auto setting_of = [&](const toml::table& st, const std::string& key) {
    Setting s;
    for (const auto& [k, v] : st) {
      const std::string kk(k.str());
      if (kk != "integrator" && kk != "dt_over_limit" && kk != "dt_factor" && kk != "speed_factor" && kk != "seeds" &&
          kk != "against" && kk != "set" && kk != "name")
        throw ConfigError(file, line(v), key + "." + kk,
                          "unknown key (integrator, dt_over_limit, dt_factor, speed_factor, seeds, against, set, "
                          "name)");
    }
    s.integrator = st["integrator"].value_or<std::string>("paper");
    s.dt_over_limit = st["dt_over_limit"].value_or(0.0);
    s.dt_factor = st["dt_factor"].value_or(0.0);
    s.speed_factor = st["speed_factor"].value_or(1.0);
    if ((s.dt_factor > 0) == (s.dt_over_limit > 0))
      throw ConfigError(file, line(st), key + ".dt_over_limit", "give one of dt_over_limit and dt_factor (> 0)");
    if (s.dt_over_limit > 1) throw ConfigError(file, line(st), key + ".dt_over_limit", "must be in (0, 1]");
    if (!(s.speed_factor > 0)) throw ConfigError(file, line(st), key + ".speed_factor", "must be > 0");
    s.seeds = st.contains("seeds") ? seeds_of(st.get("seeds"), key + ".seeds") : seeds;
    s.against = st["against"].value_or<std::string>("");
    s.name = st["name"].value_or<std::string>("");
    if (const auto* arr = st["set"].as_array()) {
      for (const auto& e : *arr) {
        const auto v = e.value<std::string>();
        if (!v) throw ConfigError(file, line(e), key + ".set", "must be an array of \"key=value\" strings");
        s.set.push_back(*v);
      }
      if (s.name.empty())
        throw ConfigError(file, line(st), key + ".name", "a setting with its own `set` needs a `name`");
    }
    return s;
  };
  std::vector<Setting> settings;
  const auto* ref = t["reference"].as_table();
  if (!ref) throw ConfigError(file, 0, "reference", "the study needs a [reference] setting");
  settings.push_back(setting_of(*ref, "reference"));
  settings.back().reference = true;
  if (const auto* arr = t["setting"].as_array())
    for (const auto& e : *arr) {
      const auto* st = e.as_table();
      if (!st) throw ConfigError(file, line(e), "setting", "must be [[setting]] tables");
      settings.push_back(setting_of(*st, "setting"));
    }

  for (const auto& st : settings) {
    if (st.against.empty()) continue;
    const bool found = std::any_of(settings.begin(), settings.end(), [&](const Setting& o) {
      return o.reference ? st.against == "reference" : o.label() == st.against;
    });
    if (!found) throw ConfigError(file, 0, "setting.against", "no setting labelled \"" + st.against + "\"");
  }
  return settings;
}

Study parse_study(const std::string& file) {
  Study study;
  study.file = file;
  study.table = parse_toml_file(file, "study file");
  const toml::table& t = study.table;
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    static const char* known[] = {
        "preset", "set", "jobs", "threads", "perturbation", "seeds", "impact_dt_over_limit", "reference", "setting"};
    if (std::none_of(std::begin(known), std::end(known), [&](const char* s) { return key == s; }))
      throw ConfigError(file, line(v), key,
                        "unknown key (preset, set, jobs, threads, perturbation, seeds, impact_dt_over_limit, "
                        "reference, setting)");
  }
  const auto preset_name = t["preset"].value<std::string>();
  if (!preset_name) throw ConfigError(file, 0, "preset", "the study needs a base preset");
  std::string preset = (fs::path(file).parent_path() / *preset_name).string();
  if (!fs::exists(preset)) preset = resolve_preset(*preset_name);
  const int jobs = static_cast<int>(t["jobs"].value_or<std::int64_t>(2));
  const int threads = static_cast<int>(t["threads"].value_or<std::int64_t>(1));
  if (jobs < 1 || threads < 1) throw ConfigError(file, 0, "jobs", "jobs and threads must be >= 1");
  const double perturbation = t["perturbation"].value_or(0.0);
  std::vector<std::string> fixed;
  if (const auto* arr = t["set"].as_array())
    for (const auto& e : *arr) fixed.push_back(e.value<std::string>().value_or(""));
  study.preset = preset;
  study.jobs = jobs;
  study.threads = threads;
  study.perturbation = perturbation;
  study.fixed = fixed;
  study.settings = settings_of(t, file);
  return study;
}

// A setting's dt_over_limit is a fraction of its own integrator's limit for this pack.
double limit_of(const Config& base, const std::string& integrator) {
  Config c = base;
  c.time.integrator = integrator;
  return stability_limit_s(c);
}

// Every member of every setting as a run into out/, the cheapest first; each setting's
// member directories into its dirs. dt0, v0: the base preset's time step and backstop
// speed.
std::vector<BatchRun> plan_runs(Study& study, const Config& base, double dt0, double v0, const std::string& out) {
  std::vector<BatchRun> runs;
  std::vector<double> costs;  // of each run, in steps per unit of the base preset's
  for (auto& s : study.settings) {
    const double limit_s = limit_of(base, s.integrator);
    if (s.dt_factor > 0) s.dt_over_limit = s.dt_factor * dt0 / limit_s;
    const double ratio = s.dt_factor > 0 ? s.dt_factor : s.dt_over_limit * limit_s / dt0;  // dt / dt0
    for (const auto seed : s.seeds) {
      BatchRun r;
      r.preset = study.preset;
      r.name = (s.reference ? "reference_" : "") + s.label() + "_s" + std::to_string(seed);
      r.overrides = study.fixed;
      // a setting whose own overrides give the backstop's motion (say, as a speed when they
      // change the stiffness and so the time step) keeps it
      const bool own_motion = std::any_of(s.set.begin(), s.set.end(), [](const std::string& o) {
        return o.rfind("backstop.step_m=", 0) == 0 || o.rfind("backstop.speed_m_s=", 0) == 0 ||
               o.rfind("backstop.strain_per_step=", 0) == 0;
      });
      std::vector<std::string> mine{"time.integrator=" + s.integrator,
                                    "time.dt_over_period=" + exact(base.time.dt_over_period * ratio)};
      if (!own_motion)
        for (const char* o : {"backstop.strain_per_step=0", "backstop.speed_m_s=0"}) mine.emplace_back(o);
      if (!own_motion) mine.push_back("backstop.step_m=" + exact(v0 * dt0 * s.speed_factor * ratio));
      mine.push_back("pack.perturbation=" + g(study.perturbation));
      mine.push_back("pack.seed=" + std::to_string(seed));
      for (const std::string& o : mine) r.overrides.push_back(o);
      r.overrides.insert(r.overrides.end(), s.set.begin(), s.set.end());
      load_preset(study.preset, r.overrides);  // every configuration is checked before any run starts
      costs.push_back(1.0 / (ratio * s.speed_factor));
      s.dirs.push_back((fs::path(out) / r.name).string());
      runs.push_back(std::move(r));
    }
  }
  // the cheapest runs first (cost: steps, 1 / (dt x speed)), so that a study's first
  // answers come early
  {
    std::vector<std::size_t> order(runs.size());
    for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return costs[x] < costs[y]; });
    std::vector<BatchRun> sorted;
    for (const std::size_t k : order) sorted.push_back(std::move(runs[k]));
    runs = std::move(sorted);
  }
  return runs;
}

// The reference ensemble, as every setting is measured against it: its finished
// members, their mean, one member's sd and the spread an independent member's error is
// held against.
struct Reference {
  std::vector<const Member*> members;
  Mean mean;
  Errors spread, sd;
  double n = 0;
};

Reference reference_of(const std::vector<Member>& ms) {
  Reference ref;
  for (const auto& m : ms)
    if (m.ok) ref.members.push_back(&m);
  if (ref.members.empty()) throw std::runtime_error("decm accuracy: no finished reference run");
  ref.mean = mean_of(ref.members);
  std::vector<Errors> dev;
  for (const auto* m : ref.members) dev.push_back(errors_of(*m, ref.mean));
  ref.n = double(ref.members.size());
  ref.spread = spread_of(dev);
  ref.sd = sd_of(dev);
  return ref;
}

// The columns of one setting's row up to `against`: its cost, its members' errors
// against the reference and the reference's against it, its bias, and the spread of
// its final values. `own` gets the setting's finished members.
void write_setting(std::ostringstream& csv, const Setting& st, const std::vector<Member>& mine, const Reference& ref,
                   const Config& base, double v0, std::vector<const Member*>& own) {
  std::vector<Errors> es;
  double wall = 0, esteps = 0, steps = 0, bw = 0, ov = 0, fh = 0, fa = 0, fs = 0;
  int done = 0;
  for (const auto& m : mine)
    if (m.ok) {
      es.push_back(errors_of(m, ref.mean));
      wall += m.wall_s, esteps += m.element_steps, steps += m.steps, bw += m.base_over_weight, ov += m.max_overlap;
      fh += m.height.back(), fa += m.ans.back(), fs += m.slope_deg;
      ++done;
    }
  const double d = done > 0 ? 1.0 / done : kNaN;
  const Errors e = rms(es);
  // The old rule, every member's RMS error within the spread: a setting that gives the
  // reference's answer passes it on each measure only about half the time (its members'
  // error is on average the spread itself), so it is kept as information only.
  const bool members_within = done == int(mine.size()) && done > 0 && ref.n > 1 && e.height <= ref.spread.height &&
                              e.ans <= ref.spread.ans && e.profile <= ref.spread.profile && e.slope <= ref.spread.slope;
  // The other way round, which needs one reference run only: the reference members
  // against this setting's own mean, held against this setting's own spread.
  for (const auto& m : mine)
    if (m.ok) own.push_back(&m);
  Errors own_spread, ref_err, bias, noise;
  bool ref_within = false;
  if (!own.empty()) {
    // The bias: this setting's ensemble mean measured as a member against the
    // reference's mean. Chaos alone leaves sqrt(sd^2/N + sd_ref^2/N_ref) of it (noise).
    const Mean own_mean = mean_of(own);
    bias = errors_of(as_member(own_mean), ref.mean);
    std::vector<Errors> dev, rv;
    for (const auto* m : own) dev.push_back(errors_of(*m, own_mean));
    for (const auto* m : ref.members) rv.push_back(errors_of(*m, own_mean));
    if (own.size() > 1) {
      own_spread = spread_of(dev);
      ref_err = rms(rv);
      ref_within = done == int(mine.size()) && ref_err.height <= own_spread.height && ref_err.ans <= own_spread.ans &&
                   ref_err.profile <= own_spread.profile && ref_err.slope <= own_spread.slope;
      const Errors sd = sd_of(dev);
      const double ns = double(own.size());
      auto nz = [&](double u, double v) { return std::sqrt(u * u / ns + v * v / ref.n); };
      noise = Errors{nz(sd.height, ref.sd.height), nz(sd.ans, ref.sd.ans), nz(sd.profile, ref.sd.profile),
                     nz(sd.slope, ref.sd.slope)};
    }
  }
  const bool within = done == int(mine.size()) && done > 0 && ref.n > 1 && bias.height <= ref.sd.height &&
                      bias.ans <= ref.sd.ans && bias.profile <= ref.sd.profile && bias.slope <= ref.sd.slope;
  bool unstable = false;
  for (const auto& m : mine) unstable |= m.status == "unstable";
  const double dt = st.dt_over_limit * limit_of(base, st.integrator);
  csv << (st.reference ? "reference" : st.label()) << ',' << st.integrator << ',' << g(st.dt_over_limit) << ',' << g(dt)
      << ',' << g(v0 * st.speed_factor) << ',' << g(v0 * st.speed_factor * dt) << ',' << mine.size() << ',' << done
      << ',' << g(steps * d) << ',' << g(esteps * d) << ',' << g(wall * d) << ',' << g(bw * d) << ',' << g(ov * d)
      << ',' << g(fh * d) << ',' << g(fa * d) << ',' << g(fs * d) << ',' << g(e.height) << ',' << g(ref.spread.height)
      << ',' << g(e.ans) << ',' << g(ref.spread.ans) << ',' << g(e.profile) << ',' << g(ref.spread.profile) << ','
      << g(e.slope) << ',' << g(ref.spread.slope) << ','
      << (st.reference ? "reference"
          : unstable   ? "unstable"
          : ref.n < 2  ? "no spread"
          : within     ? "yes"
                       : "no")
      << ',' << g(ref_err.height) << ',' << g(own_spread.height) << ',' << g(ref_err.ans) << ',' << g(own_spread.ans)
      << ',' << g(ref_err.profile) << ',' << g(own_spread.profile) << ',' << g(ref_err.slope) << ','
      << g(own_spread.slope) << ','
      << (st.reference || own.size() < 2 ? ""
          : unstable                     ? "unstable"
          : ref_within                   ? "yes"
                                         : "no")
      << ',' << g(bias.height) << ',' << g(ref.sd.height) << ',' << g(noise.height) << ',' << g(bias.ans) << ','
      << g(ref.sd.ans) << ',' << g(noise.ans) << ',' << g(bias.profile) << ',' << g(ref.sd.profile) << ','
      << g(noise.profile) << ',' << g(bias.slope) << ',' << g(ref.sd.slope) << ',' << g(noise.slope) << ','
      << (st.reference     ? ""
          : members_within ? "yes"
                           : "no");
  // the spread of the final values, the mode and how quasi-static the members were
  const auto se = [](const Scalar& x) { return x.n > 1 ? x.sd / std::sqrt(x.n) : kNaN; };
  const Scalar sh = scalar_of(own, [](const Member& m) { return m.height.back(); });
  const Scalar sa = scalar_of(own, [](const Member& m) { return m.ans.back(); });
  const Scalar ss = scalar_of(own, [](const Member& m) { return m.slope_deg; });
  csv << ',' << g(se(sh)) << ',' << g(se(sa)) << ',' << g(se(ss));
  for (double Member::*field :
       {&Member::mode2_fraction, &Member::ke_ratio, &Member::fluct_ke_ratio, &Member::inertial_number}) {
    const Scalar x = scalar_of(own, [field](const Member& m) { return m.*field; });
    csv << ',' << g(x.mean) << ',' << g(se(x));
  }
}

// The columns from `against` on: the bias against the setting it names (the next slower
// speed, say), empty if it names none.
void write_against(std::ostringstream& csv, const Setting& st, const std::vector<const Member*>& own,
                   const std::vector<Setting>& settings, const std::vector<std::vector<Member>>& members) {
  csv << ',' << st.against;
  std::size_t other = settings.size();
  for (std::size_t k = 0; k < settings.size(); ++k)
    if (!st.against.empty() && (settings[k].reference ? st.against == "reference" : settings[k].label() == st.against))
      other = k;
  if (other < settings.size()) {
    std::vector<const Member*> theirs;
    for (const auto& m : members[other])
      if (m.ok) theirs.push_back(&m);
    const Comparison cmp = compare(own, theirs);
    for (const auto& [b, sdv, nz] : {std::tuple{cmp.bias.height, cmp.sd.height, cmp.noise.height},
                                     {cmp.bias.ans, cmp.sd.ans, cmp.noise.ans},
                                     {cmp.bias.profile, cmp.sd.profile, cmp.noise.profile},
                                     {cmp.bias.slope, cmp.sd.slope, cmp.noise.slope},
                                     {cmp.mode2_bias, cmp.mode2_sd, cmp.mode2_noise}})
      csv << ',' << g(b) << ',' << g(sdv) << ',' << g(nz);
    const bool resolved = cmp.bias.height > 2 * cmp.noise.height || cmp.bias.ans > 2 * cmp.noise.ans ||
                          cmp.bias.profile > 2 * cmp.noise.profile || cmp.bias.slope > 2 * cmp.noise.slope ||
                          cmp.mode2_bias > 2 * cmp.mode2_noise;
    csv << ',' << (theirs.size() < 2 ? "no spread" : cmp.within ? "yes" : "no") << ',' << (resolved ? "yes" : "no");
  } else {
    csv << std::string(17, ',');
  }
}

// speed_error.csv: one row per setting, the reference first.
std::string speed_error_csv(const std::vector<Setting>& settings, const std::vector<std::vector<Member>>& members,
                            const Config& base, double v0) {
  const Reference ref = reference_of(members[0]);
  std::ostringstream csv;
  csv << "setting,integrator,dt_over_limit,dt_s,backstop_speed_m_s,backstop_step_m,members,finished,"
         "steps,element_steps,wall_s_mean,base_force_over_weight,max_overlap_ratio,final_height_m,final_ans_m,"
         "final_slope_deg,"
         "height_err,height_spread,ans_err,ans_spread,profile_err,profile_spread,slope_err_deg,"
         "slope_spread_deg,within_spread,ref_err_height,own_spread_height,ref_err_ans,own_spread_ans,"
         "ref_err_profile,own_spread_profile,ref_err_slope_deg,own_spread_slope_deg,ref_within_own_spread,"
         "height_bias,height_sd,height_bias_noise,ans_bias,ans_sd,ans_bias_noise,profile_bias,profile_sd,"
         "profile_bias_noise,slope_bias_deg,slope_sd_deg,slope_bias_noise_deg,members_within_spread,"
         "final_height_se_m,final_ans_se_m,final_slope_se_deg,mode2_fraction,mode2_fraction_se,ke_ratio,"
         "ke_ratio_se,fluct_ke_ratio,fluct_ke_ratio_se,inertial_number,inertial_number_se,against,"
         "against_height_bias,against_height_sd,against_height_noise,against_ans_bias,against_ans_sd,"
         "against_ans_noise,against_profile_bias,against_profile_sd,against_profile_noise,against_slope_bias_deg,"
         "against_slope_sd_deg,against_slope_noise_deg,against_mode2_bias,against_mode2_sd,against_mode2_noise,"
         "against_within,against_resolved\n";
  for (std::size_t s = 0; s < settings.size(); ++s) {
    std::vector<const Member*> own;
    write_setting(csv, settings[s], members[s], ref, base, v0, own);
    write_against(csv, settings[s], own, settings, members);
    csv << '\n';
  }
  return csv.str();
}

// contact_error.csv, the analytic contact check: one two-disc impact per integrator and
// time step (the study's impact_dt_over_limit, or its settings' dt_over_limit).
std::string contact_error_csv(const Study& study, const Config& base) {
  const toml::table& t = study.table;
  const std::string& file = study.file;
  const auto& settings = study.settings;
  std::vector<double> impact_dt;
  if (const auto* arr = t["impact_dt_over_limit"].as_array())
    for (const auto& e : *arr) {
      const double v = e.value<double>().value_or(-1);
      if (!(v > 0 && v <= 1)) throw ConfigError(file, line(e), "impact_dt_over_limit", "values in (0, 1]");
      impact_dt.push_back(v);
    }
  else
    for (const auto& s : settings) impact_dt.push_back(s.dt_over_limit);
  std::sort(impact_dt.begin(), impact_dt.end());
  impact_dt.erase(std::unique(impact_dt.begin(), impact_dt.end()), impact_dt.end());
  std::ostringstream ic;
  ic << "integrator,dt_over_limit,dt_s,steps_in_contact,restitution,restitution_exact,restitution_rel_err,"
        "duration_s,duration_exact_s,duration_rel_err\n";
  for (const char* integ : {"paper", "verlet"})
    for (const double fr : impact_dt) {
      const ImpactRow r = impact(base, integ, fr);
      ic << integ << ',' << g(fr) << ',' << g(r.dt_s) << ',' << r.steps << ',' << g(r.restitution) << ','
         << g(r.restitution_exact) << ',' << g(r.restitution / r.restitution_exact - 1) << ',' << g(r.duration_s) << ','
         << g(r.duration_exact_s) << ',' << g(r.duration_s / r.duration_exact_s - 1) << '\n';
    }
  return ic.str();
}

}  // namespace

int cmd_accuracy(int argc, char** argv) {
  return guarded("accuracy", [&] {
    Args a("accuracy", "STUDY.toml --out DIR [--reference RUN_DIR]...",
           "Speed against error: runs the study's settings and its reference setting, each on an\n"
           "ensemble of perturbed packs, into DIR/<setting>_s<seed>/ (finished runs are skipped),\n"
           "and writes DIR/speed_error.csv, DIR/speed_error.png and DIR/contact_error.csv.");
    a.positional("STUDY.toml", "the study (presets/studies/)")
        .option("out", "DIR", "where the runs and the tables go")
        .option("reference", "RUN_DIR", "a finished run to add to the reference ensemble (repeatable)")
        .option("no-run", "", "measure what is in DIR, start no run")
        .option("plot", "CSV",
                "only draw DIR/speed_error.png from a speed_error.csv (its runs may be gone); "
                "repeatable: one chart of several studies");
    if (!a.parse(argc, argv)) return 0;
    if (!a.has("out")) throw UsageError("decm accuracy: --out DIR is required");
    const std::string out = a.get("out");
    Study study = parse_study(a.pos(0));
    // the base preset's time step, stability limit and backstop speed
    const Config base = load_preset(study.preset, study.fixed);
    const World probe(base);
    const std::string title = "speed against error (" + base.name + ", " + std::to_string(probe.size()) + " elements)";
    if (a.has("plot")) {
      fs::create_directories(out);
      const std::string png = (fs::path(out) / "speed_error.png").string();
      std::vector<std::string> tables;
      for (const auto& p : a.all("plot")) tables.push_back(read_text_file(p));
      write_chart_png(speed_error_chart(tables, title), png);
      std::printf("%s\n", png.c_str());
      return 0;
    }
    const double v0 = probe.speed_m_s();
    std::vector<BatchRun> runs = plan_runs(study, base, probe.dt_s(), v0, out);
    auto& settings = study.settings;
    for (const auto& d : a.all("reference")) {
      if (summary_field(d + "/summary.json", "status") != "done")
        throw UsageError("decm accuracy: --reference " + d + " is not a finished run");
      settings.front().dirs.push_back(d);
    }
    const auto t0 = std::chrono::steady_clock::now();
    // a run that went unstable is measured as such; only an interruption stops here
    if (!a.has("no-run") && run_batch(runs, out, study.jobs, study.threads, "accuracy") == 130) return 130;
    fs::create_directories(out);

    // measure: the reference ensemble first
    std::vector<std::vector<Member>> members(settings.size());
    for (std::size_t s = 0; s < settings.size(); ++s)
      for (const auto& d : settings[s].dirs) members[s].push_back(measure(d));
    const std::string csv = speed_error_csv(settings, members, base, v0);
    write_text_file((fs::path(out) / "speed_error.csv").string(), csv);
    write_chart_png(speed_error_chart({csv}, title), (fs::path(out) / "speed_error.png").string());
    write_text_file((fs::path(out) / "contact_error.csv").string(), contact_error_csv(study, base));
    std::printf("%s/speed_error.csv, speed_error.png, contact_error.csv: %zu runs in %.1f s\n", out.c_str(),
                runs.size(), std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return 0;
  });
}

}  // namespace decm::app
