// The claim of the work-minimisation theory on where the backstop's work goes in each
// mode (C11).
#include <cmath>
#include <map>
#include <string>

#include "app/validate/validate.h"

namespace decm::app::validate {

// C11: pooled over 0.3 <= mu_b <= 0.8, basal sliding takes a larger share of the
// backstop's work in mode 1, uplift a larger share in mode 2.
Finding claim_work_by_mode(const Evidence& e) {
  Finding c;
  std::map<int, double> bas, inn, upl, bw;
  bool split = true;
  for (const auto& r : e.runs)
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
  if (!split) {
    c.measured =
        "share of the backstop's work, mu_e = 0.5, 0.3 <= mu_b <= 0.8 pooled (friction not yet split "
        "by where it acts): mode 1 friction " +
        num(share(inn, 1)) + ", uplift " + num(share(upl, 1)) + "; mode 2 friction " + num(share(inn, 2)) +
        ", uplift " + num(share(upl, 2));
    c.verdict = "not measured";
    c.why = "needs basal_friction_J and internal_friction_J in metrics.csv";
    return c;
  }
  c.measured = "share of the backstop's work, mu_e = 0.5, 0.3 <= mu_b <= 0.8 pooled: mode 1 basal " +
               num(share(bas, 1)) + ", internal " + num(share(inn, 1)) + ", uplift " + num(share(upl, 1)) +
               "; mode 2 basal " + num(share(bas, 2)) + ", internal " + num(share(inn, 2)) + ", uplift " +
               num(share(upl, 2));
  const double b1 = share(bas, 1), b2 = share(bas, 2);
  if (!std::isfinite(b1) || !std::isfinite(b2)) {
    c.verdict = "not measured";
    c.why = "one mode never occurred at intermediate mu_b";
    return c;
  }
  const double u1 = share(upl, 1), u2 = share(upl, 2);
  const bool basal_ok = b1 > b2, uplift_ok = u2 > u1;
  c.verdict = basal_ok && uplift_ok ? "agrees" : (basal_ok || uplift_ok) ? "partly" : "disagrees";
  if (!basal_ok) c.why = "basal sliding takes no larger share of the work during frontal accretion. ";
  if (!uplift_ok) c.why += "uplift takes no larger share of the work during underthrusting.";
  return c;
}

}  // namespace decm::app::validate
