#pragma once
// The preset format's one schema table, private to engine/preset*.cpp: every key with
// where it goes in a Config, the values it may hold and what it means. preset.cpp reads
// and checks presets against it; preset_schema.cpp writes it back out (to_toml, `decm
// info --keys`). Any thread; the table is built once and never changed.
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <variant>
#include <vector>

#include "engine/config.h"

namespace decm::preset_schema {

using Ref = std::variant<double*, int*, bool*, std::string*, std::vector<int>*, std::uint64_t*, std::int64_t*>;

// One key of the preset format: where it goes, what it may hold, what it means.
struct Key {
  const char* path;
  std::function<Ref(Config&)> ref;
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;  // value must be > lo (not >=)
  const char* doc = "";
};

const std::vector<Key>& schema();
const Key* find_key(const std::string& path);
// A number as messages and to_toml print it (10 significant digits).
std::string fmt(double v);

}  // namespace decm::preset_schema
