// decm render, movie and figure on a hand-made run directory (stages.bin, metrics.csv,
// config.toml), plus the option parsing they share.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include <stb/stb_image.h>

#include "app/figure_runs.h"
#include "engine/stages.h"
#include "render/movie.h"

using namespace decm;
namespace fs = std::filesystem;

namespace {

// A little lattice pack shortened by hand: stage k has k*200 m of convergence, the
// elements near the backstop pushed up. mu_b given.
fs::path make_run(const std::string& name, double mu_b, int nstages = 6) {
  const fs::path dir = fs::temp_directory_path() / ("decm_render_cmd_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const double R = 38, L = 120 * 2 * R;
  Frame f;
  f.length0_m = L;
  f.height0_m = 2 * R + 5 * R * std::sqrt(3.0);
  for (int row = 0; row < 6; ++row)
    for (int k = 0; k < 120 - row % 2; ++k) {
      f.x0.push_back(float(R + 2 * R * k + (row % 2 ? R : 0)));
      f.y0.push_back(float(R + row * R * std::sqrt(3.0)));
      f.layer.push_back(row);
      f.r.push_back(float(R));
    }
  StageHeader h = StageHeader::of(f);
  h.title = name;
  h.mu_e = 0.5;
  h.mu_b = mu_b;
  std::ofstream metrics(dir / "metrics.csv");
  metrics << "step,time_s,convergence_m,max_height_m,ans_m,surface_slope_deg,kinetic_energy_J\n";
  {
    StageWriter sw((dir / "stages.bin").string(), h, false, 0);
    for (int s = 0; s < nstages; ++s) {
      Frame g = f;
      g.step = s * 1000;
      g.convergence_m = 200.0 * s;
      g.backstop_x_m = L - g.convergence_m;
      g.walls = {{WallKind::Base, 0, 0, float(L), 0}, {WallKind::Left, 0, 0, 0, 600},
                 {WallKind::Backstop, float(g.backstop_x_m), 0, float(g.backstop_x_m), 800}};
      g.x = g.x0;
      g.y = g.y0;
      double top = 0;
      for (std::size_t i = 0; i < g.size(); ++i) {
        const double d = L - g.x0[i];
        g.x[i] = float(g.x0[i] * g.backstop_x_m / L);
        g.y[i] = float(g.y0[i] * (1 + 2 * mu_b * std::exp(-d / 1500) * s / nstages));
        top = std::max(top, double(g.y[i] + R));
      }
      g.theta.assign(g.size(), 0);
      g.speed.assign(g.size(), 0.01f);
      g.force.assign(g.size(), 1e8f);
      sw.append(g);
      for (int q = 0; q < 2; ++q)  // metrics twice as often as stages
        metrics << (2 * s + q) * 500 << ',' << s << ',' << 200.0 * s + 100 * q << ',' << top << ','
                << 10 * mu_b * (s + 0.5 * q) << ",0,0\n";
    }
  }
  std::ofstream cfg(dir / "config.toml");
  cfg << "[material]\nmu = 0.5\n\n[base]\nmu = " << mu_b << "\n";
  return dir;
}

int run_decm(const std::string& args) {
  const std::string cmd = std::string(DECM_EXE) + " " + args + " > /dev/null 2>&1";
  const int s = std::system(cmd.c_str());
  return WIFEXITED(s) ? WEXITSTATUS(s) : -1;
}

std::pair<int, int> png_size(const fs::path& p) {
  int w = 0, h = 0, c = 0;
  if (!stbi_info(p.string().c_str(), &w, &h, &c)) return {0, 0};
  return {w, h};
}

}  // namespace

TEST_CASE("stage ranges, intervals and sizes parse as documented") {
  using app::parse_stage_range;
  CHECK(parse_stage_range("", 4) == std::vector<std::size_t>{0, 1, 2, 3});
  CHECK(parse_stage_range("-1", 4) == std::vector<std::size_t>{3});
  CHECK(parse_stage_range("1:", 4) == std::vector<std::size_t>{1, 2, 3});
  CHECK(parse_stage_range("0:10:2", 4) == std::vector<std::size_t>{0, 2});
  CHECK_THROWS_AS(parse_stage_range("0:3:0", 4), app::UsageError);
  CHECK_THROWS_AS(parse_stage_range("a:b", 4), app::UsageError);
  const auto dir = make_run("parse", 0.5);
  StageReader r((dir / "stages.bin").string());
  CHECK(app::parse_interval("1824", r) == Approx(1824));
  CHECK(app::parse_interval("91m", r) == Approx(91));
  CHECK(app::parse_interval("1.8km", r) == Approx(1800));
  CHECK(app::parse_interval("5000steps", r) == Approx(1000));  // 200 m per 1000 steps
  CHECK_THROWS_AS(app::parse_interval("-3", r), app::UsageError);
  int w = 0, h = 0;
  app::parse_size("640x360", w, h);
  CHECK((w == 640 && h == 360));
  CHECK_THROWS_AS(app::parse_size("640", w, h), app::UsageError);
  const auto info = app::read_run_info(dir.string());
  CHECK(info.mu_e == 0.5);
  CHECK(info.mu_b == 0.5);
  fs::remove_all(dir);
}

TEST_CASE("decm render writes one PNG per stage at the asked size") {
  const auto dir = make_run("render", 0.5);
  const auto out = dir / "png";
  for (const char* mode : {"height", "shift", "uplift", "velocity", "force"}) {
    INFO(mode);
    CHECK(run_decm("render " + dir.string() + " --mode " + mode + " --interval 400 --size 320x160 --stages 2:5:3 --out " +
               out.string()) == 0);
    CHECK(png_size(out / (std::string(mode) + "_0002.png")) == std::pair{320, 160});
    CHECK(png_size(out / (std::string(mode) + "_0005.png")) == std::pair{320, 160});
    CHECK_FALSE(fs::exists(out / (std::string(mode) + "_0003.png")));
  }
  CHECK(run_decm("render " + dir.string() + " --mode shift --wedge --colormap viridis --size 320x160 --stages -1 --out " + out.string()) == 0);
  // bad input: exit code 2
  CHECK(run_decm("render " + dir.string() + " --mode nonsense --out " + out.string()) == 2);
  CHECK(run_decm("render " + dir.string() + " --size 12 --out " + out.string()) == 2);
  CHECK(run_decm("render " + (dir / "missing").string() + " --out " + out.string()) == 2);
  fs::remove_all(dir);
}

namespace {
// frames, width and height of an MP4 as ffprobe counts them: "W,H,N"
std::string probe(const fs::path& mp4) {
  const std::string cmd = "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                          "stream=width,height,nb_read_frames -of csv=p=0 '" + mp4.string() + "'";
  FILE* p = popen(cmd.c_str(), "r");
  REQUIRE(p);
  char buf[128] = {};
  const std::size_t got = std::fread(buf, 1, sizeof buf - 1, p);
  pclose(p);
  return std::string(buf, got);
}
}  // namespace

TEST_CASE("decm movie: one frame per stage, or frames between them for a duration, at 16:9") {
  if (render::MoviePipe::find_ffmpeg().empty()) {
    WARN("ffmpeg not installed: skipped");
    return;
  }
  const auto dir = make_run("movie", 0.5);
  const auto mp4 = dir / "m.mp4";
  // one frame per stage (six stages), the whole model, an odd size rounded up
  REQUIRE(run_decm("movie " + dir.string() + " --mode uplift --interval 200 --size 321x181 --fps 5 --duration 0 --whole --out " +
                   mp4.string()) == 0);
  CHECK(probe(mp4).find("322,182,6") != std::string::npos);
  // the default: 16:9 and at least --duration seconds, the frames between the stages
  // interpolated (five intervals, ceil(2 s x 10 fps / 5) = 4 frames each, and the last)
  REQUIRE(run_decm("movie " + dir.string() + " --size 320x0 --fps 10 --duration 2 --out " + mp4.string()) == 0);
  CHECK(probe(mp4).find("320,180,21") != std::string::npos);
  CHECK(run_decm("movie " + dir.string() + " --whole --wedge --out " + mp4.string()) == 2);
  CHECK(run_decm("movie " + dir.string() + " --duration -1 --out " + mp4.string()) == 2);
  // a missing ffmpeg is a clear failure, not a crash
  setenv("DECM_FFMPEG", "/nonexistent", 1);
  CHECK(run_decm("movie " + dir.string() + " --out " + (dir / "y.mp4").string()) == 1);
  unsetenv("DECM_FFMPEG");
  CHECK_FALSE(fs::exists(dir / "y.mp4"));
  fs::remove_all(dir);
}

TEST_CASE("decm figure makes figs 4, 5, 8 and 11 with CSVs beside the charts") {
  const auto a = make_run("figa", 0.2), b = make_run("figb", 0.5), c = make_run("figc", 1.0);
  const std::string runs = a.string() + " " + b.string() + " " + c.string();
  const auto out = fs::temp_directory_path() / ("decm_render_cmd_figs_" + std::to_string(getpid()));
  fs::remove_all(out);
  CHECK(run_decm("figure fig4 " + runs + " --width 800 --out " + (out / "fig4.png").string()) == 0);
  const auto [w4, h4] = png_size(out / "fig4.png");
  CHECK(w4 == 800);
  CHECK(h4 > 100);
  CHECK(run_decm("figure fig5 " + b.string() + " --at 0.4,0.8 --interval 400 --width 600 --out " + (out / "fig5.png").string()) == 0);
  CHECK(png_size(out / "fig5.png").first == 600);
  CHECK(run_decm("figure fig8 " + runs + " --size 600x400 --out " + (out / "fig8.png").string()) == 0);
  CHECK(png_size(out / "fig8.png") == std::pair{600, 400});
  CHECK(fs::exists(out / "fig8.csv"));
  CHECK(run_decm("figure fig11 " + runs + " --at 0.5,1.0 --size 600x400 --out " + (out / "fig11.png").string()) == 0);
  CHECK(png_size(out / "fig11.png") == std::pair{600, 400});
  std::ifstream csv(out / "fig11.csv");
  std::string header, line;
  std::getline(csv, header);
  CHECK(header == "convergence_km,run,mu_e,mu_b,ans_m");
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  CHECK(rows == 6);  // 2 convergences x 3 runs
  CHECK(run_decm("figure nosuchfigure") == 2);
  CHECK(run_decm("figure fig8 --out " + (out / "x.png").string()) == 2);
  for (const auto& d : {a, b, c, out}) fs::remove_all(d);
}
