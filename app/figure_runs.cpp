#include "app/figure_runs.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>

#include "app/summary.h"

namespace decm::app {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

bool exists(const std::string& p) { return std::ifstream(p).good(); }

std::string basename_of(std::string d) {
  while (d.size() > 1 && d.back() == '/') d.pop_back();
  const auto s = d.rfind('/');
  return s == std::string::npos ? d : d.substr(s + 1);
}
}  // namespace

RunInfo read_run_info(const std::string& dir) {
  RunInfo info{dir, basename_of(dir), kNaN, kNaN, kNaN};
  if (exists(dir + "/config.toml")) {
    try {
      const auto t = toml::parse_file(dir + "/config.toml");
      if (auto v = t["material"]["mu"].value<double>()) info.mu_e = *v;
      if (auto v = t["base"]["mu"].value<double>()) info.mu_b = *v;
      if (auto v = t["output"]["shift_interval_m"].value<double>()) info.shift_interval_m = *v;
      if (auto v = t["title"].value<std::string>()) info.title = *v;
      else if (auto n = t["name"].value<std::string>()) info.title = *n;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "decm: %s/config.toml: %s (ignored)\n", dir.c_str(), e.what());
    }
  }
  if ((std::isnan(info.mu_e) || std::isnan(info.mu_b)) && exists(dir + "/stages.bin")) {
    try {
      StageReader r(dir + "/stages.bin");
      if (std::isnan(info.mu_e)) info.mu_e = r.header().mu_e;
      if (std::isnan(info.mu_b)) info.mu_b = r.header().mu_b;
    } catch (const std::exception&) {
    }
  }
  if ((std::isnan(info.mu_e) || std::isnan(info.mu_b)) && exists(dir + "/summary.json")) {
    try {
      const nlohmann::json j = read_summary(dir + "/summary.json");
      if (std::isnan(info.mu_e) && j.value("mu_e", nlohmann::json()).is_number()) info.mu_e = j["mu_e"].get<double>();
      if (std::isnan(info.mu_b) && j.value("mu_b", nlohmann::json()).is_number()) info.mu_b = j["mu_b"].get<double>();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "decm: %s (ignored)\n", e.what());
    }
  }
  return info;
}

const std::vector<double>* Metrics::column(const std::string& name) const {
  for (std::size_t k = 0; k < names.size(); ++k)
    if (names[k] == name) return &columns[k];
  return nullptr;
}

Metrics read_metrics(const std::string& csv_path) {
  std::ifstream in(csv_path);
  if (!in) throw std::runtime_error(csv_path + ": cannot read (is this a run directory?)");
  Metrics m;
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(csv_path + ": empty");
  {
    std::stringstream s(line);
    std::string name;
    while (std::getline(s, name, ',')) {
      while (!name.empty() && (name.back() == '\r' || name.back() == ' ')) name.pop_back();
      m.names.push_back(name);
    }
  }
  m.columns.resize(m.names.size());
  std::size_t lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    std::stringstream s(line);
    std::string cell;
    std::vector<double> row;
    while (std::getline(s, cell, ',')) {
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      row.push_back(end == cell.c_str() ? kNaN : v);
    }
    if (row.size() < m.names.size()) continue;  // a line cut short by a crash
    for (std::size_t k = 0; k < m.names.size(); ++k) m.columns[k].push_back(row[k]);
  }
  return m;
}

std::unique_ptr<StageReader> open_stages(const std::string& dir) {
  const std::string p = dir + "/stages.bin";
  if (!exists(p)) throw UsageError(dir + ": no stages.bin (run `decm run` with stages, or check the directory)");
  auto r = std::make_unique<StageReader>(p);  // a damaged record is an error naming it
  if (r->count() == 0) throw std::runtime_error(p + ": holds no complete stage");
  // a record cut short at the end: the run was killed there, or is still writing it
  if (r->tail_bytes() > 0)
    std::fprintf(stderr,
                 "decm: %s: record %zu is cut short (%llu bytes of it; the run was killed while writing it, or is "
                 "still running): using the %zu complete records\n",
                 p.c_str(), r->count(), static_cast<unsigned long long>(r->tail_bytes()), r->count());
  return r;
}

double parse_interval(const std::string& s, const StageReader& r) {
  auto number = [&](const std::string& t) {
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (t.empty() || *end != '\0' || !(v > 0))
      throw UsageError("--interval: '" + s + "' is not a positive length (e.g. 1824, 1.8km, 100000steps)");
    return v;
  };
  auto ends = [&](const char* suf) {
    const std::string x = suf;
    return s.size() > x.size() && s.compare(s.size() - x.size(), x.size(), x) == 0;
  };
  if (ends("steps")) {
    const double steps = number(s.substr(0, s.size() - 5));
    const auto& st = r.steps();
    const auto& cv = r.convergence();
    if (st.size() < 2 || st.back() == st.front())
      throw UsageError("--interval in steps needs at least two stages to convert steps to convergence");
    return steps * (cv.back() - cv.front()) / double(st.back() - st.front());
  }
  if (ends("km")) return 1000 * number(s.substr(0, s.size() - 2));
  if (ends("m")) return number(s.substr(0, s.size() - 1));
  return number(s);
}

double interval_option(const Args& a, const StageReader& r, const std::string& run_dir) {
  if (a.has("interval") || !a.get("interval").empty()) return parse_interval(a.get("interval"), r);
  const double iv = read_run_info(run_dir).shift_interval_m;
  return iv > 0 ? iv : 1824.0;
}

std::vector<std::size_t> parse_stage_range(const std::string& spec, std::size_t count) {
  std::vector<std::size_t> out;
  if (count == 0) return out;
  if (spec.empty() || spec == "all") {
    for (std::size_t k = 0; k < count; ++k) out.push_back(k);
    return out;
  }
  std::vector<std::string> parts;
  std::stringstream s(spec);
  std::string p;
  while (std::getline(s, p, ':')) parts.push_back(p);
  if (spec.back() == ':') parts.emplace_back();
  if (parts.empty() || parts.size() > 3) throw UsageError("--stages: '" + spec + "' is not a:b:step");
  auto idx = [&](const std::string& t, long long def) {
    if (t.empty()) return def;
    char* end = nullptr;
    const long long v = std::strtoll(t.c_str(), &end, 10);
    if (*end) throw UsageError("--stages: '" + spec + "' is not a:b:step");
    return v < 0 ? static_cast<long long>(count) + v : v;
  };
  const long long n = static_cast<long long>(count);
  // the first stage must be in the run (a range that starts beyond it draws nothing the
  // user asked for); the end may run past the last stage, as a slice does
  const long long first = idx(parts[0], 0);
  if (first < 0 || first >= n)
    throw UsageError("--stages: '" + spec + "' starts beyond the run, which has stages 0 to " + std::to_string(n - 1) +
                     " (or -" + std::to_string(n) + " to -1 from the end)");
  const long long a = first;
  const long long b = parts.size() == 1 ? a : std::clamp(idx(parts[1], n - 1), 0LL, n - 1);
  const long long step = parts.size() == 3 ? idx(parts[2], 1) : 1;
  if (step <= 0) throw UsageError("--stages: step must be positive");
  for (long long k = a; k <= b; k += step) out.push_back(static_cast<std::size_t>(k));
  return out;
}

std::size_t stage_at_km(double km, const StageReader& r, const std::string& option) {
  const auto& cv = r.convergence();
  // within half a stage spacing of the run's first and last stage
  const double spacing = cv.size() > 1 ? (cv.back() - cv.front()) / double(cv.size() - 1) : 0.0;
  const double slack = std::max(0.5 * spacing, 1.0);
  if (!(km * 1000 >= cv.front() - slack && km * 1000 <= cv.back() + slack)) {
    char b[256];
    std::snprintf(b, sizeof b, "%s %g km is beyond the run: its %zu stages go from %.3f to %.3f km of convergence",
                  option.c_str(), km, cv.size(), cv.front() / 1000, cv.back() / 1000);
    throw UsageError(b);
  }
  return r.nearest(km * 1000);
}

std::vector<std::size_t> stages_at_km(const std::string& list, const StageReader& r) {
  std::vector<std::size_t> out;
  std::stringstream s(list);
  std::string p;
  while (std::getline(s, p, ',')) {
    char* end = nullptr;
    const double km = std::strtod(p.c_str(), &end);
    if (p.empty() || *end) throw UsageError("--at: '" + list + "' is not a comma list of km");
    out.push_back(stage_at_km(km, r, "--at"));
  }
  return out;
}

void parse_size(const std::string& s, int& w, int& h) {
  const auto x = s.find('x');
  char* e1 = nullptr;
  char* e2 = nullptr;
  if (x != std::string::npos) {
    w = static_cast<int>(std::strtol(s.substr(0, x).c_str(), &e1, 10));
    h = static_cast<int>(std::strtol(s.c_str() + x + 1, &e2, 10));
  }
  if (x == std::string::npos || *e1 || *e2 || w < 16 || (h < 16 && h != 0) || w > 16384 || h > 16384)
    throw UsageError("--size: '" + s + "' is not WxH (e.g. 1920x1080, or 1920x0 for a height to fit the model)");
}

int fit_height(const render::WorldBox& b, int w, float ui_scale) {
  const double content = (b.y1 - b.y0) / (b.x1 - b.x0) * (w - 2 * 14 * ui_scale);
  int h = static_cast<int>(std::ceil(content + (34 + 66) * ui_scale));
  h = std::clamp(h, 120, 16384);
  return h + h % 2;
}

Frame stage_frame(const StageReader& r, std::size_t k, const render::DrawOptions& o, double interval_m) {
  Frame now = r.read(k);
  if (o.mode == render::ColourMode::Shift || o.mode == render::ColourMode::Uplift) {
    std::size_t j = std::min(r.nearest(now.convergence_m - interval_m), k);
    if (j == k && k > 0) {
      // stages further apart than the interval: take the previous one, and say so once
      j = k - 1;
      static bool warned = false;
      if (!warned)
        std::fprintf(stderr,
                     "decm: stages are %.0f m of convergence apart, more than the %.0f m interval asked; using the "
                     "previous stage (run with --set output.stage_every_m=%.0f or less for this interval)\n",
                     now.convergence_m - r.convergence()[j], interval_m, interval_m);
      warned = true;
    }
    const Frame then = r.read(j);
    fill_interval_fields(then, now);
  }
  return now;
}

void declare_draw_options(Args& a, const std::string& default_mode, const std::string& default_saturation,
                          const std::string& default_colormap) {
  a.option("mode", "M", "colour by: height, shift, uplift, velocity or force", default_mode)
      .option("colormap", "NAME",
              "greys (the paper's), viridis, diverging (uplift blue-white-red), or auto (diverging for uplift, "
              "else greys)",
              default_colormap)
      .option("bands", "N", "initial-height bands (0 = one per layer, 2 = the halves of Fig. 15)", "0")
      .option("saturation", "M", "shift/uplift shading saturates at this many metres", default_saturation)
      .option("force-max", "N", "force shading saturates at this many newtons (default: the 99th percentile)")
      .option("no-title", "", "leave out the title line")
      .option("no-bars", "", "leave out the scale bar and colour bar");
}

render::DrawOptions draw_options(const Args& a) {
  render::DrawOptions o;
  if (!render::parse_mode(a.get("mode"), o.mode))
    throw UsageError("--mode: '" + a.get("mode") + "' is not one of height, shift, uplift, velocity, force");
  if (a.get("colormap") == "auto")
    o.cmap = o.mode == render::ColourMode::Uplift ? render::Colormap::Diverging : render::Colormap::Greys;
  else if (!render::parse_colormap(a.get("colormap"), o.cmap))
    throw UsageError("--colormap: '" + a.get("colormap") + "' is not greys, viridis, diverging or auto");
  o.height_bands = static_cast<int>(a.get_int("bands"));
  if (o.height_bands < 0 || o.height_bands > 1000) throw UsageError("--bands must be 0..1000");
  o.shift_saturation_m = o.uplift_saturation_m = a.get_double("saturation");
  if (!(o.shift_saturation_m > 0)) throw UsageError("--saturation must be positive");
  if (a.has("force-max")) {
    o.force_max = a.get_double("force-max");
    if (!(o.force_max > 0)) throw UsageError("--force-max must be positive");
  }
  o.title = !a.has("no-title");
  o.scale_bar = o.colour_bar = !a.has("no-bars");
  return o;
}

void write_text_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error(path + ": cannot write");
}

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::stringstream s(line);
  while (std::getline(s, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  if (!in) throw std::runtime_error(path + ": cannot read");
  return s.str();
}

}  // namespace decm::app
