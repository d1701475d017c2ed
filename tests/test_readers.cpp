// The run files' readers on damaged files: each refuses with an exception naming the file
// instead of believing a size field (the inputs the fuzzers of tests/fuzz found, made
// by hand here).
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "engine/stages.h"

using namespace decm;

namespace {
std::string temp_file(const std::string& name, const std::string& bytes) {
  const auto p = std::filesystem::temp_directory_path() / ("decm-test-" + std::to_string(getpid()) + "-" + name);
  std::ofstream(p, std::ios::binary) << bytes;
  return p.string();
}
template <class T>
std::string bytes_of(const T& v) {
  return std::string(reinterpret_cast<const char*>(&v), sizeof(T));
}
// A stage file's header: magic, version 1, element count, metadata length, metadata.
std::string stage_header(std::uint32_t n, std::uint32_t meta_bytes, const std::string& meta) {
  return std::string("DECMSTG1") + bytes_of(std::uint32_t{1}) + bytes_of(n) + bytes_of(meta_bytes) + meta;
}
}  // namespace

TEST_CASE("a stage file whose header counts more than the file holds is refused before allocating",
          "[stages][errors]") {
  // 4 GB of metadata, and 4 G elements (64 GB of fields), in files of a few bytes
  for (const std::string& bytes : {stage_header(0, 0xffffffffu, ""), stage_header(0xffffffffu, 2, "{}")}) {
    const std::string p = temp_file("stages-huge.bin", bytes);
    CHECK_THROWS_WITH(StageReader(p), Catch::Contains(p) && Catch::Contains("cut short"));
    std::filesystem::remove(p);
  }
}
