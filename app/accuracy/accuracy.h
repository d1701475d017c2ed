#pragma once
// decm accuracy's parts: what one run leaves, measured (measure.cpp, with the engine's
// wedge measures of engine/wedge.h), ensembles against each other (ensemble.cpp) and the
// speed-against-error chart (chart.cpp). Plain values and functions, used by the
// command's one thread.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "app/plot.h"

namespace decm::app::accuracy {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// What one run leaves, measured.
struct Member {
  bool ok = false;
  std::string status;
  double wall_s = kNaN, element_steps = kNaN, steps = kNaN, base_over_weight = kNaN, max_overlap = kNaN;
  std::vector<double> conv, height, ans;  // per stage [m]
  std::vector<double> profile;            // final surface, per column [m]
  double slope_deg = kNaN, h0 = kNaN;
  // from metrics.csv: the fraction of the rows with a mode (1 or 2) that are in mode 2,
  // and the medians of the quasi-static measures over the rows after the first h0 (NaN
  // for runs of versions without them)
  double mode2_fraction = kNaN, ke_ratio = kNaN, fluct_ke_ratio = kNaN, inertial_number = kNaN;
};

// Measures the run in `dir`: from stages.bin the maximum height of the resting elements
// and ANS against convergence, the final surface profile and its slope; from metrics.csv
// the settling, the mode and how quasi-static it was. A run not done is not ok.
Member measure(const std::string& dir);

// The reference ensemble's mean, on the convergences of its first member's stages.
struct Mean {
  std::vector<double> conv, height, ans, profile;
  double slope_deg = 0, h0 = 0;
};
Mean mean_of(const std::vector<const Member*>& ms);

// One member against the mean: RMS over convergence relative to the RMS of the mean
// (height, ANS), RMS over columns / h0 (profile), difference (slope) [deg].
struct Errors {
  double height = kNaN, ans = kNaN, profile = kNaN, slope = kNaN;
};
Errors errors_of(const Member& m, const Mean& a);
// An ensemble's mean measured as if it were a member.
Member as_member(const Mean& a);
// RMS over members of each error.
Errors rms(const std::vector<Errors>& es);
// From the members' deviations about their own ensemble's mean: one member's standard
// deviation (the sample's, N - 1), and the spread an independent member's error is held
// against (see spread_of in ensemble.cpp). Undefined for one member.
Errors sd_of(const std::vector<Errors>& dev);
Errors spread_of(const std::vector<Errors>& dev);

// Mean and standard deviation (n - 1) of a scalar over members, NaN values left out.
struct Scalar {
  double mean = kNaN, sd = kNaN, n = 0;
};
template <class F>
Scalar scalar_of(const std::vector<const Member*>& ms, F&& f) {
  Scalar r;
  double s = 0, s2 = 0;
  for (const auto* m : ms)
    if (const double v = f(*m); std::isfinite(v)) s += v, s2 += v * v, r.n += 1;
  if (r.n > 0) r.mean = s / r.n;
  if (r.n > 1) r.sd = std::sqrt(std::max(0.0, (s2 - s * s / r.n) / (r.n - 1)));
  return r;
}

// One ensemble against another (`other`, e.g. the next slower speed): the bias (its
// mean measured as a member against the other's mean, and the difference of the mode-2
// fractions), one member's standard deviation in the other ensemble, and the part of the
// bias that chaos alone leaves, sqrt(sd_own^2 / N_own + sd_other^2 / N_other). Within:
// every bias at most the other's sd (the rule of docs/PERFORMANCE.md, "Speed against
// error"); resolved: a bias larger than twice its noise.
struct Comparison {
  Errors bias, sd, noise;
  double mode2_bias = kNaN, mode2_sd = kNaN, mode2_noise = kNaN;
  bool within = false;
};
Comparison compare(const std::vector<const Member*>& own, const std::vector<const Member*>& other);

// The speed-against-error chart of one or more speed_error.csv tables, and its PNG.
Chart speed_error_chart(const std::vector<std::string>& csv_texts, const std::string& title);
void write_chart_png(const Chart& chart, const std::string& png);

}  // namespace decm::app::accuracy
