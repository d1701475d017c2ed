// The preset format's schema table (preset_schema.h), and what is written from it: the
// complete configuration as TOML, and the key reference of `decm info --keys`.
#include "engine/preset_schema.h"

#include <toml++/toml.h>

#include <cmath>
#include <sstream>

#include "engine/preset.h"

namespace decm {

namespace preset_schema {

constexpr double kInf = std::numeric_limits<double>::infinity();

const std::vector<Key>& schema() {
  static const std::vector<Key> keys = {
      {"description", [](Config& c) -> Ref { return &c.description; }, -kInf, kInf, false, "what the experiment is"},
      {"pack.radius_m", [](Config& c) -> Ref { return &c.pack.radius_m; }, 0, kInf, true, "disc radius R [m]"},
      {"pack.density_kg_m2", [](Config& c) -> Ref { return &c.pack.density_kg_m2; }, 0, kInf, true,
       "areal density [kg/m^2]"},
      {"pack.rows", [](Config& c) -> Ref { return &c.pack.rows; }, 1, 100000, false, "layers"},
      {"pack.bottom_row", [](Config& c) -> Ref { return &c.pack.bottom_row; }, 2, 1e8, false,
       "discs in the bottom row"},
      {"pack.layer_steps", [](Config& c) -> Ref { return &c.pack.layer_steps; }, 1, 100000, false,
       "rows per equal-width segment, left to right (Fig. 17)"},
      {"pack.length_m", [](Config& c) -> Ref { return &c.pack.length_m; }, 0, kInf, false,
       "left wall to backstop [m] (0: fits the bottom row)"},
      {"pack.perturbation", [](Config& c) -> Ref { return &c.pack.perturbation; }, 0, 0.5, false,
       "random shrink and shift, fraction of R"},
      {"pack.radius_spread", [](Config& c) -> Ref { return &c.pack.radius_spread; }, 0, 0.5, false,
       "random radius reduction, fraction of R"},
      {"pack.seed", [](Config& c) -> Ref { return &c.pack.seed; }, 0, kInf, false, "random seed"},
      {"material.kn_N_m", [](Config& c) -> Ref { return &c.material.kn_N_m; }, 0, kInf, true, "normal stiffness [N/m]"},
      {"material.ks_N_m", [](Config& c) -> Ref { return &c.material.ks_N_m; }, 0, kInf, false, "shear stiffness [N/m]"},
      {"material.mu", [](Config& c) -> Ref { return &c.material.mu; }, 0, kInf, false, "inter-element friction mu_e"},
      {"material.cohesion_N", [](Config& c) -> Ref { return &c.material.cohesion_N; }, 0, kInf, false, "cohesion [N]"},
      {"material.damping", [](Config& c) -> Ref { return &c.material.damping; }, 0, 1, false,
       "contact dashpots, fraction of critical"},
      {"base.enabled", [](Config& c) -> Ref { return &c.base.enabled; }, -kInf, kInf, false, "the base is a wall"},
      {"base.mu", [](Config& c) -> Ref { return &c.base.mu; }, 0, kInf, false, "base friction mu_b"},
      {"base.cohesion_N", [](Config& c) -> Ref { return &c.base.cohesion_N; }, 0, kInf, false,
       "cohesion of base contacts [N]"},
      {"left.enabled", [](Config& c) -> Ref { return &c.left.enabled; }, -kInf, kInf, false, "the left wall is there"},
      {"left.mu", [](Config& c) -> Ref { return &c.left.mu; }, 0, kInf, false, "left wall friction"},
      {"left.cohesion_N", [](Config& c) -> Ref { return &c.left.cohesion_N; }, 0, kInf, false,
       "cohesion of left-wall contacts [N]"},
      {"backstop.enabled", [](Config& c) -> Ref { return &c.backstop.enabled; }, -kInf, kInf, false,
       "the backstop is there"},
      {"backstop.mu", [](Config& c) -> Ref { return &c.backstop.mu; }, 0, kInf, false, "backstop friction"},
      {"backstop.cohesion_N", [](Config& c) -> Ref { return &c.backstop.cohesion_N; }, 0, kInf, false,
       "cohesion of backstop contacts [N]"},
      {"backstop.strain_per_step", [](Config& c) -> Ref { return &c.motion.strain_per_step; }, 0, 1e-2, false,
       "delta epsilon per step (of L0)"},
      {"backstop.step_m", [](Config& c) -> Ref { return &c.motion.step_m; }, 0, kInf, false,
       "displacement per step [m]"},
      {"backstop.speed_m_s", [](Config& c) -> Ref { return &c.motion.speed_m_s; }, 0, kInf, false, "speed [m/s]"},
      {"backstop.shortening", [](Config& c) -> Ref { return &c.motion.shortening; }, 0, 0.95, false,
       "total shortening, fraction of L0"},
      {"backstop.ramp_m", [](Config& c) -> Ref { return &c.motion.ramp_m; }, 0, kInf, false,
       "start-up: the speed rises from 0 along a half cosine over this convergence [m] (0: a jump)"},
      {"backstop.foot_radius_m", [](Config& c) -> Ref { return &c.motion.foot_radius_m; }, 0, kInf, false,
       "radius of the backstop's rounded foot, joining it to the base [m] (0: a sharp corner)"},
      {"shear_box.enabled", [](Config& c) -> Ref { return &c.shear_box.enabled; }, -kInf, kInf, false,
       "the shear box of Figs 1b and 3 instead of a wedge"},
      {"shear_box.top_stress_Pa", [](Config& c) -> Ref { return &c.shear_box.top_stress_Pa; }, 0, kInf, false,
       "stress on the top elements [Pa]"},
      {"shear_box.split_height", [](Config& c) -> Ref { return &c.shear_box.split_height; }, 0, 1, true,
       "right wall cut, fraction of pack height"},
      {"shear_box.strain", [](Config& c) -> Ref { return &c.shear_box.strain; }, 0, 1, true,
       "upper wall travel / length"},
      {"time.dt_over_period", [](Config& c) -> Ref { return &c.time.dt_over_period; }, 0, kInf, true,
       "time step / (2 pi sqrt(m/k))"},
      {"time.integrator", [](Config& c) -> Ref { return &c.time.integrator; }, -kInf, kInf, false,
       "\"paper\" (A8-A13) or \"verlet\""},
      {"time.gravity_m_s2", [](Config& c) -> Ref { return &c.time.gravity_m_s2; }, 0, kInf, false, "gravity [m/s^2]"},
      {"settle.enabled", [](Config& c) -> Ref { return &c.settle.enabled; }, -kInf, kInf, false,
       "settle under gravity before compression"},
      {"settle.force_ratio", [](Config& c) -> Ref { return &c.settle.force_ratio; }, 0, 1, true,
       "settled when max net force < this * weight"},
      {"settle.damping", [](Config& c) -> Ref { return &c.settle.damping; }, 0, 10, false,
       "extra damping while settling, fraction of sqrt(k/m)"},
      {"settle.max_steps", [](Config& c) -> Ref { return &c.settle.max_steps; }, 1, kInf, false,
       "give up settling after this many steps"},
      {"settle.check_every", [](Config& c) -> Ref { return &c.settle.check_every; }, 1, kInf, false,
       "steps between checks of the settling criterion"},
      {"output.metrics_every_m", [](Config& c) -> Ref { return &c.output.metrics_every_m; }, 0, kInf, true,
       "convergence between metrics rows [m]"},
      {"output.stage_every_m", [](Config& c) -> Ref { return &c.output.stage_every_m; }, 0, kInf, true,
       "convergence between stages [m]"},
      {"output.checkpoint_every_s", [](Config& c) -> Ref { return &c.output.checkpoint_every_s; }, 0, kInf, true,
       "wall time between snapshots [s]"},
      {"output.shift_interval_m", [](Config& c) -> Ref { return &c.output.shift_interval_m; }, 0, kInf, true,
       "live shift/uplift interval [m]"},
      {"output.measure_interval_m", [](Config& c) -> Ref { return &c.output.measure_interval_m; }, 0, kInf, true,
       "convergence over which metrics take uplift and shift [m] (default 4 x metrics_every_m)"},
  };
  return keys;
}

const Key* find_key(const std::string& path) {
  for (const auto& k : schema())
    if (path == k.path) return &k;
  return nullptr;
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

}  // namespace preset_schema

using preset_schema::fmt;
using preset_schema::Key;
using preset_schema::Ref;
using preset_schema::schema;

std::vector<PresetKey> preset_keys() {
  Config defaults;
  std::vector<PresetKey> out;
  for (const auto& key : schema()) {
    PresetKey k;
    k.path = key.path;
    k.meaning = key.doc;
    // the unit is the doc's [..]
    if (const auto open = k.meaning.find('['), close = k.meaning.find(']');
        open != std::string::npos && close != std::string::npos && close > open) {
      k.unit = k.meaning.substr(open + 1, close - open - 1);
      k.meaning = k.meaning.substr(0, open) + k.meaning.substr(close + 1);
      while (!k.meaning.empty() && k.meaning.back() == ' ') k.meaning.pop_back();
      if (const auto dbl = k.meaning.find("  "); dbl != std::string::npos) k.meaning.erase(dbl, 1);
    }
    if (k.meaning.empty()) k.meaning = "-";
    if (k.unit.empty()) k.unit = "-";
    bool numeric = false;
    std::visit(
        [&](auto* p) {
          using T = std::remove_pointer_t<decltype(p)>;
          std::ostringstream v;
          if constexpr (std::is_same_v<T, double>) {
            k.type = "number";
            numeric = true;
            v << fmt(*p);
          } else if constexpr (std::is_same_v<T, bool>) {
            k.type = "bool";
            v << (*p ? "true" : "false");
          } else if constexpr (std::is_same_v<T, std::string>) {
            k.type = "string";
            v << '"' << *p << '"';
          } else if constexpr (std::is_same_v<T, std::vector<int>>) {
            k.type = "integers";
            numeric = true;
            v << '[';
            for (std::size_t q = 0; q < p->size(); ++q) v << (q ? ", " : "") << (*p)[q];
            v << ']';
          } else {
            k.type = "integer";
            numeric = true;
            v << *p;
          }
          k.default_value = v.str();
        },
        key.ref(defaults));
    if (numeric) {
      k.range = std::string(key.lo_open ? "> " : ">= ") + fmt(key.lo);
      if (std::isfinite(key.hi)) k.range += ", <= " + fmt(key.hi);
    } else if (k.path == "time.integrator") {
      k.range = "paper, verlet";
    } else {
      k.range = "-";
    }
    out.push_back(std::move(k));
  }
  return out;
}

std::string to_toml(const Config& c0) {
  Config c = c0;
  toml::table t;
  bool line_breaks = false;  // in a string value
  for (const auto& key : schema()) {
    const std::string path = key.path;
    const auto dot = path.find('.');
    toml::table* tab = &t;
    std::string leaf = path;
    if (dot != std::string::npos) {
      const std::string sect = path.substr(0, dot);
      leaf = path.substr(dot + 1);
      if (!t.contains(sect)) t.insert(sect, toml::table{});
      tab = t[sect].as_table();
    }
    std::visit(
        [&](auto* p) {
          using T = std::remove_pointer_t<decltype(p)>;
          if constexpr (std::is_same_v<T, std::vector<int>>) {
            toml::array a;
            for (int v : *p) a.push_back(static_cast<std::int64_t>(v));
            tab->insert(leaf, a);
          } else if constexpr (std::is_same_v<T, int> || std::is_same_v<T, std::uint64_t>) {
            tab->insert(leaf, static_cast<std::int64_t>(*p));
          } else {
            if constexpr (std::is_same_v<T, std::string>) line_breaks = line_breaks || p->find('\n') != p->npos;
            tab->insert(leaf, *p);
          }
        },
        key.ref(c));
  }
  std::ostringstream s;
  s << "# complete configuration of experiment '" << c.name << "' (from " << c.source << ")\n";
  // toml++ 3.3 writes a string with a line break as a multi-line string, which does not
  // read back as it was: its first line break is dropped when it starts with one, and a
  // ''' in it ends the literal form early (without multi-line strings, it writes the line
  // break raw into a literal one). Such a config has every string as a basic string on
  // one line, its line breaks as \n; any other is written as it always was.
  if (line_breaks)
    s << toml::toml_formatter(t, toml::toml_formatter::default_flags & ~toml::format_flags::allow_multi_line_strings &
                                     ~toml::format_flags::allow_literal_strings);
  else
    s << t;
  s << "\n";
  return s.str();
}

}  // namespace decm
