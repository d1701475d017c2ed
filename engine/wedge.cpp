#include "engine/wedge.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace decm {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = std::numbers::pi / 180.0;

std::size_t columns_to(double backstop_x_m, double col) {
  return static_cast<std::size_t>(std::max(1.0, std::ceil(backstop_x_m / col)));
}
}  // namespace

SurfaceProfile surface_profile(std::span<const double> x, std::span<const double> y, std::span<const double> r,
                               std::span<const std::uint8_t> resting, double backstop_x_m, double R) {
  SurfaceProfile p;
  p.column_m = 2.0 * R;
  const std::size_t ncol = columns_to(backstop_x_m, p.column_m);
  p.top_m.assign(ncol, 0.0);
  for (std::size_t k = 0; k < x.size(); ++k) {
    if (x[k] < 0 || x[k] >= backstop_x_m || (!resting.empty() && !resting[k])) continue;
    const auto c = std::min(ncol - 1, static_cast<std::size_t>(x[k] / p.column_m));
    p.top_m[c] = std::max(p.top_m[c], y[k] + r[k]);
  }
  return p;
}

WedgeShape wedge_shape(const SurfaceProfile& p, double h0_m, double R, double backstop_x_m) {
  WedgeShape w;
  w.h0_m = h0_m;
  const auto& h = p.top_m;
  const std::size_t ncol = h.size();
  w.toe_x_m = backstop_x_m;
  if (ncol == 0) return w;
  // a rise of more than a radius above the pack's height: a disc resting on the flat
  // pack's surface stands R above its neighbours only if it sits on top of them
  const double raised = h0_m + R;
  std::size_t crest = ncol - 1;
  for (std::size_t c = 0; c < ncol; ++c)
    if (h[c] > h[crest]) crest = c;
  w.crest_x_m = p.column_x(crest);
  w.h1_m = std::max(0.0, h[crest] - h0_m);
  if (!(h[ncol - 1] > raised || h[crest] > raised)) return w;
  w.exists = true;
  std::size_t toe = crest;
  while (toe > 0 && h[toe - 1] > raised) --toe;
  w.toe_x_m = static_cast<double>(toe) * p.column_m;
  if (toe < crest && crest - toe >= 3) {
    double sx = 0, sy = 0, sxx = 0, sxy = 0, cnt = 0;
    for (std::size_t c = toe; c <= crest; ++c) {
      const double xc = p.column_x(c);
      sx += xc;
      sy += h[c];
      sxx += xc * xc;
      sxy += xc * h[c];
      cnt += 1;
    }
    const double slope = (cnt * sxy - sx * sy) / (cnt * sxx - sx * sx);
    w.alpha_deg = std::atan(std::abs(slope)) / kDeg;
  }
  return w;
}

GrowthMode growth_mode(std::span<const double> x, std::span<const double> uplift, std::span<const double> r,
                       double toe_x_m, double backstop_x_m, double h0_m, double R, double interval_convergence_m) {
  GrowthMode g;
  g.x_t_m = std::max(0.0, backstop_x_m - toe_x_m);
  g.expected_area_m2 = h0_m * interval_convergence_m;
  const std::size_t n = std::min({x.size(), uplift.size(), r.size()});
  if (n == 0 || !(interval_convergence_m > 0) || !(h0_m > 0) || !(R > 0)) return g;
  const double u_min = 0.25 * R;
  const double col = 2.0 * R;
  // columns from the leftmost element (a pop-up may sit at the left wall, x ~ 0) to the
  // backstop
  double x_lo = 0;
  for (std::size_t k = 0; k < n; ++k) x_lo = std::min(x_lo, x[k]);
  const double x_hi = std::max(backstop_x_m, x_lo + col);
  const auto ncol = static_cast<std::size_t>(std::ceil((x_hi - x_lo) / col));
  std::vector<double> sum_au(ncol, 0.0), sum_a(ncol, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const auto c = std::min(ncol - 1, static_cast<std::size_t>(std::max(0.0, (x[k] - x_lo) / col)));
    const double a = std::numbers::pi * r[k] * r[k];
    sum_a[c] += a;
    if (uplift[k] > u_min) sum_au[c] += a * uplift[k];
  }
  double area = 0, moment = 0;
  std::vector<double> U(ncol, 0.0);
  for (std::size_t c = 0; c < ncol; ++c) {
    if (sum_a[c] <= 0) continue;
    U[c] = sum_au[c] / sum_a[c];
    area += U[c] * col;
    moment += U[c] * col * (x_lo + (static_cast<double>(c) + 0.5) * col);
  }
  g.uplift_area_m2 = area;
  if (!(area >= 0.25 * g.expected_area_m2) || area <= 0) return g;
  g.uplift_x_m = moment / area;
  // x where a fraction q of the uplifted area lies further left
  const auto quantile_x = [&](double q) {
    double cum = 0;
    for (std::size_t c = 0; c < ncol; ++c) {
      const double next = cum + U[c] * col;
      if (next >= q * area && U[c] > 0) {
        const double f = (q * area - cum) / (U[c] * col);  // within the column
        return x_lo + (static_cast<double>(c) + std::clamp(f, 0.0, 1.0)) * col;
      }
      cum = next;
    }
    return x_hi;
  };
  const double x10 = quantile_x(0.10), x90 = quantile_x(0.90);
  g.x_w_m = std::max(0.0, backstop_x_m - x10);
  g.x_t_m = std::max(0.0, (backstop_x_m - toe_x_m) - g.x_w_m);
  if (g.uplift_x_m < toe_x_m + h0_m)
    g.mode = 1;
  else if (x90 >= backstop_x_m - h0_m)
    g.mode = 2;
  else
    g.mode = 0;
  return g;
}

double mub_crit_eq12(double alpha_deg, double h0_m, double h1_m) {
  if (!(h0_m > 0) || !(h1_m >= 0)) return kNaN;
  const double q = h1_m / h0_m;
  return std::tan(alpha_deg * kDeg) * (q + 3.0) / (q + 2.0);
}

double mub_crit_eq17(double alpha_deg, double h0_m, double h1_m, double x_w_m, double x_t_m) {
  if (!(h0_m > 0) || !(x_w_m > 0) || !(x_t_m >= 0)) return kNaN;
  const double ta = std::tan(alpha_deg * kDeg);
  const double h0 = h0_m, h1 = h1_m, xw = x_w_m, xt = x_t_m;
  const double den = (h1 + 2.0 * h0) * (xt + xw);
  return (h1 * (1.0 + xt / xw) - xt * xt / xw * ta + 2.0 * h0) * (h1 + h0) / den - 2.0 * h0 * h0 / den;
}

double mub_crit_eq19(double alpha_deg, double h0_m, double h1_m, double x_w_m, double x_t_m) {
  if (!(h0_m > 0) || !(x_w_m > 0) || !(x_t_m >= 0) || !(h1_m >= 0)) return kNaN;
  if (x_t_m > 0 && !(h1_m > 0)) return kNaN;
  const double ta = std::tan(alpha_deg * kDeg);
  const double q = h1_m / h0_m;                            // h1 / h0
  const double tq = x_t_m > 0 ? (x_t_m / h0_m) / q : 0.0;  // (x_t / h0) / (h1 / h0)
  const double brace = 1.0 + x_t_m / x_w_m * (1.0 - tq * ta);
  return ta * (brace * (q + 1.0) / (q + 2.0) + 2.0 / (q + 2.0));
}

int predicted_mode(double mu_b, double mub_crit) {
  if (!std::isfinite(mub_crit)) return 0;
  return mu_b > mub_crit ? 2 : 1;
}

double critical_taper_deg(double mu_internal, double mu_base, double beta_deg, double lambda) {
  if (!(mu_internal > 0) || !(mu_base >= 0) || !(lambda >= 0 && lambda < 1) || !std::isfinite(beta_deg)) return kNaN;
  if (mu_base > mu_internal) return kNaN;
  const double phi = std::atan(mu_internal), phib = std::atan(mu_base);
  const double sphi = std::sin(phi);
  // at mu_base = mu_internal the argument is 1 up to rounding
  const double psi_b = 0.5 * std::asin(std::min(1.0, std::sin(phib) / sphi)) - 0.5 * phib;
  const double beta = beta_deg * kDeg;
  // f(alpha) = alpha + beta - psi_b + psi_0(alpha'), increasing in alpha; alpha' may not
  // exceed phi (asin of more than 1), which bounds the bracket
  const double alpha_max = std::atan((1.0 - lambda) * std::tan(phi));
  const auto f = [&](double a) {
    const double ap = std::atan(std::tan(a) / (1.0 - lambda));
    const double psi_0 = 0.5 * std::asin(std::clamp(std::sin(ap) / sphi, -1.0, 1.0)) - 0.5 * ap;
    return a + beta - psi_b + psi_0;
  };
  double lo = -alpha_max, hi = alpha_max;
  double flo = f(lo), fhi = f(hi);
  if (!(flo <= 0 && fhi >= 0)) return kNaN;  // a base dipping so steeply that no taper holds
  for (int it = 0; it < 200 && hi - lo > 1e-16; ++it) {
    const double mid = 0.5 * (lo + hi);
    const double fm = f(mid);
    if (fm <= 0) {
      lo = mid;
      flo = fm;
    } else {
      hi = mid;
      fhi = fm;
    }
  }
  return 0.5 * (lo + hi) / kDeg;
}

void MeasureTracker::keep(std::int64_t step, double convergence_m, std::span<const double> x, std::span<const double> y,
                          double interval_m) {
  if (!refs_.empty() && step <= refs_.back().step) {
    if (step == refs_.back().step) return;
    refs_.clear();  // time went backwards: a new compression
  }
  refs_.push_back({step, convergence_m, {x.begin(), x.end()}, {y.begin(), y.end()}});
  // a later query wants a reference near (its convergence - interval) >= target: once the
  // second reference is at or before the target, the first can never be the nearest
  const double target = convergence_m - interval_m;
  std::size_t drop = 0;
  while (drop + 1 < refs_.size() && refs_[drop + 1].convergence_m <= target) ++drop;
  if (drop > 0) refs_.erase(refs_.begin(), refs_.begin() + static_cast<std::ptrdiff_t>(drop));
}

const MeasureTracker::Reference* MeasureTracker::reference(std::int64_t step, double convergence_m,
                                                           double interval_m) const {
  const double want = convergence_m - interval_m;
  const Reference* best = nullptr;
  for (const auto& r : refs_) {
    if (r.step >= step) break;
    // ties go to the older reference (the longer interval)
    if (!best || std::abs(r.convergence_m - want) < std::abs(best->convergence_m - want)) best = &r;
  }
  return best;
}

}  // namespace decm
