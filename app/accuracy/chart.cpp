// The speed-against-error chart of decm accuracy, drawn from speed_error.csv tables.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "app/accuracy/accuracy.h"
#include "app/figure_runs.h"
#include "render/headless.h"

namespace decm::app::accuracy {

// The speed-against-error chart of one or more speed_error.csv tables (the table this
// command writes; say, a time-step study and a backstop-speed study): one column of
// markers per setting at its cost, the compression steps per run (the wall time at any
// one rate, free of the load the runs shared a machine with), the four measures' bias
// over one reference member's sd (or, with one reference run, the reference's error over
// the setting's own spread), each column labelled with its setting.
Chart speed_error_chart(const std::vector<std::string>& csv_texts, const std::string& title) {
  Chart chart;
  chart.title = title;
  chart.x_label = "compression steps per run (the cost: wall time = steps / rate)";
  chart.y_label = "bias / one reference member's spread";
  chart.log_x = true;
  const char* names[] = {"max height", "ANS", "final surface", "final slope"};
  for (const char* n : names) chart.series.push_back(Series{n, {}, {}, true});
  double xmin = std::numeric_limits<double>::infinity(), xmax = 0;
  for (const std::string& csv_text : csv_texts) {
    std::istringstream in(csv_text);
    std::string line;
    std::vector<std::string> head;
    if (std::getline(in, line)) head = split_csv_line(line);
    const auto col = [&](const char* name) {
      const auto it = std::find(head.begin(), head.end(), name);
      if (it == head.end()) throw std::runtime_error(std::string("speed_error.csv: no column ") + name);
      return static_cast<std::size_t>(it - head.begin());
    };
    const std::size_t c_setting = col("setting"), c_steps = col("steps"), c_done = col("finished");
    const char* bias[] = {"height_bias", "ans_bias", "profile_bias", "slope_bias_deg"};
    const char* sd[] = {"height_sd", "ans_sd", "profile_sd", "slope_sd_deg"};
    const char* err[] = {"ref_err_height", "ref_err_ans", "ref_err_profile", "ref_err_slope_deg"};
    const char* own[] = {"own_spread_height", "own_spread_ans", "own_spread_profile", "own_spread_slope_deg"};
    const auto num = [](const std::vector<std::string>& f, std::size_t c) {
      return c < f.size() && !f[c].empty() ? std::strtod(f[c].c_str(), nullptr) : kNaN;
    };
    while (std::getline(in, line)) {
      const auto f = split_csv_line(line);
      if (f.size() <= c_setting || f[c_setting] == "reference" || !(num(f, c_done) > 0)) continue;
      const double x = num(f, c_steps);
      if (!(x > 0)) continue;
      xmin = std::min(xmin, x), xmax = std::max(xmax, x);
      // with one reference run there is no reference sd: the reference's distance from
      // this setting's mean over the setting's own spread
      const bool one_ref = !std::isfinite(num(f, col(sd[0])));
      if (one_ref) chart.y_label = "reference's error / the setting's own spread";
      double top = 0;
      for (int k = 0; k < 4; ++k) {
        const double y =
            one_ref ? num(f, col(err[k])) / num(f, col(own[k])) : num(f, col(bias[k])) / num(f, col(sd[k]));
        chart.series[static_cast<std::size_t>(k)].x.insert(chart.series[static_cast<std::size_t>(k)].x.end(),
                                                           {x, kNaN});
        chart.series[static_cast<std::size_t>(k)].y.insert(chart.series[static_cast<std::size_t>(k)].y.end(),
                                                           {y, kNaN});
        if (std::isfinite(y)) top = std::max(top, y);
      }
      // "verlet_dtx33_v2" -> "verlet dt x33, v x2"; a setting named in its study keeps its name
      const std::string label = f[c_setting];
      std::string text;
      if (label.rfind("verlet_", 0) == 0 || label.rfind("paper_", 0) == 0) {
        std::istringstream parts(label);
        for (std::string part; std::getline(parts, part, '_');) {
          if (part.rfind("dt", 0) == 0)
            text += " dt " + part.substr(2);
          else if (part.rfind("v", 0) == 0 && part != "verlet")
            text += part == "v1" ? "" : ", v x" + part.substr(1);
          else
            text += part;
        }
      } else {
        text = label;
      }
      chart.notes.push_back(Note{x, top, text});
    }
  }
  if (xmax > 0) chart.series.push_back(Series{"within the spread below 1", {xmin, xmax}, {1.0, 1.0}, false});
  return chart;
}

void write_chart_png(const Chart& chart, const std::string& png) {
  render::FrameWriter fw(1200, 800);
  draw_chart(fw.renderer(), chart, 1200, 800);
  if (!render::write_png(png, 1200, 800, fw.context().read_rgba_top_down()))
    throw std::runtime_error(png + ": cannot write PNG");
}
}  // namespace decm::app::accuracy
