// decm: the distinct-element crustal model. One executable, one subcommand per job.
#include <cstdio>
#include <cstring>
#include <string>

#include "app/commands.h"

namespace {
struct Command {
  const char* name;
  int (*fn)(int, char**);
  const char* summary;
};
constexpr Command kCommands[] = {
    {"run", decm::app::cmd_run, "run an experiment headless: metrics, stages, snapshots"},
    {"info", decm::app::cmd_info, "what a preset describes: elements, sizes, time step, cost"},
    {"bench", decm::app::cmd_bench, "engine throughput in element-steps per second"},
    {"render", decm::app::cmd_render, "render stored stages of a run to PNG"},
    {"movie", decm::app::cmd_movie, "make an H.264 MP4 of a run"},
    {"figure", decm::app::cmd_figure, "regenerate a figure of the paper from runs"},
    {"view", decm::app::cmd_view, "the live viewer (GLFW + Dear ImGui)"},
};

void usage(std::FILE* out) {
  std::fprintf(out,
               "decm - distinct-element model of accretionary wedges and fold-and-thrust belts\n\n"
               "usage: decm COMMAND [options]      (decm COMMAND --help for its options)\n\ncommands:\n");
  for (const auto& c : kCommands) std::fprintf(out, "  %-8s %s\n", c.name, c.summary);
  std::fprintf(out,
               "\nPresets are given as a path or by name (decm run table1). Exit codes: 0 done,\n"
               "1 failed, 2 bad input, 3 the run went unstable.\n");
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "help")) {
    usage(stdout);
    return argc < 2 ? 2 : 0;
  }
  if (!std::strcmp(argv[1], "--version")) {
    std::printf("decm 0.1.0\n");
    return 0;
  }
  for (const auto& c : kCommands)
    if (!std::strcmp(argv[1], c.name)) return c.fn(argc - 2, argv + 2);
  std::fprintf(stderr, "decm: unknown command '%s'\n\n", argv[1]);
  usage(stderr);
  return 2;
}
