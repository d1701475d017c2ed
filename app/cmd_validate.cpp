// decm validate: runs reduced-size (or, with --full, the paper's full-size) versions of
// the experiments of Burbidge & Braun (2002), measures each of the paper's claims in
// them and writes a report (docs/VALIDATION.md at full size, the record): for every claim
// the figure it comes from, what we measured (mean ± standard error over the ensemble),
// and whether it agrees. The runs go through app/batch (several single-threaded runs side by side,
// finished runs skipped, interrupted ones resumed), so a second call only re-measures.
//
// Sizes:
//   --tiny    4 layers of 60 discs, 1.8 km of convergence: seconds; for the CI test only
//             (too small for the numbers to mean anything).
//   reduced   (default) the classroom pack, 10 layers of 300 discs, at
//             classroom-weak-base.toml's time step and speed, shortened by 40 %.
//   --full    the paper's presets (mueE-mubB, fig17-stepped, fig18-mue10-mub0.8,
//             fig3-shear-box), four perturbed packs each by default (--seeds).
//
// The parts live in app/validate/: the runs (specs.cpp), what each run measures
// (measure.cpp), the claims as a table of small functions (claims.cpp, claims_*.cpp)
// and the report (report.cpp).
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "app/batch.h"
#include "app/cli.h"
#include "app/commands.h"
#include "app/figure_runs.h"
#include "app/validate/validate.h"
#include "engine/preset.h"
#include "engine/stages.h"

namespace decm::app {

namespace {
namespace fs = std::filesystem;
using namespace validate;

// Reads every run's summary.json, metrics.csv and stages and measures it; with
// measure_only, the runs that have not finished are listed in `missing` instead.
std::vector<RunResult> measure_runs(const std::vector<Spec>& specs, const std::vector<BatchRun>& batch,
                                    const std::string& out, bool measure_only, std::vector<std::string>& missing) {
  std::vector<RunResult> results;
  for (std::size_t k = 0; k < specs.size(); ++k) {
    RunResult r;
    r.spec = specs[k];
    r.dir = (fs::path(out) / specs[k].run.name).string();
    const std::string sj = r.dir + "/summary.json";
    r.status = summary_field(sj, "status");
    if (measure_only && r.status != "done" && r.status != "stopped" && r.status != "unstable") {
      missing.push_back(specs[k].run.name);
      continue;
    }
    if (r.status.empty()) throw std::runtime_error(sj + ": missing or without a status");
    r.wall_s = std::atof(summary_field(sj, "wall_s").c_str());
    r.steps = std::atoll(summary_field(sj, "steps").c_str());
    r.elements = std::atoll(summary_field(sj, "elements").c_str());
    r.convergence_m = std::atof(summary_field(sj, "convergence_m").c_str());
    if (batch[k].status == 3) {
      std::fprintf(stderr, "decm validate: %s went unstable; measured up to its last good state\n",
                   specs[k].run.name.c_str());
    }
    const std::string csv = r.dir + "/metrics.csv";
    const Metrics m = read_metrics(csv);
    const RunConfig cfg = read_config(r.dir);
    if (r.spec.group == "shear") {
      measure_shear(r, m, csv);
    } else {
      const auto st = open_stages(r.dir);
      measure_wedge(r, m, csv, *st, cfg);
      if (r.spec.group == "fig17") measure_steps(r, *st, cfg);
    }
    results.push_back(std::move(r));
  }
  return results;
}

std::string read_notes(const std::string& path) {
  if (path.empty()) return "";
  std::ifstream in(path);
  if (!in) throw UsageError("decm validate: cannot read the notes file " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

int cmd_validate(int argc, char** argv) {
  return guarded("validate", [&] {
    Args a("validate", "[--full | --tiny] [--out DIR] [--report FILE]",
           "Runs reduced-size (default), full-size (--full) or tiny (--tiny, for CI) versions of the paper's\n"
           "experiments, several at once, skipping finished runs and resuming interrupted ones, measures each\n"
           "claim of the paper and writes a Markdown report (docs/VALIDATION.md for --full, the record;\n"
           "docs/VALIDATION-reduced.md for the reduced size).");
    a.option("full", "", "the paper's full-size presets")
        .option("tiny", "", "a few seconds of tiny runs (for the CI test; numbers meaningless)")
        .option("out", "DIR", "where the runs go (default runs/validate-SIZE)")
        .option("report", "FILE",
                "the report to write (default docs/VALIDATION.md with --full, docs/VALIDATION-reduced.md for the "
                "reduced size, runs/validate-tiny/VALIDATION.md with --tiny)")
        .option("notes", "FILE",
                "Markdown appended as the report's discussion (default: docs/validation-full-notes.md with --full, "
                "docs/validation-reduced-notes.md for the reduced size, when it exists)")
        .option("jobs", "J", "runs at once (default: cores; 1 with --full)")
        .option("threads", "T", "engine threads per run (default 1; cores with --full)")
        .option("seeds", "N",
                "ensemble members per experiment (default 3; 4 with --full; 1: the presets as they are)")
        .option("perturbation", "F", "pack.perturbation of the ensemble members, fraction of R", "0.01")
        .option("steps", "N", "stop every run after N compression steps (to try --full briefly)")
        .option("only", "TEXT", "only the runs whose name contains TEXT (e.g. mue0.5-mub0.5)")
        .option("measure-only", "", "run nothing: measure the runs that have finished, list the others as missing");
    if (!a.parse(argc, argv)) return 0;
    if (a.has("full") && a.has("tiny")) throw UsageError("decm validate: --full and --tiny exclude each other");
    const Size size = a.has("full") ? Size::Full : a.has("tiny") ? Size::Tiny : Size::Reduced;
    const std::string out = a.has("out") ? a.get("out") : std::string("runs/validate-") + size_name(size);
    const std::string report_path = a.has("report")        ? a.get("report")
                                    : size == Size::Full    ? std::string("docs/VALIDATION.md")
                                    : size == Size::Reduced ? std::string("docs/VALIDATION-reduced.md")
                                                            : out + "/VALIDATION.md";
    const int cores = omp_get_num_procs();
    const int jobs = a.has("jobs") ? static_cast<int>(a.get_int("jobs")) : (size == Size::Full ? 1 : cores);
    const int threads = a.has("threads") ? static_cast<int>(a.get_int("threads")) : (size == Size::Full ? cores : 1);
    const int seeds = a.has("seeds") ? static_cast<int>(a.get_int("seeds")) : (size == Size::Full ? 4 : 3);
    const double perturbation = a.get_double("perturbation");
    const std::int64_t steps = a.has("steps") ? a.get_int("steps") : -1;
    if (jobs < 1 || threads < 1 || seeds < 1)
      throw UsageError("decm validate: --jobs, --threads, --seeds must be >= 1");
    if (a.has("steps") && steps < 0) throw UsageError("decm validate: --steps must be >= 0");
    if (!(perturbation > 0 && perturbation <= 0.5))
      throw UsageError("decm validate: --perturbation must be in (0, 0.5]");
    std::string notes_path = a.get("notes");
    const char* default_notes = size == Size::Full      ? "docs/validation-full-notes.md"
                                : size == Size::Reduced ? "docs/validation-reduced-notes.md"
                                                        : "";
    if (!a.has("notes") && *default_notes && fs::exists(default_notes)) notes_path = default_notes;
    const std::string notes = read_notes(notes_path);
    std::string command = "decm validate";
    for (int k = 0; k < argc; ++k) command += std::string(" ") + argv[k];

    std::vector<Spec> specs = make_specs(size, seeds, perturbation, steps);
    if (a.has("only")) {
      std::erase_if(specs, [&](const Spec& s) { return s.run.name.find(a.get("only")) == std::string::npos; });
      if (specs.empty()) throw UsageError("decm validate: no run's name contains '" + a.get("only") + "'");
    }
    for (auto& s : specs) {
      s.run.preset = resolve_preset(s.run.preset);
      load_preset(s.run.preset, s.run.overrides);  // every configuration checked before any run starts
    }
    const std::string load0 = load_text();
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<BatchRun> batch;
    for (const auto& s : specs) batch.push_back(s.run);
    const bool measure_only = a.has("measure-only");
    const int status = measure_only ? 0 : run_batch(batch, out, jobs, threads, "validate");
    if (status == 130) return 130;
    const double batch_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    ReportContext ctx;
    ctx.size = size;
    ctx.out_dir = out;
    ctx.command = command;
    ctx.notes = notes;
    ctx.load0 = load0;
    ctx.batch_wall_s = batch_wall;
    const std::vector<RunResult> results = measure_runs(specs, batch, out, measure_only, ctx.missing);
    ctx.load1 = load_text();
    const std::string report = write_report(results, ctx);
    if (const auto dir = fs::path(report_path).parent_path(); !dir.empty()) fs::create_directories(dir);
    write_text_file(report_path, report);
    std::printf("%s: %zu runs measured, %.1f s\n", report_path.c_str(), results.size(), batch_wall);
    return status;
  });
}

}  // namespace decm::app
