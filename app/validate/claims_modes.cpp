// The claims on the mode of growth against mu_b: two modes (C1), where they change
// (C2), the ANS jump that goes with it (C3) and eq. (19)'s prediction of the mode (C12).
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "app/validate/validate.h"

namespace decm::app::validate {

// C1: mostly frontal (mode-2 fraction below 1/2) on weak bases (mu_b <= 0.3), mostly
// underthrusting on strong ones (mu_b >= 0.8), each over all members of those mu_b.
Finding claim_two_modes(const Evidence& e) {
  Finding c;
  std::vector<double> lo, hi;
  for (const auto& r : e.runs)
    if (r.spec.group == "mub") {
      if (r.spec.mu_b <= 0.3) lo.push_back(r.mode2_fraction);
      if (r.spec.mu_b >= 0.8) hi.push_back(r.mode2_fraction);
    }
  const Stat flo = stat_of(lo), fhi = stat_of(hi);
  c.measured = "fraction of metrics rows in mode 2 (underthrusting), mu_e = 0.5, per mu_b (mean ± SE (members)): " +
               e.mode2_text + ". All members with mu_b <= 0.3: " + pm(flo) + ", with mu_b >= 0.8: " + pm(fhi);
  if (flo.n == 0 || fhi.n == 0) {
    c.verdict = "not measured";
    c.why = "no weak- or strong-base runs with a determined mode";
    return c;
  }
  const Side weak = side_of(flo, 0.5), strong = side_of(fhi, 0.5);
  c.verdict = verdict_of(weak == Side::Below && strong == Side::Above, weak == Side::Above || strong == Side::Below);
  if (weak == Side::Above) c.why = "the weak bases are mostly underthrusting. ";
  if (strong == Side::Below) c.why += "the strong bases are mostly frontal. ";
  if (weak == Side::NotResolved) c.why += "the weak bases' fraction is within 2 SE of 1/2 (or too few members). ";
  if (strong == Side::NotResolved) c.why += "the strong bases' fraction is within 2 SE of 1/2 (or too few members).";
  return c;
}

// C2: the mu_b where the mode-2 fraction first crosses 1/2 (linear between the mu_b
// run), found for each pack seed across the series: its mean ± 2 SE within 0.3-0.6 to
// agree (eq. 12's 0.36-0.55 with room for the series' spacing), wholly outside to
// disagree.
Finding claim_transition(const Evidence& e) {
  Finding t;
  std::map<int, std::map<double, double>> by_seed;  // seed -> mu_b -> mode-2 fraction
  for (const auto& r : e.runs)
    if (r.spec.group == "mub" && std::isfinite(r.mode2_fraction)) by_seed[r.spec.seed][r.spec.mu_b] = r.mode2_fraction;
  std::vector<double> crossings;
  int never = 0;
  for (const auto& [seed, f] : by_seed) {
    double cross = kNaN;
    for (auto it = f.begin(), prev = f.end(); it != f.end() && !std::isfinite(cross); prev = it++)
      if (prev != f.end() && prev->second < 0.5 && it->second >= 0.5)
        cross = prev->first + (0.5 - prev->second) / (it->second - prev->second) * (it->first - prev->first);
    if (std::isfinite(cross))
      crossings.push_back(cross);
    else
      ++never;
  }
  const Stat cs = stat_of(crossings);
  t.measured = "mu_b where each pack's mode-2 fraction first crosses 1/2 (linear between the mu_b run): " + pm(cs) +
               (never ? "; " + std::to_string(never) + " pack(s) never cross" : std::string());
  if (cs.n == 0) {
    t.verdict = "disagrees";
    t.why = "the mode-2 fraction never crosses 1/2 from below over the mu_b run";
    return t;
  }
  t.judge_band(cs, 0.3, 0.6, "the crossing", "");
  return t;
}

// C3: the largest rise of the mean final ANS between neighbouring mu_b is resolved
// (more than 2 SE) and lies between 0.3 and 0.6 to agree; resolved and elsewhere to
// disagree.
Finding claim_ans_jump(const Evidence& e) {
  Finding c;
  const auto& mubs = e.mubs;
  const auto& ansm = e.ans;
  std::size_t best = 0;
  double bestd = -1e300;
  for (std::size_t k = 1; k < mubs.size(); ++k) {
    const double d = ansm[k].mean - ansm[k - 1].mean;
    if (d > bestd) bestd = d, best = k;
  }
  c.measured = "final ANS [m] per mu_b (mean ± SE (members)): " + e.ans_text;
  if (best == 0) {
    c.verdict = "not measured";
    c.why = "fewer than two values of mu_b";
    return c;
  }
  const double lo = mubs[best - 1], hi = mubs[best];
  const double se = std::hypot(se_of(ansm[best]), se_of(ansm[best - 1]));
  c.measured += ". Largest rise between mu_b = " + num(lo, 1) + " and " + num(hi, 1) + ": " + num(bestd, 0) + " ± " +
                num(se, 0) + " m (x" + num(ansm[best].mean / ansm[best - 1].mean) + ")";
  const bool where = lo >= 0.3 && hi <= 0.6, resolved = side_of(ansm[best], ansm[best - 1]) == Side::Above;
  c.verdict = verdict_of(resolved && where, resolved && !where);
  if (!resolved) c.why = "the largest rise is within 2 SE (or over too few members).";
  else if (!where) c.why = "the largest rise is not between mu_b = 0.3 and 0.6.";
  return c;
}

// C12: each run's fraction of rows where mode_predicted (mu_b against mub_crit_eq19)
// equals the measured mode: its mean ± 2 SE within 0.75-1 to agree, wholly below to
// disagree.
Finding claim_eq19_predicts(const Evidence& e) {
  Finding c;
  std::vector<double> f;
  int rows = 0;
  for (const auto& r : e.runs)
    if (r.spec.group == "mub" && r.eq19_rows > 0) f.push_back(double(r.eq19_match) / r.eq19_rows), rows += r.eq19_rows;
  if (f.empty()) {
    c.verdict = "not measured";
    c.measured = "metrics.csv has no `mode_predicted` column (or no row with both modes determined)";
    return c;
  }
  const Stat s = stat_of(f);
  c.measured =
      "each run's fraction of rows where mode_predicted (mu_b against mub_crit_eq19) equals the measured mode, "
      "mu_e = 0.5, all mu_b: " +
      pm(s) + " (" + std::to_string(rows) + " rows)";
  c.judge_band(s, 0.75, 1.0, "the fraction", "");
  return c;
}

}  // namespace decm::app::validate
