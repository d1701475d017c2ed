// `decm movie RUN_DIR --mode M --out FILE.mp4`: the stored stages, piped to ffmpeg. Paced
// by the stages (evenly spaced in convergence), so a movie is the same every time it is
// made: as many frames per stage as make it last --duration, the frames between two
// stages drawn from positions and fields interpolated between them. By default the
// camera frames the wedge and follows it as it grows (never narrowing, its right edge
// with the backstop); --whole keeps the whole model in view.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <tuple>
#include <vector>

#include "app/cli.h"
#include "app/commands.h"
#include "app/figure_runs.h"
#include "render/headless.h"
#include "render/layout.h"
#include "render/movie.h"

namespace decm::app {

namespace {

double lerp(double a, double b, double t) { return a == b ? a : a + t * (b - a); }

void lerp_into(std::vector<float>& out, const std::vector<float>& a, const std::vector<float>& b, double t) {
  if (a.size() != b.size()) return;  // a field only one stage has: the earlier one's
  out.resize(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) out[k] = static_cast<float>(lerp(a[k], b[k], t));
}

// The frame a fraction t of the way from stage a to stage b (the same elements).
Frame between(const Frame& a, const Frame& b, double t) {
  if (t <= 0) return a;
  Frame f = a;
  for (auto [field, from, to] : {std::tuple{&f.x, &a.x, &b.x}, {&f.y, &a.y, &b.y}, {&f.theta, &a.theta, &b.theta},
                                 {&f.speed, &a.speed, &b.speed}, {&f.force, &a.force, &b.force},
                                 {&f.vx, &a.vx, &b.vx}, {&f.vy, &a.vy, &b.vy}, {&f.shift, &a.shift, &b.shift},
                                 {&f.uplift, &a.uplift, &b.uplift}})
    lerp_into(*field, *from, *to, t);
  f.convergence_m = lerp(a.convergence_m, b.convergence_m, t);
  f.time_s = lerp(a.time_s, b.time_s, t);
  f.step = std::llround(lerp(double(a.step), double(b.step), t));
  f.backstop_x_m = lerp(a.backstop_x_m, b.backstop_x_m, t);
  f.foot_x_m = lerp(a.foot_x_m, b.foot_x_m, t);
  if (a.walls.size() == b.walls.size())
    for (std::size_t q = 0; q < a.walls.size(); ++q) {
      WallSegment& w = f.walls[q];
      const WallSegment &wa = a.walls[q], &wb = b.walls[q];
      w.x0 = static_cast<float>(lerp(wa.x0, wb.x0, t)), w.x1 = static_cast<float>(lerp(wa.x1, wb.x1, t));
      w.y0 = static_cast<float>(lerp(wa.y0, wb.y0, t)), w.y1 = static_cast<float>(lerp(wa.y1, wb.y1, t));
    }
  return f;
}

// The camera box around the wedge in frame f (render::wedge_extent) whose width over
// height is `aspect`: h0 of margin ahead of the toe and half of it behind the backstop,
// at least as wide as makes the wedge's top fill 4/5 of the height.
render::WorldBox wedge_camera(const Frame& f, double aspect) {
  const render::WedgeExtent e = render::wedge_extent(f);
  const double h0 = e.h0 > 0 ? e.h0 : 1;
  const double y1 = std::max(e.top, h0) + 2 * e.r_mean, x1 = e.backstop_x + 0.5 * h0;
  const double width = std::max(x1 - (e.toe_x - h0), aspect * y1 / 0.8);
  return {x1 - width, x1, 0.0, std::max(y1, width / aspect)};
}

// The camera of each stage: the wedge's, never narrower than at the stages before (the
// wedge only grows), its right edge with the backstop.
std::vector<render::WorldBox> following_boxes(const StageReader& r, const std::vector<std::size_t>& ks, double aspect) {
  std::vector<render::WorldBox> boxes;
  double width = 0;
  for (std::size_t k : ks) {
    const render::WorldBox b = wedge_camera(r.read(k), aspect);
    width = std::max(width, b.x1 - b.x0);
    boxes.push_back({b.x1 - width, b.x1, 0.0, width / aspect});
  }
  return boxes;
}

render::WorldBox between(const render::WorldBox& a, const render::WorldBox& b, double t) {
  return {lerp(a.x0, b.x0, t), lerp(a.x1, b.x1, t), lerp(a.y0, b.y0, t), lerp(a.y1, b.y1, t)};
}

}  // namespace

int cmd_movie(int argc, char** argv) {
  return guarded("movie", [&] {
    Args a("movie", "RUN_DIR --mode M --out FILE.mp4 [options]",
           "Makes an H.264 (yuv420p) MP4 of a run's stored stages by piping frames to the ffmpeg\n"
           "executable, headless (OSMesa): at least --duration seconds, the frames between stages\n"
           "interpolated, the camera on the wedge as it grows (--whole: the whole model).");
    a.positional("RUN_DIR", "a directory written by decm run");
    declare_draw_options(a);
    a.option("out", "FILE.mp4", "the movie to write")
        .option("interval", "I", "shift/uplift interval: metres (1824, 1.8km) or steps (100000steps); default the run's output.shift_interval_m, else 1824")
        .option("size", "WxH", "frame size in pixels, even (odd sizes are rounded up; Wx0: the height that fits the model)", "1280x720")
        .option("fps", "N", "video frames per second", "24")
        .option("duration", "S", "at least this many seconds: frames interpolated between stages as needed (0: one frame per stage)", "20")
        .option("whole", "", "the whole model in view, one camera for the whole movie")
        .option("wedge", "", "the camera on the wedge, following it (the default)")
        .option("stages", "a:b:step", "stage indices, inclusive, negative from the end (default all)");
    if (!a.parse(argc, argv)) return 0;
    if (!a.has("out")) throw UsageError("decm movie: --out FILE.mp4 is required");
    // the pipe makes H.264 in an MP4 container (render/movie.h); another name would get
    // a container ffmpeg picks from it, which this command does not promise
    if (std::string ext = std::filesystem::path(a.get("out")).extension().string();
        ext.size() != 4 || std::tolower(ext[1]) != 'm' || std::tolower(ext[2]) != 'p' || ext[3] != '4')
      throw UsageError("decm movie: --out " + a.get("out") + ": the movie is an MP4 (H.264): give a name ending in .mp4");
    render::DrawOptions o = draw_options(a);
    int w = 0, h = 0;
    parse_size(a.get("size"), w, h);
    const long long fps = a.get_int("fps");
    if (fps < 1 || fps > 240) throw UsageError("--fps must be 1..240");
    const double duration = a.get_double("duration");
    if (!(duration >= 0) || duration > 3600) throw UsageError("--duration must be 0..3600 seconds");
    if (a.has("whole") && a.has("wedge")) throw UsageError("--whole and --wedge: give one");
    const bool whole = a.has("whole");
    auto stages = open_stages(a.pos(0));
    const double interval = interval_option(a, *stages, a.pos(0));
    const auto ks = parse_stage_range(a.get("stages"), stages->count());

    if (h == 0 && !whole) h = (w * 9 / 16 + 1) / 2 * 2;  // the wedge's camera at 16:9
    // the camera: one view of the whole model (the union of a few stages' boxes), or one
    // per stage on the wedge, following it, as wide as the frame's free area allows
    std::vector<render::WorldBox> boxes;
    if (whole) {
      render::WorldBox box = render::frame_box(stages->read(ks.front()), false);
      for (std::size_t q = 1; q <= 4; ++q) box.unite(render::frame_box(stages->read(ks[(ks.size() - 1) * q / 4]), false));
      if (h == 0) h = fit_height(box, w, o.ui_scale);
      boxes.assign(ks.size(), box);
    }
    if (w % 2 || h % 2) {
      w += w % 2;
      h += h % 2;
      std::fprintf(stderr, "decm movie: size rounded up to %dx%d (H.264 yuv420p needs even sizes)\n", w, h);
    }
    if (!whole) {
      const double free_w = w - 2 * render::layout::kSidePad * o.ui_scale;
      const double free_h = h - (render::layout::kTitleBand + render::layout::kBottomBand) * o.ui_scale;
      if (!(free_w > 0 && free_h > 0)) throw UsageError("--size " + a.get("size") + ": too small for the title and bars");
      boxes = following_boxes(*stages, ks, free_w / free_h);
    }
    // frames per stage interval: enough for the duration asked (the last stage one frame)
    const std::size_t gaps = ks.size() > 1 ? ks.size() - 1 : 1;
    const auto per_stage = static_cast<std::size_t>(std::max(1.0, std::ceil(duration * double(fps) / double(gaps))));

    render::FrameWriter writer(w, h);
    render::MoviePipe movie(a.get("out"), w, h, static_cast<int>(fps));
    Frame next = stage_frame(*stages, ks.front(), o, interval);
    const std::size_t total = (ks.size() - 1) * per_stage + 1;
    for (std::size_t q = 0; q < ks.size(); ++q) {
      const Frame now = std::move(next);
      const bool last = q + 1 == ks.size();
      if (!last) next = stage_frame(*stages, ks[q + 1], o, interval);
      for (std::size_t i = 0; i < (last ? 1 : per_stage); ++i) {
        const double t = double(i) / double(per_stage);
        const render::WorldBox box = last ? boxes[q] : between(boxes[q], boxes[q + 1], t);
        movie.add(writer.render(last ? now : between(now, next, t), o, render::view_for_box(box, w, h, o.ui_scale)));
      }
      if ((q + 1) % 25 == 0 || last)
        std::fprintf(stderr, "\rdecm movie: %d/%zu frames", movie.frames(), total);
    }
    std::fprintf(stderr, "\n");
    movie.finish();
    std::printf("%s  (%d frames, %dx%d, %lld fps, %.1f s; %zu per stage)\n", a.get("out").c_str(), movie.frames(), w, h,
                fps, double(movie.frames()) / double(fps), per_stage);
    return 0;
  });
}

}  // namespace decm::app
