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

// toml++ 3.3.0 (Debian 12's) reaches undefined behaviour in reading some text: its test
// for non-ASCII whitespace (is_non_ascii_horizontal_whitespace) ends in
// __builtin_unreachable, instead of returning false, for the code points of the blocks 0,
// 11 and 63 of its table (0x3FA code points each from U+00A0: U+00A1..U+0499, among them
// the accented Latin letters, U+2C8E..U+3087 and U+FB36..U+FEFE) but for U+3000
// (marzer/tomlplusplus issues 190 and 295). The parser asks that test about characters
// outside strings and comments, where TOML allows no non-ASCII character anyway, and
// about the first one after a backslash in a multi-line basic string (`"""\` followed by
// spaces and line breaks, or by the character itself), which is valid TOML.
constexpr bool toml_unreachable_at(char32_t c) {
  if (c <= 0xA0 || c >= 0xFEFF || c == 0x3000) return false;
  const char32_t block = (c - 0xA0) / 0x3FA;
  return block == 0 || block == 11 || block == 63;
}

// Where toml_unreachable_at would be met in reading text. Strings are told apart as the
// parser sees them: a quote starts one only where a string may start (a line's start, after
// `=`, `[`, `{`, a comma, a key's dot, and spaces), so that a quote inside a bare value
// (`1f'x`), which the parser reads on to the value's end, does not hide what follows it.
// Past a document's first syntax error, where the parser stops, the two may disagree only
// by finding more than the parser would read.
struct TomlHazard {
  int line = 0;                // 1-based; 0: none, the text is safe to parse
  const char* what = nullptr;  // for the message
};

inline TomlHazard toml_hazard(std::string_view t) {
  constexpr const char* kOutside = "a non-ASCII character outside a string or comment";
  constexpr const char* kAfterBackslash =
      "a non-ASCII character after a line-ending backslash in a multi-line string (the TOML library cannot read it)";
  const auto at = [&](std::size_t q) { return q < t.size() ? t[q] : '\0'; };
  const auto byte = [&](std::size_t q) { return static_cast<unsigned char>(at(q)); };
  // the code point that starts at q, if it takes two or three bytes (all the bad ones do)
  const auto bad = [&](std::size_t q) {
    const unsigned b0 = byte(q), b1 = byte(q + 1), b2 = byte(q + 2);
    if ((b1 & 0xC0) != 0x80) return false;
    if ((b0 & 0xE0) == 0xC0) return toml_unreachable_at(((b0 & 0x1Fu) << 6) | (b1 & 0x3Fu));
    if ((b0 & 0xF0) == 0xE0 && (b2 & 0xC0) == 0x80)
      return toml_unreachable_at(((b0 & 0x0Fu) << 12) | ((b1 & 0x3Fu) << 6) | (b2 & 0x3Fu));
    return false;
  };
  const auto space = [&](std::size_t q) { return at(q) == ' ' || at(q) == '\t' || at(q) == '\r' || at(q) == '\n'; };
  int line = 1;
  std::string open;      // the arrays ('[') and inline tables ('{') the text is in
  bool key = true;       // in a key (a line's, an inline table's), not a value
  bool boundary = true;  // where a string may start
  std::size_t k = t.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;  // a byte-order mark, which toml++ skips
  while (k < t.size()) {
    const char c = t[k];
    if (bad(k)) return {line, kOutside};
    if (c == '\n') {
      ++line;
      key = key || open.empty();
      boundary = true;
    } else if (c == ' ' || c == '\t' || c == '\r') {
      // spaces keep what came before them
    } else if (c == '#') {
      while (k + 1 < t.size() && t[k + 1] != '\n') ++k;
    } else if ((c == '"' || c == '\'') && boundary) {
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
          if (multi && bad(k)) return {line, kAfterBackslash};
          if (multi && space(k)) {
            for (; space(k); ++k)
              if (t[k] == '\n') ++line;
            if (bad(k)) return {line, kAfterBackslash};
          } else if (k < t.size() && t[k] != '\n') {
            ++k;  // the escaped character
          }
        } else {
          ++k;
        }
      }
      boundary = false;
      continue;
    } else if (c == '=') {
      key = false;
      boundary = true;
    } else if (c == '[') {
      if (!(key && open.empty())) open.push_back('[');  // else a table's header
      key = key && open.empty();
      boundary = true;
    } else if (c == '{') {
      open.push_back('{');
      key = boundary = true;
    } else if (c == ']' || c == '}') {
      if (!open.empty() && open.back() == (c == ']' ? '[' : '{')) open.pop_back();
      key = boundary = false;
    } else if (c == ',') {
      key = !open.empty() && open.back() == '{';
      boundary = !open.empty();
    } else if (c == '.') {
      boundary = key;
    } else {
      boundary = false;
    }
    ++k;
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
