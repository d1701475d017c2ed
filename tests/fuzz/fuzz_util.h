#pragma once
// What the libFuzzer targets share: a private temporary directory for the files they hand
// to the readers (which take paths, not bytes), and the checks every target makes.
// One fuzzing process, one thread: nothing here is shared between threads.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>

#include "engine/preset.h"

namespace decm::fuzz {

// A directory of this process's own, made on first use and removed at exit.
inline const std::filesystem::path& temp_dir() {
  static const std::filesystem::path dir = [] {
    const char* base = std::getenv("TMPDIR");
    std::string tmpl = std::string(base && *base ? base : "/tmp") + "/decm-fuzz-XXXXXX";
    if (!::mkdtemp(tmpl.data())) {
      std::perror("mkdtemp");
      std::abort();
    }
    static const std::string made = tmpl;
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(made, ec);
    });
    return std::filesystem::path(tmpl);
  }();
  return dir;
}

// Writes bytes to name in temp_dir() and returns the path.
inline std::string write_temp(const std::string& name, std::string_view bytes) {
  const std::string path = (temp_dir() / name).string();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size() || std::fclose(f) != 0) {
    std::perror(path.c_str());
    std::abort();
  }
  return path;
}

// A property that must hold for every input: report it and abort, so that libFuzzer keeps
// the input as a crash.
inline void require(bool ok, const char* what, const std::string& detail = {}) {
  if (ok) return;
  std::fprintf(stderr, "decm fuzz: %s\n%s\n", what, detail.c_str());
  std::abort();
}

// An input refused with an exception: the right answer to bad input, so not a finding.
// With DECM_FUZZ_VERBOSE set the message is printed (to see why a seed goes no deeper).
inline int refused(const std::exception& e) {
  static const bool verbose = std::getenv("DECM_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "refused: %s\n", e.what());
  return 0;
}

// A preset file from the source tree (presets/NAME.toml).
inline std::string source_preset(const char* name) {
  return std::string(DECM_SOURCE_DIR) + "/presets/" + name + ".toml";
}

// The configuration as to_toml writes it, without its first line (the comment naming
// the file it came from).
inline std::string body_of(const Config& c) {
  const std::string t = to_toml(c);
  const auto nl = t.find('\n');
  return nl == std::string::npos ? t : t.substr(nl + 1);
}

// A configuration that loaded must load again, the same, from the config.toml that a run
// directory keeps of it (to_toml): that file is the record of what ran.
inline void check_round_trip(const Config& c) {
  const std::string first = body_of(c);
  const std::string path = write_temp("config.toml", to_toml(c));
  Config again;
  try {
    again = load_preset(path);
  } catch (const std::runtime_error& e) {
    require(false, "to_toml wrote a configuration that load_preset refuses", e.what() + std::string("\n") + first);
  }
  const std::string second = body_of(again);
  require(first == second, "to_toml and load_preset do not round-trip", first + "\n---\n" + second);
}

}  // namespace decm::fuzz
