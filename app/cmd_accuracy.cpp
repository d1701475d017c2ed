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
// profile (highest resting element top in columns 2R wide) and its slope (least
// squares from the toe to the crest, as World::metrics() does). Settling (base force
// over weight, largest overlap) from the first row of metrics.csv.
#include <toml++/toml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <numbers>
#include <sstream>
#include <tuple>

#include "app/batch.h"
#include "app/cli.h"
#include "app/commands.h"
#include "app/figure_runs.h"
#include "app/plot.h"
#include "engine/cell_grid.h"
#include "engine/fields.h"
#include "engine/packing.h"
#include "engine/preset.h"
#include "engine/toml_file.h"
#include "engine/world.h"
#include "render/headless.h"

namespace decm::app {

namespace {
namespace fs = std::filesystem;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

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

// What one run leaves, measured.
struct Member {
  bool ok = false;
  std::string status;
  double wall_s = kNaN, element_steps = kNaN, steps = kNaN, base_over_weight = kNaN, max_overlap = kNaN;
  std::vector<double> conv, height, ans;  // per stage [m]
  std::vector<double> profile;            // final surface, per column [m]
  double slope_deg = kNaN, h0 = kNaN;
  // from metrics.csv: the fraction of the rows with a mode (1 or 2) that are in mode 2,
  // and the medians of the quasi-static measures over the rows after the first h0 (NaN
  // for runs of versions without them)
  double mode2_fraction = kNaN, ke_ratio = kNaN, fluct_ke_ratio = kNaN, inertial_number = kNaN;
};

double median_after(const Metrics& mc, const char* name, double from_m) {
  const auto* col = mc.column(name);
  const auto* conv = mc.column("convergence_m");
  if (!col || !conv) return kNaN;
  std::vector<double> v;
  for (std::size_t k = 0; k < col->size(); ++k)
    if ((*conv)[k] > from_m && std::isfinite((*col)[k])) v.push_back((*col)[k]);
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t h = v.size() / 2;
  return v.size() % 2 ? v[h] : 0.5 * (v[h - 1] + v[h]);
}

// Surface of the resting elements (two contacts or more, walls included: an overlap,
// as World::metrics() counts them) in columns `col` wide from x = 0 to the backstop.
// On a run of this program it gives metrics.csv's final max_height_m and
// surface_slope_deg (checked: 2466.37 m and 12.7233 deg on the reduced Table 1 pack).
std::vector<double> surface(const Frame& f, double col, double& max_height) {
  const std::size_t n = f.size();
  std::vector<int> touching(n, 0);
  float rmax = 0;
  for (float r : f.r) rmax = std::max(rmax, r);
  for_each_close_pair(
      std::span<const float>(f.x), std::span<const float>(f.y), 2.0 * rmax,
      [&](std::size_t i, std::size_t j) { return double(f.r[i]) + f.r[j]; },
      [&](std::size_t i, std::size_t j, double) { ++touching[i], ++touching[j]; });
  const double xb = f.backstop_x_m > 0 ? f.backstop_x_m : f.length0_m;
  const auto ncol = static_cast<std::size_t>(std::max(1.0, std::ceil(xb / col)));
  std::vector<double> h(ncol, 0.0);
  max_height = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double r = f.r[k];
    touching[k] += (f.y[k] < r) + (f.x[k] < r) + (xb - f.x[k] < r);
    if (f.x[k] < 0 || f.x[k] >= xb || touching[k] < 2) continue;
    const auto c = std::min(ncol - 1, static_cast<std::size_t>(f.x[k] / col));
    h[c] = std::max(h[c], double(f.y[k]) + f.r[k]);
    max_height = std::max(max_height, double(f.y[k]) + f.r[k]);
  }
  return h;
}

// Slope of the wedge as World::metrics() takes it: from the toe (leftmost column of
// the raised region joined to the crest, above h0 + R) to the crest, least squares.
double slope_deg(const std::vector<double>& h, double col, double raised) {
  const std::size_t ncol = h.size();
  std::size_t crest = ncol - 1;
  for (std::size_t c = 0; c < ncol; ++c)
    if (h[c] > h[crest]) crest = c;
  if (!(h[crest] > raised)) return 0.0;
  std::size_t toe = crest;
  while (toe > 0 && h[toe - 1] > raised) --toe;
  if (crest < toe + 3) return 0.0;
  double sx = 0, sy = 0, sxx = 0, sxy = 0, cnt = 0;
  for (std::size_t c = toe; c <= crest; ++c) {
    const double xc = (c + 0.5) * col;
    sx += xc, sy += h[c], sxx += xc * xc, sxy += xc * h[c], cnt += 1;
  }
  const double s = (cnt * sxy - sx * sy) / (cnt * sxx - sx * sx);
  return std::atan(std::abs(s)) * 180.0 / std::numbers::pi;
}

double num(const std::string& s) { return s.empty() ? kNaN : std::atof(s.c_str()); }

Member measure(const std::string& dir) {
  Member m;
  const std::string summary = dir + "/summary.json";
  m.status = summary_field(summary, "status");
  if (m.status != "done") return m;
  m.wall_s = num(summary_field(summary, "wall_s"));
  const double n = num(summary_field(summary, "elements"));
  m.steps = num(summary_field(summary, "total_steps"));
  m.element_steps = n * (m.steps + num(summary_field(summary, "settle_steps")));
  const Metrics mc = read_metrics(dir + "/metrics.csv");
  if (const auto* b = mc.column("base_force_N"), *w = mc.column("weight_N"); b && w && !b->empty())
    m.base_over_weight = (*b)[0] / (*w)[0];
  if (const auto* o = mc.column("max_overlap_ratio"); o && !o->empty()) m.max_overlap = (*o)[0];
  if (const auto* md = mc.column("mode")) {
    double n2 = 0, nd = 0;
    for (const double v : *md)
      if (v == 1 || v == 2) nd += 1, n2 += v == 2;
    if (nd > 0) m.mode2_fraction = n2 / nd;
  }
  if (const auto* h0 = mc.column("h0_m"); h0 && !h0->empty()) {
    m.ke_ratio = median_after(mc, "ke_ratio", (*h0)[0]);
    m.fluct_ke_ratio = median_after(mc, "fluct_ke_ratio", (*h0)[0]);
    m.inertial_number = median_after(mc, "inertial_number", (*h0)[0]);
  }

  StageReader r(dir + "/stages.bin");
  if (r.count() == 0) throw std::runtime_error(dir + "/stages.bin: no stages");
  const auto& hd = r.header();
  m.h0 = hd.height0_m;
  // columns 2R wide with the preset's R (as World::metrics() has them), the largest
  // radius if the run has no config.toml
  float rmax = 0;
  for (float x : hd.r) rmax = std::max(rmax, x);
  double R = rmax;
  try {
    R = toml::parse_file(dir + "/config.toml")["pack"]["radius_m"].value_or(R);
  } catch (const std::exception&) {
  }
  const double col = 2.0 * R;
  const auto pairs = find_neighbours(hd.x0, hd.y0, hd.r);
  for (std::size_t k = 0; k < r.count(); ++k) {
    const Frame f = r.read(k);
    if (f.settling) continue;
    double hmax = 0;
    auto prof = surface(f, col, hmax);
    m.conv.push_back(f.convergence_m);
    m.height.push_back(hmax);
    m.ans.push_back(average_neighbour_shift(pairs, f.x, f.y));
    if (k + 1 == r.count()) {
      m.slope_deg = slope_deg(prof, col, m.h0 + R);
      m.profile = std::move(prof);
    }
  }
  m.ok = !m.conv.empty();
  return m;
}

double interpolate_at(const std::vector<double>& xs, const std::vector<double>& ys, double x) {
  if (xs.empty()) return kNaN;
  if (x <= xs.front()) return x == xs.front() ? ys.front() : kNaN;
  for (std::size_t k = 1; k < xs.size(); ++k)
    if (x <= xs[k]) {
      const double t = (x - xs[k - 1]) / (xs[k] - xs[k - 1]);
      return ys[k - 1] + t * (ys[k] - ys[k - 1]);
    }
  return std::abs(x - xs.back()) < 1e-6 * std::max(1.0, x) ? ys.back() : kNaN;
}

// The reference ensemble's mean, on the convergences of its first member's stages.
struct Mean {
  std::vector<double> conv, height, ans, profile;
  double slope_deg = 0, h0 = 0;
};

Mean mean_of(const std::vector<const Member*>& ms) {
  Mean a;
  a.conv = ms.front()->conv;
  double last = a.conv.back();
  std::size_t ncol = ms.front()->profile.size();
  for (const auto* m : ms) last = std::min(last, m->conv.back()), ncol = std::min(ncol, m->profile.size());
  while (!a.conv.empty() && a.conv.back() > last + 1e-6) a.conv.pop_back();
  a.height.assign(a.conv.size(), 0.0);
  a.ans.assign(a.conv.size(), 0.0);
  a.profile.assign(ncol, 0.0);
  const double w = 1.0 / double(ms.size());
  for (const auto* m : ms) {
    for (std::size_t k = 0; k < a.conv.size(); ++k) {
      a.height[k] += w * interpolate_at(m->conv, m->height, a.conv[k]);
      a.ans[k] += w * interpolate_at(m->conv, m->ans, a.conv[k]);
    }
    for (std::size_t c = 0; c < ncol; ++c) a.profile[c] += w * m->profile[c];
    a.slope_deg += w * m->slope_deg;
    a.h0 += w * m->h0;
  }
  return a;
}

// One member against the mean: RMS over convergence relative to the RMS of the mean
// (height, ANS), RMS over columns / h0 (profile), difference (slope) [deg].
struct Errors {
  double height = kNaN, ans = kNaN, profile = kNaN, slope = kNaN;
};

Errors errors_of(const Member& m, const Mean& a) {
  auto rel = [&](const std::vector<double>& ys, const std::vector<double>& ref) {
    double d2 = 0, r2 = 0;
    int cnt = 0;
    for (std::size_t k = 0; k < a.conv.size(); ++k) {
      const double y = interpolate_at(m.conv, ys, a.conv[k]);
      if (!std::isfinite(y)) continue;
      d2 += (y - ref[k]) * (y - ref[k]), r2 += ref[k] * ref[k], ++cnt;
    }
    return cnt > 0 && r2 > 0 ? std::sqrt(d2 / r2) : kNaN;
  };
  Errors e;
  e.height = rel(m.height, a.height);
  e.ans = rel(m.ans, a.ans);
  double p2 = 0;
  const std::size_t nc = std::min(m.profile.size(), a.profile.size());
  for (std::size_t c = 0; c < nc; ++c) p2 += (m.profile[c] - a.profile[c]) * (m.profile[c] - a.profile[c]);
  e.profile = nc > 0 ? std::sqrt(p2 / double(nc)) / a.h0 : kNaN;
  e.slope = std::abs(m.slope_deg - a.slope_deg);
  return e;
}

// RMS over members of each error.
Errors rms(const std::vector<Errors>& es) {
  Errors s{0, 0, 0, 0};
  for (const auto& e : es)
    s.height += e.height * e.height, s.ans += e.ans * e.ans, s.profile += e.profile * e.profile,
        s.slope += e.slope * e.slope;
  const double n = double(es.size());
  return es.empty()
             ? Errors{}
             : Errors{std::sqrt(s.height / n), std::sqrt(s.ans / n), std::sqrt(s.profile / n), std::sqrt(s.slope / n)};
}

// Mean and standard deviation (n - 1) of a scalar over members, NaN values left out.
struct Scalar {
  double mean = kNaN, sd = kNaN, n = 0;
};
template <class F>
Scalar scalar_of(const std::vector<const Member*>& ms, F&& f) {
  Scalar r;
  double s = 0, s2 = 0;
  for (const auto* m : ms)
    if (const double v = f(*m); std::isfinite(v)) s += v, s2 += v * v, r.n += 1;
  if (r.n > 0) r.mean = s / r.n;
  if (r.n > 1) r.sd = std::sqrt(std::max(0.0, (s2 - s * s / r.n) / (r.n - 1)));
  return r;
}

// One ensemble against another (`other`, e.g. the next slower speed): the bias (its
// mean measured as a member against the other's mean, and the difference of the mode-2
// fractions), one member's standard deviation in the other ensemble, and the part of the
// bias that chaos alone leaves, sqrt(sd_own^2 / N_own + sd_other^2 / N_other). Within:
// every bias at most the other's sd (the rule of docs/PERFORMANCE.md, "Speed against
// error"); resolved: a bias larger than twice its noise.
struct Comparison {
  Errors bias, sd, noise;
  double mode2_bias = kNaN, mode2_sd = kNaN, mode2_noise = kNaN;
  bool within = false;
};
Comparison compare(const std::vector<const Member*>& own, const std::vector<const Member*>& other) {
  Comparison c;
  if (own.empty() || other.size() < 2) return c;
  const auto sd_about = [](const std::vector<const Member*>& ms, const Mean& mean) {
    std::vector<Errors> dev;
    for (const auto* m : ms) dev.push_back(errors_of(*m, mean));
    const Errors r = rms(dev);
    const double n = double(ms.size()), f = n > 1 ? std::sqrt(n / (n - 1)) : kNaN;
    return Errors{r.height * f, r.ans * f, r.profile * f, r.slope * f};
  };
  const Mean other_mean = mean_of(other), own_mean = mean_of(own);
  Member as_member;
  as_member.conv = own_mean.conv, as_member.height = own_mean.height, as_member.ans = own_mean.ans;
  as_member.profile = own_mean.profile, as_member.slope_deg = own_mean.slope_deg;
  c.bias = errors_of(as_member, other_mean);
  c.sd = sd_about(other, other_mean);
  const Errors own_sd = own.size() > 1 ? sd_about(own, own_mean) : Errors{};
  const double no = double(own.size()), nr = double(other.size());
  const auto nz = [&](double u, double v) { return std::sqrt(u * u / no + v * v / nr); };
  c.noise = Errors{nz(own_sd.height, c.sd.height), nz(own_sd.ans, c.sd.ans), nz(own_sd.profile, c.sd.profile),
                   nz(own_sd.slope, c.sd.slope)};
  const Scalar m2o = scalar_of(own, [](const Member& m) { return m.mode2_fraction; });
  const Scalar m2r = scalar_of(other, [](const Member& m) { return m.mode2_fraction; });
  c.mode2_bias = std::abs(m2o.mean - m2r.mean);
  c.mode2_sd = m2r.sd;
  c.mode2_noise = std::sqrt((std::isfinite(m2o.sd) ? m2o.sd * m2o.sd / m2o.n : 0.0) + m2r.sd * m2r.sd / m2r.n);
  c.within = c.bias.height <= c.sd.height && c.bias.ans <= c.sd.ans && c.bias.profile <= c.sd.profile &&
             c.bias.slope <= c.sd.slope && !(c.mode2_bias > c.mode2_sd);
  return c;
}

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

// The speed-against-error chart of one or more speed_error.csv tables (the table this
// command writes; say, a time-step study and a backstop-speed study): one column of
// markers per setting at its cost, the compression steps per run (the wall time at any
// one rate, free of the load the runs shared a machine with), the four measures' bias
// over one reference member's sd (or, with one reference run, the reference's error over
// the setting's own spread), each column labelled with its setting.
Chart speed_error_chart(const std::vector<std::string>& csv_texts, const std::string& title) {
  Chart chart;
  chart.title = title;
  chart.x_label = "compression steps per run (the cost: wall time = steps / rate)";
  chart.y_label = "bias / one reference member's spread";
  chart.log_x = true;
  const char* names[] = {"max height", "ANS", "final surface", "final slope"};
  for (const char* n : names) chart.series.push_back(Series{n, {}, {}, true});
  double xmin = std::numeric_limits<double>::infinity(), xmax = 0;
  for (const std::string& csv_text : csv_texts) {
    std::istringstream in(csv_text);
    std::string line;
    std::vector<std::string> head;
    if (std::getline(in, line)) head = split_csv_line(line);
    const auto col = [&](const char* name) {
      const auto it = std::find(head.begin(), head.end(), name);
      if (it == head.end()) throw std::runtime_error(std::string("speed_error.csv: no column ") + name);
      return static_cast<std::size_t>(it - head.begin());
    };
    const std::size_t c_setting = col("setting"), c_steps = col("steps"), c_done = col("finished");
    const char* bias[] = {"height_bias", "ans_bias", "profile_bias", "slope_bias_deg"};
    const char* sd[] = {"height_sd", "ans_sd", "profile_sd", "slope_sd_deg"};
    const char* err[] = {"ref_err_height", "ref_err_ans", "ref_err_profile", "ref_err_slope_deg"};
    const char* own[] = {"own_spread_height", "own_spread_ans", "own_spread_profile", "own_spread_slope_deg"};
    const auto num = [](const std::vector<std::string>& f, std::size_t c) {
      return c < f.size() && !f[c].empty() ? std::strtod(f[c].c_str(), nullptr) : kNaN;
    };
    while (std::getline(in, line)) {
      const auto f = split_csv_line(line);
      if (f.size() <= c_setting || f[c_setting] == "reference" || !(num(f, c_done) > 0)) continue;
      const double x = num(f, c_steps);
      if (!(x > 0)) continue;
      xmin = std::min(xmin, x), xmax = std::max(xmax, x);
      // with one reference run there is no reference sd: the reference's distance from
      // this setting's mean over the setting's own spread
      const bool one_ref = !std::isfinite(num(f, col(sd[0])));
      if (one_ref) chart.y_label = "reference's error / the setting's own spread";
      double top = 0;
      for (int k = 0; k < 4; ++k) {
        const double y =
            one_ref ? num(f, col(err[k])) / num(f, col(own[k])) : num(f, col(bias[k])) / num(f, col(sd[k]));
        chart.series[static_cast<std::size_t>(k)].x.insert(chart.series[static_cast<std::size_t>(k)].x.end(), {x, kNaN});
        chart.series[static_cast<std::size_t>(k)].y.insert(chart.series[static_cast<std::size_t>(k)].y.end(), {y, kNaN});
        if (std::isfinite(y)) top = std::max(top, y);
      }
      // "verlet_dtx33_v2" -> "verlet dt x33, v x2"; a setting named in its study keeps its name
      const std::string label = f[c_setting];
      std::string text;
      if (label.rfind("verlet_", 0) == 0 || label.rfind("paper_", 0) == 0) {
        std::istringstream parts(label);
        for (std::string part; std::getline(parts, part, '_');) {
          if (part.rfind("dt", 0) == 0)
            text += " dt " + part.substr(2);
          else if (part.rfind("v", 0) == 0 && part != "verlet")
            text += part == "v1" ? "" : ", v x" + part.substr(1);
          else
            text += part;
        }
      } else {
        text = label;
      }
      chart.notes.push_back(Note{x, top, text});
    }
  }
  if (xmax > 0) chart.series.push_back(Series{"within the spread below 1", {xmin, xmax}, {1.0, 1.0}, false});
  return chart;
}

void write_chart_png(const Chart& chart, const std::string& png) {
  render::FrameWriter fw(1200, 800);
  draw_chart(fw.renderer(), chart, 1200, 800);
  if (!render::write_png(png, 1200, 800, fw.context().read_rgba_top_down()))
    throw std::runtime_error(png + ": cannot write PNG");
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
        .option("plot", "CSV", "only draw DIR/speed_error.png from a speed_error.csv (its runs may be gone); "
                               "repeatable: one chart of several studies");
    if (!a.parse(argc, argv)) return 0;
    if (!a.has("out")) throw UsageError("decm accuracy: --out DIR is required");
    const std::string file = a.pos(0), out = a.get("out");
    const toml::table t = parse_toml_file(file, "study file");
    auto line = [](const toml::node& n) { return static_cast<int>(n.source().begin.line); };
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
        if (kk != "integrator" && kk != "dt_over_limit" && kk != "dt_factor" && kk != "speed_factor" &&
            kk != "seeds" && kk != "against" && kk != "set" && kk != "name")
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
    // the base preset's time step, stability limit and backstop speed
    const Config base = load_preset(preset, fixed);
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
    const double dt0 = probe.dt_s(), v0 = probe.speed_m_s();
    // a setting's dt_over_limit is a fraction of its own integrator's limit for this pack
    const auto limit_of = [&base](const std::string& integrator) {
      Config c = base;
      c.time.integrator = integrator;
      return stability_limit_s(c);
    };
    std::vector<BatchRun> runs;
    std::vector<double> costs;  // of each run, in steps per unit of the base preset's
    for (auto& s : settings) {
      const double limit_s = limit_of(s.integrator);
      if (s.dt_factor > 0) s.dt_over_limit = s.dt_factor * dt0 / limit_s;
      const double ratio = s.dt_factor > 0 ? s.dt_factor : s.dt_over_limit * limit_s / dt0;  // dt / dt0
      for (const auto seed : s.seeds) {
        BatchRun r;
        r.preset = preset;
        r.name = (s.reference ? "reference_" : "") + s.label() + "_s" + std::to_string(seed);
        r.overrides = fixed;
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
        mine.push_back("pack.perturbation=" + g(perturbation));
        mine.push_back("pack.seed=" + std::to_string(seed));
        for (const std::string& o : mine) r.overrides.push_back(o);
        r.overrides.insert(r.overrides.end(), s.set.begin(), s.set.end());
        load_preset(preset, r.overrides);  // every configuration is checked before any run starts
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
    for (const auto& d : a.all("reference")) {
      if (summary_field(d + "/summary.json", "status") != "done")
        throw UsageError("decm accuracy: --reference " + d + " is not a finished run");
      settings.front().dirs.push_back(d);
    }
    const auto t0 = std::chrono::steady_clock::now();
    // a run that went unstable is measured as such; only an interruption stops here
    if (!a.has("no-run") && run_batch(runs, out, jobs, threads, "accuracy") == 130) return 130;
    fs::create_directories(out);

    // measure: the reference ensemble first
    std::vector<std::vector<Member>> members(settings.size());
    for (std::size_t s = 0; s < settings.size(); ++s)
      for (const auto& d : settings[s].dirs) members[s].push_back(measure(d));
    std::vector<const Member*> refs;
    for (const auto& m : members[0])
      if (m.ok) refs.push_back(&m);
    if (refs.empty()) throw std::runtime_error("decm accuracy: no finished reference run");
    const Mean mean = mean_of(refs);
    std::vector<Errors> ref_dev;
    for (const auto* m : refs) ref_dev.push_back(errors_of(*m, mean));
    // A member's deviation from its own ensemble's mean is on average smaller, by
    // sqrt((N-1)/N), than an independent member's, and an independent member's
    // distance from an N-member mean is larger, by sqrt((N+1)/N), than the member
    // spread: the spread a setting's error is held against is the reference members'
    // RMS deviation times sqrt((N+1)/(N-1)). Undefined for one member.
    auto spread_of = [](const std::vector<Errors>& dev) {
      const double n = double(dev.size()), f = n > 1 ? std::sqrt((n + 1) / (n - 1)) : kNaN;
      const Errors r = rms(dev);
      return Errors{r.height * f, r.ans * f, r.profile * f, r.slope * f};
    };
    const double nref = double(refs.size());
    const Errors spread = spread_of(ref_dev);
    // One member's standard deviation about the ensemble's mean (the sample's, N - 1).
    auto sd_of = [](const std::vector<Errors>& dev) {
      const double n = double(dev.size()), f = n > 1 ? std::sqrt(n / (n - 1)) : kNaN;
      const Errors r = rms(dev);
      return Errors{r.height * f, r.ans * f, r.profile * f, r.slope * f};
    };
    const Errors ref_sd = sd_of(ref_dev);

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
      const Setting& st = settings[s];
      std::vector<Errors> es;
      double wall = 0, esteps = 0, steps = 0, bw = 0, ov = 0, fh = 0, fa = 0, fs = 0;
      int done = 0;
      for (const auto& m : members[s])
        if (m.ok) {
          es.push_back(errors_of(m, mean));
          wall += m.wall_s, esteps += m.element_steps, steps += m.steps, bw += m.base_over_weight, ov += m.max_overlap;
          fh += m.height.back(), fa += m.ans.back(), fs += m.slope_deg;
          ++done;
        }
      const double d = done > 0 ? 1.0 / done : kNaN;
      const Errors e = rms(es);
      // The old rule, every member's RMS error within the spread: a setting that gives the
      // reference's answer passes it on each measure only about half the time (its members'
      // error is on average the spread itself), so it is kept as information only.
      const bool members_within = done == int(members[s].size()) && done > 0 && nref > 1 && e.height <= spread.height &&
                                  e.ans <= spread.ans && e.profile <= spread.profile && e.slope <= spread.slope;
      // The other way round, which needs one reference run only: the reference members
      // against this setting's own mean, held against this setting's own spread.
      std::vector<const Member*> own;
      for (const auto& m : members[s])
        if (m.ok) own.push_back(&m);
      Errors own_spread, ref_err, bias, noise;
      bool ref_within = false;
      if (!own.empty()) {
        // The bias: this setting's ensemble mean measured as a member against the
        // reference's mean. Chaos alone leaves sqrt(sd^2/N + sd_ref^2/N_ref) of it (noise).
        const Mean own_mean = mean_of(own);
        Member as_member;
        as_member.conv = own_mean.conv, as_member.height = own_mean.height, as_member.ans = own_mean.ans;
        as_member.profile = own_mean.profile, as_member.slope_deg = own_mean.slope_deg;
        bias = errors_of(as_member, mean);
        std::vector<Errors> dev, rv;
        for (const auto* m : own) dev.push_back(errors_of(*m, own_mean));
        for (const auto* m : refs) rv.push_back(errors_of(*m, own_mean));
        if (own.size() > 1) {
          own_spread = spread_of(dev);
          ref_err = rms(rv);
          ref_within = done == int(members[s].size()) && ref_err.height <= own_spread.height &&
                       ref_err.ans <= own_spread.ans && ref_err.profile <= own_spread.profile &&
                       ref_err.slope <= own_spread.slope;
          const Errors sd = sd_of(dev);
          const double ns = double(own.size());
          auto nz = [&](double u, double v) { return std::sqrt(u * u / ns + v * v / nref); };
          noise = Errors{nz(sd.height, ref_sd.height), nz(sd.ans, ref_sd.ans), nz(sd.profile, ref_sd.profile),
                         nz(sd.slope, ref_sd.slope)};
        }
      }
      const bool within = done == int(members[s].size()) && done > 0 && nref > 1 && bias.height <= ref_sd.height &&
                          bias.ans <= ref_sd.ans && bias.profile <= ref_sd.profile && bias.slope <= ref_sd.slope;
      bool unstable = false;
      for (const auto& m : members[s]) unstable |= m.status == "unstable";
      const double dt = st.dt_over_limit * limit_of(st.integrator);
      csv << (st.reference ? "reference" : st.label()) << ',' << st.integrator << ',' << g(st.dt_over_limit) << ','
          << g(dt) << ',' << g(v0 * st.speed_factor) << ',' << g(v0 * st.speed_factor * dt) << ',' << members[s].size()
          << ',' << done << ',' << g(steps * d) << ',' << g(esteps * d) << ',' << g(wall * d) << ',' << g(bw * d) << ','
          << g(ov * d) << ',' << g(fh * d) << ',' << g(fa * d) << ',' << g(fs * d) << ',' << g(e.height) << ','
          << g(spread.height) << ',' << g(e.ans) << ',' << g(spread.ans) << ',' << g(e.profile) << ','
          << g(spread.profile) << ',' << g(e.slope) << ',' << g(spread.slope) << ','
          << (st.reference ? "reference"
              : unstable   ? "unstable"
              : nref < 2   ? "no spread"
              : within     ? "yes"
                           : "no")
          << ',' << g(ref_err.height) << ',' << g(own_spread.height) << ',' << g(ref_err.ans) << ','
          << g(own_spread.ans) << ',' << g(ref_err.profile) << ',' << g(own_spread.profile) << ',' << g(ref_err.slope)
          << ',' << g(own_spread.slope) << ','
          << (st.reference || own.size() < 2 ? ""
              : unstable                     ? "unstable"
              : ref_within                   ? "yes"
                                             : "no")
          << ',' << g(bias.height) << ',' << g(ref_sd.height) << ',' << g(noise.height) << ',' << g(bias.ans) << ','
          << g(ref_sd.ans) << ',' << g(noise.ans) << ',' << g(bias.profile) << ',' << g(ref_sd.profile) << ','
          << g(noise.profile) << ',' << g(bias.slope) << ',' << g(ref_sd.slope) << ',' << g(noise.slope) << ','
          << (st.reference     ? ""
              : members_within ? "yes"
                               : "no");
      // the spread of the final values, the mode and how quasi-static the members were
      const auto se = [](const Scalar& x) { return x.n > 1 ? x.sd / std::sqrt(x.n) : kNaN; };
      const Scalar sh = scalar_of(own, [](const Member& m) { return m.height.back(); });
      const Scalar sa = scalar_of(own, [](const Member& m) { return m.ans.back(); });
      const Scalar ss = scalar_of(own, [](const Member& m) { return m.slope_deg; });
      csv << ',' << g(se(sh)) << ',' << g(se(sa)) << ',' << g(se(ss));
      for (double Member::*field : {&Member::mode2_fraction, &Member::ke_ratio, &Member::fluct_ke_ratio,
                                    &Member::inertial_number}) {
        const Scalar x = scalar_of(own, [field](const Member& m) { return m.*field; });
        csv << ',' << g(x.mean) << ',' << g(se(x));
      }
      // against the setting it names (the next slower speed, say)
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
      csv << '\n';
    }
    write_text_file((fs::path(out) / "speed_error.csv").string(), csv.str());
    write_chart_png(speed_error_chart({csv.str()}, title), (fs::path(out) / "speed_error.png").string());

    // the analytic contact check: one two-disc impact per integrator and time step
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
           << g(r.restitution_exact) << ',' << g(r.restitution / r.restitution_exact - 1) << ',' << g(r.duration_s)
           << ',' << g(r.duration_exact_s) << ',' << g(r.duration_s / r.duration_exact_s - 1) << '\n';
      }
    write_text_file((fs::path(out) / "contact_error.csv").string(), ic.str());
    std::printf("%s/speed_error.csv, speed_error.png, contact_error.csv: %zu runs in %.1f s\n", out.c_str(),
                runs.size(), std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    return 0;
  });
}

}  // namespace decm::app
