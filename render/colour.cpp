// Colours and views: the CPU side of the renderer (no GL), shared by draw(), the colour
// bar, pick() and the tests.
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "render/layout.h"
#include "render/renderer.h"
#include "render/walls.h"

namespace decm::render {

bool parse_mode(const std::string& s, ColourMode& out) {
  static const std::pair<const char*, ColourMode> kNames[] = {{"height", ColourMode::Height},
                                                              {"shift", ColourMode::Shift},
                                                              {"uplift", ColourMode::Uplift},
                                                              {"velocity", ColourMode::Velocity},
                                                              {"force", ColourMode::Force}};
  for (const auto& [n, m] : kNames)
    if (s == n) {
      out = m;
      return true;
    }
  return false;
}

bool parse_colormap(const std::string& s, Colormap& out) {
  if (s == "greys" || s == "grays") {
    out = Colormap::Greys;
    return true;
  }
  if (s == "viridis") {
    out = Colormap::Viridis;
    return true;
  }
  if (s == "diverging") {
    out = Colormap::Diverging;
    return true;
  }
  return false;
}

const char* mode_name(ColourMode m) {
  switch (m) {
    case ColourMode::Height: return "height";
    case ColourMode::Shift: return "shift";
    case ColourMode::Uplift: return "uplift";
    case ColourMode::Velocity: return "velocity";
    case ColourMode::Force: return "force";
  }
  return "?";
}

const char* colormap_name(Colormap c) {
  return c == Colormap::Viridis ? "viridis" : c == Colormap::Diverging ? "diverging" : "greys";
}

namespace {
// viridis (matplotlib, CC0) sampled at t = 0, 0.1, ..., 1; linear in between.
constexpr std::array<std::array<unsigned char, 3>, 11> kViridis = {{{0x44, 0x01, 0x54},
                                                                     {0x48, 0x24, 0x75},
                                                                     {0x41, 0x44, 0x87},
                                                                     {0x35, 0x5f, 0x8d},
                                                                     {0x2a, 0x78, 0x8e},
                                                                     {0x21, 0x91, 0x8c},
                                                                     {0x22, 0xa8, 0x84},
                                                                     {0x44, 0xbf, 0x70},
                                                                     {0x7a, 0xd1, 0x51},
                                                                     {0xbd, 0xdf, 0x26},
                                                                     {0xfd, 0xe7, 0x25}}};

// Greys: the value with no deformation is a light mid grey (the paper's "grey
// background"), full scale is black.
constexpr double kGreyZero = 0.78;
constexpr double kGreyNegative = kNegativeShiftGrey;
constexpr Rgb kNoData = {0.6f, 0.6f, 0.6f};

Rgb grey(double v) {
  const auto g = static_cast<float>(std::clamp(v, 0.0, 1.0));
  return {g, g, g};
}

// The diverging map at t in -1..1: blue, white at 0, red (the ends of ColorBrewer's RdBu).
constexpr Rgb kDown = {0.13f, 0.40f, 0.67f}, kZero = {0.97f, 0.97f, 0.97f}, kUp = {0.70f, 0.09f, 0.17f};
Rgb diverging(double t) {
  t = std::clamp(t, -1.0, 1.0);
  const Rgb& end = t < 0 ? kDown : kUp;
  const auto a = static_cast<float>(std::abs(t));
  return {kZero.r + a * (end.r - kZero.r), kZero.g + a * (end.g - kZero.g), kZero.b + a * (end.b - kZero.b)};
}

double percentile(std::vector<float> v, double q) {
  if (v.empty()) return 0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

const std::vector<float>* field_of(const Frame& f, ColourMode m) {
  switch (m) {
    case ColourMode::Shift: return &f.shift;
    case ColourMode::Uplift: return &f.uplift;
    case ColourMode::Velocity: return &f.speed;
    case ColourMode::Force: return &f.force;
    case ColourMode::Height: return nullptr;
  }
  return nullptr;
}
}  // namespace

Rgb colormap_at(Colormap c, double t) {
  t = std::clamp(t, 0.0, 1.0);
  if (c == Colormap::Greys) return grey(kGreyZero * (1 - t));
  if (c == Colormap::Diverging) return diverging(t);
  const double u = t * 10;
  const auto k = std::min<std::size_t>(9, static_cast<std::size_t>(u));
  const double a = u - static_cast<double>(k);
  auto ch = [&](int j) {
    return static_cast<float>(((1 - a) * kViridis[k][j] + a * kViridis[k + 1][j]) / 255.0);
  };
  return {ch(0), ch(1), ch(2)};
}

Rgb height_band_colour(Colormap c, int band, int bands) {
  bands = std::max(1, bands);
  band = std::clamp(band, 0, bands - 1);
  if (c == Colormap::Viridis) return colormap_at(c, bands > 1 ? double(band) / (bands - 1) : 0.5);
  // Fig. 15: two halves, bottom dark grey, top black; otherwise alternating greys.
  if (bands == 2) return grey(band == 0 ? 0.45 : 0.08);
  return grey(band % 2 == 0 ? 0.40 : 0.72);
}

int effective_bands(const DrawOptions& o, const ColourScale& s) {
  // 0 (or less): one band per layer; never more bands than layers, or neighbouring
  // layers would share a shade
  if (o.height_bands <= 0) return std::max(1, s.nlayers);
  return s.nlayers > 1 ? std::min(o.height_bands, s.nlayers) : o.height_bands;
}

ColourScale colour_scale(const Frame& f, const DrawOptions& o) {
  ColourScale s;
  const std::size_t n = f.size();
  if (o.mode == ColourMode::Height) {
    s.has_field = true;
    int mx = 0;
    for (auto l : f.layer) mx = std::max(mx, static_cast<int>(l));
    s.nlayers = mx + 1;
    return s;
  }
  const auto* v = field_of(f, o.mode);
  s.has_field = v && v->size() == n && n > 0;
  switch (o.mode) {
    case ColourMode::Shift: s.max = o.shift_saturation_m; break;
    case ColourMode::Uplift: s.max = o.uplift_saturation_m; break;
    case ColourMode::Velocity:
      // 99th percentile: one element thrown out of the wedge must not grey out the rest
      s.max = o.velocity_max > 0 ? o.velocity_max : (s.has_field ? percentile(*v, 0.99) : 1.0);
      break;
    case ColourMode::Force:
      s.max = o.force_max > 0 ? o.force_max : (s.has_field ? percentile(*v, 0.99) : 1.0);
      break;
    case ColourMode::Height: break;
  }
  if (!(s.max > 0)) s.max = 1;
  return s;
}

Rgb element_colour(const Frame& f, std::size_t i, const DrawOptions& o, const ColourScale& s) {
  if (!s.has_field) return kNoData;
  switch (o.mode) {
    case ColourMode::Height: {
      // Band by initial layer when the pack has layers, else by initial height.
      const int bands = effective_bands(o, s);
      int band = 0;
      if (f.layer.size() == f.size()) {
        band = static_cast<int>(static_cast<long long>(f.layer[i]) * bands / std::max(1, s.nlayers));
      } else if (f.y0.size() == f.size() && f.height0_m > 0) {
        band = static_cast<int>(f.y0[i] / f.height0_m * bands);
      }
      return height_band_colour(o.cmap, band, bands);
    }
    case ColourMode::Shift: {
      const double v = f.shift[i];
      // Light grey marks the paper's "highly compressed" elements: the elastic shortening
      // of a loaded foreland (centimetres to a metre) stays the background grey.
      if (v < -0.01 * s.max && o.cmap == Colormap::Greys) return grey(kGreyNegative);
      if (v < 0) return colormap_at(o.cmap, 0.0);
      return colormap_at(o.cmap, v / s.max);
    }
    case ColourMode::Uplift: {
      const double t = f.uplift[i] / s.max;  // -1 .. 1
      if (o.cmap == Colormap::Viridis) return colormap_at(o.cmap, 0.5 + 0.5 * t);
      if (o.cmap == Colormap::Diverging) return diverging(t);
      // dark up, light down
      if (t >= 0) return grey(kGreyZero * (1 - std::min(t, 1.0)));
      return grey(kGreyZero + (0.97 - kGreyZero) * std::min(-t, 1.0));
    }
    case ColourMode::Velocity: return colormap_at(o.cmap, f.speed[i] / s.max);
    case ColourMode::Force: return colormap_at(o.cmap, f.force[i] / s.max);
  }
  return kNoData;
}

Rgb element_colour(const Frame& f, std::size_t i, const DrawOptions& o) {
  return element_colour(f, i, o, colour_scale(f, o));
}

void WorldBox::unite(const WorldBox& b) {
  x0 = std::min(x0, b.x0);
  x1 = std::max(x1, b.x1);
  y0 = std::min(y0, b.y0);
  y1 = std::max(y1, b.y1);
}

namespace {
// The surface of the pack: per column of width `bin` from xmin, the top of the elements
// connected to the base through gaps smaller than 1.5 diameters, so that elements thrown
// up (or a spray from an unstable run) do not set the picture's height.
std::vector<double> surface(const Frame& f, double xmin, double bin, std::size_t nb) {
  std::vector<std::vector<std::pair<float, float>>> cols(nb);  // (bottom, top) of elements
  for (std::size_t i = 0; i < f.size(); ++i) {
    const auto k = static_cast<long long>((f.x[i] - xmin) / bin);
    if (k >= 0 && k < static_cast<long long>(nb)) cols[k].push_back({f.y[i] - f.r[i], f.y[i] + f.r[i]});
  }
  std::vector<double> top(nb, 0);
  for (std::size_t k = 0; k < nb; ++k) {
    auto& c = cols[k];
    std::sort(c.begin(), c.end());
    double t = 0;
    for (const auto& [lo, hi] : c) {
      if (lo > t + 1.5 * bin) break;
      t = std::max(t, double(hi));
    }
    top[k] = t;
  }
  return top;
}
}  // namespace

namespace {
// The model's extent in x (elements and walls, the base left out), its surface in 2R
// columns, and the wedge's toe in it.
struct Extent {
  double xmin = 0, xmax = 0, top = 0, h0 = 0, rmean = 1, bx = 0, toe = 0;
};
Extent extent_of(const Frame& f) {
  Extent e;
  const std::size_t n = f.size();
  double rmean = 0;
  e.xmax = std::max(f.length0_m, f.backstop_x_m + f.convergence_m);
  for (std::size_t i = 0; i < n; ++i) {
    rmean += f.r[i];
    e.xmin = std::min(e.xmin, double(f.x[i] - f.r[i]));
    e.xmax = std::max(e.xmax, double(f.x[i] + f.r[i]));
  }
  e.rmean = n ? rmean / double(n) : 1;
  for (const auto& w : drawn_walls(f)) {
    if (w.kind == WallKind::Base) continue;  // the base may be drawn long
    e.xmin = std::min<double>(e.xmin, std::min(w.x0, w.x1));
    e.xmax = std::max<double>(e.xmax, std::max(w.x0, w.x1));
  }
  const double bin = 2 * e.rmean;
  const auto nb = static_cast<std::size_t>(std::max(1.0, std::ceil((e.xmax - e.xmin) / bin)));
  const auto col = surface(f, e.xmin, bin, nb);
  for (double t : col) e.top = std::max(e.top, t);
  e.h0 = f.height0_m > 0 ? f.height0_m : e.top;
  // The wedge: from the backstop leftwards over the columns that stand above the initial
  // surface, gaps shorter than 3 pack heights allowed (pop-ups ahead of the wedge).
  e.bx = f.backstop_x_m > 0 ? f.backstop_x_m : e.xmax;
  const double threshold = e.h0 + 2 * e.rmean;
  e.toe = e.bx;
  double last_high = e.bx;
  for (std::size_t k = nb; k-- > 0;) {
    const double xc = e.xmin + (double(k) + 0.5) * bin;
    if (xc > e.bx) continue;
    if (col[k] > threshold) {
      e.toe = xc;
      last_high = xc;
    } else if (last_high - xc > 3 * e.h0) {
      break;
    }
  }
  return e;
}
}  // namespace

WorldBox frame_box(const Frame& f, bool wedge_only) {
  const Extent e = extent_of(f);
  WorldBox b{e.xmin, e.xmax, 0.0, std::max(e.top, e.h0) + 2 * e.rmean};
  if (!wedge_only || f.size() == 0) return b;
  const double span = std::max(e.bx - e.toe, 10 * e.h0);
  b.x0 = std::max(e.xmin, e.bx - span - 1.5 * e.h0);
  b.x1 = std::min(e.xmax, e.bx + 0.12 * span);
  return b;
}

WedgeExtent wedge_extent(const Frame& f) {
  const Extent e = extent_of(f);
  return {e.toe, e.bx, e.top, e.h0, e.rmean};
}

View view_for_box(const WorldBox& b, int width_px, int height_px, float ui_scale) {
  const double top = layout::kTitleBand * ui_scale, bottom = layout::kBottomBand * ui_scale;
  const double pad = layout::kSidePad * ui_scale;
  const double uw = std::max(1.0, width_px - 2 * pad), uh = std::max(1.0, height_px - top - bottom);
  View v;
  v.m_per_px = std::max((b.x1 - b.x0) / uw, (b.y1 - b.y0) / uh);
  if (!(v.m_per_px > 0)) v.m_per_px = 1;
  v.cx_m = 0.5 * (b.x0 + b.x1);
  // world y at pixel row Y (top-left origin) is cy - (Y - h/2) * mpp; put b.y0 at the
  // bottom of the free area.
  const double y_bottom_px = height_px - bottom;
  v.cy_m = b.y0 + (y_bottom_px - 0.5 * height_px) * v.m_per_px;
  return v;
}

View fit_view(const Frame& f, int width_px, int height_px, bool wedge_only, float ui_scale) {
  return view_for_box(frame_box(f, wedge_only), width_px, height_px, ui_scale);
}

}  // namespace decm::render
