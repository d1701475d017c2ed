// `decm movie RUN_DIR --mode M --out FILE.mp4`: one video frame per stored stage, piped to
// ffmpeg. Paced by the stages (evenly spaced in convergence), so a movie is the same
// every time it is made.
#include <cctype>
#include <cstdio>
#include <filesystem>

#include "app/cli.h"
#include "app/commands.h"
#include "app/figure_runs.h"
#include "render/headless.h"
#include "render/movie.h"

namespace decm::app {

int cmd_movie(int argc, char** argv) {
  return guarded("movie", [&] {
    Args a("movie", "RUN_DIR --mode M --out FILE.mp4 [options]",
           "Makes an H.264 (yuv420p) MP4 of a run's stored stages, one stage per video frame,\n"
           "by piping frames to the ffmpeg executable. Headless (OSMesa).");
    a.positional("RUN_DIR", "a directory written by decm run");
    declare_draw_options(a);
    a.option("out", "FILE.mp4", "the movie to write")
        .option("interval", "I", "shift/uplift interval: metres (1824, 1.8km) or steps (100000steps); default the run's output.shift_interval_m, else 1824")
        .option("size", "WxH", "frame size in pixels, even (odd sizes are rounded up; Wx0: the height that fits the model)", "1280x0")
        .option("fps", "N", "video frames per second", "15")
        .option("wedge", "", "zoom to the wedge next to the backstop")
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
    const bool wedge = a.has("wedge");
    auto stages = open_stages(a.pos(0));
    const double interval = interval_option(a, *stages, a.pos(0));
    const auto ks = parse_stage_range(a.get("stages"), stages->count());

    // one view for the whole movie: the union of a few stages' boxes
    render::WorldBox box = render::frame_box(stages->read(ks.front()), wedge);
    for (std::size_t q = 1; q <= 4; ++q) box.unite(render::frame_box(stages->read(ks[(ks.size() - 1) * q / 4]), wedge));
    if (h == 0) h = fit_height(box, w, o.ui_scale);
    if (w % 2 || h % 2) {
      w += w % 2;
      h += h % 2;
      std::fprintf(stderr, "decm movie: size rounded up to %dx%d (H.264 yuv420p needs even sizes)\n", w, h);
    }
    const render::View v = render::view_for_box(box, w, h, o.ui_scale);

    render::FrameWriter writer(w, h);
    render::MoviePipe movie(a.get("out"), w, h, static_cast<int>(fps));
    for (std::size_t q = 0; q < ks.size(); ++q) {
      movie.add(writer.render(stage_frame(*stages, ks[q], o, interval), o, v));
      if ((q + 1) % 25 == 0 || q + 1 == ks.size()) std::fprintf(stderr, "\rdecm movie: %zu/%zu frames", q + 1, ks.size());
    }
    std::fprintf(stderr, "\n");
    movie.finish();
    std::printf("%s  (%d frames, %dx%d, %lld fps)\n", a.get("out").c_str(), movie.frames(), w, h, fps);
    return 0;
  });
}

}  // namespace decm::app
