#pragma once
// Reading a TOML file (a preset, a sweep or a study) with the project's error: a syntax
// error names the file and line, an unreadable file the file. Header-only, because only
// the files that already include toml++ use it. Any thread.
#include <toml++/toml.h>

#include <string>

#include "engine/preset.h"

namespace decm {

// what: the kind of file, for the message ("sweep file", "study file").
inline toml::table parse_toml_file(const std::string& path, const std::string& what) {
  try {
    return toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw ConfigError(path, static_cast<int>(e.source().begin.line), "",
                      std::string("TOML syntax error: ") + std::string(e.description()));
  } catch (const std::exception&) {
    throw ConfigError(path, 0, "", "cannot read the " + what);
  }
}

}  // namespace decm
