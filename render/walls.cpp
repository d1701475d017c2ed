#include "render/walls.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace decm::render {

std::vector<WallSegment> drawn_walls(const Frame& f) {
  float r_max = 0;
  for (float r : f.r) r_max = std::max(r_max, r);
  const auto top = static_cast<float>(f.height0_m * 1.5 + 4.0 * r_max);
  const auto length = static_cast<float>(f.length0_m);
  std::vector<WallSegment> out;
  out.reserve(f.walls.size() + kFootSegments);
  for (WallSegment d : f.walls) {
    if (d.kind == WallKind::TopPlate) {
      out.push_back(d);
      continue;
    }
    if (d.x0 == d.x1) {  // vertical
      d.y0 = std::max(d.y0, 0.0f);
      d.y1 = std::min(d.y1, top);
      if (d.kind == WallKind::Backstop && f.foot_radius_m > 0) d.y0 = static_cast<float>(f.foot_radius_m);
    } else {
      d.x0 = std::max(d.x0, 0.0f);
      d.x1 = std::min(d.x1, length);
    }
    out.push_back(d);
  }
  if (f.foot_radius_m > 0) {
    const double R = f.foot_radius_m, cx = f.foot_x_m;
    for (int i = 0; i < kFootSegments; ++i) {
      const double a0 = -0.5 * std::numbers::pi * (1.0 - double(i) / kFootSegments);
      const double a1 = -0.5 * std::numbers::pi * (1.0 - double(i + 1) / kFootSegments);
      WallSegment d;
      d.kind = WallKind::Fixed;
      d.x0 = static_cast<float>(cx + R * std::cos(a0));
      d.y0 = static_cast<float>(R + R * std::sin(a0));
      d.x1 = static_cast<float>(cx + R * std::cos(a1));
      d.y1 = static_cast<float>(R + R * std::sin(a1));
      out.push_back(d);
    }
  }
  return out;
}

}  // namespace decm::render
