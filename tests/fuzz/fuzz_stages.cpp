// libFuzzer target: a fuzzed stages.bin through StageReader: the header, the index of
// the records, every frame read back, and the search by convergence.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "engine/stages.h"
#include "tests/fuzz/fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace decm;
  const std::string path = fuzz::write_temp("stages.bin", std::string_view(reinterpret_cast<const char*>(data), size));
  try {
    const StageReader rd(path);
    for (std::size_t k = 0; k < rd.count(); ++k) {
      const Frame f = rd.read(k);
      fuzz::require(f.size() == rd.header().size(), "a frame's size differs from the header's");
    }
    if (rd.count() > 0) (void)rd.nearest(rd.convergence().back());
  } catch (const std::runtime_error& e) {
    return fuzz::refused(e);  // refused (not a stage file, cut short): the right answer to bad input
  }
  return 0;
}
