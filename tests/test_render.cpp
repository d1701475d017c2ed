// The renderer, headless: known scenes give known colours at known pixels.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>

#include <unistd.h>

#include <stb/stb_image.h>

#include "engine/stages.h"
#include "render/headless.h"
#include "render/movie.h"
#include "render/walls.h"

using namespace decm;
using render::ColourMode;

namespace {

// A frame of a few big discs in a 10 km x 5 km box: element k at (1000 + 2000 k, 1000).
Frame scene(int n = 4) {
  Frame f;
  f.title = "scene";
  f.mu_e = 0.5;
  f.mu_b = 0.3;
  f.length0_m = 10000;
  f.height0_m = 2000;
  f.backstop_x_m = 9500;
  f.convergence_m = 500;
  for (int k = 0; k < n; ++k) {
    f.x.push_back(1000.0f + 2000.0f * k);
    f.y.push_back(1000);
    f.r.push_back(400);
    f.theta.push_back(0);
    f.x0.push_back(f.x.back());
    f.y0.push_back(500.0f * k);
    f.layer.push_back(k);
  }
  return f;
}

// pixel of world point (x, y) in a w x h picture drawn with v (top-left origin)
std::pair<int, int> pixel_of(const render::View& v, double x, double y, int w, int h) {
  return {int(std::lround(0.5 * w + (x - v.cx_m) / v.m_per_px)), int(std::lround(0.5 * h - (y - v.cy_m) / v.m_per_px))};
}

struct Px {
  int r, g, b, a;
};
Px at(const std::vector<unsigned char>& img, int w, int x, int y) {
  const auto* p = &img[(std::size_t(y) * w + x) * 4];
  return {p[0], p[1], p[2], p[3]};
}

void require_colour(const Px& p, const render::Rgb& c) {
  CHECK(std::abs(p.r - int(std::lround(c.r * 255))) <= 2);
  CHECK(std::abs(p.g - int(std::lround(c.g * 255))) <= 2);
  CHECK(std::abs(p.b - int(std::lround(c.b * 255))) <= 2);
  CHECK(p.a == 255);
}

render::View plain_view(int w, int h) {
  render::View v;
  v.cx_m = 5000;
  v.cy_m = 2500;
  v.m_per_px = 10000.0 / w;
  (void)h;
  return v;
}

render::FrameWriter& writer() {
  static render::FrameWriter fw(400, 200);
  return fw;
}

}  // namespace

TEST_CASE("mode and colour-map names parse both ways") {
  for (auto m : {ColourMode::Height, ColourMode::Shift, ColourMode::Uplift, ColourMode::Velocity, ColourMode::Force}) {
    ColourMode back{};
    REQUIRE(render::parse_mode(render::mode_name(m), back));
    CHECK(back == m);
  }
  ColourMode m{};
  CHECK_FALSE(render::parse_mode("heights", m));
  render::Colormap c{};
  CHECK(render::parse_colormap("viridis", c));
  CHECK(c == render::Colormap::Viridis);
  CHECK(render::parse_colormap("greys", c));
  CHECK(c == render::Colormap::Greys);
  CHECK(render::parse_colormap("diverging", c));
  CHECK(std::string(render::colormap_name(c)) == "diverging");
  CHECK_FALSE(render::parse_colormap("jet", c));
}

TEST_CASE("a known scene renders the disc colours at the disc centres, upright") {
  auto& fw = writer();
  const int w = fw.width(), h = fw.height();
  Frame f = scene();
  render::DrawOptions o;
  o.title = o.scale_bar = o.colour_bar = o.shortening_line = false;
  o.height_bands = 4;
  const render::View v = plain_view(w, h);
  const auto img = fw.render(f, o, v);
  REQUIRE(img.size() == std::size_t(w) * h * 4);
  for (std::size_t k = 0; k < f.size(); ++k) {
    const auto [x, y] = pixel_of(v, f.x[k], f.y[k], w, h);
    require_colour(at(img, w, x, y), render::height_band_colour(o.cmap, int(k), 4));
  }
  // background is white; the bands alternate dark and light
  const auto [bx, by] = pixel_of(v, 2000, 2000, w, h);
  require_colour(at(img, w, bx, by), {1, 1, 1});
  CHECK(render::height_band_colour(o.cmap, 0, 4).r < render::height_band_colour(o.cmap, 1, 4).r);
  // never more bands than layers: with the default 15 bands, 4 layers still alternate
  render::DrawOptions o15;
  const auto s15 = render::colour_scale(f, o15);
  CHECK(render::effective_bands(o15, s15) == 4);
  for (std::size_t k = 1; k < f.size(); ++k)
    CHECK(render::element_colour(f, k, o15, s15).r != render::element_colour(f, k - 1, o15, s15).r);

  // upright: a disc high up lands in the top half of the image, one low in the bottom half
  Frame g = scene(1);
  g.y[0] = 4000;
  const auto up = fw.render(g, o, v);
  const auto [ux, uy] = pixel_of(v, g.x[0], 4000, w, h);
  REQUIRE(uy < h / 2);
  require_colour(at(up, w, ux, uy), render::height_band_colour(o.cmap, 0, 4));
  require_colour(at(up, w, ux, h - 1 - uy), {1, 1, 1});
}

TEST_CASE("disc edges are antialiased and discs are round") {
  auto& fw = writer();
  const int w = fw.width(), h = fw.height();
  Frame f = scene(1);
  render::DrawOptions o;
  o.title = o.scale_bar = o.colour_bar = o.shortening_line = false;
  const render::View v = plain_view(w, h);
  const auto img = fw.render(f, o, v);
  const auto [cx, cy] = pixel_of(v, f.x[0], f.y[0], w, h);
  const double r_px = f.r[0] / v.m_per_px;  // 16 px
  // inside along both axes the disc colour (rim darkening is within 1.5 px of the edge)
  const auto inside = render::height_band_colour(o.cmap, 0, 15);
  for (auto [dx, dy] : {std::pair{int(r_px) - 3, 0}, {0, int(r_px) - 3}, {-(int(r_px) - 3), 0}, {0, -(int(r_px) - 3)}})
    require_colour(at(img, w, cx + dx, cy + dy), inside);
  // outside the corner of the bounding square: white (round, not square)
  const int d = int(0.8 * r_px);
  require_colour(at(img, w, cx + d, cy + d), {1, 1, 1});
  // somewhere along the edge a pixel between disc and background (antialiasing)
  bool partial = false;
  for (int x = cx; x < cx + int(r_px) + 3; ++x) {
    const Px p = at(img, w, x, cy - int(0.6 * r_px));
    partial |= p.r > 110 && p.r < 250;
  }
  CHECK(partial);
}

TEST_CASE("each colour mode on a hand-made stage file") {
  const auto dir = std::filesystem::temp_directory_path() / ("decm_render_test_stage_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "stages.bin").string();
  Frame f0 = scene();
  StageHeader hd = StageHeader::of(f0);
  hd.title = "hand";
  hd.mu_e = 0.5;
  hd.mu_b = 0.3;
  {
    StageWriter sw(path, hd, false, 0);
    f0.speed = {0, 1, 2, 4};
    f0.force = {0, 1e8, 2e8, 4e8};
    sw.append(f0);
    Frame f1 = f0;
    f1.step = 1000;
    f1.convergence_m = 1000;
    // element 3 goes up 600 m, element 2 down 300 m; element 1 moves away from 0 by 300 m
    f1.y[3] += 600;
    f1.y[2] -= 300;
    f1.x[1] += 300;
    sw.append(f1);
  }
  StageReader rd(path);
  REQUIRE(rd.count() == 2);
  Frame then = rd.read(0), now = rd.read(1);
  fill_interval_fields(then, now, 3.0);  // big discs far apart: widen the neighbour reach
  REQUIRE(now.uplift.size() == 4);
  CHECK(now.uplift[3] == Approx(600));
  CHECK(now.uplift[2] == Approx(-300));

  auto& fw = writer();
  const int w = fw.width(), h = fw.height();
  const render::View v = plain_view(w, h);
  for (auto mode : {ColourMode::Height, ColourMode::Shift, ColourMode::Uplift, ColourMode::Velocity, ColourMode::Force})
    for (auto cmap : {render::Colormap::Greys, render::Colormap::Viridis, render::Colormap::Diverging}) {
      INFO(render::mode_name(mode) << " " << render::colormap_name(cmap));
      render::DrawOptions o;
      o.mode = mode;
      o.cmap = cmap;
      o.title = o.scale_bar = o.colour_bar = o.shortening_line = false;
      const auto img = fw.render(now, o, v);
      const auto s = render::colour_scale(now, o);
      CHECK(s.has_field);
      for (std::size_t k = 0; k < now.size(); ++k) {
        const auto [x, y] = pixel_of(v, now.x[k], now.y[k], w, h);
        require_colour(at(img, w, x, y), render::element_colour(now, k, o, s));
      }
    }
  // the paper's greys: up is dark, down light; large shift dark; negative shift light grey
  render::DrawOptions o;
  o.mode = ColourMode::Uplift;
  CHECK(render::element_colour(now, 3, o).r < render::element_colour(now, 0, o).r);
  CHECK(render::element_colour(now, 2, o).r > render::element_colour(now, 0, o).r);
  o.mode = ColourMode::Shift;
  Frame s = now;
  s.shift = {-10, 0, 250, 600};
  CHECK(render::element_colour(s, 0, o).r == Approx(render::kNegativeShiftGrey));
  s.shift[0] = -2;  // elastic compaction, under 1 % of the saturation: background grey
  CHECK(render::element_colour(s, 0, o).r == Approx(render::element_colour(s, 1, o).r));
  CHECK(render::element_colour(s, 1, o).r > render::element_colour(s, 2, o).r);
  CHECK(render::element_colour(s, 3, o).r == Approx(0).margin(1e-6));  // saturated: black
  // the diverging map: up red, down blue, zero white, not the pack's grey
  o.mode = ColourMode::Uplift;
  o.cmap = render::Colormap::Diverging;
  const auto up = render::element_colour(now, 3, o), down = render::element_colour(now, 2, o),
             zero = render::element_colour(now, 0, o);
  CHECK((up.r > up.b && up.r > 0.5f));
  CHECK((down.b > down.r && down.b > 0.5f));
  CHECK((zero.r > 0.9f && zero.g > 0.9f && zero.b > 0.9f));
  o.cmap = render::Colormap::Greys;
  // a field that was not computed is drawn, not crashed on
  o.mode = ColourMode::Force;
  Frame nf = now;
  nf.force.clear();
  CHECK_FALSE(render::colour_scale(nf, o).has_field);
  fw.render(nf, o, v);
  std::filesystem::remove_all(dir);
}

TEST_CASE("walls as far as they reach are drawn beside the pack, the foot as a polyline") {
  const float inf = std::numeric_limits<float>::infinity();
  Frame f;
  f.length0_m = 10000;
  f.height0_m = 1000;
  f.r = {40, 50};
  f.backstop_x_m = 9000;
  f.walls = {{WallKind::Base, -inf, 0, inf, 0}, {WallKind::Left, 0, -inf, 0, inf},
             {WallKind::Backstop, 9000, -inf, 9000, inf}};
  const auto d = render::drawn_walls(f);
  REQUIRE(d.size() == 3);
  const float top = 1.5f * 1000 + 4 * 50;
  CHECK(d[0].x0 == 0.0f);
  CHECK(d[0].x1 == 10000.0f);
  CHECK(d[1].y0 == 0.0f);
  CHECK(d[1].y1 == top);
  CHECK(d[2].y0 == 0.0f);
  CHECK(d[2].y1 == top);
  // cut once, cut the same again (stage files before format 3 hold the walls drawn)
  Frame g = f;
  g.walls = d;
  const auto again = render::drawn_walls(g);
  REQUIRE(again.size() == d.size());
  for (std::size_t q = 0; q < d.size(); ++q) CHECK((again[q].y1 == d[q].y1 && again[q].x1 == d[q].x1));
  // a rounded foot: the backstop's plane above it, the quarter circle from the base to it
  f.foot_radius_m = 100;
  f.foot_x_m = 8900;
  const auto e = render::drawn_walls(f);
  REQUIRE(e.size() == 3 + render::kFootSegments);
  CHECK(e[2].y0 == 100.0f);
  const WallSegment &first = e[3], &last = e.back();
  CHECK(first.x0 == Approx(8900).margin(1e-3));
  CHECK(first.y0 == Approx(0).margin(1e-3));
  CHECK(last.x1 == Approx(9000).margin(1e-3));
  CHECK(last.y1 == Approx(100).margin(1e-3));
  for (std::size_t q = 4; q < e.size(); ++q) {
    CHECK(e[q].x0 == Approx(e[q - 1].x1));
    CHECK(e[q].y0 == Approx(e[q - 1].y1));
  }
}

TEST_CASE("title, scale bar and colour bar draw text and marks where expected") {
  auto& fw = writer();
  const int w = fw.width(), h = fw.height();
  Frame f = scene();
  render::DrawOptions o;
  const auto v = render::fit_view(f, w, h, false);
  const auto with = fw.render(f, o, v);
  o.title = o.scale_bar = o.colour_bar = false;
  const auto without = fw.render(f, o, v);
  auto dark_in = [&](const std::vector<unsigned char>& img, int x0, int y0, int x1, int y1) {
    int n = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) n += at(img, w, x, y).r < 100;
    return n;
  };
  CHECK(dark_in(with, 0, 0, w, 30) > 50);  // the title line
  CHECK(dark_in(without, 0, 0, w, 30) == 0);
  CHECK(dark_in(with, 0, h - 50, 100, h) > 50);  // the scale bar
  CHECK(dark_in(without, 0, h - 50, 100, h) == 0);
}

TEST_CASE("fit_view keeps the whole model and the wedge zoom in the picture") {
  Frame f = scene();
  for (bool wedge : {false, true}) {
    const auto v = render::fit_view(f, 800, 400, wedge);
    const auto [x0, y0] = pixel_of(v, 0, 0, 800, 400);
    const auto [x1, y1] = pixel_of(v, f.backstop_x_m, 1400, 800, 400);
    CHECK(x0 >= 0);
    CHECK(x1 <= 800);
    CHECK(y1 >= 0);
    CHECK(y0 <= 400);
  }
}

TEST_CASE("pick finds the element under a pixel") {
  Frame f = scene();
  auto& fw = writer();
  const int w = fw.width(), h = fw.height();
  const render::View v = plain_view(w, h);
  for (std::size_t k = 0; k < f.size(); ++k) {
    const auto [x, y] = pixel_of(v, f.x[k] + 100, f.y[k] - 100, w, h);
    CHECK(fw.renderer().pick(f, v, x, y, w, h) == int(k));
  }
  const auto [x, y] = pixel_of(v, 2000, 3000, w, h);
  CHECK(fw.renderer().pick(f, v, x, y, w, h) == -1);
}

TEST_CASE("a PNG has the size and the pixels drawn") {
  auto& fw = writer();
  const int w = fw.width(), h = fw.height();
  Frame f = scene();
  render::DrawOptions o;
  o.title = o.scale_bar = o.colour_bar = o.shortening_line = false;
  const auto v = plain_view(w, h);
  const auto img = fw.render(f, o, v);
  const auto path = (std::filesystem::temp_directory_path() / ("decm_render_test_" + std::to_string(getpid()) + ".png")).string();
  REQUIRE(render::write_png(path, w, h, img));
  int rw = 0, rh = 0, ch = 0;
  unsigned char* back = stbi_load(path.c_str(), &rw, &rh, &ch, 4);
  REQUIRE(back);
  CHECK(rw == w);
  CHECK(rh == h);
  CHECK(std::equal(img.begin(), img.end(), back));
  stbi_image_free(back);
  std::filesystem::remove(path);
  CHECK_FALSE(render::write_png("/nonexistent-dir/x.png", w, h, img));
}

TEST_CASE("an MP4 from the movie pipe has the frames written") {
  if (render::MoviePipe::find_ffmpeg().empty()) {
    WARN("ffmpeg not installed: skipped");
    return;
  }
  const auto path = (std::filesystem::temp_directory_path() / ("decm_render_test_" + std::to_string(getpid()) + ".mp4")).string();
  render::FrameWriter fw(160, 90);
  {
    render::MoviePipe movie(path, 160, 90, 10);
    Frame f = scene();
    render::DrawOptions o;
    for (int k = 0; k < 12; ++k) {
      f.x[0] = 1000.0f + 500.0f * k;
      movie.add(fw.render(f, o, false));
    }
    movie.finish();
    CHECK(movie.frames() == 12);
  }
  const std::string cmd = "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                          "stream=nb_read_frames,width,height,pix_fmt,codec_name -of csv=p=0 '" + path + "'";
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p);
  char buf[256] = {};
  const std::size_t got = std::fread(buf, 1, sizeof buf - 1, p);
  pclose(p);
  const std::string out(buf, got);
  CHECK(out.find("h264,160,90,yuv420p,12") != std::string::npos);
  std::filesystem::remove(path);
  CHECK_THROWS(render::MoviePipe(path, 161, 90, 10));  // odd sizes are refused
}
