// The claims on the wedge's inner structure: interlayer sliding (C6), localisation in
// very strong material (C7), normal faults at the change of mode (C8) and the pop-ups
// of the stepped pack (C9).
#include <cmath>
#include <string>

#include "app/validate/validate.h"

namespace decm::app::validate {

// C6: pairs across a layer interface break relatively more often at mu_e = 0.2 than at
// 0.8, at both bases.
Finding claim_interlayer(const Evidence& e) {
  Finding c;
  int wins = 0, both = 0;
  for (double b : {0.2, 1.0}) {
    const Stat lo = over(members(e.runs, "mue", 0.2, b), [](const RunResult& r) { return r.interlayer_ratio; });
    const Stat hi = over(members(e.runs, "mue", 0.8, b), [](const RunResult& r) { return r.interlayer_ratio; });
    c.measured += (c.measured.empty() ? "" : "; ") + std::string("mu_b = ") + num(b, 1) + ": " + pm(lo) +
                  " at mu_e = 0.2 against " + pm(hi) + " at mu_e = 0.8";
    if (std::isfinite(lo.mean) && std::isfinite(hi.mean)) {
      ++both;
      wins += lo.mean > hi.mean;
    }
  }
  c.measured = "P(broken, across a layer interface) / P(broken, within a layer): " + c.measured;
  c.verdict = both == 0 ? "not measured" : wins == both ? "agrees" : wins > 0 ? "partly" : "disagrees";
  if (wins < both) c.why = "pairs across the layers do not break more often at mu_e = 0.2 than at 0.8 at every base";
  return c;
}

// C7: at mu_b = 0.8, mu_e = 10 against 0.5: more localised (the top-10 % share or its
// persistence above the mu_e = 0.5 ensemble's by more than its spread) and no more
// interlayer sliding.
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
  const bool loc = s10.mean > s05.mean + finite_or(s05.sd, 0) || p10.mean > p05.mean + finite_or(p05.sd, 0);
  const bool nosl = !(i10.mean > i05.mean);
  c.verdict = loc && nosl ? "agrees" : (loc || nosl) ? "partly" : "disagrees";
  if (!loc)
    c.why =
        "the deformation is neither more concentrated nor more persistent at mu_e = 10 than at 0.5 by more "
        "than the ensemble's spread. ";
  if (!nosl) c.why += "pairs across the layers break relatively more often at mu_e = 10 than at 0.5.";
  return c;
}

// C8: rows with a normal fault are more frequent within one measure interval after a
// change 1 -> 2 than elsewhere.
Finding claim_normal_faults(const Evidence& e) {
  Finding c;
  int a12 = 0, n12 = 0, a21 = 0, n21 = 0, ao = 0, no = 0;
  bool any = false;
  for (const auto& r : e.runs)
    if (r.spec.group == "mub" && r.has_normal_faults) {
      any = true;
      a12 += r.nf_after12, n12 += r.rows_after12, a21 += r.nf_after21, n21 += r.rows_after21;
      ao += r.nf_other, no += r.rows_other;
    }
  if (!any) {
    c.verdict = "not measured";
    c.measured = "metrics.csv has no `normal_faults` column (the faults measures)";
    c.why = "needs the fault measures";
    return c;
  }
  auto rate = [](int a, int n) { return n > 0 ? double(a) / n : kNaN; };
  const double r12 = rate(a12, n12), r21 = rate(a21, n21), ro = rate(ao, no);
  c.measured =
      "fraction of metrics rows with a normal fault, mu_e = 0.5, all mu_b: within one measure interval "
      "after a change 1 -> 2 (frontal to underthrusting): " +
      num(r12) + " of " + std::to_string(n12) + " rows; after 2 -> 1: " + num(r21) + " of " + std::to_string(n21) +
      "; elsewhere: " + num(ro) + " of " + std::to_string(no);
  if (n12 == 0) {
    c.verdict = "not measured";
    c.why = "no change from mode 1 to mode 2 was seen";
  } else if (r12 > ro) {
    c.verdict = "agrees";
  } else {
    c.verdict = "disagrees";
    c.why =
        "normal faults are no more frequent after a change from frontal accretion to underthrusting than "
        "elsewhere";
  }
  return c;
}

// C9: the pop-ups' mean distance to the nearest step at most 1/8 of a segment, and each
// new pop-up left of the one before.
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
               ". Steps at " + steps + " km. Mean distance " + num(off.mean) +
               " of a segment (0.25 for positions unrelated to the steps); " +
               (leftward ? "each new pop-up left of the one before" : "not always right to left");
  if (off.mean <= 0.125 && leftward) {
    c.verdict = "agrees";
  } else if (off.mean <= 0.125 || leftward) {
    c.verdict = "partly";
    c.why = off.mean <= 0.125 ? "the pop-ups sit on the steps but do not always move right to left"
                              : "the pop-ups move right to left but are not centred on the steps";
  } else {
    c.verdict = "disagrees";
    c.why = "the pop-ups are not centred on the steps";
  }
  return c;
}

}  // namespace decm::app::validate
