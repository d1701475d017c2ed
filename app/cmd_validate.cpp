// decm validate: runs reduced-size (or, with --full, the paper's full-size) versions of
// the experiments of Burbidge & Braun (2002), measures each of the paper's claims in
// them and writes docs/VALIDATION.md: for every claim the figure it comes from, what we
// measured (ensemble mean and spread where the claim is statistical), and whether it
// agrees. The runs go through app/batch (several single-threaded runs side by side,
// finished runs skipped, interrupted ones resumed), so a second call only re-measures.
//
// Sizes:
//   --tiny    4 layers of 60 discs, 1.8 km of convergence: seconds; for the CI test only
//             (too small for the numbers to mean anything).
//   reduced   (default) the classroom pack, 10 layers of 300 discs, at
//             classroom-weak-base.toml's time step and speed, shortened by 40 %.
//   --full    the paper's presets (mueE-mubB, fig17-stepped, fig18-mue10-mub0.8,
//             fig3-shear-box), one run each unless --seeds is given.
#include <omp.h>
#include <toml++/toml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <memory>
#include <numeric>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "app/batch.h"
#include "app/cli.h"
#include "app/commands.h"
#include "app/figure_runs.h"
#include "engine/fields.h"
#include "engine/preset.h"
#include "engine/stages.h"
#include "engine/validation.h"
#include "engine/wedge.h"

namespace decm::app {

namespace {
namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;

enum class Size { Tiny, Reduced, Full };

// ---------------------------------------------------------------- small statistics
struct Stat {
  double mean = kNaN, sd = kNaN, min = kNaN, max = kNaN;
  int n = 0;
};
Stat stat_of(const std::vector<double>& v) {
  Stat s;
  std::vector<double> f;
  for (double x : v)
    if (std::isfinite(x)) f.push_back(x);
  s.n = static_cast<int>(f.size());
  if (f.empty()) return s;
  s.mean = std::accumulate(f.begin(), f.end(), 0.0) / f.size();
  double q = 0;
  for (double x : f) q += (x - s.mean) * (x - s.mean);
  s.sd = f.size() > 1 ? std::sqrt(q / (f.size() - 1)) : 0.0;  // sample standard deviation
  s.min = *std::min_element(f.begin(), f.end());
  s.max = *std::max_element(f.begin(), f.end());
  return s;
}
std::string num(double v, int prec = 2) {
  if (!std::isfinite(v)) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}
// "m ± sd" (the sample standard deviation over the ensemble; n members)
std::string pm(const Stat& s, int prec = 2) {
  if (s.n == 0) return "n/a";
  if (s.n == 1) return num(s.mean, prec);
  return num(s.mean, prec) + " ± " + num(s.sd, prec);
}
double finite_or(double v, double d) { return std::isfinite(v) ? v : d; }

// ---------------------------------------------------------------- the experiments
struct Spec {
  std::string group;  // mub, mue, mue10, fig17, shear
  double mu_e = kNaN, mu_b = kNaN;
  int seed = 0;  // 0: the preset's own pack (no perturbation)
  BatchRun run;
};

std::string g(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// Per-size settings: the base preset for the wedges and the overrides that make them
// that size. Every wall takes mu_b, as in the paper and the full presets, with their
// rounded foot at the backstop (2R, 4R at mu_b >= 1.5: docs/PHYSICS.md, "The corner").
std::vector<Spec> make_specs(Size size, int seeds, double perturbation, std::int64_t steps) {
  std::vector<Spec> specs;
  const std::vector<std::string> tiny = {"pack.rows=4", "pack.bottom_row=60", "output.metrics_every_m=20",
                                         "output.stage_every_m=40", "output.shift_interval_m=160"};
  auto wedge = [&](const std::string& group, double mu_e, double mu_b, int seed) {
    Spec s;
    s.group = group;
    s.mu_e = mu_e;
    s.mu_b = mu_b;
    s.seed = seed;
    char name[128];
    std::snprintf(name, sizeof name, "mue%s-mub%s%s", g(mu_e).c_str(), g(mu_b).c_str(),
                  seed > 0 ? ("-s" + std::to_string(seed)).c_str() : "");
    s.run.name = name;
    s.run.max_steps = steps;
    if (size == Size::Full) {
      // preset names write whole numbers with one decimal: mue0.5-mub1.0
      const auto p = [](double v) { return v == std::floor(v) ? num(v, 1) : g(v); };
      s.run.preset = mu_e == 10.0 ? "fig18-mue10-mub0.8" : "mue" + p(mu_e) + "-mub" + p(mu_b);
    } else {
      s.run.preset = "classroom-weak-base";
      s.run.overrides = {"material.mu=" + g(mu_e), "base.mu=" + g(mu_b), "left.mu=" + g(mu_b),
                         "backstop.mu=" + g(mu_b), mu_b >= 1.5 ? "backstop.foot_radius_m=152" : "backstop.foot_radius_m=76"};
      if (size == Size::Tiny) s.run.overrides.insert(s.run.overrides.end(), tiny.begin(), tiny.end());
    }
    if (seed > 0) {
      s.run.overrides.push_back("pack.perturbation=" + g(perturbation));
      s.run.overrides.push_back("pack.seed=" + std::to_string(seed));
    }
    specs.push_back(s);
  };
  const int members = std::max(1, seeds);
  // Full size: the presets as they are unless an ensemble is asked for.
  const int first = (size == Size::Full && seeds <= 1) ? 0 : 1;
  const std::vector<double> mub =
      size == Size::Tiny ? std::vector<double>{0.2, 0.8} : std::vector<double>{0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 1.5};
  for (double b : mub)
    for (int k = 0; k < members; ++k) wedge("mub", 0.5, b, first == 0 ? 0 : k + 1);
  for (double e : {0.2, 0.8})
    for (double b : {0.2, 1.0}) wedge("mue", e, b, first == 0 ? 0 : 1);
  wedge("mue10", 10.0, 0.8, first == 0 ? 0 : 1);

  // Fig. 17: the stepped pack, no perturbation (the steps are the only inhomogeneity).
  Spec st;
  st.group = "fig17";
  st.mu_e = 0.5;
  st.mu_b = 0.2;
  st.run.name = "fig17-stepped";
  st.run.max_steps = steps;
  if (size == Size::Full) {
    st.run.preset = "fig17-stepped";
  } else {
    st.run.preset = "classroom-weak-base";
    // Reduced: 6 to 12 layers in 7 segments of 3.3 km (the paper: 10 to 20 in 11 of 4.1 km)
    st.run.overrides = {"material.mu=0.5", "pack.layer_steps=[6, 7, 8, 9, 10, 11, 12]"};
    if (size == Size::Tiny) {
      st.run.overrides = {"material.mu=0.5", "pack.layer_steps=[2, 3, 4]"};
      for (std::size_t k = 1; k < tiny.size(); ++k) st.run.overrides.push_back(tiny[k]);  // not pack.rows
    }
  }
  specs.push_back(st);

  // The shear box (Fig. 3) for the bulk friction of the same packing and material.
  Spec sb;
  sb.group = "shear";
  sb.mu_e = 0.5;
  sb.run.name = "fig3-shear-box";
  sb.run.preset = "fig3-shear-box";
  sb.run.max_steps = steps;
  if (size == Size::Tiny) sb.run.overrides = {"pack.rows=10", "pack.bottom_row=30"};
  specs.push_back(sb);
  return specs;
}

// ---------------------------------------------------------------- one run's measures
struct RunResult {
  Spec spec;
  std::string dir, status;
  double wall_s = kNaN, convergence_m = kNaN, length0_m = kNaN;
  std::int64_t steps = 0, elements = 0;
  std::vector<int> mode;  // per metrics row: 0 undetermined, 1 frontal, 2 underthrusting
  double mode2_fraction = kNaN;
  double ans_m = kNaN;              // final average neighbour shift [m]
  double slope_late_deg = kNaN;     // mean surface slope over the second half of the run [deg]
  double slope_max_deg = kNaN;      // largest surface slope of any row [deg]
  double h0_m = kNaN;               // initial pack height [m]
  double height_exponent = kNaN;    // p in h1 ~ c^p (h1 = max height - h0, c = convergence)
  double sqrt_K = kNaN;             // K in h1 = K sqrt(c) [m^0.5]
  double sqrt_r2 = kNaN;            // its coefficient of determination
  double interlayer_ratio = kNaN;   // P(broken | across an interface) / P(broken | within a layer)
  double top10_share = kNaN;        // share of the wedge's neighbour shift on its top 10 % of elements
  double top10_persistence = kNaN;  // overlap of the top-10 % sets of consecutive intervals
  // work by mode: increments of basal, internal (or all) friction and potential energy [J/m]
  std::map<int, double> basal_J, internal_J, uplift_J, backstop_J;
  bool friction_split = false;
  // normal faults near mode transitions: rows with a normal fault, rows in all (per kind)
  int nf_after12 = 0, rows_after12 = 0, nf_after21 = 0, rows_after21 = 0, nf_other = 0, rows_other = 0;
  bool has_normal_faults = false;
  // eq. (19): rows where mode_predicted equals the measured mode, of rows with both
  int eq19_match = 0, eq19_rows = 0;
  double eq12_late = kNaN;  // mean mub_crit_eq12 over the second half of the run
  // Fig. 17
  std::vector<double> popup_x_m, popup_offset;  // distinct pop-up centres, offset / segment width
  std::vector<double> steps_x_m;
  double segment_m = kNaN;
  // shear box
  double bulk_peak = kNaN, bulk_residual = kNaN;
};

struct RunConfig {
  double shift_interval_m = 1824, metrics_every_m = 91.2, measure_interval_m = kNaN, radius_m = 38;
  int bottom_row = 600;
  std::vector<int> layer_steps;
};
RunConfig read_config(const std::string& dir) {
  RunConfig c;
  const auto t = toml::parse_file(dir + "/config.toml");
  c.shift_interval_m = t["output"]["shift_interval_m"].value_or(c.shift_interval_m);
  c.metrics_every_m = t["output"]["metrics_every_m"].value_or(c.metrics_every_m);
  c.measure_interval_m = t["output"]["measure_interval_m"].value_or(4.0 * c.metrics_every_m);
  c.radius_m = t["pack"]["radius_m"].value_or(c.radius_m);
  c.bottom_row = static_cast<int>(t["pack"]["bottom_row"].value_or<std::int64_t>(c.bottom_row));
  if (const auto* a = t["pack"]["layer_steps"].as_array())
    for (const auto& e : *a) c.layer_steps.push_back(static_cast<int>(e.value_or<std::int64_t>(0)));
  return c;
}

const std::vector<double>& need(const Metrics& m, const std::string& name, const std::string& file) {
  const auto* c = m.column(name);
  if (!c) throw std::runtime_error(file + ": no column '" + name + "'");
  return *c;
}

std::size_t nearest_row(const std::vector<double>& conv, double c) {
  const auto it = std::lower_bound(conv.begin(), conv.end(), c);
  if (it == conv.begin()) return 0;
  if (it == conv.end()) return conv.size() - 1;
  const std::size_t k = static_cast<std::size_t>(it - conv.begin());
  return (c - conv[k - 1] <= conv[k] - c) ? k - 1 : k;
}

void measure_wedge(RunResult& r, const Metrics& m, const std::string& csv, const StageReader& st,
                   const RunConfig& cfg) {
  const auto& conv = need(m, "convergence_m", csv);
  const auto& hmax = need(m, "max_height_m", csv);
  const auto& ans = need(m, "ans_m", csv);
  const auto& slope = need(m, "surface_slope_deg", csv);
  const auto& toe = need(m, "toe_x_m", csv);
  const std::size_t rows = m.rows();
  if (rows < 3) {  // a run stopped early (--steps): nothing to measure yet
    std::fprintf(stderr, "decm validate: %s: only %zu metrics rows, not measured\n", csv.c_str(), rows);
    return;
  }
  const double cend = conv.back();
  const double R = cfg.radius_m;
  r.h0_m = m.column("h0_m") ? m.column("h0_m")->front() : hmax.front();
  r.ans_m = ans.back();
  {
    std::vector<double> late;
    for (std::size_t k = 0; k < rows; ++k)
      if (conv[k] >= 0.5 * cend) late.push_back(slope[k]);
    r.slope_late_deg = stat_of(late).mean;
    r.slope_max_deg = stat_of(slope).max;
  }
  // h1 = max height - h0 against convergence, beyond the first tenth of the run and once
  // the wedge stands a radius above the pack
  {
    std::vector<double> c, h;
    for (std::size_t k = 0; k < rows; ++k) {
      const double h1 = m.column("h1_m") ? (*m.column("h1_m"))[k] : hmax[k] - r.h0_m;
      if (conv[k] < 0.1 * cend || !(h1 > R)) continue;
      c.push_back(conv[k]);
      h.push_back(h1);
    }
    const PowerFit f = fit_power(c, h);
    r.height_exponent = f.exponent;
    r.sqrt_K = f.K;
    r.sqrt_r2 = f.r2_sqrt;
  }

  // mode per row: the engine's rule (engine/wedge.h, growth_mode), as metrics.csv has it
  {
    const auto& mc = need(m, "mode", csv);
    r.mode.assign(rows, 0);
    for (std::size_t k = 0; k < rows; ++k) r.mode[k] = std::isfinite(mc[k]) ? static_cast<int>(mc[k]) : 0;
  }
  {
    int n2 = 0, nd = 0;
    for (int md : r.mode)
      if (md == 1 || md == 2) {
        ++nd;
        n2 += md == 2;
      }
    r.mode2_fraction = nd > 0 ? double(n2) / nd : kNaN;
  }

  // work by mode: the increments from the row before to this row go to this row's mode
  {
    const auto* basal = m.column("basal_friction_J");
    const auto* internal = m.column("internal_friction_J");
    const auto& fric = need(m, "friction_dissipation_J", csv);
    const auto& pe = need(m, "potential_energy_J", csv);
    const auto& bw = need(m, "backstop_work_J", csv);
    r.friction_split = basal && internal;
    for (std::size_t k = 1; k < rows; ++k) {
      const int md = r.mode[k];
      if (md == 0) continue;
      if (r.friction_split) {
        r.basal_J[md] += (*basal)[k] - (*basal)[k - 1];
        r.internal_J[md] += (*internal)[k] - (*internal)[k - 1];
      } else {
        r.internal_J[md] += fric[k] - fric[k - 1];  // all friction, no split yet
      }
      r.uplift_J[md] += pe[k] - pe[k - 1];
      r.backstop_J[md] += bw[k] - bw[k - 1];
    }
  }

  // normal faults after a change of mode (within one measure interval of rows)
  if (const auto* nf = m.column("normal_faults")) {
    r.has_normal_faults = true;
    const std::size_t window =
        std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(cfg.measure_interval_m / cfg.metrics_every_m)));
    int last = 0;
    std::size_t since12 = rows + window, since21 = rows + window, k12 = 0, k21 = 0;
    for (std::size_t k = 0; k < rows; ++k) {
      const int md = r.mode[k];
      if (md != 0) {
        if (last == 1 && md == 2) k12 = k, since12 = 0;
        if (last == 2 && md == 1) k21 = k, since21 = 0;
        last = md;
      }
      const bool has = (*nf)[k] > 0;
      const bool in12 = since12 == 0 || (k > k12 && k - k12 <= window && since12 < rows);
      const bool in21 = since21 == 0 || (k > k21 && k - k21 <= window && since21 < rows);
      if (in12) r.rows_after12++, r.nf_after12 += has;
      if (in21) r.rows_after21++, r.nf_after21 += has;
      if (!in12 && !in21) r.rows_other++, r.nf_other += has;
      since12 = std::min(since12 + 1, rows + window);
      since21 = std::min(since21 + 1, rows + window);
    }
  }
  if (const auto* e12 = m.column("mub_crit_eq12")) {
    std::vector<double> late;
    for (std::size_t k = 0; k < rows; ++k)
      if (conv[k] >= 0.5 * cend) late.push_back((*e12)[k]);
    r.eq12_late = stat_of(late).mean;
  }
  if (const auto* mp = m.column("mode_predicted"))
    for (std::size_t k = 0; k < rows; ++k) {
      const int p = std::isfinite((*mp)[k]) ? static_cast<int>((*mp)[k]) : 0;
      if (p == 0 || r.mode[k] == 0) continue;
      ++r.eq19_rows;
      r.eq19_match += p == r.mode[k];
    }

  // interlayer sliding and localisation, over consecutive intervals of the run's
  // shift interval (the paper's 1.8 km, scaled): pairs of neighbours at the start of
  // the interval whose initial layers are equal (within a layer) or differ by one
  // (across an interface); a pair is broken when its separation changed by more than R/2.
  {
    LayerPairs lp;
    std::vector<double> shares, keeps;
    std::vector<std::size_t> prev_top;
    std::size_t j = 0;
    while (true) {
      const std::size_t k = st.nearest(st.convergence()[j] + cfg.shift_interval_m);
      if (k <= j) break;
      const Frame then = st.read(j), now = st.read(k);
      lp += layer_pairs(then, now, 0.5 * R);
      const auto shift = neighbour_shift(find_neighbours(then.x, then.y, then.r), now.x, now.y, now.size());
      const double toe_x = toe[nearest_row(conv, now.convergence_m)];
      std::vector<double> s, all(now.size(), 0.0);  // all: the wedge's shift by element, 0 elsewhere
      for (std::size_t i = 0; i < now.size(); ++i)
        if (now.x[i] >= toe_x) s.push_back(shift[i]), all[i] = std::max(0.0f, shift[i]);
      if (s.size() >= 10) {
        shares.push_back(top_share(s, 0.1));
        auto top = top_indices(all, s.size() / 10);
        if (!prev_top.empty()) keeps.push_back(overlap(prev_top, top));
        prev_top = std::move(top);
      }
      j = k;
    }
    r.interlayer_ratio = lp.ratio();
    r.top10_share = stat_of(shares).mean;
    r.top10_persistence = stat_of(keeps).mean;
  }
}

// Fig. 17: the centres of the uplift zones away from the walls, one per pop-up (a zone
// within a third of a segment of one seen before is the same pop-up), and their distance
// to the nearest step as a fraction of the segment width (0: on the step; 0.25 is the
// mean for positions unrelated to the steps).
void measure_steps(RunResult& r, const StageReader& st, const RunConfig& cfg) {
  if (cfg.layer_steps.size() < 2) throw std::runtime_error(r.dir + "/config.toml: pack.layer_steps has no steps");
  const double L = 2.0 * cfg.radius_m * cfg.bottom_row;  // lattice length [m]
  r.segment_m = L / cfg.layer_steps.size();
  for (std::size_t k = 1; k < cfg.layer_steps.size(); ++k) r.steps_x_m.push_back(k * r.segment_m);
  std::size_t j = 0;
  while (true) {
    const std::size_t k = st.nearest(st.convergence()[j] + cfg.shift_interval_m);
    if (k <= j) break;
    for (double xc : uplift_zone_centres(st.read(j), st.read(k), 4.0 * cfg.radius_m)) {
      bool seen = false;
      for (double x : r.popup_x_m) seen = seen || std::abs(x - xc) < r.segment_m / 3;
      if (seen) continue;
      double off = 1e300;
      for (double s : r.steps_x_m) off = std::min(off, std::abs(xc - s));
      r.popup_x_m.push_back(xc);
      r.popup_offset.push_back(off / r.segment_m);
    }
    j = k;
  }
}

void measure_shear(RunResult& r, const Metrics& m, const std::string& csv) {
  const auto& mu = need(m, "bulk_friction", csv);
  const auto& strain = need(m, "shear_strain", csv);
  const double smax = stat_of(strain).max;
  std::vector<double> peak, late;
  for (std::size_t k = 0; k < m.rows(); ++k) {
    if (!(strain[k] > 0)) continue;
    peak.push_back(mu[k]);
    if (strain[k] >= 0.75 * smax) late.push_back(mu[k]);
  }
  r.bulk_peak = stat_of(peak).max;
  r.bulk_residual = stat_of(late).mean;
}

// ---------------------------------------------------------------- the report
struct Claim {
  std::string id, claim, figure, measured, verdict, why;
  // A value the paper gives as a band: agrees inside [lo, hi], partly inside the wider
  // [lo2, hi2], else disagrees; `what` names the value in the reason ("the slope").
  void judge_band(double v, double lo, double hi, double lo2, double hi2, const std::string& what,
                  const std::string& unit) {
    auto range = [&](double a, double b) { return num(a, 1) + "-" + num(b, 1) + unit; };
    if (v >= lo && v <= hi) {
      verdict = "agrees";
    } else if (v >= lo2 && v <= hi2) {
      verdict = "partly";
      why = what + " is outside " + range(lo, hi) + " but within " + range(lo2, hi2);
    } else {
      verdict = "disagrees";
      why = what + " is outside " + range(lo2, hi2);
    }
  }
};

std::string load_text() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a.empty() ? "unknown" : a + ", " + b + ", " + c;
}

std::string now_text() {
  const std::time_t t = std::time(nullptr);
  char b[64];
  std::strftime(b, sizeof b, "%Y-%m-%d %H:%M UTC", std::gmtime(&t));
  return b;
}

// The ensemble of one (mu_e, mu_b) in a group.
std::vector<const RunResult*> members(const std::vector<RunResult>& rs, const std::string& group, double mu_e,
                                      double mu_b) {
  std::vector<const RunResult*> out;
  for (const auto& r : rs)
    if (r.spec.group == group && r.spec.mu_e == mu_e && r.spec.mu_b == mu_b) out.push_back(&r);
  return out;
}
Stat over(const std::vector<const RunResult*>& ms, const std::function<double(const RunResult&)>& f) {
  std::vector<double> v;
  for (const auto* r : ms) v.push_back(f(*r));
  return stat_of(v);
}

std::string write_report(const std::vector<RunResult>& rs, const std::vector<std::string>& missing, Size size,
                         const std::string& out_dir, double batch_wall_s, const std::string& load0,
                         const std::string& load1, const std::string& command, const std::string& notes) {
  std::vector<Claim> claims;
  std::vector<double> mubs;
  for (const auto& r : rs)
    if (r.spec.group == "mub" && std::find(mubs.begin(), mubs.end(), r.spec.mu_b) == mubs.end())
      mubs.push_back(r.spec.mu_b);
  std::sort(mubs.begin(), mubs.end());
  const std::string mode_src = "the `mode` column of metrics.csv";

  // C1, C2: mode-2 fraction against mu_b
  std::vector<Stat> f2, ansm;
  std::string f2_text, ans_text;
  for (double b : mubs) {
    const auto ms = members(rs, "mub", 0.5, b);
    f2.push_back(over(ms, [](const RunResult& r) { return r.mode2_fraction; }));
    ansm.push_back(over(ms, [](const RunResult& r) { return r.ans_m; }));
    f2_text += (f2_text.empty() ? "" : "; ") + num(b, 1) + ": " + pm(f2.back());
    ans_text += (ans_text.empty() ? "" : "; ") + num(b, 1) + ": " + pm(ansm.back(), 0);
  }
  {
    Claim c{"C1",
            "Two modes, set mainly by mu_b: frontal accretion on weak bases, underthrusting on strong ones",
            "Figs 4, 5, 9; Sec. 3.1",
            "",
            "",
            ""};
    std::vector<double> lo, hi;
    for (std::size_t k = 0; k < mubs.size(); ++k) {
      if (mubs[k] <= 0.3) lo.push_back(f2[k].mean);
      if (mubs[k] >= 0.8) hi.push_back(f2[k].mean);
    }
    const double flo = stat_of(lo).mean, fhi = stat_of(hi).mean;
    c.measured =
        "fraction of metrics rows in mode 2 (underthrusting), mu_e = 0.5, per mu_b (ensemble mean ± sd): " + f2_text +
        ". Mean for mu_b <= 0.3: " + num(flo) + ", for mu_b >= 0.8: " + num(fhi);
    if (!std::isfinite(flo) || !std::isfinite(fhi)) {
      c.verdict = "not measured";
      c.why = "no weak- or strong-base runs with a determined mode";
    } else if (flo < 0.5 && fhi > 0.5) {
      c.verdict = "agrees";
    } else if (fhi > flo) {
      c.verdict = "partly";
      c.why =
          "mode 2 is more frequent on strong bases, but the weak bases are not mostly frontal or the strong "
          "ones not mostly underthrusting";
    } else {
      c.verdict = "disagrees";
      c.why = "mode 2 is not more frequent on strong bases than on weak ones";
    }
    claims.push_back(c);

    Claim t{"C2",
            "Transition between the modes at mu_b ~ 0.36-0.55 (eq. 12 with alpha ~ 20 deg)",
            "Fig. 11; Sec. 4.1",
            "",
            "",
            ""};
    double cross = kNaN;
    for (std::size_t k = 1; k < mubs.size() && !std::isfinite(cross); ++k)
      if (f2[k - 1].mean < 0.5 && f2[k].mean >= 0.5)
        cross = mubs[k - 1] + (0.5 - f2[k - 1].mean) / (f2[k].mean - f2[k - 1].mean) * (mubs[k] - mubs[k - 1]);
    t.measured =
        "mu_b where the ensemble-mean mode-2 fraction first crosses 1/2 (linear between the mu_b run): " + num(cross);
    if (!std::isfinite(cross)) {
      t.verdict = "disagrees";
      t.why = "the mode-2 fraction never crosses 1/2 from below over the mu_b run";
    } else if (cross >= 0.3 && cross <= 0.6) {
      t.verdict = "agrees";
    } else if (cross >= 0.2 && cross <= 0.8) {
      t.verdict = "partly";
      t.why = "the crossing lies outside 0.3-0.6 but within 0.2-0.8";
    } else {
      t.verdict = "disagrees";
      t.why = "the crossing lies outside 0.2-0.8";
    }
    claims.push_back(t);
  }
  // C3: the ANS jump
  {
    Claim c{"C3",      "Final average neighbour shift (ANS) jumps from low (mu_b < 0.4) to high (mu_b > 0.4)",
            "Fig. 11", "",
            "",        ""};
    std::size_t best = 0;
    double bestd = -1e300;
    for (std::size_t k = 1; k < mubs.size(); ++k) {
      const double d = ansm[k].mean - ansm[k - 1].mean;
      if (d > bestd) bestd = d, best = k;
    }
    c.measured = "final ANS [m] per mu_b (mean ± sd): " + ans_text;
    if (best == 0) {
      c.verdict = "not measured";
      c.why = "fewer than two values of mu_b";
    } else {
      const double lo = mubs[best - 1], hi = mubs[best];
      const double spread = finite_or(ansm[best].sd, 0) + finite_or(ansm[best - 1].sd, 0);
      c.measured += ". Largest rise between mu_b = " + num(lo, 1) + " and " + num(hi, 1) + ": " + num(bestd, 0) +
                    " m (x" + num(ansm[best].mean / ansm[best - 1].mean) + "; sum of the two spreads " +
                    num(spread, 0) + " m)";
      const bool where = lo >= 0.3 && hi <= 0.6, big = bestd > spread;
      c.verdict = where && big ? "agrees" : (where || big) ? "partly" : "disagrees";
      if (!where) c.why = "the largest rise is not between mu_b = 0.3 and 0.6. ";
      if (!big) c.why += "the rise is within the ensemble spread.";
    }
    claims.push_back(c);
  }
  // C4, C5: strong bases
  {
    std::vector<const RunResult*> strong;
    for (const auto& r : rs)
      if (r.spec.group == "mub" && r.spec.mu_b >= 0.8) strong.push_back(&r);
    const Stat sl = over(strong, [](const RunResult& r) { return r.slope_late_deg; });
    const Stat smax = over(strong, [](const RunResult& r) { return r.slope_max_deg; });
    Claim c{
        "C4", "Strong bases: the surface slope rises to about 20 deg (the angle of repose)", "Sec. 4.1, Fig. 4", "", "",
        ""};
    c.measured = "surface slope over the second half of the run, mu_b >= 0.8, mu_e = 0.5, all members: " + pm(sl, 1) +
                 " deg (n = " + std::to_string(sl.n) + "); largest row value " + pm(smax, 1) + " deg";
    if (sl.n == 0)
      c.verdict = "not measured";
    else
      c.judge_band(sl.mean, 15, 25, 10, 30, "the slope", " deg");
    claims.push_back(c);
    const Stat p = over(strong, [](const RunResult& r) { return r.height_exponent; });
    const Stat r2 = over(strong, [](const RunResult& r) { return r.sqrt_r2; });
    const Stat K = over(strong, [](const RunResult& r) { return r.sqrt_K; });
    Claim h{"C5", "Strong bases: the height grows as h ~ K sqrt(t)", "Fig. 8; Sec. 3.1.1", "", "", ""};
    h.measured = "h1 = max height - h0 against convergence c, mu_b >= 0.8: exponent p of h1 ~ c^p " + pm(p) +
                 " (n = " + std::to_string(p.n) + "); fit h1 = K sqrt(c): K = " + pm(K, 1) + " m^0.5, R^2 = " + pm(r2);
    if (p.n == 0) {
      h.verdict = "not measured";
      h.why = "the wedge never stood a radius above the pack";
    } else {
      h.judge_band(p.mean, 0.4, 0.6, 0.3, 0.7, "the exponent", "");
    }
    claims.push_back(h);
  }
  // C6: interlayer sliding
  {
    Claim c{"C6", "Much interlayer sliding at mu_e = 0.2, none at mu_e = 0.8", "Figs 12-14; Secs 3.2, 3.3, 4.3", "", "",
            ""};
    int wins = 0, both = 0;
    for (double b : {0.2, 1.0}) {
      const Stat lo = over(members(rs, "mue", 0.2, b), [](const RunResult& r) { return r.interlayer_ratio; });
      const Stat hi = over(members(rs, "mue", 0.8, b), [](const RunResult& r) { return r.interlayer_ratio; });
      c.measured += (c.measured.empty() ? "" : "; ") + std::string("mu_b = ") + num(b, 1) + ": " + pm(lo) +
                    " at mu_e = 0.2 against " + pm(hi) + " at mu_e = 0.8";
      if (std::isfinite(lo.mean) && std::isfinite(hi.mean)) {
        ++both;
        wins += lo.mean > hi.mean;
      }
    }
    c.measured = "P(broken, across a layer interface) / P(broken, within a layer): " + c.measured;
    c.verdict = both == 0 ? "not measured" : wins == both ? "agrees" : wins > 0 ? "partly" : "disagrees";
    if (wins < both) c.why = "pairs across the layers do not break more often at mu_e = 0.2 than at 0.8 at every base";
    claims.push_back(c);
  }
  // C7: localisation at mu_e = 10
  {
    Claim c{"C7",
            "Very strong material (mu_e = 10): strong localisation, no interlayer sliding",
            "Fig. 18; Sec. 4.3",
            "",
            "",
            ""};
    const auto m10 = members(rs, "mue10", 10.0, 0.8);
    const auto m05 = members(rs, "mub", 0.5, 0.8);
    const Stat s10 = over(m10, [](const RunResult& r) { return r.top10_share; });
    const Stat s05 = over(m05, [](const RunResult& r) { return r.top10_share; });
    const Stat p10 = over(m10, [](const RunResult& r) { return r.top10_persistence; });
    const Stat p05 = over(m05, [](const RunResult& r) { return r.top10_persistence; });
    const Stat i10 = over(m10, [](const RunResult& r) { return r.interlayer_ratio; });
    const Stat i05 = over(m05, [](const RunResult& r) { return r.interlayer_ratio; });
    c.measured = "share of the wedge's neighbour shift carried by its top 10 % of elements, mu_b = 0.8: " + pm(s10) +
                 " at mu_e = 10 against " + pm(s05) +
                 " at mu_e = 0.5; persistence (overlap of the top-10 % sets of "
                 "consecutive intervals) " +
                 pm(p10) + " against " + pm(p05) + "; interlayer ratio (C6) " + pm(i10) + " against " + pm(i05);
    if (s10.n == 0 || s05.n == 0) {
      c.verdict = "not measured";
    } else {
      // more localised only when the share exceeds the mu_e = 0.5 ensemble's by more than its spread
      // more localised when the share or the persistence exceeds the mu_e = 0.5 ensemble's by more than its spread
      const bool loc = s10.mean > s05.mean + finite_or(s05.sd, 0) || p10.mean > p05.mean + finite_or(p05.sd, 0);
      const bool nosl = !(i10.mean > i05.mean);
      c.verdict = loc && nosl ? "agrees" : (loc || nosl) ? "partly" : "disagrees";
      if (!loc)
        c.why =
            "the deformation is neither more concentrated nor more persistent at mu_e = 10 than at 0.5 by more "
            "than the ensemble's spread. ";
      if (!nosl) c.why += "pairs across the layers break relatively more often at mu_e = 10 than at 0.5.";
    }
    claims.push_back(c);
  }
  // C8: normal faults at the mode transition
  {
    Claim c{
        "C8", "Large normal faults just after the change from frontal to rear accretion", "Fig. 19b; Sec. 4.4", "", "",
        ""};
    int a12 = 0, n12 = 0, a21 = 0, n21 = 0, ao = 0, no = 0;
    bool any = false;
    for (const auto& r : rs)
      if (r.spec.group == "mub" && r.has_normal_faults) {
        any = true;
        a12 += r.nf_after12, n12 += r.rows_after12, a21 += r.nf_after21, n21 += r.rows_after21;
        ao += r.nf_other, no += r.rows_other;
      }
    if (!any) {
      c.verdict = "not measured";
      c.measured = "metrics.csv has no `normal_faults` column (the faults measures)";
      c.why = "needs the fault measures";
    } else {
      auto rate = [](int a, int n) { return n > 0 ? double(a) / n : kNaN; };
      const double r12 = rate(a12, n12), r21 = rate(a21, n21), ro = rate(ao, no);
      c.measured =
          "fraction of metrics rows with a normal fault, mu_e = 0.5, all mu_b: within one measure interval "
          "after a change 1 -> 2 (frontal to underthrusting): " +
          num(r12) + " of " + std::to_string(n12) + " rows; after 2 -> 1: " + num(r21) + " of " + std::to_string(n21) +
          "; elsewhere: " + num(ro) + " of " + std::to_string(no);
      if (n12 == 0) {
        c.verdict = "not measured";
        c.why = "no change from mode 1 to mode 2 was seen";
      } else if (r12 > ro) {
        c.verdict = "agrees";
      } else {
        c.verdict = "disagrees";
        c.why =
            "normal faults are no more frequent after a change from frontal accretion to underthrusting than "
            "elsewhere";
      }
    }
    claims.push_back(c);
  }
  // C9: Fig. 17
  {
    Claim c{"C9", "Stepped pack: pop-ups centre on the steps and move from right to left", "Fig. 17; Sec. 4.2", "", "",
            ""};
    const RunResult* st = nullptr;
    for (const auto& r : rs)
      if (r.spec.group == "fig17") st = &r;
    if (!st || st->popup_x_m.empty()) {
      c.verdict = "not measured";
      c.measured = "no pop-up away from the walls was found";
    } else {
      const Stat off = stat_of(st->popup_offset);
      std::string list;
      bool leftward = true;
      for (std::size_t k = 0; k < st->popup_x_m.size(); ++k) {
        list += (list.empty() ? "" : ", ") + num(st->popup_x_m[k] / 1000, 2) + " km (" + num(st->popup_offset[k]) + ")";
        if (k > 0 && st->popup_x_m[k] > st->popup_x_m[k - 1]) leftward = false;
      }
      std::string steps;
      for (double s : st->steps_x_m) steps += (steps.empty() ? "" : ", ") + num(s / 1000, 2);
      c.measured = "pop-up centres in order of appearance (distance to the nearest step / segment width): " + list +
                   ". Steps at " + steps + " km. Mean distance " + num(off.mean) +
                   " of a segment (0.25 for positions unrelated to the steps); " +
                   (leftward ? "each new pop-up left of the one before" : "not always right to left");
      if (off.mean <= 0.125 && leftward) {
        c.verdict = "agrees";
      } else if (off.mean <= 0.125 || leftward) {
        c.verdict = "partly";
        c.why = off.mean <= 0.125 ? "the pop-ups sit on the steps but do not always move right to left"
                                  : "the pop-ups move right to left but are not centred on the steps";
      } else {
        c.verdict = "disagrees";
        c.why = "the pop-ups are not centred on the steps";
      }
    }
    claims.push_back(c);
  }
  // C10: Dahlen's critical taper against the slope
  {
    Claim c{"C10",
            "Critical Coulomb wedge (Dahlen 1984) from the shear box's bulk friction against the slope",
            "Fig. 3 (bulk friction); issue 6",
            "",
            "",
            ""};
    const RunResult* sb = nullptr;
    for (const auto& r : rs)
      if (r.spec.group == "shear") sb = &r;
    const Stat weak = over(members(rs, "mub", 0.5, 0.2), [](const RunResult& r) { return r.slope_late_deg; });
    std::vector<const RunResult*> strong;
    for (const auto& r : rs)
      if (r.spec.group == "mub" && r.spec.mu_b >= 0.8) strong.push_back(&r);
    const Stat st = over(strong, [](const RunResult& r) { return r.slope_late_deg; });
    if (!sb || !std::isfinite(sb->bulk_peak)) {
      c.verdict = "not measured";
      c.measured = "no bulk friction from the shear box";
    } else {
      const double a_peak = critical_taper_deg(sb->bulk_peak, 0.2);
      const double a_res = critical_taper_deg(sb->bulk_residual, 0.2);
      const double phi_peak = std::atan(sb->bulk_peak) * 180 / kPi, phi_res = std::atan(sb->bulk_residual) * 180 / kPi;
      c.measured = "bulk friction peak " + num(sb->bulk_peak) + ", residual " + num(sb->bulk_residual) +
                   ". Weak base (mu_b = 0.2): critical taper " + num(a_peak, 1) + " deg (peak), " + num(a_res, 1) +
                   " deg (residual) against the measured slope " + pm(weak, 1) +
                   " deg. Strong bases (mu_b >= 0.8 >= bulk friction: no critical taper, the slope is bounded by "
                   "the friction angle " +
                   num(phi_res, 1) + "-" + num(phi_peak, 1) + " deg) against " + pm(st, 1) + " deg";
      const double lo = std::min(a_peak, a_res) - 3, hi = std::max(a_peak, a_res) + 3;
      const bool w = std::isfinite(weak.mean) && weak.mean >= lo && weak.mean <= hi;
      const bool s = std::isfinite(st.mean) && st.mean <= phi_peak + 3;
      c.verdict = w && s ? "agrees" : (w || s) ? "partly" : "disagrees";
      if (!w) c.why = "the weak-base slope is not within 3 deg of the critical taper range. ";
      if (!s) c.why += "the strong-base slope exceeds the friction angle by more than 3 deg.";
    }
    claims.push_back(c);
  }
  // C11: work by mode
  {
    Claim c{"C11",
            "Work minimisation: in frontal accretion the wedge slides on its base (basal friction, eqs 7-8), in "
            "underthrusting the work lifts the wedge (eqs 5-6): a larger share to basal sliding in mode 1, to "
            "uplift in mode 2",
            "Sec. 4.1 (eqs 5-19)",
            "",
            "",
            ""};
    std::map<int, double> bas, inn, upl, bw;
    bool split = true;
    for (const auto& r : rs)
      if (r.spec.group == "mub" && r.spec.mu_b >= 0.3 && r.spec.mu_b <= 0.8) {
        split = split && r.friction_split;
        for (int md : {1, 2}) {
          auto get = [&](const std::map<int, double>& m) {
            const auto it = m.find(md);
            return it == m.end() ? 0.0 : it->second;
          };
          bas[md] += get(r.basal_J), inn[md] += get(r.internal_J), upl[md] += get(r.uplift_J),
              bw[md] += get(r.backstop_J);
        }
      }
    auto share = [&](std::map<int, double>& m, int md) { return bw[md] > 0 ? m[md] / bw[md] : kNaN; };
    if (split) {
      c.measured = "share of the backstop's work, mu_e = 0.5, 0.3 <= mu_b <= 0.8 pooled: mode 1 basal " +
                   num(share(bas, 1)) + ", internal " + num(share(inn, 1)) + ", uplift " + num(share(upl, 1)) +
                   "; mode 2 basal " + num(share(bas, 2)) + ", internal " + num(share(inn, 2)) + ", uplift " +
                   num(share(upl, 2));
      const double b1 = share(bas, 1), b2 = share(bas, 2);
      if (!std::isfinite(b1) || !std::isfinite(b2)) {
        c.verdict = "not measured";
        c.why = "one mode never occurred at intermediate mu_b";
      } else {
        const double u1 = share(upl, 1), u2 = share(upl, 2);
        const bool basal_ok = b1 > b2, uplift_ok = u2 > u1;
        c.verdict = basal_ok && uplift_ok ? "agrees" : (basal_ok || uplift_ok) ? "partly" : "disagrees";
        if (!basal_ok) c.why = "basal sliding takes no larger share of the work during frontal accretion. ";
        if (!uplift_ok) c.why += "uplift takes no larger share of the work during underthrusting.";
      }
    } else {
      c.measured =
          "share of the backstop's work, mu_e = 0.5, 0.3 <= mu_b <= 0.8 pooled (friction not yet split "
          "by where it acts): mode 1 friction " +
          num(share(inn, 1)) + ", uplift " + num(share(upl, 1)) + "; mode 2 friction " + num(share(inn, 2)) +
          ", uplift " + num(share(upl, 2));
      c.verdict = "not measured";
      c.why = "needs basal_friction_J and internal_friction_J in metrics.csv";
    }
    claims.push_back(c);
  }
  // C12: eq. (19) predicts the mode
  {
    Claim c{"C12", "The critical basal friction of eq. (19) predicts the mode", "Sec. 4.1, eqs 12-19", "", "", ""};
    int match = 0, rows = 0;
    for (const auto& r : rs)
      if (r.spec.group == "mub") match += r.eq19_match, rows += r.eq19_rows;
    if (rows == 0) {
      c.verdict = "not measured";
      c.measured = "metrics.csv has no `mode_predicted` column (or no row with both modes determined)";
    } else {
      const double f = double(match) / rows;
      c.measured =
          "rows where mode_predicted (mu_b against mub_crit_eq19) equals the measured mode, mu_e = 0.5, all "
          "mu_b: " +
          num(f) + " of " + std::to_string(rows);
      c.verdict = f >= 0.75 ? "agrees" : f >= 0.5 ? "partly" : "disagrees";
      if (f < 0.75) c.why = "eq. (19) and the measured mode agree in fewer than 3 of 4 rows";
    }
    claims.push_back(c);
  }

  std::ostringstream md;
  const char* size_name = size == Size::Tiny ? "tiny" : size == Size::Full ? "full" : "reduced";
  md << "# Validation against Burbidge & Braun (2002)\n\n"
     << "Generated by `" << command << "` on " << now_text() << " (size: **" << size_name << "**, runs in `" << out_dir
     << "`). Do not edit by hand: change `app/cmd_validate.cpp` or the notes file and "
     << "run the command again.\n\n";
  if (size == Size::Tiny)
    md << "**Tiny size**: 4 layers of 60 discs, for the CI test of the command. The numbers below mean nothing "
          "physically.\n\n";
  if (size == Size::Reduced) {
    // the setting as the base preset has it now, not as it had when this was written
    const Config base = load_preset(resolve_preset("classroom-weak-base"));
    const double dt_multiple = base.time.dt_over_period * 2.0 * std::numbers::pi / 0.01;
    md << "Reduced size: the classroom pack (10 layers of 300 discs, 2,995 elements, L0 = 22.8 km, h0 = 0.66 km) "
          "at classroom-weak-base.toml's setting: "
       << (base.time.integrator == "verlet" ? "velocity Verlet" : "the paper's scheme") << " at "
       << num(dt_multiple, 0) << "x Table 1's time step, the backstop at " << num(base.motion.step_m, 4)
       << " m per step, shortened by 40 % (9.1 km). "
          "The paper's pack is 15 layers of 600 (h0 = 1.0 km, L0 = 45.6 km) shortened by 50 %: absolute numbers "
          "(ANS, heights) are smaller here, and the convergence is 14 pack heights against the paper's 23: compare "
          "trends and angles, not metres.\n\n";
  }
  if (!missing.empty()) {
    md << "**Incomplete**: measured with `--measure-only` before these runs had finished:";
    for (const auto& n : missing) md << " " << n;
    md << ".\n\n";
  }
  md << "## Claims\n\n| # | Claim | Paper | Measured | Verdict | Why it differs |\n|---|---|---|---|---|---|\n";
  for (const auto& c : claims)
    md << "| " << c.id << " | " << c.claim << " | " << c.figure << " | " << c.measured << " | **" << c.verdict
       << "** | " << c.why << " |\n";

  md << "\n## How each claim is measured\n\n"
     << "- **Mode** (C1, C2, C8, C11, C12): per metrics row, from " << mode_src
     << ". 1 = frontal accretion, 2 = underthrusting, 0 = undetermined (rows with 0 are left out). "
     << "The rule (engine/wedge.h, docs/OUTPUTS.md): uplift above R/4 over the measure interval counts; mode 1 when "
        "its centre lies ahead of the toe or less than h0 behind it, mode 2 when it lies further behind and "
        "reaches within h0 of the backstop, 0 when the uplifted area is under h0 x (the interval's convergence) "
        "/ 4. "
     << "The mode fraction of a run is the share of its determined rows in mode 2; an ensemble gives its mean and "
        "sample standard deviation.\n"
     << "- **Transition** (C2): the mu_b at which the ensemble-mean mode-2 fraction first reaches 1/2, linear "
        "between neighbouring mu_b.\n"
     << "- **ANS** (C3): `ans_m` of the last metrics row (mean |change of separation| over the pairs that were "
        "neighbours at the start of compression). The jump is the largest rise of the ensemble mean between "
        "neighbouring mu_b; it counts when it exceeds the sum of the two ensemble standard deviations.\n"
     << "- **Slope** (C4, C10): `surface_slope_deg`, averaged over the rows of the second half of the convergence.\n"
     << "- **Height law** (C5): h1 = max height - h0 (h0 the first row's maximum height), over the rows beyond a "
        "tenth of the convergence with h1 > R: least squares of log h1 on log c gives the exponent; h1 = K sqrt(c) "
        "is fitted through the origin and its R^2 given.\n"
     << "- **Interlayer sliding** (C6, C7): over consecutive intervals of the run's `output.shift_interval_m` of "
        "convergence (stages.bin), the neighbour pairs (centres within 1.5 (ri + rj)) at the start of each "
        "interval whose initial layers are the same (within a layer) or differ by one (across an interface). A "
        "pair is broken when its separation changed by more than R/2 over the interval. The measure is "
        "P(broken, across) / P(broken, within), summed over all intervals: about 1 when faults cut the layers "
        "as often as they follow them, large when layers slide on each other.\n"
     << "- **Localisation** (C7): over the same intervals, the positive recent neighbour shift of each element "
        "right of the toe; the share of its sum carried by the 10 % of those elements with the largest shift, "
        "averaged over the intervals; and its persistence, the overlap |A and B| / |A or B| of the sets A, B of those "
        "elements in consecutive intervals (1: the same elements keep moving).\n"
     << "- **Normal faults** (C8): metrics rows with `normal_faults` > 0 within one measure interval after a "
        "change of mode, against the other rows.\n"
     << "- **Pop-ups on the steps** (C9): over the same intervals, the positive uplift summed in x bins of 4 R; "
        "runs of bins above a quarter of the largest bin are uplift zones, those within one bin of the left wall "
        "or the backstop are left out, the uplift-weighted centre of each is a pop-up (one within a third of a segment "
        "of an earlier one is the same pop-up). Its distance to the nearest step over the segment width: 0 on "
        "the step, 0.25 on average for positions unrelated to the steps; agreement needs a mean of 1/8 or less.\n"
     << "- **Bulk friction and Dahlen's wedge** (C10): `bulk_friction` of the shear box (fig3-shear-box: peak, and "
        "the mean over the last quarter of the strain as the residual), the dry non-cohesive critical taper of "
        "Dahlen (1984) for a flat base (beta = 0) and mu_b = 0.2, compared with the weak-base slope; for mu_b "
        "above the bulk friction there is no critical taper and the slope is compared with atan(bulk friction).\n"
     << "- **Work by mode** (C11): the increments between consecutive metrics rows of `basal_friction_J`, "
        "`internal_friction_J`, `potential_energy_J` (uplift) and `backstop_work_J`, summed by the mode of the "
        "later row over the runs with 0.3 <= mu_b <= 0.8, as shares of the backstop's work.\n";

  // per-run table
  md << "\n## Runs\n\n| run | group | mu_e | mu_b | seed | status | steps | convergence [km] | ANS [m] | slope "
        "(2nd half) [deg] | h0 [m] | exponent p | mode-2 fraction | interlayer ratio | top-10 % share | bulk "
        "friction (peak/resid.) | wall [s] |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  double sum_wall = 0;
  std::map<std::string, double> group_wall;
  for (const auto& r : rs) {
    sum_wall += finite_or(r.wall_s, 0);
    group_wall[r.spec.group] += finite_or(r.wall_s, 0);
    md << "| " << r.spec.run.name << " | " << r.spec.group << " | " << num(r.spec.mu_e, 1) << " | "
       << num(r.spec.mu_b, 1) << " | " << r.spec.seed << " | " << r.status << " | " << r.steps << " | "
       << num(r.convergence_m / 1000, 2) << " | " << num(r.ans_m, 1) << " | " << num(r.slope_late_deg, 1) << " | "
       << num(r.h0_m, 0) << " | " << num(r.height_exponent) << " | " << num(r.mode2_fraction) << " | "
       << num(r.interlayer_ratio) << " | " << num(r.top10_share) << " | " << num(r.bulk_peak, 3) << "/"
       << num(r.bulk_residual, 3) << " | " << num(r.wall_s, 1) << " |\n";
  }
  md << "\n## Wall times\n\nSum of the runs' wall times " << num(sum_wall, 0) << " s (";
  bool first = true;
  for (const auto& [gname, w] : group_wall) {
    md << (first ? "" : ", ") << gname << " " << num(w, 0) << " s";
    first = false;
  }
  md << "); this invocation took " << num(batch_wall_s, 0)
     << " s (runs already finished are skipped and only measured). Load average (1, 5, 15 min) at the start " << load0
     << ", at the end " << load1 << "; " << omp_get_num_procs() << " cores.\n";
  if (!notes.empty()) md << "\n## Discussion\n\n" << notes << "\n";
  return md.str();
}

}  // namespace

int cmd_validate(int argc, char** argv) {
  return guarded("validate", [&] {
    Args a("validate", "[--full | --tiny] [--out DIR] [--report FILE]",
           "Runs reduced-size (default), full-size (--full) or tiny (--tiny, for CI) versions of the paper's\n"
           "experiments, several at once, skipping finished runs and resuming interrupted ones, measures each\n"
           "claim of the paper and writes a Markdown report (docs/VALIDATION.md by default).");
    a.option("full", "", "the paper's full-size presets")
        .option("tiny", "", "a few seconds of tiny runs (for the CI test; numbers meaningless)")
        .option("out", "DIR", "where the runs go (default runs/validate-SIZE)")
        .option("report", "FILE", "the report to write", "docs/VALIDATION.md")
        .option("notes", "FILE",
                "Markdown appended as the report's discussion (default: docs/validation-notes.md "
                "for the reduced size, when it exists)")
        .option("jobs", "J", "runs at once (default: cores; 1 with --full)")
        .option("threads", "T", "engine threads per run (default 1; cores with --full)")
        .option("seeds", "N",
                "ensemble members per mu_b at mu_e = 0.5 (default 3; 1 with --full: the presets as "
                "they are)")
        .option("perturbation", "F", "pack.perturbation of the ensemble members, fraction of R", "0.01")
        .option("steps", "N", "stop every run after N compression steps (to try --full briefly)")
        .option("only", "TEXT", "only the runs whose name contains TEXT (e.g. mue0.5-mub0.5)")
        .option("measure-only", "", "run nothing: measure the runs that have finished, list the others as missing");
    if (!a.parse(argc, argv)) return 0;
    if (a.has("full") && a.has("tiny")) throw UsageError("decm validate: --full and --tiny exclude each other");
    const Size size = a.has("full") ? Size::Full : a.has("tiny") ? Size::Tiny : Size::Reduced;
    const char* size_name = size == Size::Tiny ? "tiny" : size == Size::Full ? "full" : "reduced";
    const std::string out = a.has("out") ? a.get("out") : std::string("runs/validate-") + size_name;
    const int cores = omp_get_num_procs();
    const int jobs = a.has("jobs") ? static_cast<int>(a.get_int("jobs")) : (size == Size::Full ? 1 : cores);
    const int threads = a.has("threads") ? static_cast<int>(a.get_int("threads")) : (size == Size::Full ? cores : 1);
    const int seeds = a.has("seeds") ? static_cast<int>(a.get_int("seeds")) : (size == Size::Full ? 1 : 3);
    const double perturbation = a.get_double("perturbation");
    const std::int64_t steps = a.has("steps") ? a.get_int("steps") : -1;
    if (jobs < 1 || threads < 1 || seeds < 1)
      throw UsageError("decm validate: --jobs, --threads, --seeds must be >= 1");
    if (a.has("steps") && steps < 0) throw UsageError("decm validate: --steps must be >= 0");
    if (!(perturbation > 0 && perturbation <= 0.5))
      throw UsageError("decm validate: --perturbation must be in (0, 0.5]");
    std::string notes_path = a.get("notes");
    if (!a.has("notes") && size == Size::Reduced && fs::exists("docs/validation-notes.md"))
      notes_path = "docs/validation-notes.md";
    std::string notes;
    if (!notes_path.empty()) {
      std::ifstream in(notes_path);
      if (!in) throw UsageError("decm validate: cannot read the notes file " + notes_path);
      std::ostringstream s;
      s << in.rdbuf();
      notes = s.str();
    }
    std::string command = "decm validate";
    for (int k = 0; k < argc; ++k) command += std::string(" ") + argv[k];

    std::vector<Spec> specs = make_specs(size, seeds, perturbation, steps);
    if (a.has("only")) {
      std::erase_if(specs, [&](const Spec& s) { return s.run.name.find(a.get("only")) == std::string::npos; });
      if (specs.empty()) throw UsageError("decm validate: no run's name contains '" + a.get("only") + "'");
    }
    for (auto& s : specs) {
      s.run.preset = resolve_preset(s.run.preset);
      load_preset(s.run.preset, s.run.overrides);  // every configuration checked before any run starts
    }
    const std::string load0 = load_text();
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<BatchRun> batch;
    for (const auto& s : specs) batch.push_back(s.run);
    const bool measure_only = a.has("measure-only");
    const int status = measure_only ? 0 : run_batch(batch, out, jobs, threads, "validate");
    if (status == 130) return 130;
    const double batch_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    std::vector<RunResult> results;
    std::vector<std::string> missing;
    for (std::size_t k = 0; k < specs.size(); ++k) {
      RunResult r;
      r.spec = specs[k];
      r.dir = (fs::path(out) / specs[k].run.name).string();
      const std::string sj = r.dir + "/summary.json";
      r.status = summary_field(sj, "status");
      if (measure_only && r.status != "done" && r.status != "stopped" && r.status != "unstable") {
        missing.push_back(specs[k].run.name);
        continue;
      }
      if (r.status.empty()) throw std::runtime_error(sj + ": missing or without a status");
      r.wall_s = std::atof(summary_field(sj, "wall_s").c_str());
      r.steps = std::atoll(summary_field(sj, "steps").c_str());
      r.elements = std::atoll(summary_field(sj, "elements").c_str());
      r.convergence_m = std::atof(summary_field(sj, "convergence_m").c_str());
      if (batch[k].status == 3) {
        std::fprintf(stderr, "decm validate: %s went unstable; measured up to its last good state\n",
                     specs[k].run.name.c_str());
      }
      const std::string csv = r.dir + "/metrics.csv";
      const Metrics m = read_metrics(csv);
      const RunConfig cfg = read_config(r.dir);
      if (r.spec.group == "shear") {
        measure_shear(r, m, csv);
      } else {
        const auto st = open_stages(r.dir);
        measure_wedge(r, m, csv, *st, cfg);
        if (r.spec.group == "fig17") measure_steps(r, *st, cfg);
      }
      results.push_back(std::move(r));
    }
    const std::string report =
        write_report(results, missing, size, out, batch_wall, load0, load_text(), command, notes);
    if (const auto dir = fs::path(a.get("report")).parent_path(); !dir.empty()) fs::create_directories(dir);
    write_text_file(a.get("report"), report);
    std::printf("%s: %zu runs measured, %.1f s\n", a.get("report").c_str(), results.size(), batch_wall);
    return status;
  });
}

}  // namespace decm::app
