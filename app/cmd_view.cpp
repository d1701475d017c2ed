// `decm view`: the live viewer. Parses the command line into ViewerOptions and opens
// the window (app/viewer/viewer_app.cpp).
#include <cstdio>
#include <string>

#include "app/cli.h"
#include "app/commands.h"
#include "engine/preset.h"

#ifndef DECM_WITH_VIEWER
namespace decm::app {
int cmd_view(int, char**) {
  std::fprintf(stderr, "decm view: this decm was built without the viewer (DECM_BUILD_VIEWER=OFF, or GLFW/ImGui missing)\n");
  return 1;
}
}  // namespace decm::app
#else
#include "app/viewer/viewer_app.h"
#include "render/renderer.h"

namespace decm::app {

int cmd_view(int argc, char** argv) {
  return guarded("view", [&] {
    Args a("view", "PRESET [PRESET2] [options]",
           "The live viewer: the wedge grows while you pan, zoom, colour, pause and record.\n"
           "Two presets run side by side (one above the other), started together.\n"
           "Keys: space pause, n single step, r reset, f fit, 1-5 colour modes, h help.");
    a.positional("PRESET", "preset name or path (decm view table1)")
        .positional("PRESET2", "a second run shown with the first (e.g. a strong base against a weak one)", false)
        .option("set", "KEY=VALUE", "override a preset key (repeatable), applied to both runs")
        .option("threads", "N", "OpenMP threads per run (0: the cores less one for the UI, shared between the runs)", "0")
        .option("run-steps", "N", "pause after N compression steps (after settling)", "-1")
        .option("screenshot", "FILE", "write a PNG of the whole window once the run steps are done")
        .option("quit", "", "exit after --run-steps / --screenshot")
        .option("size", "WxH", "window size in screen pixels", "1280x800")
        .option("ui-scale", "S", "text and widget size (classroom: 1.5-2)", "1")
        .option("mode", "M", "colour by: height, shift, uplift, velocity or force (keys 1-5)", "height")
        .option("colormap", "NAME", "greys (the paper's), viridis or diverging", "greys")
        .option("wedge", "", "zoom to the wedge next to the backstop")
        .option("paused", "", "start paused")
        .option("no-vsync", "", "do not wait for the display's refresh")
        .option("max-fps", "N", "cap the UI frame rate (0: no cap, to measure it)", "60")
        .option("movie", "FILE", "record the window to an MP4 from the start until it closes")
        .option("quit-after", "S", "close the window after S seconds (for measurements)", "0")
        .option("final-snapshot", "FILE", "save the complete state here when the viewer closes (run 2: FILE-2)");
    if (!a.parse(argc, argv)) return 0;

    ViewerOptions o;
    o.overrides = a.all("set");
    for (std::size_t k = 0; k < a.npos(); ++k) o.configs.push_back(load_preset(resolve_preset(a.pos(k)), o.overrides));
    o.threads = static_cast<int>(a.get_int("threads"));
    if (o.threads < 0) throw UsageError("decm view: --threads must be >= 0");
    o.run_steps = a.get_int("run-steps");
    o.screenshot = a.get("screenshot");
    o.quit = a.has("quit");
    o.start_paused = a.has("paused");
    o.vsync = !a.has("no-vsync");
    o.max_fps = a.get_double("max-fps");
    if (!(o.max_fps >= 0)) throw UsageError("decm view: --max-fps wants a number >= 0");
    o.final_snapshot = a.get("final-snapshot");
    o.movie = a.get("movie");
    if (!render::parse_mode(a.get("mode"), o.mode))
      throw UsageError("decm view: --mode '" + a.get("mode") + "' is not one of height, shift, uplift, velocity, force");
    if (!render::parse_colormap(a.get("colormap"), o.cmap))
      throw UsageError("decm view: --colormap '" + a.get("colormap") + "' is not greys, viridis or diverging");
    o.wedge_only = a.has("wedge");
    o.quit_after_s = a.get_double("quit-after");
    const std::string size = a.get("size");
    if (std::sscanf(size.c_str(), "%dx%d", &o.width, &o.height) != 2 || o.width < 200 || o.height < 150 ||
        o.width > 16384 || o.height > 16384)
      throw UsageError("decm view: --size wants WxH, e.g. 1280x800 (got '" + size + "')");
    o.ui_scale = static_cast<float>(a.get_double("ui-scale"));
    if (!(o.ui_scale >= 0.5f && o.ui_scale <= 4.0f)) throw UsageError("decm view: --ui-scale wants 0.5 to 4");
    if (o.quit && o.run_steps < 0 && o.screenshot.empty())
      std::fprintf(stderr, "decm view: --quit without --run-steps or --screenshot closes after the first frame\n");
    return run_viewer(o);
  });
}

}  // namespace decm::app
#endif  // DECM_WITH_VIEWER
