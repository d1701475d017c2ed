#pragma once
// Reading what `decm run` leaves in a run directory (stages.bin, metrics.csv,
// config.toml, summary.json) for the render, movie and figure commands, and the option
// parsing those commands share. Plain functions; any thread, one call at a time per file.
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "app/cli.h"
#include "engine/stages.h"
#include "render/renderer.h"

namespace decm::app {

// Who a run is: its directory, title and frictions (NaN when unknown). Plain value.
struct RunInfo {
  std::string dir, title;
  double mu_e, mu_b;
  double shift_interval_m;  // the run's output.shift_interval_m [m]
};
// From config.toml (material.mu, base.mu), else the stage header, else summary.json.
RunInfo read_run_info(const std::string& dir);

// metrics.csv as columns of numbers, by header name. Plain value, owned by the caller.
struct Metrics {
  std::vector<std::string> names;
  std::vector<std::vector<double>> columns;
  const std::vector<double>* column(const std::string& name) const;  // nullptr if absent
  std::size_t rows() const { return columns.empty() ? 0 : columns[0].size(); }
};
Metrics read_metrics(const std::string& csv_path);  // throws std::runtime_error naming the file

// DIR/stages.bin opened; a clear error if the run has none.
std::unique_ptr<StageReader> open_stages(const std::string& dir);

// "1824", "1824m", "1.8km" or "100000steps" -> metres of convergence (steps converted
// with the run's stage spacing). Throws UsageError.
double parse_interval(const std::string& s, const StageReader& r);
// --interval if given, else the run's output.shift_interval_m, else 1824 m.
double interval_option(const Args& a, const StageReader& r, const std::string& run_dir);
// "a:b:step" (inclusive, negative from the end, parts may be empty), "a", or "" (all).
std::vector<std::size_t> parse_stage_range(const std::string& spec, std::size_t count);
// The stage nearest km of convergence; a UsageError naming the option and the run's
// range when km lies beyond the run (more than half a stage spacing past either end).
std::size_t stage_at_km(double km, const StageReader& r, const std::string& option);
// Comma list of convergences in km ("10.9,12.8") -> nearest stage indices (each checked
// as stage_at_km does).
std::vector<std::size_t> stages_at_km(const std::string& list, const StageReader& r);
// "WxH"; H = 0 means "fit the model's aspect" (see fit_height). Throws UsageError.
void parse_size(const std::string& s, int& w, int& h);
// The height of a w-wide picture that shows box b with the title and bars, even.
int fit_height(const render::WorldBox& b, int w, float ui_scale);

// Stage k, with shift and uplift over interval_m if the mode needs them.
Frame stage_frame(const StageReader& r, std::size_t k, const render::DrawOptions& o, double interval_m);

// Declares and reads the drawing options shared by render, movie and figure:
// --mode --colormap --bands --saturation --no-title --no-bars.
// The colour map defaults to `auto` (uplift diverging, else the paper's greys); the
// paper's figures pass "greys".
void declare_draw_options(Args& a, const std::string& default_mode = "height", const std::string& default_saturation = "500",
                          const std::string& default_colormap = "auto");
render::DrawOptions draw_options(const Args& a);

// Writes text to a file; throws std::runtime_error naming the file.
void write_text_file(const std::string& path, const std::string& text);
// Reads a whole file; throws std::runtime_error naming the file.
std::string read_text_file(const std::string& path);
// The cells of one line of a CSV without quoting (metrics.csv, speed_error.csv); a
// trailing comma ends with an empty cell.
std::vector<std::string> split_csv_line(const std::string& line);

}  // namespace decm::app
