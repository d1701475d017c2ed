// The table of the paper's claims, in the report's order, and what the claims share:
// small statistics, the ensembles, the mu_e = 0.5 series against mu_b.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>

#include "app/validate/validate.h"

namespace decm::app::validate {

const std::vector<Claim>& claims() {
  static const std::vector<Claim> table = {
      {"C1", "Two modes, set mainly by mu_b: frontal accretion on weak bases, underthrusting on strong ones",
       "Figs 4, 5, 9; Sec. 3.1", claim_two_modes},
      {"C2", "Transition between the modes at mu_b ~ 0.36-0.55 (eq. 12 with alpha ~ 20 deg)", "Fig. 11; Sec. 4.1",
       claim_transition},
      {"C3", "Final average neighbour shift (ANS) jumps from low (mu_b < 0.4) to high (mu_b > 0.4)", "Fig. 11",
       claim_ans_jump},
      {"C4", "Strong bases: the surface slope rises to about 20 deg (the angle of repose)", "Sec. 4.1, Fig. 4",
       claim_strong_slope},
      {"C5", "Strong bases: the height grows as h ~ K sqrt(t)", "Fig. 8; Sec. 3.1.1", claim_height_law},
      {"C6", "Much interlayer sliding at mu_e = 0.2, none at mu_e = 0.8", "Figs 12-14; Secs 3.2, 3.3, 4.3",
       claim_interlayer},
      {"C7", "Very strong material (mu_e = 10): strong localisation, no interlayer sliding", "Fig. 18; Sec. 4.3",
       claim_localisation},
      {"C8", "Large normal faults just after the change from frontal to rear accretion", "Fig. 19b; Sec. 4.4",
       claim_normal_faults},
      {"C9", "Stepped pack: pop-ups centre on the steps and move from right to left", "Fig. 17; Sec. 4.2",
       claim_popups_on_steps},
      {"C10", "Critical Coulomb wedge (Dahlen 1984) from the shear box's bulk friction against the slope",
       "Fig. 3 (bulk friction); issue 6", claim_dahlen_taper},
      {"C11",
       "Work minimisation: in frontal accretion the wedge slides on its base (basal friction, eqs 7-8), in "
       "underthrusting the work lifts the wedge (eqs 5-6): a larger share to basal sliding in mode 1, to "
       "uplift in mode 2",
       "Sec. 4.1 (eqs 5-19)", claim_work_by_mode},
      {"C12", "The critical basal friction of eq. (19) predicts the mode", "Sec. 4.1, eqs 12-19", claim_eq19_predicts},
  };
  return table;
}

const char* size_name(Size size) { return size == Size::Tiny ? "tiny" : size == Size::Full ? "full" : "reduced"; }

// ---------------------------------------------------------------- small statistics
Stat stat_of(const std::vector<double>& v) {
  Stat s;
  std::vector<double> f;
  for (double x : v)
    if (std::isfinite(x)) f.push_back(x);
  s.n = static_cast<int>(f.size());
  if (f.empty()) return s;
  s.mean = std::accumulate(f.begin(), f.end(), 0.0) / f.size();
  double q = 0;
  for (double x : f) q += (x - s.mean) * (x - s.mean);
  s.sd = f.size() > 1 ? std::sqrt(q / (f.size() - 1)) : 0.0;  // sample standard deviation
  s.min = *std::min_element(f.begin(), f.end());
  s.max = *std::max_element(f.begin(), f.end());
  return s;
}

std::string num(double v, int prec) {
  if (!std::isfinite(v)) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

double se_of(const Stat& s) { return s.n >= 2 ? s.sd / std::sqrt(double(s.n)) : kNaN; }

std::string pm(const Stat& s, int prec) {
  if (s.n == 0) return "n/a";
  if (s.n == 1) return num(s.mean, prec) + " (1)";
  return num(s.mean, prec) + " ± " + num(se_of(s), prec) + " (" + std::to_string(s.n) + ")";
}

namespace {
Side side_with(double d, double se) {
  if (!std::isfinite(d) || !std::isfinite(se)) return Side::NotResolved;
  if (d > 2 * se) return Side::Above;
  if (d < -2 * se) return Side::Below;
  return Side::NotResolved;
}
}  // namespace

Side side_of(const Stat& a, double v) {
  if (a.n < kMinMembers) return Side::NotResolved;
  return side_with(a.mean - v, se_of(a));
}

Side side_of(const Stat& a, const Stat& b) {
  if (a.n < kMinMembers || b.n < kMinMembers) return Side::NotResolved;
  return side_with(a.mean - b.mean, std::hypot(se_of(a), se_of(b)));
}

Band band_of(const Stat& a, double lo, double hi) {
  if (a.n < kMinMembers || !std::isfinite(a.mean) || !std::isfinite(se_of(a))) return Band::NotResolved;
  const double l = a.mean - 2 * se_of(a), h = a.mean + 2 * se_of(a);
  if (l >= lo && h <= hi) return Band::Inside;
  if (h < lo || l > hi) return Band::Outside;
  return Band::NotResolved;
}

const char* verdict_of(bool agrees, bool disagrees) {
  return agrees && !disagrees ? "agrees" : disagrees && !agrees ? "disagrees" : "not resolved";
}

double finite_or(double v, double d) { return std::isfinite(v) ? v : d; }

std::string g(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// ---------------------------------------------------------------- ensembles
std::vector<const RunResult*> members(const std::vector<RunResult>& rs, const std::string& group, double mu_e,
                                      double mu_b) {
  std::vector<const RunResult*> out;
  for (const auto& r : rs)
    if (r.spec.group == group && r.spec.mu_e == mu_e && r.spec.mu_b == mu_b) out.push_back(&r);
  return out;
}

std::vector<const RunResult*> strong_bases(const std::vector<RunResult>& rs) {
  std::vector<const RunResult*> out;
  for (const auto& r : rs)
    if (r.spec.group == "mub" && r.spec.mu_b >= 0.8) out.push_back(&r);
  return out;
}

Stat over(const std::vector<const RunResult*>& ms, const std::function<double(const RunResult&)>& f) {
  std::vector<double> v;
  for (const auto* r : ms) v.push_back(f(*r));
  return stat_of(v);
}

Evidence::Evidence(const std::vector<RunResult>& rs) : runs(rs) {
  for (const auto& r : rs)
    if (r.spec.group == "mub" && std::find(mubs.begin(), mubs.end(), r.spec.mu_b) == mubs.end())
      mubs.push_back(r.spec.mu_b);
  std::sort(mubs.begin(), mubs.end());
  for (double b : mubs) {
    const auto ms = members(rs, "mub", 0.5, b);
    mode2.push_back(over(ms, [](const RunResult& r) { return r.mode2_fraction; }));
    ans.push_back(over(ms, [](const RunResult& r) { return r.ans_m; }));
    mode2_text += (mode2_text.empty() ? "" : "; ") + num(b, 1) + ": " + pm(mode2.back());
    ans_text += (ans_text.empty() ? "" : "; ") + num(b, 1) + ": " + pm(ans.back(), 0);
  }
}

void Finding::judge_band(const Stat& s, double lo, double hi, const std::string& what, const std::string& unit) {
  const std::string range = num(lo, 2) + "-" + num(hi, 2) + unit;
  switch (band_of(s, lo, hi)) {
    case Band::Inside: verdict = "agrees"; break;
    case Band::Outside:
      verdict = "disagrees";
      why = what + " ± 2 SE lies outside " + range;
      break;
    case Band::NotResolved:
      verdict = "not resolved";
      why = s.n < kMinMembers ? what + " is over " + std::to_string(s.n) + " members, fewer than " +
                                    std::to_string(kMinMembers)
                              : what + " ± 2 SE straddles an end of " + range;
      break;
  }
}

}  // namespace decm::app::validate
