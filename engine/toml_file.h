#pragma once
// Reading a TOML file (a preset, a sweep or a study) with the project's error: a syntax
// error names the file and line, an unreadable file the file. Header-only, because only
// the files that already include toml++ use it. Any thread.
#include <toml++/toml.h>

#include <algorithm>
#include <fstream>
#include <string>
#include <string_view>

#include "engine/preset.h"

namespace decm {

// Where toml++ 3.3.0 (Debian 12's) would reach undefined behaviour in reading text: its
// test for non-ASCII whitespace ends in __builtin_unreachable for most non-ASCII
// characters (marzer/tomlplusplus issues 190 and 295), and the parser asks it about any
// character outside strings and comments (where TOML allows no non-ASCII character
// anyway) and about the first one after a backslash in a multi-line basic string
// (`"""\` followed by spaces and line breaks, or by the character itself, which is valid
// TOML). Strings and comments are told apart as TOML does; past a document's first
// syntax error, where the parser stops, the two may disagree, which does not matter.
struct TomlHazard {
  int line = 0;                // 1-based; 0: none, the text is safe to parse
  const char* what = nullptr;  // for the message
};

inline TomlHazard toml_hazard(std::string_view t) {
  constexpr const char* kOutside = "a non-ASCII character outside a string or comment";
  constexpr const char* kAfterBackslash =
      "a non-ASCII character after a line-ending backslash in a multi-line string (the TOML library cannot read it)";
  const auto at = [&](std::size_t q) { return q < t.size() ? t[q] : '\0'; };
  const auto high = [&](std::size_t q) { return q < t.size() && static_cast<unsigned char>(t[q]) >= 0x80; };
  const auto space = [&](std::size_t q) { return at(q) == ' ' || at(q) == '\t' || at(q) == '\r' || at(q) == '\n'; };
  int line = 1;
  std::size_t k = t.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;  // a byte-order mark, which toml++ skips
  while (k < t.size()) {
    const char c = t[k];
    if (c == '\n') {
      ++line;
      ++k;
    } else if (high(k)) {
      return {line, kOutside};
    } else if (c == '#') {
      while (k < t.size() && t[k] != '\n') ++k;
    } else if (c == '"' || c == '\'') {
      // a string: basic ("), literal ('), each single-line or multi-line (three quotes)
      const bool multi = at(k + 1) == c && at(k + 2) == c;
      k += multi ? 3 : 1;
      while (k < t.size()) {
        if (t[k] == '\n') {
          if (!multi) break;  // a syntax error; the line is counted outside
          ++line;
          ++k;
        } else if (t[k] == c && (!multi || (at(k + 1) == c && at(k + 2) == c))) {
          k += multi ? 3 : 1;
          for (int extra = 0; multi && extra < 2 && at(k) == c; ++extra) ++k;  // quotes ending the content
          break;
        } else if (t[k] == '\\' && c == '"') {
          ++k;
          if (multi && high(k)) return {line, kAfterBackslash};
          if (multi && space(k)) {
            for (; space(k); ++k)
              if (t[k] == '\n') ++line;
            if (high(k)) return {line, kAfterBackslash};
          } else if (at(k) != '\n') {
            ++k;  // the escaped character
          }
        } else {
          ++k;
        }
      }
    } else {
      ++k;
    }
  }
  return {};
}

// toml::parse, refusing first what toml_hazard finds with a parse error of its own.
inline toml::table parse_toml(std::string_view text, std::string_view source = {}) {
  if (const TomlHazard h = toml_hazard(text); h.line > 0)
    throw toml::parse_error(h.what, toml::source_position{static_cast<toml::source_index>(h.line), 1});
  return toml::parse(text, source);
}

// what: the kind of file, for the message ("sweep file", "study file"). The file is read
// as toml::parse_file reads it, as many bytes as its size says (none of a device that
// reports 0; a directory reports 2^63 - 1 and gives none), up to 16 MB, far beyond any
// preset.
inline toml::table parse_toml_file(const std::string& path, const std::string& what) {
  constexpr std::streamoff kMaxBytes = std::streamoff{16} << 20;
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  const std::streamoff size = f ? static_cast<std::streamoff>(f.tellg()) : -1;
  if (size < 0 || !f.seekg(0)) throw ConfigError(path, 0, "", "cannot read the " + what);
  const std::streamoff want = std::min(size, kMaxBytes + 1);
  std::string text;
  char chunk[1 << 16];
  while (static_cast<std::streamoff>(text.size()) < want) {
    const auto ask = std::min<std::streamoff>(sizeof chunk, want - static_cast<std::streamoff>(text.size()));
    f.read(chunk, ask);
    text.append(chunk, static_cast<std::size_t>(f.gcount()));
    if (f.gcount() < ask) break;
  }
  if (static_cast<std::streamoff>(text.size()) > kMaxBytes)
    throw ConfigError(path, 0, "", "cannot read the " + what + " (larger than 16 MB)");
  try {
    return parse_toml(text, path);
  } catch (const toml::parse_error& e) {
    throw ConfigError(path, static_cast<int>(e.source().begin.line), "",
                      std::string("TOML syntax error: ") + std::string(e.description()));
  }
}

}  // namespace decm
