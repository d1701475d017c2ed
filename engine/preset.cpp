// Presets: TOML (toml++) into Config, with every key checked against one schema table
// (preset_schema.h): reading the layers a preset extends, assigning each key, and the
// checks across keys. The same table writes the complete configuration back out
// (preset_schema.cpp), so a run directory always holds exactly what ran.
#include "engine/preset.h"

#include <toml++/toml.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <numbers>
#include <set>
#include <sstream>
#include <variant>

#include "engine/preset_schema.h"
#include "engine/suggest.h"
#include "engine/toml_file.h"

namespace decm {

namespace fs = std::filesystem;

namespace {

using preset_schema::find_key;
using preset_schema::fmt;
using preset_schema::Key;
using preset_schema::Ref;
using preset_schema::schema;

struct Where {
  std::string file;
  int line = 0;
};
Where where_of(const toml::node& n, const std::string& fallback) {
  Where w{fallback, 0};
  const auto& src = n.source();
  if (src.path && !src.path->empty()) w.file = *src.path;
  w.line = static_cast<int>(src.begin.line);
  if (fallback.rfind("--set ", 0) == 0) return {fallback, 0};
  return w;
}

[[noreturn]] void fail(const toml::node& n, const std::string& fallback, const std::string& key,
                       const std::string& msg) {
  const Where w = where_of(n, fallback);
  throw ConfigError(w.file, w.line, key, msg);
}

// A preset is a stack of layers: the files it extends (first), itself, then each --set.
// Lookups take the last layer that has a key, so every value keeps the file and line it
// was written at (toml++ nodes lose their source when copied between tables).
struct Layer {
  toml::table table;
  std::string file;
};

// A preset file must be a regular file: a directory, a device (/dev/zero) or a pipe is
// not one, and reading it would fail or never end.
std::string not_a_preset_file(const fs::path& p) {
  std::error_code ec;
  const auto st = fs::status(p, ec);
  if (ec || !fs::exists(st)) return "no such file";
  if (fs::is_directory(st)) return "a directory, not a preset file";
  if (!fs::is_regular_file(st)) return "not a regular file";
  return "";
}

// The file that `extends = "name"` in the preset at `from` means: a path relative to
// that preset's directory (with or without .toml), else a preset name found as the
// command line finds one (presets/NAME.toml). "" when there is none.
std::string find_extended(const std::string& name, const std::string& from) {
  const fs::path dir = fs::path(from).parent_path();
  for (const fs::path& p : {dir / name, dir / (name + ".toml")})
    if (not_a_preset_file(p).empty()) return p.lexically_normal().string();
  if (name.find('/') == std::string::npos) {
    const std::string r = resolve_preset(name);
    if (not_a_preset_file(r).empty()) return r;
  }
  return "";
}

// chain: the files being read, outermost first (for the cycle's message).
void parse_layers(const std::string& path, std::vector<std::string>& chain, std::vector<Layer>& layers) {
  toml::table t = parse_toml_file(path, "preset file");
  if (auto b = t["extends"]) {
    const auto* s = b.as_string();
    if (!s)
      fail(*b.node(), path, "extends",
           "must be a string naming another preset (a file or a name like \"table1-paper\")");
    const std::string name = s->get();
    if (name.empty())
      fail(*b.node(), path, "extends", "is empty: name a preset (e.g. \"table1-paper\") or remove the key");
    const fs::path given = fs::path(path).parent_path() / name;
    if (const std::string why = not_a_preset_file(given); !why.empty() && why != "no such file")
      fail(*b.node(), path, "extends", "'" + name + "' is " + why);
    const std::string base = find_extended(name, path);
    if (base.empty()) {
      std::string hint = did_you_mean(fs::path(name).stem().string(), list_presets());
      fail(*b.node(), path, "extends",
           "no preset file or preset named '" + name + "' (looked next to this file and in presets/)" + hint);
    }
    std::error_code ec;
    const std::string canon = fs::weakly_canonical(base, ec).string();
    for (std::size_t k = 0; k < chain.size(); ++k)
      if (chain[k] == canon) {
        std::string cycle;
        for (std::size_t q = k; q < chain.size(); ++q) cycle += chain[q] + " -> ";
        fail(*b.node(), path, "extends", "presets extend each other in a cycle: " + cycle + canon);
      }
    if (chain.size() > 32) fail(*b.node(), path, "extends", "presets extend each other more than 32 deep");
    chain.push_back(canon);
    parse_layers(base, chain, layers);
    chain.pop_back();
  }
  layers.push_back({std::move(t), path});
}

struct Found {
  const toml::node* node = nullptr;
  const std::string* file = nullptr;
};
Found lookup(const std::vector<Layer>& layers, const std::string& path) {
  for (auto it = layers.rbegin(); it != layers.rend(); ++it)
    if (const toml::node* n = it->table.at_path(path).node()) return {n, &it->file};
  return {};
}

void check_unknown(const toml::table& t, const std::string& prefix, const std::string& file) {
  for (const auto& [k, v] : t) {
    const std::string path = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (path == "extends") continue;
    if (v.is_table() && !find_key(path)) {
      check_unknown(*v.as_table(), path, file);
      continue;
    }
    if (!find_key(path)) {
      // suggest the closest known key in the same table
      std::string hint;
      for (const auto& key : schema()) {
        const std::string kp = key.path;
        if (kp.rfind(prefix.empty() ? "" : prefix + ".", 0) == 0) hint += (hint.empty() ? "" : ", ") + kp;
      }
      std::vector<std::string> all;
      for (const auto& key : schema()) all.emplace_back(key.path);
      const std::string near = nearest_word(path, all);
      if (!near.empty()) fail(v, file, path, "unknown key (did you mean '" + near + "'?)");
      fail(v, file, path, "unknown key" + (hint.empty() ? std::string() : " (known here: " + hint + ")"));
    }
  }
}

void assign(Config& c, const Key& key, const toml::node& n, const std::string& file) {
  const std::string path = key.path;
  const Ref ref = key.ref(c);
  auto range = [&](double v) {
    const bool below = key.lo_open ? !(v > key.lo) : !(v >= key.lo);
    if (below || !(v <= key.hi) || !std::isfinite(v)) {
      std::string want = key.lo_open ? "> " + fmt(key.lo) : ">= " + fmt(key.lo);
      if (std::isfinite(key.hi)) want += " and <= " + fmt(key.hi);
      fail(n, file, path, "must be " + want + " (got " + fmt(v) + ")");
    }
  };
  std::visit(
      [&](auto* p) {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, double>) {
          const auto v = n.value<double>();
          if (!v || n.is_boolean() || n.is_string()) fail(n, file, path, "must be a number");
          range(*v);
          *p = *v;
        } else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::int64_t> ||
                             std::is_same_v<T, std::uint64_t>) {
          if (!n.is_integer()) fail(n, file, path, "must be a whole number");
          const auto v = *n.value<std::int64_t>();
          range(static_cast<double>(v));
          *p = static_cast<T>(v);
        } else if constexpr (std::is_same_v<T, bool>) {
          if (!n.is_boolean()) fail(n, file, path, "must be true or false");
          *p = *n.value<bool>();
        } else if constexpr (std::is_same_v<T, std::string>) {
          if (!n.is_string()) fail(n, file, path, "must be a string");
          *p = *n.value<std::string>();
        } else if constexpr (std::is_same_v<T, std::vector<int>>) {
          const auto* a = n.as_array();
          if (!a) fail(n, file, path, "must be an array of whole numbers");
          p->clear();
          for (const auto& e : *a) {
            if (!e.is_integer()) fail(e, file, path, "must be an array of whole numbers");
            const auto v = *e.value<std::int64_t>();
            range(static_cast<double>(v));
            p->push_back(static_cast<int>(v));
          }
        }
      },
      ref);
}

// The three ways to give the backstop's speed, of which a preset sets exactly one.
constexpr const char* kMotionKeys[] = {"backstop.strain_per_step", "backstop.step_m", "backstop.speed_m_s"};
// The smallest pack that is a wedge experiment (check_config says why).
constexpr int kMinWedgeRows = 2, kMinWedgeRow = 10;

std::string where_text(const toml::node& n, const std::string& file) {
  const Where w = where_of(n, file);
  return w.line > 0 ? w.file + ":" + std::to_string(w.line) : w.file;
}

std::string join_words(const std::vector<std::string>& v) {
  std::string o;
  for (std::size_t k = 0; k < v.size(); ++k) o += (k == 0 ? "" : k + 1 == v.size() ? " and " : ", ") + v[k];
  return o;
}

void check_config(const Config& c, const std::vector<Layer>& layers, const std::string& file) {
  auto fail_key = [&](const std::string& key, const std::string& msg) {
    if (const Found f = lookup(layers, key); f.node) fail(*f.node, *f.file, key, msg);
    throw ConfigError(file, 0, key, msg);
  };
  if (c.time.integrator != "paper" && c.time.integrator != "verlet")
    fail_key("time.integrator", "must be \"paper\" or \"verlet\" (got \"" + c.time.integrator + "\")");
  // the backstop's motion: exactly one of three keys (a --set of one has already cleared
  // the other two where the preset files set them, load_preset)
  std::vector<std::string> motion;
  for (const char* k : kMotionKeys)
    if (const Found f = lookup(layers, k); f.node && f.node->value<double>().value_or(0) > 0)
      motion.push_back(std::string(k) + " (" + where_text(*f.node, *f.file) + ")");
  if (motion.size() > 1)
    fail_key(c.motion.speed_m_s > 0 ? "backstop.speed_m_s" : "backstop.step_m",
             "the backstop's motion is given " + std::to_string(motion.size()) + " times: " + join_words(motion) +
                 "; exactly one of backstop.strain_per_step, backstop.step_m and backstop.speed_m_s may be set "
                 "(a --set of one replaces the preset's)");
  const int speeds = (c.motion.strain_per_step > 0) + (c.motion.step_m > 0) + (c.motion.speed_m_s > 0);
  if (speeds == 0 && (c.backstop.enabled || c.shear_box.enabled))
    fail_key("backstop.strain_per_step", "the backstop needs a speed: strain_per_step, step_m or speed_m_s > 0");
  // the time step against the single-contact stability limit of the integrator
  const double R = c.pack.radius_m;
  const double m = c.pack.density_kg_m2 * std::numbers::pi * R * R;
  const double period = 2.0 * std::numbers::pi * std::sqrt(m / c.material.kn_N_m);  // [s]
  const double dt = c.time.dt_over_period * period;
  // Above the limit the fastest mode grows at every step: refused rather than started,
  // since a run past it either explodes or, while settling with the extra damping, buzzes
  // without ever settling (measured, docs/PERFORMANCE.md "Hard cases").
  const double limit = stability_limit_s(c);
  if (c.time.integrator == "paper" && !(c.material.damping > 0))
    fail_key("time.dt_over_period",
             "the paper's scheme gains energy at every step without contact damping (material.damping = 0): "
             "use time.integrator = \"verlet\" or damping > 0");
  if (dt > limit) {
    // the largest dt_over_period accepted, printed rounded down: the number shown passes
    // this very check when it is given back
    double bound = c.time.dt_over_period * limit / dt;
    std::string shown = fmt(bound);
    for (int k = 0; k < 100 && std::strtod(shown.c_str(), nullptr) * period > limit; ++k) {
      bound = std::strtod(shown.c_str(), nullptr);
      bound -= std::pow(10.0, std::floor(std::log10(bound)) - 9);
      shown = fmt(bound);
    }
    fail_key("time.dt_over_period", "time step " + fmt(dt) + " s is above the stability limit " + fmt(limit) +
                                        " s of the " + c.time.integrator +
                                        " integrator for this pack (dt_over_period <= " + shown + ")");
  }
  // Too small a step is no run either: the backstop's speed is no number, or settling
  // cannot even begin (a contact needs a period of its oscillation to respond, and
  // settle.max_steps steps would not cover one), or the run would take more steps than a
  // computer makes.
  if (!(dt >= std::numeric_limits<double>::min()))
    fail_key("time.dt_over_period", "gives a time step of " + fmt(dt) + " s, too small to compute with");
  const double length0 = c.pack.length_m > 0 ? c.pack.length_m : 2.0 * R * c.pack.bottom_row;  // [m]
  const double speed = c.motion.speed_m_s > 0 ? c.motion.speed_m_s
                       : c.motion.step_m > 0  ? c.motion.step_m / dt
                                              : c.motion.strain_per_step * length0 / dt;  // [m/s]
  if (!std::isfinite(speed))
    fail_key("time.dt_over_period",
             "gives a time step of " + fmt(dt) + " s, at which the backstop would move at " + fmt(speed) + " m/s");
  if (c.settle.enabled && c.time.dt_over_period * double(c.settle.max_steps) < 1.0)
    fail_key("time.dt_over_period",
             "settle.max_steps (" + std::to_string(c.settle.max_steps) + ") steps of this time step (" + fmt(dt) +
                 " s) cover " + fmt(c.time.dt_over_period * double(c.settle.max_steps)) +
                 " of one period of a contact's oscillation: the pack cannot settle (dt_over_period >= " +
                 fmt(1.0 / double(c.settle.max_steps)) + ", or a larger settle.max_steps)");
  const double travel = c.shear_box.enabled ? c.shear_box.strain * length0 : c.motion.shortening * length0;  // [m]
  if (speed > 0 && travel / (speed * dt) > 1e15)
    fail_key(c.motion.speed_m_s > 0 ? "backstop.speed_m_s" : "time.dt_over_period",
             "the compression would take " + fmt(travel / (speed * dt)) + " steps (the backstop moves " +
                 fmt(speed * dt) + " m per step)");
  // a wedge needs layers to thicken and columns to measure: the surface slope, the toe
  // and the mode are taken over 2R-wide columns, and a pack of one layer or a handful of
  // discs has nowhere to go but into itself (two discs end 0.68 R deep in each other)
  if (c.backstop.enabled && !c.shear_box.enabled && (c.pack.rows < kMinWedgeRows || c.pack.bottom_row < kMinWedgeRow))
    fail_key(c.pack.rows < kMinWedgeRows ? "pack.rows" : "pack.bottom_row",
             "a pack of " + std::to_string(c.pack.rows) + " layers with " + std::to_string(c.pack.bottom_row) +
                 " discs in the bottom row is too small to be a wedge: at least " + std::to_string(kMinWedgeRows) +
                 " layers (pack.rows) of at least " + std::to_string(kMinWedgeRow) + " discs (pack.bottom_row)");
  if (!c.pack.layer_steps.empty() && c.pack.layer_steps.size() > static_cast<std::size_t>(c.pack.bottom_row))
    fail_key("pack.layer_steps", "more segments than discs in the bottom row");
  const double lattice = 2.0 * R * c.pack.bottom_row;
  if (c.pack.length_m > 0 && c.pack.length_m + 1e-9 < lattice)
    fail_key("pack.length_m", "the pack (" + fmt(lattice) + " m for " + std::to_string(c.pack.bottom_row) +
                                  " discs of radius " + fmt(R) + " m) does not fit between the walls (" +
                                  fmt(c.pack.length_m) + " m)");
}

}  // namespace

// Whether s is well-formed UTF-8 (no overlong forms, surrogates or code points past
// U+10FFFF), as a TOML string must be.
static bool valid_utf8(const std::string& s) {
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    const std::size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
    if (len == 0 || i + len > s.size()) return false;
    std::uint32_t cp = len == 1 ? c : c & (0x7F >> len);
    for (std::size_t k = 1; k < len; ++k) {
      const auto d = static_cast<unsigned char>(s[i + k]);
      if ((d >> 6) != 0x2) return false;
      cp = (cp << 6) | (d & 0x3F);
    }
    static constexpr std::uint32_t kMin[] = {0, 0, 0x80, 0x800, 0x10000};
    if (cp < kMin[len] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += len;
  }
  return true;
}

Config load_preset(const std::string& path, const std::vector<std::string>& overrides) {
  if (const std::string why = not_a_preset_file(path); !why.empty()) {
    if (why != "no such file") throw ConfigError(path, 0, "", why);
    throw ConfigError(
        path, 0, "",
        "no such preset file or preset name" + did_you_mean(fs::path(path).stem().string(), list_presets()));
  }
  std::vector<Layer> layers;
  std::error_code ec;
  std::vector<std::string> chain = {fs::weakly_canonical(path, ec).string()};
  parse_layers(path, chain, layers);
  const std::size_t file_layers = layers.size();
  for (const auto& o : overrides) {
    const auto eq = o.find('=');
    const std::string where = "--set " + o;
    if (eq == std::string::npos || eq == 0)
      throw ConfigError(where, 0, "", "expected key=value, e.g. --set base.mu=0.3");
    const std::string key = o.substr(0, eq), value = o.substr(eq + 1);
    if (!find_key(key)) {
      std::vector<std::string> all;
      for (const auto& k : schema()) all.emplace_back(k.path);
      throw ConfigError(where, 0, key, "unknown key" + did_you_mean(key, all));
    }
    // the value as TOML (0.3, true, "text", [1, 2]); text that is not TOML is a string
    // (--set time.integrator=verlet), unless it starts as TOML syntax and breaks off
    toml::table one;
    try {
      one = parse_toml("v = " + value);
    } catch (const toml::parse_error& e) {
      if (value.empty() || std::string("\"'[{").find(value[0]) != std::string::npos)
        throw ConfigError(where, 0, key,
                          "the value " + value + " is not TOML (" + std::string(e.description()) +
                              "): give a number, true or false, a word, or a quoted string, e.g. --set '" + key +
                              "=\"text\"'");
      if (!valid_utf8(value)) throw ConfigError(where, 0, key, "the value is not UTF-8 text (TOML's strings are)");
      one.insert_or_assign("v", value);
    }
    // build {a = {b = value}} for key a.b
    toml::table layer;
    toml::table* cur = &layer;
    std::string rest = key;
    for (auto dot = rest.find('.'); dot != std::string::npos; dot = rest.find('.')) {
      cur->insert_or_assign(rest.substr(0, dot), toml::table{});
      cur = (*cur)[rest.substr(0, dot)].as_table();
      rest = rest.substr(dot + 1);
    }
    cur->insert_or_assign(rest, std::move(*one["v"].node()));
    layers.push_back({std::move(layer), where});
  }
  for (const auto& l : layers) check_unknown(l.table, "", l.file);
  // A --set of the backstop's motion replaces the preset's, whichever of the three keys
  // the preset used: the files' motion keys are dropped (exactly one may be set).
  bool motion_set = false;
  for (std::size_t k = file_layers; k < layers.size(); ++k)
    for (const char* key : kMotionKeys) motion_set |= layers[k].table.at_path(key).node() != nullptr;
  if (motion_set)
    for (std::size_t k = 0; k < file_layers; ++k)
      if (auto* b = layers[k].table["backstop"].as_table())
        for (const char* key : kMotionKeys) b->erase(std::string(key).substr(std::string("backstop.").size()));
  Config c;
  c.source = path;
  c.name = fs::path(path).stem().string();
  for (const auto& key : schema())
    if (const Found f = lookup(layers, key.path); f.node) assign(c, key, *f.node, *f.file);
  check_config(c, layers, path);
  // absent: four metrics rows, so that the mode is taken over a stretch of convergence
  // long enough for a pop-up to rise well clear of the noise threshold
  if (c.output.measure_interval_m <= 0) c.output.measure_interval_m = 4.0 * c.output.metrics_every_m;
  return c;
}

std::string resolve_preset(const std::string& name) {
  std::vector<fs::path> tries;
  tries.emplace_back(name);
  const std::string file = name.size() > 5 && name.substr(name.size() - 5) == ".toml" ? name : name + ".toml";
  tries.emplace_back(fs::path("presets") / file);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    tries.push_back(exe.parent_path() / ".." / "presets" / file);
    tries.push_back(exe.parent_path() / "presets" / file);
  }
  tries.push_back(fs::path(DECM_SOURCE_DIR) / "presets" / file);
  for (const auto& p : tries)
    if (fs::is_regular_file(p)) return p.lexically_normal().string();
  return name;  // load_preset reports it missing
}

std::vector<std::string> list_presets() {
  std::set<std::string> names;
  std::vector<fs::path> dirs = {"presets", fs::path(DECM_SOURCE_DIR) / "presets"};
  for (const auto& d : dirs) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(d, ec))
      if (e.path().extension() == ".toml") names.insert(e.path().stem().string());
  }
  return {names.begin(), names.end()};
}

}  // namespace decm
