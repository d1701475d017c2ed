#pragma once
// Presets: TOML files that describe an experiment completely (engine/config.h). A
// preset may name another preset in `extends` whose keys it inherits. Every key is checked: an
// unknown key, a wrong type or a meaningless value is a ConfigError naming the file,
// the line and the key. Any thread; no shared state.
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/config.h"

namespace decm {

struct ConfigError : std::runtime_error {
  ConfigError(std::string file_, int line_, std::string key_, const std::string& what)
      : std::runtime_error(format(file_, line_, key_, what)),
        file(std::move(file_)),
        line(line_),
        key(std::move(key_)) {}
  std::string file;
  int line;
  std::string key;
  // "file:line: key 'a.b': what"
  static std::string format(const std::string& file, int line, const std::string& key, const std::string& what) {
    std::string m = file;
    if (line > 0) m.append(":").append(std::to_string(line));
    if (!key.empty()) m.append(": key '").append(key).append("'");
    m.append(": ").append(what);
    return m;
  }
};

// Finds a preset given as a path or as a name ("table1" -> presets/table1.toml), looking
// in ./presets, next to the executable (../presets) and in the source tree.
std::string resolve_preset(const std::string& name_or_path);

// Names of the presets found (file stems), sorted.
std::vector<std::string> list_presets();

// Loads and validates; overrides are "key.path=value" with a TOML value.
Config load_preset(const std::string& path, const std::vector<std::string>& overrides = {});

// One key of the preset format as `decm info --keys` prints it (from the schema in
// preset.cpp): its type, unit ("" for a pure number), the values it takes, its default
// and what it means. Plain value.
struct PresetKey {
  std::string path, type, unit, range, default_value, meaning;
};
std::vector<PresetKey> preset_keys();

// The complete configuration as TOML (written into every run directory).
std::string to_toml(const Config& c);

}  // namespace decm
