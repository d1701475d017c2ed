// libFuzzer target: World::load of a fuzzed snapshot.bin against a fixed small config
// (the classroom preset with a pack of 2 rows on 10 discs, 19 in all: the config of the
// seed run that tests/fuzz/make_seeds.sh makes), then the loaded World's state hash.
//
// The first byte of the input is a control byte, the rest the file. A file carries the
// xxh3 of its payload, which random mutation would almost never keep right, so with bit 0
// of the control byte set the target first writes the payload's true size and checksum
// into the header: the payload's reader is fuzzed behind the checksum. With bit 0 clear
// the file goes to the reader as it is (the header, the size and checksum checks).
#include <xxhash.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

#include "engine/preset.h"
#include "engine/world.h"
#include "tests/fuzz/fuzz_util.h"

namespace {
// "DECMSNP1", u32 version, u64 payload bytes, u64 xxh3 of the payload (engine/snapshot.cpp)
constexpr std::size_t kSizeAt = 12, kHashAt = 20, kPayloadAt = 28;
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace decm;
  static const Config cfg =
      load_preset(fuzz::source_preset("classroom-weak-base"), {"pack.rows=2", "pack.bottom_row=10"});
  if (size == 0) return 0;
  std::string file(reinterpret_cast<const char*>(data) + 1, size - 1);
  if ((data[0] & 1) != 0 && file.size() >= kPayloadAt) {
    const std::uint64_t payload = file.size() - kPayloadAt;
    const std::uint64_t hash = XXH3_64bits(file.data() + kPayloadAt, payload);
    std::memcpy(file.data() + kSizeAt, &payload, 8);
    std::memcpy(file.data() + kHashAt, &hash, 8);
  }
  const std::string path = fuzz::write_temp("snapshot.bin", file);
  try {
    const World w = World::load(path, cfg);
    (void)w.state_hash();
  } catch (const std::runtime_error& e) {
    return fuzz::refused(e);  // refused (damaged, cut short, another config): the right answer to bad input
  }
  return 0;
}
