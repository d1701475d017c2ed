// libFuzzer target: `--set key=value` overrides on a fixed valid preset (the classroom's,
// which extends table1-paper.toml). Each line of the input is one override, as the
// command line passes them to load_preset. A configuration that loads must round-trip
// through to_toml.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "engine/preset.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace decm;
  static const std::string preset = fuzz::source_preset("classroom-weak-base");
  std::vector<std::string> overrides;
  std::string_view in(reinterpret_cast<const char*>(data), size);
  while (!in.empty()) {
    const auto nl = in.find('\n');
    overrides.emplace_back(in.substr(0, nl));
    if (nl == std::string_view::npos) break;
    in.remove_prefix(nl + 1);
  }
  Config c;
  try {
    c = load_preset(preset, overrides);
  } catch (const std::runtime_error& e) {
    return fuzz::refused(e);  // refused by name (ConfigError): the right answer to bad input
  }
  fuzz::check_round_trip(c);
  return 0;
}
