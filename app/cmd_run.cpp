// decm run: one experiment headless.
#include <csignal>
#include <cstdio>

#include "app/cli.h"
#include "app/commands.h"
#include "app/runner.h"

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
        .option("threads", "N", "engine threads (default: all cores)")
        .option("steps", "N", "stop after N compression steps (0: settle only)")
        .option("resume", "", "continue from DIR/snapshot.bin")
        .option("quiet", "", "no progress output");
    if (!a.parse(argc, argv)) return 0;
    if (!a.has("out")) throw UsageError("decm run: --out DIR is required");
    RunOptions o;
    o.preset = a.pos(0);
    o.overrides = a.all("set");
    o.out_dir = a.get("out");
    o.resume = a.has("resume");
    o.quiet = a.has("quiet");
    if (a.has("threads")) o.threads = static_cast<int>(a.get_int("threads"));
    if (a.has("steps")) o.max_steps = a.get_int("steps");
    if (o.max_steps < -1) throw UsageError("decm run: --steps must be >= 0");
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    o.stop = &g_stop;
    return run_experiment(o);
  });
}

}  // namespace decm::app
