// What one run of a study leaves, measured from its stages.bin, so that runs made by
// other versions of the program (--reference) are measured the same way, with the
// engine's wedge measures (engine/wedge.h: the surface profile of the resting elements,
// the toe-to-crest slope) and neighbour shift (engine/fields.h).
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <stdexcept>

#include "app/accuracy/accuracy.h"
#include "app/batch.h"
#include "app/figure_runs.h"
#include "engine/cell_grid.h"
#include "engine/fields.h"
#include "engine/stages.h"
#include "engine/wedge.h"

namespace decm::app::accuracy {

namespace {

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

// Elements resting on something, as World::metrics() takes them for the surface: two
// contacts or more, an overlap with the base, the left wall or the backstop counting as
// one. A stage keeps no contact list, so the contacts are found again from the stored
// positions: centres closer than the sum of the radii.
std::vector<std::uint8_t> resting(const Frame& f, double backstop_x_m) {
  const std::size_t n = f.size();
  std::vector<int> touching(n, 0);
  float rmax = 0;
  for (float r : f.r) rmax = std::max(rmax, r);
  for_each_close_pair(
      std::span<const float>(f.x), std::span<const float>(f.y), 2.0 * rmax,
      [&](std::size_t i, std::size_t j) { return double(f.r[i]) + f.r[j]; },
      [&](std::size_t i, std::size_t j, double) { ++touching[i], ++touching[j]; });
  std::vector<std::uint8_t> out(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const double r = f.r[k];
    touching[k] += (f.y[k] < r) + (f.x[k] < r) + (backstop_x_m - f.x[k] < r);
    out[k] = touching[k] >= 2;
  }
  return out;
}

double num(const std::string& s) { return s.empty() ? kNaN : std::atof(s.c_str()); }

}  // namespace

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
  const auto pairs = find_neighbours(hd.x0, hd.y0, hd.r);
  for (std::size_t k = 0; k < r.count(); ++k) {
    const Frame f = r.read(k);
    if (f.settling) continue;
    const double xb = f.backstop_x_m > 0 ? f.backstop_x_m : f.length0_m;
    const std::vector<double> x(f.x.begin(), f.x.end()), y(f.y.begin(), f.y.end()), rr(f.r.begin(), f.r.end());
    SurfaceProfile prof = surface_profile(x, y, rr, resting(f, xb), xb, R);
    m.conv.push_back(f.convergence_m);
    m.height.push_back(*std::max_element(prof.top_m.begin(), prof.top_m.end()));
    m.ans.push_back(average_neighbour_shift(pairs, f.x, f.y));
    if (k + 1 == r.count()) {
      m.slope_deg = wedge_shape(prof, m.h0, R, xb).alpha_deg;
      m.profile = std::move(prof.top_m);
    }
  }
  m.ok = !m.conv.empty();
  return m;
}

}  // namespace decm::app::accuracy
