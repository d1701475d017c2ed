// decm: the distinct-element crustal model. One executable, one subcommand per job.
#include <sched.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "app/build_info.h"
#include "app/commands.h"
#include "app/cpus.h"
#include "engine/suggest.h"

namespace decm::app {
namespace {
const char* g_program = "decm";
}
const char* program_path() { return g_program; }
}  // namespace decm::app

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
    {"sweep", decm::app::cmd_sweep, "a preset over a range of values, several runs at once"},
    {"validate", decm::app::cmd_validate, "measure the paper's claims in reduced or full runs: docs/VALIDATION.md"},
    {"accuracy", decm::app::cmd_accuracy, "speed against error: settings x perturbed packs against a reference"},
    {"render", decm::app::cmd_render, "render stored stages of a run to PNG"},
    {"export", decm::app::cmd_export, "write a run's stages as VTU (ParaView, OVITO) or CSV"},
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

// OpenMP threads that wait at a barrier spin by default (GNU: 300,000 spins). When
// another program (or the viewer's own renderer) takes a core, a spinning thread holds
// up the preempted one and two threads ran 5 to 10 times slower than one (measured:
// 2.4 M against 14 M element-steps/s on a loaded machine). A short spin and then sleep
// keeps that case at 12 M. libgomp reads this at start-up, so set it and start again;
// a user's own OMP_WAIT_POLICY or GOMP_SPINCOUNT is left alone.
//
// With OMP_PROC_BIND (or OMP_PLACES) set, libgomp has already bound this thread to its
// first place, and the new image would inherit that one place as all the CPUs it may use:
// every thread then ran on CPU 0 (decm run twice as slow on two cores). So the thread
// gets every place's CPUs back before the exec.
static void bounded_spin(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT")) return;
  ::setenv("GOMP_SPINCOUNT", "20000", 1);
  if (const std::vector<int> cpus = decm::app::process_cpus(); !cpus.empty()) {
    cpu_set_t all;
    CPU_ZERO(&all);
    for (const int c : cpus) CPU_SET(c, &all);
    sched_setaffinity(0, sizeof all, &all);
  }
  ::execv("/proc/self/exe", argv);  // returns only if it failed: carry on as we are
}

int main(int argc, char** argv) {
  bounded_spin(argv);
  decm::app::g_program = argv[0];
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "help")) {
    usage(stdout);
    return argc < 2 ? 2 : 0;
  }
  if (!std::strcmp(argv[1], "--version")) {
    std::printf("decm %s (git %s, %s build)\n", decm::app::program_version(), decm::app::program_commit(),
                decm::app::program_build_type());
    return 0;
  }
  for (const auto& c : kCommands)
    if (!std::strcmp(argv[1], c.name)) return c.fn(argc - 2, argv + 2);
  std::vector<std::string> names;
  for (const auto& c : kCommands) names.emplace_back(c.name);
  std::fprintf(stderr, "decm: unknown command '%s'%s\n\n", argv[1], decm::did_you_mean(argv[1], names).c_str());
  usage(stderr);
  return 2;
}
