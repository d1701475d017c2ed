// The claims on the wedge's inner structure: interlayer sliding (C6), localisation in
// very strong material (C7), normal faults at the change of mode (C8) and the pop-ups
// of the stepped pack (C9).
#include <cmath>
#include <string>
#include <vector>

#include "app/validate/validate.h"

namespace decm::app::validate {

// C6: pairs across a layer interface break relatively more often at mu_e = 0.2 than at
// 0.8 (resolved, at every base measured); disagrees if resolved the other way at any.
Finding claim_interlayer(const Evidence& e) {
  Finding c;
  int wins = 0, losses = 0, both = 0;
  for (double b : {0.2, 0.5, 1.0}) {
    const Stat lo = over(members(e.runs, "mue", 0.2, b), [](const RunResult& r) { return r.interlayer_ratio; });
    const Stat hi = over(members(e.runs, "mue", 0.8, b), [](const RunResult& r) { return r.interlayer_ratio; });
    if (lo.n == 0 && hi.n == 0) continue;  // a base this size does not run
    c.measured += (c.measured.empty() ? "" : "; ") + std::string("mu_b = ") + num(b, 1) + ": " + pm(lo) +
                  " at mu_e = 0.2 against " + pm(hi) + " at mu_e = 0.8";
    if (lo.n > 0 && hi.n > 0) {
      ++both;
      wins += side_of(lo, hi) == Side::Above;
      losses += side_of(lo, hi) == Side::Below;
    }
  }
  c.measured = "P(broken, across a layer interface) / P(broken, within a layer): " + c.measured;
  c.verdict = both == 0 ? "not measured" : verdict_of(wins == both, losses > 0);
  if (losses > 0) c.why = "at some base pairs across the layers break less often at mu_e = 0.2 than at 0.8";
  else if (wins < both) c.why = "at some base the difference is within 2 SE (or over too few members)";
  return c;
}

// C7: at mu_b = 0.8, mu_e = 10 against 0.5: more localised (the top-10 % share or its
// persistence resolved above the mu_e = 0.5 ensemble's) and no interlayer sliding
// resolved above it.
Finding claim_localisation(const Evidence& e) {
  Finding c;
  const auto m10 = members(e.runs, "mue10", 10.0, 0.8);
  const auto m05 = members(e.runs, "mub", 0.5, 0.8);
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
    return c;
  }
  const Side share = side_of(s10, s05), persist = side_of(p10, p05), slide = side_of(i10, i05);
  const bool loc = share == Side::Above || persist == Side::Above;
  const bool less_loc = share == Side::Below && persist == Side::Below;
  c.verdict = verdict_of(loc && slide != Side::Above, less_loc || slide == Side::Above);
  if (!loc)
    c.why =
        "the deformation is not resolved as more concentrated or more persistent at mu_e = 10 than at 0.5 "
        "(2 SE). ";
  if (slide == Side::Above) c.why += "pairs across the layers break relatively more often at mu_e = 10 than at 0.5.";
  return c;
}

// C8: rows with a normal fault are more frequent within one measure interval after a
// change 1 -> 2 than elsewhere: per run, the difference of the two fractions, over the
// runs that saw such a change, resolved above 0 to agree, below to disagree.
Finding claim_normal_faults(const Evidence& e) {
  Finding c;
  int a12 = 0, n12 = 0, a21 = 0, n21 = 0, ao = 0, no = 0;
  bool any = false;
  std::vector<double> diff;
  for (const auto& r : e.runs)
    if (r.spec.group == "mub" && r.has_normal_faults) {
      any = true;
      a12 += r.nf_after12, n12 += r.rows_after12, a21 += r.nf_after21, n21 += r.rows_after21;
      ao += r.nf_other, no += r.rows_other;
      if (r.rows_after12 > 0 && r.rows_other > 0)
        diff.push_back(double(r.nf_after12) / r.rows_after12 - double(r.nf_other) / r.rows_other);
    }
  if (!any) {
    c.verdict = "not measured";
    c.measured = "metrics.csv has no `normal_faults` column (the faults measures)";
    c.why = "needs the fault measures";
    return c;
  }
  auto rate = [](int a, int n) { return n > 0 ? double(a) / n : kNaN; };
  const Stat d = stat_of(diff);
  c.measured =
      "fraction of metrics rows with a normal fault, mu_e = 0.5, all mu_b: within one measure interval "
      "after a change 1 -> 2 (frontal to underthrusting): " +
      num(rate(a12, n12)) + " of " + std::to_string(n12) + " rows; after 2 -> 1: " + num(rate(a21, n21)) + " of " +
      std::to_string(n21) + "; elsewhere: " + num(rate(ao, no)) + " of " + std::to_string(no) +
      ". Per run, after 1 -> 2 less elsewhere: " + pm(d);
  if (d.n == 0) {
    c.verdict = "not measured";
    c.why = "no change from mode 1 to mode 2 was seen";
    return c;
  }
  const Side sd = side_of(d, 0.0);
  c.verdict = verdict_of(sd == Side::Above, sd == Side::Below);
  if (sd == Side::Below)
    c.why = "normal faults are less frequent after a change from frontal accretion to underthrusting than elsewhere";
  else if (sd == Side::NotResolved)
    c.why = "the difference is within 2 SE (or over too few runs)";
  return c;
}

// C9: the pop-ups' distance to the nearest step (over the pop-ups of the run) resolved
// below 1/4 of a segment (where positions unrelated to the steps would lie on average),
// and each new pop-up left of the one before; disagrees when the distance is resolved
// above 1/4.
Finding claim_popups_on_steps(const Evidence& e) {
  Finding c;
  const RunResult* st = nullptr;
  for (const auto& r : e.runs)
    if (r.spec.group == "fig17") st = &r;
  if (!st || st->popup_x_m.empty()) {
    c.verdict = "not measured";
    c.measured = "no pop-up away from the walls was found";
    return c;
  }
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
               ". Steps at " + steps + " km. Distance " + pm(off) +
               " of a segment (0.25 for positions unrelated to the steps); " +
               (leftward ? "each new pop-up left of the one before" : "not always right to left");
  const Side near = side_of(off, 0.25);
  c.verdict = verdict_of(near == Side::Below && leftward, near == Side::Above);
  if (near == Side::Above) c.why = "the pop-ups lie further from the steps than unrelated positions would";
  else if (near == Side::NotResolved) c.why = "the distance to the steps is within 2 SE of 1/4 (or too few pop-ups)";
  else if (!leftward) c.why = "the pop-ups sit on the steps but do not always move right to left";
  return c;
}

}  // namespace decm::app::validate
