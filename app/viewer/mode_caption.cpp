#include "app/viewer/mode_caption.h"

#include <algorithm>
#include <cstdio>
#include <vector>

namespace decm::app {

ModeCaption classify_mode(const Frame& f, double toe_x_m) {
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
  double sw = 0, sx = 0, toe = toe_x_m, xmin = 1e300;
  for (std::size_t i = 0; i < n; ++i) {
    if (f.uplift[i] > 0.1 * p98) xmin = std::min(xmin, static_cast<double>(f.x[i]));
    if (f.uplift[i] < threshold) continue;
    sw += f.uplift[i];
    sx += f.uplift[i] * f.x[i];
  }
  if (toe <= 0 || toe >= f.backstop_x_m) toe = xmin;
  m.uplift_x_m = sx / sw;
  const double span = std::max(f.backstop_x_m - toe, 1.0);
  m.position = std::clamp((m.uplift_x_m - toe) / span, 0.0, 1.0);
  // The wedge's interior rises a little everywhere; what tells the modes apart is whether
  // the strongest uplift sits in the third next to the backstop.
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
