// `decm figure NAME ...`: the paper's figures regenerated from runs, headless.
//   fig4 (also fig12, fig13): final stages of several runs stacked, labelled by μb
//   stages (fig5 6 7 9 10 14 15 17 18): stages of one run stacked, labelled by convergence
//   fig8: maximum height against convergence; fig11: ANS against μb (PNG + CSV)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include "app/cli.h"
#include "app/commands.h"
#include "app/figure_runs.h"
#include "engine/suggest.h"
#include "app/plot.h"
#include "render/headless.h"

namespace decm::app {

namespace {

std::string fmt_g(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

std::string mu_label(const RunInfo& i, bool with_e) {
  std::string s;
  if (with_e && !std::isnan(i.mu_e)) s += "\u03bc_{e} = " + fmt_g(i.mu_e) + "  ";
  s += std::isnan(i.mu_b) ? i.title : "\u03bc_{b} = " + fmt_g(i.mu_b);
  return s;
}

std::string replace_ext(const std::string& p, const std::string& ext) {
  return std::filesystem::path(p).replace_extension(ext).string();
}

void make_parent(const std::string& p) {
  const auto parent = std::filesystem::path(p).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
}

// The run directories given (the positionals of a RUN_DIR... command).
std::vector<std::string> run_dirs(const Args& a) {
  std::vector<std::string> dirs;
  for (std::size_t k = 0; k < a.npos(); ++k) dirs.push_back(a.pos(k));
  return dirs;
}

// One panel of a stacked figure: a frame, its label, the elements to mark. Plain value.
struct Panel {
  Frame frame;
  std::string label;
  std::vector<std::size_t> arrows;  // elements to mark with an arrow from above (Fig. 17)
};

// The elements at the steps of a stepped pack (Fig. 17): where the initial top surface
// changes by more than a radius from one column to the next, the top element of the
// taller side. They move with the material, so the arrows close up towards the backstop.
std::vector<std::size_t> step_elements(const Frame& f) {
  std::vector<std::size_t> out;
  if (f.size() == 0 || f.x0.size() != f.size()) return out;
  const double r = f.r[0], bin = 2 * r;
  double xmax = 0;
  for (float x : f.x0) xmax = std::max(xmax, double(x));
  const auto nb = std::size_t(xmax / bin) + 1;
  std::vector<long long> top(nb, -1);  // element with the highest y0 per column
  for (std::size_t i = 0; i < f.size(); ++i) {
    const auto k = std::size_t(std::max(0.0, f.x0[i] / bin));
    if (k < nb && (top[k] < 0 || f.y0[i] > f.y0[std::size_t(top[k])])) top[k] = static_cast<long long>(i);
  }
  // median of five columns: a single column short of its top element (a vacancy, or the
  // alternate row ending) is not a step, and a true step edge stays where it is
  std::vector<double> h(nb, 0);
  for (std::size_t k = 0; k < nb; ++k) {
    std::vector<double> w;
    for (std::size_t j = k >= 2 ? k - 2 : 0; j <= std::min(nb - 1, k + 2); ++j)
      if (top[j] >= 0) w.push_back(f.y0[std::size_t(top[j])]);
    if (w.empty()) continue;
    std::nth_element(w.begin(), w.begin() + std::ptrdiff_t(w.size() / 2), w.end());
    h[k] = w[w.size() / 2];
  }
  for (std::size_t k = 1; k < nb; ++k) {
    if (std::fabs(h[k] - h[k - 1]) <= r) continue;
    const std::size_t tall = h[k] > h[k - 1] ? k : k - 1;  // the column on the taller side
    if (top[tall] >= 0) out.push_back(std::size_t(top[tall]));
  }
  return out;
}

// Writes a stack of model panels sharing one scale, a label left of each, one heading on
// top and the scale and colour bars under the last, as one PNG.
void write_stack(const std::vector<Panel>& panels, const std::string& heading, const render::DrawOptions& base,
                 bool wedge, int width, const std::string& out) {
  const float ui = std::max(1.0f, float(width) / 1600.0f);
  render::WorldBox box = render::frame_box(panels.front().frame, wedge);
  for (const auto& p : panels) box.unite(render::frame_box(p.frame, wedge));
  const double label_w = 150 * ui, pad = 14 * ui, head = 44 * ui, gap = 10 * ui, bottom = 70 * ui;
  const double mpp = (box.x1 - box.x0) / (width - label_w - 2 * pad);
  const int panel_h = std::max(8, int(std::ceil((box.y1 - box.y0) / mpp + 2 * gap)));
  int height = int(head + panels.size() * panel_h + bottom);
  height += height % 2;
  render::FrameWriter fw(width, height);
  auto& r = fw.renderer();
  r.clear(width, height);
  const int px = int(label_w + pad), pw = int(width - label_w - 2 * pad);
  for (std::size_t k = 0; k < panels.size(); ++k) {
    const bool last = k + 1 == panels.size();
    render::DrawOptions o = base;
    o.ui_scale = ui;
    o.title = false;
    o.scale_bar = o.colour_bar = last && base.colour_bar;
    const int py = int(head + k * panel_h);
    const int ph = panel_h + (last ? int(bottom) : 0);
    render::View v;
    v.m_per_px = mpp;
    v.cx_m = 0.5 * (box.x0 + box.x1);
    // the box sits gap px above the panel's model area bottom
    v.cy_m = box.y0 + (panel_h - gap - 0.5 * ph) * mpp;
    r.draw_panel(panels[k].frame, v, o, px, py, pw, ph, width, height, false);
    r.begin_overlay(width, height);
    const Frame& pf = panels[k].frame;
    for (std::size_t e : panels[k].arrows) {
      // a downward arrow onto the surface above element e
      double top = pf.y[e] + pf.r[e];
      for (std::size_t i = 0; i < pf.size(); ++i)
        if (std::fabs(pf.x[i] - pf.x[e]) < 2 * pf.r[i]) top = std::max(top, double(pf.y[i] + pf.r[i]));
      const double ax = px + 0.5 * pw + (pf.x[e] - v.cx_m) / mpp;
      const double ay = py + 0.5 * ph - (top - v.cy_m) / mpp - 3 * ui;
      if (ax < px + 6 * ui || ax > px + pw - 6 * ui) continue;  // outside this panel's view
      const float ink = 0.8f;
      r.line(ax, ay - 22 * ui, ax, ay - 4 * ui, 2 * ui, ink, 0.1f, 0.1f);
      r.line(ax, ay, ax - 5 * ui, ay - 8 * ui, 2 * ui, ink, 0.1f, 0.1f);
      r.line(ax, ay, ax + 5 * ui, ay - 8 * ui, 2 * ui, ink, 0.1f, 0.1f);
    }
    r.text(pad, py + 0.5 * panel_h + 6 * ui, panels[k].label, 16 * ui, 0.05f, 0.05f, 0.05f);
    r.end_overlay();
  }
  r.begin_overlay(width, height);
  r.text(pad, 28 * ui, heading, 18 * ui, 0.05f, 0.05f, 0.05f);
  r.end_overlay();
  make_parent(out);
  if (!render::write_png(out, width, height, fw.context().read_rgba_top_down()))
    throw std::runtime_error(out + ": cannot write PNG");
  std::printf("%s  (%dx%d, %zu panels)\n", out.c_str(), width, height, panels.size());
}

int fig_final_stages(const std::string& name, int argc, char** argv) {
  Args a("figure " + name, "RUN_DIR... --out FILE.png [options]",
         "Final stages of several runs stacked, one panel per run sorted by basal friction,\n"
         "labelled by μb, with the line right of the backstop showing the shortening (Figs 4, 12, 13).");
  a.positional("RUN_DIR...", "run directories (one panel each)");
  declare_draw_options(a, "height", "500", "greys");
  a.option("out", "FILE.png", "the figure", name + ".png")
      .option("width", "PX", "figure width", "1800")
      .option("interval", "I", "shift/uplift interval: metres (1824, 1.8km) or steps (100000steps); default the run's output.shift_interval_m, else 1824")
      .option("at", "KM", "use the stage nearest this convergence instead of the last");
  if (!a.parse(argc, argv)) return 0;
  const std::vector<std::string> dirs = run_dirs(a);
  const render::DrawOptions o = draw_options(a);
  std::vector<std::pair<RunInfo, Panel>> runs;
  for (const auto& d : dirs) {
    auto st = open_stages(d);
    const std::size_t k = a.has("at") ? stage_at_km(a.get_double("at"), *st, d + ": --at") : st->count() - 1;
    const RunInfo info = read_run_info(d);
    runs.push_back({info, Panel{stage_frame(*st, k, o, interval_option(a, *st, d)), mu_label(info, false), {}}});
  }
  std::stable_sort(runs.begin(), runs.end(), [](const auto& x, const auto& y) { return x.first.mu_b < y.first.mu_b; });
  std::vector<Panel> panels;
  std::string heading = "Final stages";
  if (!runs.empty() && !std::isnan(runs[0].first.mu_e)) heading += ",  \u03bc_{e} = " + fmt_g(runs[0].first.mu_e);
  for (auto& [info, p] : runs) panels.push_back(std::move(p));
  write_stack(panels, heading, o, false, int(a.get_int("width")), a.get("out"));
  return 0;
}

int fig_stages(const std::string& name, const std::string& mode, const std::string& interval, const std::string& bands,
               int argc, char** argv) {
  Args a("figure " + name, "RUN_DIR --at KM,... --out FILE.png [options]",
         "Stages of one run stacked and labelled by convergence (Figs 5, 6, 7, 9, 10, 14, 15, 17, 18).");
  a.positional("RUN_DIR", "a run directory");
  // Fig. 7's 91 m interval moves elements far less than 500 m: saturate at 50 m there
  declare_draw_options(a, mode, name == "fig7" ? "50" : "500", "greys");
  a.option("out", "FILE.png", "the figure", name + ".png")
      .option("width", "PX", "figure width", "1800")
      .option("interval", "I", interval.empty() ? "shift/uplift interval: metres (1824, 1.8km) or steps (100000steps); default the run's output.shift_interval_m, else 1824" : "shift/uplift interval: metres or steps", interval)
      .option("at", "KM,...", "convergences of the stages [km] (default five evenly spaced)")
      .option("whole", "", "show the whole model instead of the wedge")
      .option("arrows", "", "mark the steps of a stepped pack with arrows (on for fig17)");
  // the figure kind's defaults for bands
  std::vector<char*> args(argv, argv + argc);
  std::string bands_opt = "--bands=" + bands;
  bool has_bands = false;
  for (auto* s : args) has_bands |= std::string(s).rfind("--bands", 0) == 0;
  if (!has_bands) args.push_back(bands_opt.data());
  if (!a.parse(int(args.size()), args.data())) return 0;
  const render::DrawOptions o = draw_options(a);
  auto st = open_stages(a.pos(0));
  std::vector<std::size_t> ks;
  if (a.has("at")) {
    ks = stages_at_km(a.get("at"), *st);
  } else {
    for (int q = 1; q <= 5; ++q) ks.push_back(std::size_t((st->count() - 1) * q / 5));
  }
  const double iv = interval_option(a, *st, a.pos(0));
  static const char* kRoman[] = {"i", "ii", "iii", "iv", "v", "vi", "vii", "viii", "ix", "x"};
  std::vector<Panel> panels;
  const bool arrows = a.has("arrows") || name == "fig17";
  for (std::size_t q = 0; q < ks.size(); ++q) {
    Frame f = stage_frame(*st, ks[q], o, iv);
    char lab[96];
    std::snprintf(lab, sizeof lab, "%s   %.1f km", q < 10 ? kRoman[q] : "", f.convergence_m / 1000);
    auto marks = arrows ? step_elements(f) : std::vector<std::size_t>{};
    panels.push_back({std::move(f), lab, std::move(marks)});
  }
  const RunInfo info = read_run_info(a.pos(0));
  static const char* kShading[] = {"initial height", "neighbour shift", "uplift", "speed", "contact force"};
  std::string heading = info.title + "   " + mu_label(info, true) + "   shaded by " + kShading[int(o.mode)];
  if (o.mode == render::ColourMode::Height && o.height_bands == 2) heading += " (two halves)";
  if (o.mode == render::ColourMode::Shift || o.mode == render::ColourMode::Uplift)
    heading += " over the last " + (iv >= 1000 ? fmt_g(std::round(iv / 100) / 10) + " km" : fmt_g(std::round(iv)) + " m") +
               " of convergence";
  write_stack(panels, heading, o, !a.has("whole"), int(a.get_int("width")), a.get("out"));
  return 0;
}

void write_chart_png(const Chart& c, int w, int h, const std::string& out) {
  render::FrameWriter fw(w, h);
  draw_chart(fw.renderer(), c, w, h);
  make_parent(out);
  if (!render::write_png(out, w, h, fw.context().read_rgba_top_down())) throw std::runtime_error(out + ": cannot write PNG");
}

// Linear interpolation of y at x in a table sorted by x; NaN outside.
double interpolate(const std::vector<double>& xs, const std::vector<double>& ys, double x) {
  for (std::size_t k = 1; k < xs.size(); ++k)
    if ((xs[k - 1] <= x && x <= xs[k]) && std::isfinite(ys[k - 1]) && std::isfinite(ys[k])) {
      const double t = xs[k] == xs[k - 1] ? 0 : (x - xs[k - 1]) / (xs[k] - xs[k - 1]);
      return ys[k - 1] + t * (ys[k] - ys[k - 1]);
    }
  return std::numeric_limits<double>::quiet_NaN();
}

// A column of metrics.csv against another, one line per run: Fig. 8 (maximum height
// against convergence), Fig. 3 (bulk friction against strain in the shear box), or any.
// The defaults of one line-chart figure kind (constant data).
struct LineFigure {
  const char* name;
  const char* description;
  const char* x, *y;              // default columns
  double x_scale, y_scale;        // multipliers for display
  const char* x_label, *y_label, *title;
};


// A chart as PNG with its data as CSV beside it (same name, .csv); prints both paths.
int write_chart_and_csv(const Chart& c, int w, int h, const std::string& out, const std::string& csv) {
  write_chart_png(c, w, h, out);
  write_text_file(replace_ext(out, ".csv"), csv);
  std::printf("%s\n%s\n", out.c_str(), replace_ext(out, ".csv").c_str());
  return 0;
}

int fig_lines(const LineFigure& d, int argc, char** argv) {
  Args a(std::string("figure ") + d.name, "RUN_DIR... --out FILE.png [options]",
         std::string(d.description) + "\nWrites the PNG and a CSV beside it.");
  a.option("out", "FILE.png", "the chart (the CSV gets the same name)", std::string(d.name) + ".png")
      .option("size", "WxH", "chart size", "1200x800")
      .option("x", "COLUMN", "metrics.csv column along x", d.x)
      .option("y", "COLUMN", "metrics.csv column along y", d.y)
      .option("x-scale", "F", "multiply x by this for display", fmt_g(d.x_scale))
      .option("y-scale", "F", "multiply y by this for display", fmt_g(d.y_scale))
      .option("x-label", "TEXT", "x axis label", d.x_label)
      .option("y-label", "TEXT", "y axis label", d.y_label)
      .option("title", "TEXT", "chart title", d.title);
  a.positional("RUN_DIR...", "run directories (one line each)");
  if (!a.parse(argc, argv)) return 0;
  const std::vector<std::string> dirs = run_dirs(a);
  int w = 0, h = 0;
  parse_size(a.get("size"), w, h);
  const std::string xc = a.get("x"), yc = a.get("y");
  const double xs = a.get_double("x-scale"), ys = a.get_double("y-scale");
  std::vector<std::pair<RunInfo, Metrics>> runs;
  for (const auto& dir : dirs) runs.push_back({read_run_info(dir), read_metrics(dir + "/metrics.csv")});
  std::stable_sort(runs.begin(), runs.end(), [](const auto& p, const auto& q) { return p.first.mu_b < q.first.mu_b; });
  Chart c;
  c.x_label = a.get("x-label");
  c.y_label = a.get("y-label");
  c.title = a.get("title");
  if (!std::isnan(runs[0].first.mu_e)) c.title += ",  \u03bc_{e} = " + fmt_g(runs[0].first.mu_e);
  std::ostringstream csv;
  csv << "run,mu_e,mu_b," << xc << ',' << yc << '\n';
  for (const auto& [info, m] : runs) {
    const auto* cx = m.column(xc);
    const auto* cy = m.column(yc);
    if (!cx || !cy) {
      const std::string& missing = cx ? yc : xc;
      std::string have;
      for (const auto& n : m.names) have += (have.empty() ? "" : ", ") + n;
      throw UsageError(std::string("decm figure ") + d.name + ": --" + (cx ? "y" : "x") + " " + missing + ": " +
                       info.dir + "/metrics.csv has no column '" + missing + "'" + did_you_mean(missing, m.names) +
                       "; it has " + have);
    }
    Series s;
    s.label = runs.size() > 1 ? mu_label(info, false) : info.title;
    for (std::size_t k = 0; k < cx->size(); ++k) {
      s.x.push_back((*cx)[k] * xs);
      s.y.push_back((*cy)[k] * ys);
      csv << std::filesystem::path(info.dir).filename().string() << ',' << fmt_g(info.mu_e) << ',' << fmt_g(info.mu_b) << ','
          << (*cx)[k] << ',' << (*cy)[k] << '\n';
    }
    c.series.push_back(std::move(s));
  }
  return write_chart_and_csv(c, w, h, a.get("out"), csv.str());
}

int fig11(int argc, char** argv) {
  Args a("figure fig11", "RUN_DIR... --out FILE.png [options]",
         "Average neighbour shift against basal friction, one line per amount of convergence\n"
         "(Fig. 11). Writes the PNG and a CSV beside it.");
  a.option("out", "FILE.png", "the chart (the CSV gets the same name)", "fig11.png")
      .option("size", "WxH", "chart size", "1200x800")
      .option("at", "KM,...", "convergences [km] (default four evenly spaced up to the shortest run)")
      .option("log-x", "", "logarithmic μb axis (for μb = 100)");
  a.positional("RUN_DIR...", "run directories (one point each on every line)");
  if (!a.parse(argc, argv)) return 0;
  const std::vector<std::string> dirs = run_dirs(a);
  int w = 0, h = 0;
  parse_size(a.get("size"), w, h);
  std::vector<std::pair<RunInfo, Metrics>> runs;
  double reach = std::numeric_limits<double>::infinity();
  for (const auto& d : dirs) {
    runs.push_back({read_run_info(d), read_metrics(d + "/metrics.csv")});
    const auto* cx = runs.back().second.column("convergence_m");
    if (!cx || !runs.back().second.column("ans_m"))
      throw std::runtime_error(d + "/metrics.csv: needs columns convergence_m and ans_m");
    reach = std::min(reach, cx->empty() ? 0.0 : cx->back());
  }
  std::stable_sort(runs.begin(), runs.end(), [](const auto& x, const auto& y) { return x.first.mu_b < y.first.mu_b; });
  std::vector<double> at_km;
  if (a.has("at")) {
    std::stringstream s(a.get("at"));
    std::string p;
    while (std::getline(s, p, ',')) at_km.push_back(std::strtod(p.c_str(), nullptr));
  } else {
    for (int q = 1; q <= 4; ++q) at_km.push_back(std::floor(reach / 1000 * q / 4 * 10) / 10);
  }
  Chart c;
  c.x_label = "basal friction \u03bc_{b}";
  c.y_label = "average neighbour shift [m]";
  c.title = "Average neighbour shift against basal friction";
  if (!std::isnan(runs[0].first.mu_e)) c.title += ",  \u03bc_{e} = " + fmt_g(runs[0].first.mu_e);
  c.log_x = a.has("log-x");
  std::ostringstream csv;
  csv << "convergence_km,run,mu_e,mu_b,ans_m\n";
  for (double km : at_km) {
    Series s;
    s.label = "convergence " + fmt_g(km) + " km";
    s.markers = true;
    for (const auto& [info, m] : runs) {
      const double ans = interpolate(*m.column("convergence_m"), *m.column("ans_m"), km * 1000);
      s.x.push_back(info.mu_b);
      s.y.push_back(ans);
      csv << km << ',' << std::filesystem::path(info.dir).filename().string() << ',' << fmt_g(info.mu_e) << ','
          << fmt_g(info.mu_b) << ',' << (std::isfinite(ans) ? fmt_g(ans) : std::string()) << '\n';
    }
    c.series.push_back(std::move(s));
  }
  return write_chart_and_csv(c, w, h, a.get("out"), csv.str());
}

void usage() {
  std::printf(
      "usage: decm figure NAME [options]   (decm figure NAME --help for its options)\n\n"
      "figures:\n"
      "  fig4 fig12 fig13   final stages of several runs stacked by \u03bcb     RUN_DIR...\n"
      "  fig5 fig14 fig18   stages of one run by neighbour shift           RUN_DIR\n"
      "  fig6 fig10         stages of one run by uplift                    RUN_DIR\n"
      "  fig7               stages by neighbour shift over 91 m            RUN_DIR\n"
      "  fig9 fig17         stages of one run by initial height            RUN_DIR\n"
      "  fig15              stages by initial height in two halves         RUN_DIR\n"
      "  stages             stages of one run, any --mode                  RUN_DIR\n"
      "  fig8               maximum height against convergence (PNG+CSV)   RUN_DIR...\n"
      "  fig11              ANS against \u03bcb at several convergences         RUN_DIR...\n"
      "  fig3               bulk friction against strain, shear box        RUN_DIR...\n"
      "  plot               any two metrics.csv columns (--x, --y)         RUN_DIR...\n"
      "\nShift and uplift are taken over the run's output.shift_interval_m (1.8 km for the\n"
      "Table 1 presets) unless --interval says otherwise.\n");
}

}  // namespace

int cmd_figure(int argc, char** argv) {
  return guarded("figure", [&] {
    if (argc < 1 || std::string(argv[0]) == "--help" || std::string(argv[0]) == "-h") {
      usage();
      return argc < 1 ? 2 : 0;
    }
    const std::string name = argv[0];
    --argc, ++argv;
    if (name == "fig4" || name == "fig12" || name == "fig13") return fig_final_stages(name, argc, argv);
    static const LineFigure kFig8{"fig8", "Maximum height of any element against convergence, one line per run (Fig. 8).",
                                  "convergence_m", "max_height_m", 1e-3, 1e-3, "convergence [km]", "maximum height [km]",
                                  "Maximum height against convergence"};
    static const LineFigure kFig3{"fig3", "Bulk friction (shear over normal stress on the mid plane) against strain in the\n"
                                  "shear box (Fig. 3).", "shear_strain", "bulk_friction", 1, 1, "strain",
                                  "bulk coefficient of friction", "Bulk friction against strain"};
    static const LineFigure kPlot{"plot", "Any two columns of metrics.csv, one line per run.", "convergence_m",
                                  "surface_slope_deg", 1e-3, 1, "convergence [km]", "surface slope [\u00b0]", "Surface slope"};
    if (name == "fig8") return fig_lines(kFig8, argc, argv);
    if (name == "fig3") return fig_lines(kFig3, argc, argv);
    if (name == "plot") return fig_lines(kPlot, argc, argv);
    if (name == "fig11") return fig11(argc, argv);
    // A stage-figure kind and its default mode, interval and bands (constant data).
    struct Kind {
      const char* name;
      const char* mode;
      const char* interval;
      const char* bands;
    };
    static const Kind kKinds[] = {{"fig5", "shift", "", "0"},  {"fig14", "shift", "", "0"},
                                  {"fig18", "shift", "", "0"}, {"fig6", "uplift", "", "0"},
                                  {"fig10", "uplift", "", "0"}, {"fig7", "shift", "91", "0"},
                                  {"fig9", "height", "", "0"}, {"fig17", "height", "", "0"},
                                  {"fig15", "height", "", "2"}, {"stages", "height", "", "0"}};
    for (const auto& k : kKinds)
      if (name == k.name) return fig_stages(name, k.mode, k.interval, k.bands, argc, argv);
    std::vector<std::string> names = {"fig4", "fig12", "fig13", "fig8", "fig3", "plot", "fig11"};
    for (const auto& k : kKinds) names.emplace_back(k.name);
    std::fprintf(stderr, "decm figure: unknown figure '%s'%s\n\n", name.c_str(), did_you_mean(name, names).c_str());
    usage();
    return 2;
  });
}

}  // namespace decm::app
