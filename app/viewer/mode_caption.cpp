#include "app/viewer/mode_caption.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace decm::app {

double wedge_toe_x(const Frame& f) {
  const std::size_t n = f.size();
  if (n == 0) return f.backstop_x_m;
  double r = 0;
  for (float ri : f.r) r = std::max(r, static_cast<double>(ri));
  const double bin = 2 * r;
  const double x_end = f.backstop_x_m;
  const auto nbins = static_cast<std::size_t>(std::max(1.0, std::ceil(x_end / bin)));
  std::vector<double> top(nbins, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const double xi = f.x[i];
    if (xi < 0 || xi >= x_end) continue;
    auto& t = top[std::min(nbins - 1, static_cast<std::size_t>(xi / bin))];
    t = std::max(t, static_cast<double>(f.y[i] + f.r[i]));
  }
  double peak = 0;
  for (double t : top) peak = std::max(peak, t);
  const double threshold = f.height0_m + std::max(2 * r, 0.1 * (peak - f.height0_m));
  if (peak < threshold) return x_end;
  // start at the highest bin within a few diameters of the backstop, walk left
  int below = 0;
  std::size_t toe = nbins;
  for (std::size_t j = nbins; j-- > 0;) {
    if (top[j] >= threshold) {
      below = 0;
      toe = j;
    } else if (toe < nbins && ++below >= 3) {
      break;
    }
  }
  return toe < nbins ? static_cast<double>(toe) * bin : x_end;
}

ModeCaption classify_mode(const Frame& f, double position_hint) {
  ModeCaption m;
  if (f.settling) {
    m.kind = ModeCaption::Settling;
    m.text = "Settling: the pack comes to rest under gravity";
    return m;
  }
  const std::size_t n = f.size();
  if (f.uplift.size() != n || n == 0 || f.convergence_m <= 0) {
    m.text = "Compression starting";
    return m;
  }
  // "strong" uplift: above half of the 98th percentile, and above a tenth of a radius
  std::vector<float> up(f.uplift.begin(), f.uplift.end());
  const std::size_t k = std::min(n - 1, static_cast<std::size_t>(0.98 * static_cast<double>(n)));
  std::nth_element(up.begin(), up.begin() + static_cast<std::ptrdiff_t>(k), up.end());
  const double p98 = up[k];
  const double r = f.r.empty() ? 1.0 : f.r[0];
  if (p98 < 0.1 * r) {
    m.text = "Compression starting: no uplift yet";
    return m;
  }
  const double threshold = 0.5 * p98;
  const double toe = wedge_toe_x(f);
  double sw = 0, sx = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (f.uplift[i] < threshold || f.x[i] < toe) continue;
    sw += f.uplift[i];
    sx += f.uplift[i] * f.x[i];
  }
  // a wedge shorter than about one and a half pack heights has no toe and interior yet
  if (sw <= 0 || f.backstop_x_m - toe < std::max(4 * r, 1.5 * f.height0_m)) {
    m.text = "Compression starting: the wedge is forming at the backstop";
    return m;
  }
  m.uplift_x_m = sx / sw;
  const double span = f.backstop_x_m - toe;
  m.position = std::clamp((m.uplift_x_m - toe) / span, 0.0, 1.0);
  if (position_hint >= 0) m.position = position_hint;
  // The wedge's interior rises a little everywhere; what tells the modes apart is whether
  // the strongest uplift sits in the third of the wedge next to the backstop.
  char buf[160];
  if (m.position > 2.0 / 3.0) {
    m.kind = ModeCaption::Underthrusting;
    std::snprintf(buf, sizeof buf, "Underthrusting: uplift near the backstop (%.1f km from it)",
                  (f.backstop_x_m - m.uplift_x_m) / 1000);
  } else {
    m.kind = ModeCaption::Frontal;
    std::snprintf(buf, sizeof buf, "Frontal accretion: pop-ups near the toe (%.1f km from the backstop)",
                  (f.backstop_x_m - m.uplift_x_m) / 1000);
  }
  m.text = buf;
  return m;
}

}  // namespace decm::app
