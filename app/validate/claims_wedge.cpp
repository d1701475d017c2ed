// The claims on the wedge's shape: the strong-base slope (C4), the height law (C5) and
// the slope against Dahlen's critical taper from the shear box's bulk friction (C10).
#include <algorithm>
#include <cmath>
#include <string>

#include "app/validate/validate.h"
#include "engine/wedge.h"

namespace decm::app::validate {

// C4: the slope over the second half of the strong-base runs: mean ± 2 SE within 15-25
// deg to agree, wholly outside to disagree.
Finding claim_strong_slope(const Evidence& e) {
  const auto strong = strong_bases(e.runs);
  const Stat sl = over(strong, [](const RunResult& r) { return r.slope_late_deg; });
  const Stat smax = over(strong, [](const RunResult& r) { return r.slope_max_deg; });
  Finding c;
  c.measured = "surface slope over the second half of the run, mu_b >= 0.8, mu_e = 0.5, all members: " + pm(sl, 1) +
               " deg; largest row value " + pm(smax, 1) + " deg";
  if (sl.n == 0)
    c.verdict = "not measured";
  else
    c.judge_band(sl, 15, 25, "the slope", " deg");
  return c;
}

// C5: the exponent p of h1 ~ c^p on strong bases: mean ± 2 SE within 0.4-0.6 to agree,
// wholly outside to disagree.
Finding claim_height_law(const Evidence& e) {
  const auto strong = strong_bases(e.runs);
  const Stat p = over(strong, [](const RunResult& r) { return r.height_exponent; });
  const Stat r2 = over(strong, [](const RunResult& r) { return r.sqrt_r2; });
  const Stat K = over(strong, [](const RunResult& r) { return r.sqrt_K; });
  Finding h;
  h.measured = "h1 = max height - h0 against convergence c, mu_b >= 0.8: exponent p of h1 ~ c^p " + pm(p) +
               "; fit h1 = K sqrt(c): K = " + pm(K, 1) + " m^0.5, R^2 = " + pm(r2);
  if (p.n == 0) {
    h.verdict = "not measured";
    h.why = "the wedge never stood a radius above the pack";
  } else {
    h.judge_band(p, 0.4, 0.6, "the exponent", "");
  }
  return h;
}

// C10: the weak-base slope (mean ± 2 SE) within 3 deg of the critical taper for the peak
// and residual bulk friction, and the strong-base slope not resolved above the peak
// friction angle + 3 deg; disagrees when either is resolved the other way.
Finding claim_dahlen_taper(const Evidence& e) {
  Finding c;
  const RunResult* sb = nullptr;
  for (const auto& r : e.runs)
    if (r.spec.group == "shear") sb = &r;
  const Stat weak = over(members(e.runs, "mub", 0.5, 0.2), [](const RunResult& r) { return r.slope_late_deg; });
  const Stat st = over(strong_bases(e.runs), [](const RunResult& r) { return r.slope_late_deg; });
  if (!sb || !std::isfinite(sb->bulk_peak)) {
    c.verdict = "not measured";
    c.measured = "no bulk friction from the shear box";
    return c;
  }
  const double a_peak = critical_taper_deg(sb->bulk_peak, 0.2);
  const double a_res = critical_taper_deg(sb->bulk_residual, 0.2);
  const double phi_peak = std::atan(sb->bulk_peak) * 180 / std::numbers::pi, phi_res = std::atan(sb->bulk_residual) * 180 / std::numbers::pi;
  c.measured = "bulk friction peak " + num(sb->bulk_peak) + ", residual " + num(sb->bulk_residual) +
               ". Weak base (mu_b = 0.2): critical taper " + num(a_peak, 1) + " deg (peak), " + num(a_res, 1) +
               " deg (residual) against the measured slope " + pm(weak, 1) +
               " deg. Strong bases (mu_b >= 0.8 >= bulk friction: no critical taper, the slope is bounded by "
               "the friction angle " +
               num(phi_res, 1) + "-" + num(phi_peak, 1) + " deg) against " + pm(st, 1) + " deg";
  const double lo = std::min(a_peak, a_res) - 3, hi = std::max(a_peak, a_res) + 3;
  const Band w = band_of(weak, lo, hi);
  const Side s = side_of(st, phi_peak + 3);
  c.verdict = verdict_of(w == Band::Inside && s == Side::Below, w == Band::Outside || s == Side::Above);
  if (w == Band::Outside) c.why = "the weak-base slope ± 2 SE lies outside 3 deg of the critical taper range. ";
  if (w == Band::NotResolved) c.why = "the weak-base slope ± 2 SE straddles the critical taper range's ends (or too few members). ";
  if (s == Side::Above) c.why += "the strong-base slope exceeds the friction angle by more than 3 deg.";
  if (s == Side::NotResolved) c.why += "the strong-base slope is within 2 SE of the friction angle + 3 deg.";
  return c;
}

}  // namespace decm::app::validate
