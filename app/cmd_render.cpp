// `decm render RUN_DIR --mode M --out DIR`: stored stages of a run to PNG, headless.
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "app/cli.h"
#include "app/commands.h"
#include "app/figure_runs.h"
#include "render/headless.h"

namespace decm::app {

int cmd_render(int argc, char** argv) {
  return guarded("render", [&] {
    Args a("render", "RUN_DIR --mode M --out DIR [options]",
           "Renders stored stages of a run (RUN_DIR/stages.bin) to PNG files DIR/MODE_KKKK.png,\n"
           "headless (OSMesa). Shift and uplift are taken over --interval of convergence.");
    a.positional("RUN_DIR", "a directory written by decm run");
    declare_draw_options(a);
    a.option("out", "DIR", "where the PNGs go (made if missing)")
        .option("interval", "I", "shift/uplift interval: metres (1824, 1.8km) or steps (100000steps); default the run's output.shift_interval_m, else 1824")
        .option("size", "WxH", "picture size in pixels (Wx0: the height that fits the model)", "1920x0")
        .option("wedge", "", "zoom to the wedge next to the backstop")
        .option("box", "X0,Y0,X1,Y1", "show this rectangle of the model [m] (x from the left wall, y from the base)")
        .option("stages", "a:b:step", "stage indices, inclusive, negative from the end (default all)")
        .option("at", "KM,...", "stages nearest these convergences [km] instead of --stages")
        .option("fit", "all|each", "one view for all pictures, or each fitted on its own", "all");
    if (!a.parse(argc, argv)) return 0;
    if (!a.has("out")) throw UsageError("decm render: --out DIR is required");
    render::DrawOptions o = draw_options(a);
    int w = 0, h = 0;
    parse_size(a.get("size"), w, h);
    const bool wedge = a.has("wedge");
    const std::string fit = a.get("fit");
    if (fit != "all" && fit != "each") throw UsageError("--fit: 'all' or 'each'");
    auto stages = open_stages(a.pos(0));
    const double interval = interval_option(a, *stages, a.pos(0));
    const auto ks = a.has("at") ? stages_at_km(a.get("at"), *stages) : parse_stage_range(a.get("stages"), stages->count());
    const std::string out = a.get("out");
    std::filesystem::create_directories(out);

    render::WorldBox box = render::frame_box(stages->read(ks.front()), wedge);
    for (std::size_t k : {ks[ks.size() / 2], ks.back()}) box.unite(render::frame_box(stages->read(k), wedge));
    const bool fixed_box = a.has("box");
    if (fixed_box) {
      double b[4];
      char tail = 0;
      const std::string spec = a.get("box");
      if (std::sscanf(spec.c_str(), "%lf,%lf,%lf,%lf%c", &b[0], &b[1], &b[2], &b[3], &tail) != 4 || !(b[2] > b[0]) ||
          !(b[3] > b[1]))
        throw UsageError("--box " + spec + ": X0,Y0,X1,Y1 in metres with X1 > X0 and Y1 > Y0");
      box = render::WorldBox{b[0], b[2], b[1], b[3]};
    }
    if (h == 0) h = fit_height(box, w, o.ui_scale);
    render::FrameWriter writer(w, h);
    using clock = std::chrono::steady_clock;
    double draw_ms = 0, png_ms = 0;
    for (std::size_t k : ks) {
      const Frame f = stage_frame(*stages, k, o, interval);
      const render::View v = fit == "all" || fixed_box ? render::view_for_box(box, w, h, o.ui_scale)
                                                       : render::fit_view(f, w, h, wedge, o.ui_scale);
      char name[64];
      std::snprintf(name, sizeof name, "/%s_%04zu.png", render::mode_name(o.mode), k);
      const std::string path = out + name;
      const auto t0 = clock::now();
      const auto& rgba = writer.render(f, o, v);
      const auto t1 = clock::now();
      if (!render::write_png(path, w, h, rgba)) throw std::runtime_error(path + ": cannot write PNG");
      draw_ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
      png_ms += std::chrono::duration<double, std::milli>(clock::now() - t1).count();
      std::printf("%s  (stage %zu, step %lld, convergence %.0f m)\n", path.c_str(), k, static_cast<long long>(f.step),
                  f.convergence_m);
    }
    std::fprintf(stderr, "decm render: %zu pictures of %zu elements at %dx%d: %.1f ms drawing + read-back, %.1f ms PNG each\n",
                 ks.size(), stages->header().size(), w, h, draw_ms / double(ks.size()), png_ms / double(ks.size()));
    return 0;
  });
}

}  // namespace decm::app
