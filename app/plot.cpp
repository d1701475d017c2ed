#include "app/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace decm::app {

render::Rgb series_colour(std::size_t k) {
  static const render::Rgb kColours[] = {{0.00f, 0.45f, 0.70f}, {0.84f, 0.37f, 0.00f}, {0.00f, 0.62f, 0.45f},
                                         {0.80f, 0.47f, 0.65f}, {0.90f, 0.62f, 0.00f}, {0.34f, 0.71f, 0.91f},
                                         {0.00f, 0.00f, 0.00f}, {0.94f, 0.89f, 0.26f}};
  return kColours[k % (sizeof kColours / sizeof kColours[0])];
}

namespace {
// Ticks at 1, 2 or 5 x 10^k, about `want` of them.
std::vector<double> nice_ticks(double lo, double hi, int want, double& step) {
  const double raw = (hi - lo) / std::max(1, want);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  std::vector<double> t;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step; v += step) t.push_back(std::fabs(v) < 1e-12 * step ? 0 : v);
  return t;
}

std::string tick_label(double v, double step) {
  char b[32];
  const int dec = step >= 1 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  std::snprintf(b, sizeof b, "%.*f", dec, v);
  return b;
}
}  // namespace

void draw_chart(render::Renderer& r, const Chart& c, int w, int h) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  auto fx = [&](double x) { return c.log_x ? (x > 0 ? std::log10(x) : nan) : x; };
  for (const auto& s : c.series)
    for (std::size_t k = 0; k < std::min(s.x.size(), s.y.size()); ++k) {
      const double X = fx(s.x[k]), Y = s.y[k];
      if (!std::isfinite(X) || !std::isfinite(Y)) continue;
      x0 = std::min(x0, X), x1 = std::max(x1, X), y0 = std::min(y0, Y), y1 = std::max(y1, Y);
    }
  if (!(x1 >= x0)) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (c.y_from_zero) y0 = std::min(0.0, y0);
  if (x1 == x0) x0 -= 0.5, x1 += 0.5;
  bool any_markers = false;
  for (const auto& s : c.series) any_markers |= s.markers;
  if (any_markers && !c.log_x) {  // keep markers off the axes
    const double m = 0.04 * (x1 - x0);
    x0 = x0 - m < 0 && x0 >= 0 ? 0 : x0 - m;
    x1 += m;
  }
  if (y1 == y0) y1 = y0 + 1;
  y1 += (c.notes.empty() ? 0.05 : 0.15) * (y1 - y0);  // room for the labels above the points
  if (c.log_x) {
    x0 = std::floor(x0 * 10) / 10, x1 = std::ceil(x1 * 10) / 10;
  }

  const float fs = std::max(12.0f, float(h) / 40.0f);  // text size
  const double left = 5.0 * fs, right = 1.5 * fs, top = 2.6 * fs, bottom = 3.6 * fs;
  const double pw = w - left - right, ph = h - top - bottom;
  auto PX = [&](double X) { return left + (X - x0) / (x1 - x0) * pw; };
  auto PY = [&](double Y) { return top + ph - (Y - y0) / (y1 - y0) * ph; };
  const float ink = 0.1f;

  r.clear(w, h);
  r.begin_overlay(w, h);
  r.text(0.5 * w, 1.6 * fs, c.title, fs * 1.15f, ink, ink, ink, 1, 0);
  // grid and ticks
  double ystep = 1, xstep = 1;
  for (double t : nice_ticks(y0, y1, 6, ystep)) {
    r.line(left, PY(t), left + pw, PY(t), 1, 0.88f, 0.88f, 0.88f);
    r.line(left - 6, PY(t), left, PY(t), 1.5f, ink, ink, ink);
    r.text(left - 9, PY(t) + 0.35 * fs, tick_label(t, ystep), fs, ink, ink, ink, 1, 1);
  }
  if (c.log_x) {
    for (int e = int(std::floor(x0)); e <= int(std::ceil(x1)); ++e)
      for (int m = 1; m < 10; ++m) {
        const double X = e + std::log10(double(m));
        if (X < x0 - 1e-9 || X > x1 + 1e-9) continue;
        const bool major = m == 1 || m == 2 || m == 5;
        r.line(PX(X), top + ph, PX(X), top + ph + (major ? 6 : 3), 1.5f, ink, ink, ink);
        if (major) {
          r.line(PX(X), top, PX(X), top + ph, 1, 0.88f, 0.88f, 0.88f);
          char b[32];
          std::snprintf(b, sizeof b, "%g", std::pow(10.0, X));
          r.text(PX(X), top + ph + 8 + fs, b, fs, ink, ink, ink, 1, 0);
        }
      }
  } else {
    for (double t : nice_ticks(x0, x1, 8, xstep)) {
      r.line(PX(t), top, PX(t), top + ph, 1, 0.88f, 0.88f, 0.88f);
      r.line(PX(t), top + ph, PX(t), top + ph + 6, 1.5f, ink, ink, ink);
      r.text(PX(t), top + ph + 8 + fs, tick_label(t, xstep), fs, ink, ink, ink, 1, 0);
    }
  }
  // axes box
  r.line(left, top, left, top + ph, 1.5f, ink, ink, ink);
  r.line(left, top + ph, left + pw, top + ph, 1.5f, ink, ink, ink);
  r.line(left, top, left + pw, top, 1, 0.5f, 0.5f, 0.5f);
  r.line(left + pw, top, left + pw, top + ph, 1, 0.5f, 0.5f, 0.5f);
  r.text(left + 0.5 * pw, h - 0.9 * fs, c.x_label, fs, ink, ink, ink, 1, 0);
  // y label written horizontally above the axis (the overlay has no rotated text)
  r.text(left - 4.6 * fs, top - 0.8 * fs, c.y_label, fs, ink, ink, ink, 1, -1);
  r.end_overlay();

  // series, clipped to the plot area by drawing only in-range segments
  r.begin_overlay(w, h);
  const float lw = std::max(2.0f, fs / 7);
  for (std::size_t s = 0; s < c.series.size(); ++s) {
    const auto& se = c.series[s];
    const auto col = series_colour(s);
    double px = nan, py = nan;
    for (std::size_t k = 0; k < std::min(se.x.size(), se.y.size()); ++k) {
      const double X = fx(se.x[k]), Y = se.y[k];
      if (!std::isfinite(X) || !std::isfinite(Y)) {
        px = py = nan;
        continue;
      }
      const double qx = PX(X), qy = PY(Y);
      if (std::isfinite(px)) r.line(px, py, qx, qy, lw, col.r, col.g, col.b);
      if (se.markers) {
        const double m = 0.3 * fs;
        r.rect(qx - m, qy - m, qx + m, qy + m, col.r, col.g, col.b);
      }
      px = qx, py = qy;
    }
  }
  // labels, centred above their points; one that would overlap an earlier one moves up
  // a line at a time
  {
    struct Box {
      double x0, x1, y0, y1;
    };
    std::vector<Box> placed;
    for (const auto& nt : c.notes) {
      const double X = fx(nt.x);
      if (!std::isfinite(X) || !std::isfinite(nt.y)) continue;
      const double tw = r.text_width(nt.text, fs);
      Box b{PX(X) - 0.5 * tw, PX(X) + 0.5 * tw, 0, 0};
      b.x0 = std::clamp(b.x0, left, left + pw - tw);
      b.x1 = b.x0 + tw;
      double base = PY(nt.y) - 0.9 * fs;
      for (bool moved = true; moved;) {
        moved = false;
        for (const auto& o : placed)
          if (b.x0 < o.x1 && o.x0 < b.x1 && base - fs < o.y1 && o.y0 < base + 0.3 * fs) {
            base = o.y0 - 0.3 * fs;
            moved = true;
          }
      }
      b.y0 = base - fs, b.y1 = base + 0.3 * fs;
      placed.push_back(b);
      r.text(0.5 * (b.x0 + b.x1), base, nt.text, fs * 0.9f, ink, ink, ink, 1, 0);
    }
  }
  // legend, top left inside the axes
  if (!c.series.empty()) {
    double lw_max = 0;
    for (const auto& se : c.series) lw_max = std::max(lw_max, r.text_width(se.label, fs));
    const double row = 1.45 * fs, lw_box = lw_max + 3.6 * fs, lh_box = row * double(c.series.size()) + 0.5 * fs;
    // the corner of the axes where the legend hides the fewest data points
    double bx = left + 0.8 * fs, by = top + 0.6 * fs;
    std::size_t best = std::numeric_limits<std::size_t>::max();
    for (int corner = 0; corner < 4; ++corner) {
      const double cx = corner % 2 ? left + pw - 0.8 * fs - lw_box : left + 0.8 * fs;
      const double cy = corner / 2 ? top + ph - 0.6 * fs - lh_box : top + 0.6 * fs;
      std::size_t hidden = 0;
      for (const auto& se : c.series)
        for (std::size_t k = 0; k < std::min(se.x.size(), se.y.size()); ++k) {
          const double X = fx(se.x[k]), Y = se.y[k];
          if (!std::isfinite(X) || !std::isfinite(Y)) continue;
          const double qx = PX(X), qy = PY(Y);
          hidden += qx >= cx - fs && qx <= cx + lw_box + fs && qy >= cy - fs && qy <= cy + lh_box + fs;
        }
      if (hidden < best) best = hidden, bx = cx, by = cy;
    }
    r.rect(bx, by, bx + lw_box, by + lh_box, 1, 1, 1, 0.92f);
    for (std::size_t s = 0; s < c.series.size(); ++s) {
      const auto col = series_colour(s);
      const double yy = by + 0.5 * fs + row * (double(s) + 0.5);
      r.line(bx + 0.5 * fs, yy, bx + 2.3 * fs, yy, lw, col.r, col.g, col.b);
      if (c.series[s].markers) r.rect(bx + 1.4 * fs - 0.3 * fs, yy - 0.3 * fs, bx + 1.4 * fs + 0.3 * fs, yy + 0.3 * fs, col.r, col.g, col.b);
      r.text(bx + 2.8 * fs, yy + 0.35 * fs, c.series[s].label, fs, ink, ink, ink);
    }
  }
  r.end_overlay();
}

}  // namespace decm::app
