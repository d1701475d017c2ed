// libFuzzer target: the text of a preset file through load_preset, `extends` included.
// The input holds up to two files: the bytes before the first NUL are preset.toml, the
// bytes after it base.toml (absent without a NUL), side by side in a temporary directory,
// so that `extends = "base.toml"` reads fuzzed text too, and base.toml extending
// preset.toml makes a cycle. A preset that loads must round-trip through to_toml.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string_view>

#include "engine/preset.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace decm;
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  const auto nul = in.find('\0');
  const std::string path = fuzz::write_temp("preset.toml", in.substr(0, nul));
  if (nul != std::string_view::npos) {
    fuzz::write_temp("base.toml", in.substr(nul + 1));
  } else {
    std::error_code ec;
    std::filesystem::remove(fuzz::temp_dir() / "base.toml", ec);
  }
  Config c;
  try {
    c = load_preset(path);
  } catch (const std::runtime_error& e) {
    return fuzz::refused(e);  // refused by name (ConfigError) or unreadable: the right answer to bad input
  }
  fuzz::check_round_trip(c);
  return 0;
}
