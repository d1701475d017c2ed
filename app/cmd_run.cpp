// decm run: one experiment headless.
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

#include "app/cli.h"
#include "app/commands.h"
#include "app/runner.h"
#include "engine/fields.h"
#include "engine/preset.h"
#include "render/headless.h"

namespace decm::app {

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }
}  // namespace

int cmd_run(int argc, char** argv) {
  return guarded("run", [&] {
    Args a("run", "PRESET --out DIR [options]",
           "Runs an experiment headless: settles the pack under gravity, then shortens it with the\n"
           "backstop, writing DIR/metrics.csv, DIR/stages.bin (pictures to render later),\n"
           "DIR/snapshot.bin (checkpoints), DIR/config.toml and DIR/summary.json.");
    a.positional("PRESET", "a preset file, or a name from presets/ (e.g. table1)")
        .option("out", "DIR", "run directory")
        .option("set", "KEY=VALUE", "override a preset key (repeatable), e.g. --set base.mu=0.3")
        .option("threads", "N", "engine threads (default: all cores, or one while another program makes that faster)")
        .option("steps", "N", "stop after N compression steps (0: settle only)")
        .option("resume", "", "continue the run in DIR from DIR/snapshot.bin (a finished run is left as it is)")
        .option("force", "", "replace the run DIR holds (without --resume or --force that is refused)")
        .option("frames", "MODES[@WxH]",
                "also write a PNG per stage into DIR/frames, e.g. shift or height,uplift@1280x720")
        .option("frames-wedge", "", "zoom the --frames pictures to the wedge")
        .option("quiet", "", "no progress output");
    if (!a.parse(argc, argv)) return 0;
    if (!a.has("out")) throw UsageError("decm run: --out DIR is required");
    RunOptions o;
    o.preset = a.pos(0);
    o.overrides = a.all("set");
    o.out_dir = a.get("out");
    o.resume = a.has("resume");
    o.force = a.has("force");
    // the command that continues this run: this one, less --force, plus --resume
    o.resume_command = shell_word(program_path()) + " run";
    for (int k = 0; k < argc; ++k)
      if (std::string(argv[k]) != "--force" && std::string(argv[k]) != "--resume")
        o.resume_command += " " + shell_word(argv[k]);
    o.resume_command += " --resume";
    o.quiet = a.has("quiet");
    if (a.has("threads")) o.threads = static_cast<int>(a.get_int("threads"));
    if (a.has("steps")) o.max_steps = a.get_int("steps");
    if (o.max_steps < -1) throw UsageError("decm run: --steps must be >= 0");
    // --frames: PNGs of the live frames at every stage, coloured over the run's interval
    std::unique_ptr<render::FrameWriter> writer;
    std::unique_ptr<IntervalTracker> tracker;
    std::vector<render::ColourMode> modes;
    std::vector<std::string> mode_names;
    if (a.has("frames")) {
      std::string spec = a.get("frames"), size = "1280x720";
      if (const auto at = spec.find('@'); at != std::string::npos) {
        size = spec.substr(at + 1);
        spec = spec.substr(0, at);
      }
      std::stringstream ss(spec);
      for (std::string m; std::getline(ss, m, ',');) {
        render::ColourMode cm;
        if (!render::parse_mode(m, cm))
          throw UsageError("decm run: --frames: unknown mode '" + m + "' (height, shift, uplift, velocity, force)");
        modes.push_back(cm);
        mode_names.push_back(m);
      }
      int w = 0, h = 0;
      if (std::sscanf(size.c_str(), "%dx%d", &w, &h) != 2 || w < 16 || h < 16)
        throw UsageError("decm run: --frames: size must be WxH, e.g. 1280x720");
      const Config cfg = load_preset(resolve_preset(o.preset), o.overrides);
      writer = std::make_unique<render::FrameWriter>(w + (w & 1), h + (h & 1));
      tracker = std::make_unique<IntervalTracker>(cfg.output.shift_interval_m);
      const std::string dir = (std::filesystem::path(o.out_dir) / "frames").string();
      std::filesystem::create_directories(dir);
      const bool wedge = a.has("frames-wedge");
      const int bands = cfg.pack.layer_steps.empty() ? cfg.pack.rows : 0;
      o.on_stage = [&, dir, wedge, bands](const Frame& f0) {
        Frame f = f0;
        tracker->apply(f);
        for (std::size_t k = 0; k < modes.size(); ++k) {
          render::DrawOptions d;
          d.mode = modes[k];
          if (bands > 0) d.height_bands = bands;
          char name[64];
          std::snprintf(name, sizeof name, "/%s_%09lld.png", mode_names[k].c_str(), static_cast<long long>(f.step));
          writer->write(f, d, wedge, dir + name);
        }
      };
    }
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    o.stop = &g_stop;
    return run_experiment(o);
  });
}

}  // namespace decm::app
