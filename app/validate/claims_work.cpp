// The claim of the work-minimisation theory on where the backstop's work goes in each
// mode (C11).
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "app/validate/validate.h"

namespace decm::app::validate {

// C11: over 0.3 <= mu_b <= 0.8, basal sliding takes a larger share of the backstop's work
// in mode 1, uplift a larger share in mode 2: per run that saw both modes, the two
// differences of shares, each resolved above 0 to agree; either below to disagree.
Finding claim_work_by_mode(const Evidence& e) {
  Finding c;
  std::map<int, double> bas, inn, upl, bw;
  std::vector<double> d_basal, d_uplift;  // per run: mode 1 less mode 2, mode 2 less mode 1
  bool split = true;
  for (const auto& r : e.runs)
    if (r.spec.group == "mub" && r.spec.mu_b >= 0.3 && r.spec.mu_b <= 0.8) {
      split = split && r.friction_split;
      std::map<int, double> rb, ru, rw;
      for (int md : {1, 2}) {
        auto get = [&](const std::map<int, double>& m) {
          const auto it = m.find(md);
          return it == m.end() ? 0.0 : it->second;
        };
        bas[md] += get(r.basal_J), inn[md] += get(r.internal_J), upl[md] += get(r.uplift_J),
            bw[md] += get(r.backstop_J);
        rb[md] = get(r.basal_J), ru[md] = get(r.uplift_J), rw[md] = get(r.backstop_J);
      }
      if (rw[1] > 0 && rw[2] > 0) {
        d_basal.push_back(rb[1] / rw[1] - rb[2] / rw[2]);
        d_uplift.push_back(ru[2] / rw[2] - ru[1] / rw[1]);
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
  const Stat db = stat_of(d_basal), du = stat_of(d_uplift);
  c.measured += ". Per run with both modes: basal share in mode 1 less mode 2 " + pm(db) +
                ", uplift share in mode 2 less mode 1 " + pm(du);
  const Side sb = side_of(db, 0.0), su = side_of(du, 0.0);
  c.verdict = verdict_of(sb == Side::Above && su == Side::Above, sb == Side::Below || su == Side::Below);
  if (sb == Side::Below) c.why = "basal sliding takes a smaller share of the work during frontal accretion. ";
  if (su == Side::Below) c.why += "uplift takes a smaller share of the work during underthrusting. ";
  if (sb == Side::NotResolved || su == Side::NotResolved)
    c.why += "a difference is within 2 SE (or over too few runs with both modes).";
  return c;
}

}  // namespace decm::app::validate
