#pragma once
// Measures of the paper's claims that `decm validate` takes from stage frames and
// metrics series (docs/VALIDATION.md says how each claim uses them). Pure functions of
// their arguments: any thread.
#include <cstddef>
#include <vector>

#include "engine/frame.h"

namespace decm {

// Least squares of y = a x^p on log-log axes (points with x, y > 0), and of y = K sqrt(x)
// through the origin with its coefficient of determination. NaN when under 3 points.
struct PowerFit {
  double exponent, a;  // y ~ a x^exponent
  double K, r2_sqrt;   // y = K sqrt(x) [units of y / sqrt(units of x)], its R^2
  int points;
};
PowerFit fit_power(const std::vector<double>& x, const std::vector<double>& y);

// Neighbour pairs of `then` (centres within 1.5 (ri + rj)) whose initial layers are the
// same (within a layer) or differ by one (across an interface), and how many of each
// changed their separation by more than threshold_m [m] by `now` (same run).
struct LayerPairs {
  double within = 0, within_broken = 0, across = 0, across_broken = 0;
  LayerPairs& operator+=(const LayerPairs& o);
  // P(broken, across) / P(broken, within): ~1 when faults cut layers as often as they
  // follow them, large when layers slide on each other. NaN when undefined.
  double ratio() const;
};
LayerPairs layer_pairs(const Frame& then, const Frame& now, double threshold_m);

// The share of sum(values) carried by the largest `fraction` of them (at least one
// value); negative values count as 0. NaN for an empty list or a zero sum.
double top_share(std::vector<double> values, double fraction);

// Indices of the `count` largest values (ties by index), ascending; and the overlap
// |a and b| / |a or b| of two ascending index sets (Jaccard; NaN when both are empty).
// Used for persistence: do the most-shifted elements of one interval stay the most
// shifted in the next?
std::vector<std::size_t> top_indices(const std::vector<double>& values, std::size_t count);
double overlap(const std::vector<std::size_t>& a, const std::vector<std::size_t>& b);

// Uplift zones between two frames: the positive uplift summed in x bins of bin_m [m]
// from 0 to now.backstop_x_m; runs of bins at or above a quarter of the largest bin are
// zones; the uplift-weighted x centres [m] of those that come no closer than one bin to
// the left wall (start after bin 1) or the backstop (end before the last two bins).
std::vector<double> uplift_zone_centres(const Frame& then, const Frame& now, double bin_m);

}  // namespace decm
