// What one run of the validation measures: from metrics.csv the wedge's slope, height law,
// mode, work by mode and normal faults; from stages.bin the interlayer sliding, the
// localisation and (Fig. 17) the pop-ups; from the shear box its bulk friction.
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "app/validate/validate.h"
#include "engine/fields.h"
#include "engine/validation.h"

namespace decm::app::validate {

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

namespace {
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

// The final ANS, the slope late in the run and the height law h1 ~ c^p.
void measure_shape(RunResult& r, const Metrics& m, const std::string& csv, const RunConfig& cfg) {
  const auto& conv = need(m, "convergence_m", csv);
  const auto& hmax = need(m, "max_height_m", csv);
  const auto& ans = need(m, "ans_m", csv);
  const auto& slope = need(m, "surface_slope_deg", csv);
  const std::size_t rows = m.rows();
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
}

// The mode of each row, the mode-2 fraction and the work done in each mode.
void measure_modes(RunResult& r, const Metrics& m, const std::string& csv) {
  const std::size_t rows = m.rows();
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
}

// Normal faults after a change of mode, and the critical basal friction of eqs (12), (19).
void measure_faults_and_theory(RunResult& r, const Metrics& m, const std::string& csv, const RunConfig& cfg) {
  const auto& conv = need(m, "convergence_m", csv);
  const std::size_t rows = m.rows();
  const double cend = conv.back();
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
}

// Interlayer sliding and localisation, over consecutive intervals of the run's shift
// interval (the paper's 1.8 km, scaled): pairs of neighbours at the start of the interval
// whose initial layers are equal (within a layer) or differ by one (across an interface);
// a pair is broken when its separation changed by more than R/2.
void measure_intervals(RunResult& r, const Metrics& m, const std::string& csv, const StageReader& st,
                       const RunConfig& cfg) {
  const auto& conv = need(m, "convergence_m", csv);
  const auto& toe = need(m, "toe_x_m", csv);
  const double R = cfg.radius_m;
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

}  // namespace

void measure_wedge(RunResult& r, const Metrics& m, const std::string& csv, const StageReader& st,
                   const RunConfig& cfg) {
  for (const char* c : {"convergence_m", "max_height_m", "ans_m", "surface_slope_deg", "toe_x_m"}) need(m, c, csv);
  const std::size_t rows = m.rows();
  if (rows < 3) {  // a run stopped early (--steps): nothing to measure yet
    std::fprintf(stderr, "decm validate: %s: only %zu metrics rows, not measured\n", csv.c_str(), rows);
    return;
  }
  measure_shape(r, m, csv, cfg);
  measure_modes(r, m, csv);
  measure_faults_and_theory(r, m, csv, cfg);
  measure_intervals(r, m, csv, st, cfg);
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

}  // namespace decm::app::validate
