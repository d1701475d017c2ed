// The readers of presets and run files on damaged input: each refuses with an exception
// naming the file instead of believing a size field or an index, or handing the TOML
// library what it cannot read (the inputs the fuzzers of tests/fuzz found, made by hand
// here).
#include <unistd.h>
#include <xxhash.h>

#include <catch2/catch.hpp>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "engine/preset.h"
#include "engine/stages.h"
#include "engine/testing.h"
#include "engine/toml_file.h"
#include "engine/world.h"
#include "tests/scenes.h"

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
template <class T>
T get_at(const std::string& b, std::size_t at) {
  T v;
  std::memcpy(&v, b.data() + at, sizeof(T));
  return v;
}
template <class T>
void put_at(std::string& b, std::size_t at, T v) {
  std::memcpy(b.data() + at, &v, sizeof(T));
}
// A snapshot's header (engine/snapshot.cpp): magic, version, payload bytes at 12, the
// payload's xxh3 at 20, the payload at 28.
constexpr std::size_t kPayloadAt = 28;
void fix_checksum(std::string& b) {
  put_at<std::uint64_t>(b, 12, b.size() - kPayloadAt);
  put_at<std::uint64_t>(b, 20, XXH3_64bits(b.data() + kPayloadAt, b.size() - kPayloadAt));
}
// Offsets in a snapshot's payload: the first element array's count (after the config
// text and n), and the walls' count (after the 18 arrays of doubles, the layers and the
// initial pairs).
std::size_t first_array_at(const std::string& b) { return kPayloadAt + 8 + get_at<std::uint64_t>(b, kPayloadAt) + 8; }
std::size_t walls_at(const std::string& b) {
  std::size_t at = first_array_at(b);
  for (int k = 0; k < 18; ++k) at += 8 + 8 * get_at<std::uint64_t>(b, at);
  at += 8 + 4 * get_at<std::uint64_t>(b, at);   // layer
  at += 8 + 12 * get_at<std::uint64_t>(b, at);  // initial pairs
  return at;
}
std::string read_file(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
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

TEST_CASE("a snapshot whose sizes or counts exceed its bytes is refused before allocating", "[world][resume][errors]") {
  const Config c = test::small_wedge(3, 20);
  const World w(c);  // unsettled: no measure references yet, so the payload ends with their count 0
  const std::string p = temp_file("snapshot-huge.bin", "");
  w.save(p);
  const std::string good = read_file(p);
  REQUIRE(get_at<std::uint64_t>(good, good.size() - 8) == 0);
  const auto refused = [&](std::string bytes, bool fix, const char* why) {
    if (fix) fix_checksum(bytes);
    std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
    CHECK_THROWS_WITH(World::load(p, c), Catch::Contains(why));
  };
  SECTION("the payload's size in the header") {
    std::string b = good;
    put_at<std::uint64_t>(b, 12, std::uint64_t{1} << 62);
    refused(b, false, "damaged");
  }
  SECTION("an array's count whose size in bytes wraps around") {
    std::string b = good;
    put_at<std::uint64_t>(b, first_array_at(b), (std::uint64_t{1} << 61) + 1);
    refused(b, true, "cut short");
  }
  SECTION("the walls' count") {
    std::string b = good;
    put_at<std::uint64_t>(b, walls_at(b), std::uint64_t{1} << 40);
    refused(b, true, "walls, the config makes");
  }
  SECTION("the measure references' count") {
    std::string b = good;
    put_at<std::uint64_t>(b, b.size() - 8, std::uint64_t{1} << 40);
    refused(b, true, "cut short");
  }
  std::filesystem::remove(p);
}

TEST_CASE("a snapshot whose state does not fit its config is refused, naming what", "[world][resume][errors]") {
  const Config c = test::small_wedge(3, 20);
  const std::string p = temp_file("snapshot-state.bin", "");
  // settled and compressing: pairs, wall contacts, measure references
  const auto compressing = [&] {
    World w(c);
    w.keep_measure_references();
    for (int k = 0; k < 100 && w.phase() == Phase::Settling; ++k) w.run(500);
    w.run(200);
    return w;
  };
  const World good = compressing();
  REQUIRE(good.phase() == Phase::Compressing);
  REQUIRE(!testing::measures(good).tracker.references().empty());
  good.save(p);
  CHECK(World::load(p, c).state_hash() == good.state_hash());
  // a state changed through engine/testing.h and saved (so with a true checksum) must be
  // refused
  const auto refused = [&](auto&& change, const char* why) {
    World w = compressing();
    change(w);
    w.save(p);
    CHECK_THROWS_WITH(World::load(p, c), Catch::Contains(p) && Catch::Contains(why));
  };
  using testing::contacts, testing::measures, testing::particles, testing::walls;
  refused([](World& w) { particles(w).n -= 2; }, "elements, the config makes");
  refused([](World& w) { particles(w).vx.pop_back(); }, "an element array holds");
  refused([](World& w) { walls(w).list.pop_back(); }, "walls, the config makes");
  refused([](World& w) { walls(w).shear.pop_back(); }, "a wall array's length");
  refused([](World& w) { walls(w).mask[0] |= std::uint8_t{1} << walls(w).list.size(); }, "a wall there is not");
  refused(
      [](World& w) {
        const unsigned char two = 2;  // neither false nor true
        std::memcpy(&walls(w).list[0].vertical, &two, 1);
      },
      "wall 0 is not the one the config places");
  refused([](World& w) { walls(w).list[1].kind = WallKind::TopPlate; }, "wall 1 is not the one");
  refused([](World& w) { contacts(w).pairs.j[0] = static_cast<std::int32_t>(w.size()); },
          "a neighbour pair's elements are out of range");
  refused(
      [](World& w) {
        NeighbourList& l = contacts(w).pairs;
        std::swap(l.i[0], l.i[1]);
        std::swap(l.j[0], l.j[1]);
      },
      "not in order");
  refused([](World& w) { contacts(w).pairs.inc[0] ^= 1; }, "incidence does not fit its pairs");
  refused([](World& w) { contacts(w).pairs.shear.pop_back(); }, "arrays differ in length");
  refused(
      [](World& w) {
        measures(w).initial_pairs.push_back({0, static_cast<std::int32_t>(w.size()), 0.0f});
      },
      "initial neighbour pair");
  refused([](World& w) { measures(w).tracker.references().back().x.pop_back(); }, "a measure reference's length");
  refused([](World& w) { testing::set_phase(w, static_cast<Phase>(7)); }, "unknown phase 7");
  std::filesystem::remove(p);
}

TEST_CASE("TOML text that toml++ 3.3 cannot read is found, and valid text is not", "[preset][errors]") {
  const auto line = [](const std::string& t) { return toml_hazard(t).line; };
  // U+00CB (E with diaeresis) is one of the code points its whitespace test fails on
  CHECK(toml_unreachable_at(U'\u00CB'));
  CHECK(toml_unreachable_at(U'\u2C8E'));
  CHECK(toml_unreachable_at(U'\uFEFE'));
  CHECK(!toml_unreachable_at(U'\u00A0'));  // no-break space: a whitespace it names
  CHECK(!toml_unreachable_at(U'\u3000'));
  CHECK(!toml_unreachable_at(U'\u4E2D'));
  // non-ASCII characters in strings and comments of every kind, and in quoted keys
  CHECK(
      line(
          "# \xc3\x8b\na = \"\xc3\x8b\"\nb = '\xc3\x8b'\nc = \"\"\"\xc3\x8b\n\xc3\x8b\"\"\"\nd = '''\n\xc3\x8b'''\n") ==
      0);
  CHECK(line("\"\xc3\x8b\" = 1\na.\"\xc3\x8b\" = 2\n[ \"\xc3\x8b\" ]\n[[t.'\xc3\x8b']]\n"
             "x = {\"\xc3\x8b\" = [\"\xc3\x8b\", {y = '\xc3\x8b'}]}\n") == 0);
  CHECK(line("a = [\n  \"\xc3\x8b\", # \xc3\x8b\n  '\xc3\x8b',\n]\n") == 0);
  CHECK(line("s = \"\\\"\xc3\x8b\"") == 0);     // an escaped quote does not end a basic string
  CHECK(line("s = \"\"\"a\"\"\"\"\"\n") == 0);  // a multi-line string ending in two quotes
  CHECK(line("\xef\xbb\xbf"
             "a = 1\n") == 0);                                 // a byte-order mark
  CHECK(line("s = \"\"\"\\\n  x\xc3\x8b\"\"\"") == 0);         // after a line-ending backslash, ASCII first
  CHECK(line("a = 1\xe4\xb8\xad\nb = 1\xe3\x80\x80\n") == 0);  // errors toml++ reports itself
  // outside strings and comments
  CHECK(line("a = 1\nb = 0.2\xc3\x8b\n") == 2);
  CHECK(line("b = 0.2\xe2\xb2\x8e\n") == 1);
  CHECK(line("b = 0.2\xef\xbb\xbe\n") == 1);
  CHECK(line("s = 'a\\'\xc3\x8b'") == 1);             // no escapes in a literal string
  CHECK(line("s = \"\"\"a\"\"\"\"\"\xc3\x8b") == 1);  // after the quotes that end the content
  CHECK(line("s = \"a\nb = \xc3\x8b") == 2);          // a basic string ends at the line's end
  // a quote inside a bare value is read on by the parser to the value's end
  CHECK(line("mu = 1f>'f>\xef\xbb\x9e") == 1);
  CHECK(line("a = 1.\"\xc3\x8b\"") == 1);
  CHECK(line("d = 1979-05-27 '\xc3\x8b'") == 1);
  // the first character after a line-ending backslash (marzer/tomlplusplus issue 190)
  CHECK(line("s = \"\"\"\\\n\xc2\xa7\"\"\"") == 2);
  CHECK(line("s = \"\"\"\\ \t\r\n\n  \xc2\xa7\"\"\"") == 3);
  CHECK(line("s = \"\"\"\\\xc2\xa7\"\"\"") == 1);
}

TEST_CASE("a preset or --set value that toml++ 3.3 cannot read is a syntax error with its line", "[preset][errors]") {
  const std::string bad = temp_file("hazard.toml", "description = \"x\"\n[base]\nmu = 0.2\xc3\x8b\n");
  try {
    load_preset(bad);
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK_THAT(e.what(), Catch::Contains(bad + ":3") && Catch::Contains("non-ASCII"));
  }
  // accents in strings and comments still load, and a bare word after --set is a string
  const std::string good =
      temp_file("accents.toml", "extends = \"" + std::filesystem::absolute(resolve_preset("table1")).string() +
                                    "\"\n# caf\xc3\xa9\ndescription = \"\xc3\x89t\xc3\xa9\"\n");
  CHECK(load_preset(good).description == "\xc3\x89t\xc3\xa9");
  CHECK(load_preset(good, {"description=caf\xc3\xa9"}).description == "caf\xc3\xa9");
  std::filesystem::remove(bad);
  std::filesystem::remove(good);
}

TEST_CASE("config.toml reads back as the config it records, whatever its description", "[preset]") {
  const std::string base = std::filesystem::absolute(resolve_preset("table1")).string();
  for (const std::string description :
       {"one line", "it's", "two\nlines", "\nstarts with a line break", "holds ''' and\na line break",
        "ends in quotes '''\n'''", "tab\tand \"quotes\"\n", "caf\xc3\xa9\n\xc3\x89t\xc3\xa9"}) {
    INFO(description);
    Config c = load_preset(base);
    c.description = description;
    const std::string p = temp_file("config.toml", to_toml(c));
    const Config again = load_preset(p);
    CHECK(again.description == description);
    const std::string a = to_toml(c), b = to_toml(again);
    CHECK(a.substr(a.find('\n')) == b.substr(b.find('\n')));  // all but the comment naming the file
    std::filesystem::remove(p);
  }
}
