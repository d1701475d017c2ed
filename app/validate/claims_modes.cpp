// The claims on the mode of growth against mu_b: two modes (C1), where they change
// (C2), the ANS jump that goes with it (C3) and eq. (19)'s prediction of the mode (C12).
#include <cmath>
#include <string>

#include "app/validate/validate.h"

namespace decm::app::validate {

// C1: mostly frontal (mode-2 fraction below 1/2) for mu_b <= 0.3, mostly underthrusting
// for mu_b >= 0.8.
Finding claim_two_modes(const Evidence& e) {
  Finding c;
  std::vector<double> lo, hi;
  for (std::size_t k = 0; k < e.mubs.size(); ++k) {
    if (e.mubs[k] <= 0.3) lo.push_back(e.mode2[k].mean);
    if (e.mubs[k] >= 0.8) hi.push_back(e.mode2[k].mean);
  }
  const double flo = stat_of(lo).mean, fhi = stat_of(hi).mean;
  c.measured = "fraction of metrics rows in mode 2 (underthrusting), mu_e = 0.5, per mu_b (ensemble mean ± sd): " +
               e.mode2_text + ". Mean for mu_b <= 0.3: " + num(flo) + ", for mu_b >= 0.8: " + num(fhi);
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
  return c;
}

// C2: the ensemble-mean mode-2 fraction crosses 1/2 (linear between the mu_b run) within
// 0.3-0.6 to agree, within 0.2-0.8 for partly.
Finding claim_transition(const Evidence& e) {
  Finding t;
  const auto& mubs = e.mubs;
  const auto& f2 = e.mode2;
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
  return t;
}

// C3: the largest rise of the ensemble-mean final ANS between neighbouring mu_b lies
// between 0.3 and 0.6 and exceeds the sum of the two ensemble spreads.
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
  c.measured = "final ANS [m] per mu_b (mean ± sd): " + e.ans_text;
  if (best == 0) {
    c.verdict = "not measured";
    c.why = "fewer than two values of mu_b";
    return c;
  }
  const double lo = mubs[best - 1], hi = mubs[best];
  const double spread = finite_or(ansm[best].sd, 0) + finite_or(ansm[best - 1].sd, 0);
  c.measured += ". Largest rise between mu_b = " + num(lo, 1) + " and " + num(hi, 1) + ": " + num(bestd, 0) + " m (x" +
                num(ansm[best].mean / ansm[best - 1].mean) + "; sum of the two spreads " + num(spread, 0) + " m)";
  const bool where = lo >= 0.3 && hi <= 0.6, big = bestd > spread;
  c.verdict = where && big ? "agrees" : (where || big) ? "partly" : "disagrees";
  if (!where) c.why = "the largest rise is not between mu_b = 0.3 and 0.6. ";
  if (!big) c.why += "the rise is within the ensemble spread.";
  return c;
}

// C12: the rows where mode_predicted (mu_b against mub_crit_eq19) equals the measured
// mode, at least 3 of 4 to agree, half for partly.
Finding claim_eq19_predicts(const Evidence& e) {
  Finding c;
  int match = 0, rows = 0;
  for (const auto& r : e.runs)
    if (r.spec.group == "mub") match += r.eq19_match, rows += r.eq19_rows;
  if (rows == 0) {
    c.verdict = "not measured";
    c.measured = "metrics.csv has no `mode_predicted` column (or no row with both modes determined)";
    return c;
  }
  const double f = double(match) / rows;
  c.measured =
      "rows where mode_predicted (mu_b against mub_crit_eq19) equals the measured mode, mu_e = 0.5, all "
      "mu_b: " +
      num(f) + " of " + std::to_string(rows);
  c.verdict = f >= 0.75 ? "agrees" : f >= 0.5 ? "partly" : "disagrees";
  if (f < 0.75) c.why = "eq. (19) and the measured mode agree in fewer than 3 of 4 rows";
  return c;
}

}  // namespace decm::app::validate
