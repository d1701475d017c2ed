// Presets: every shipped preset loads, overrides work, and bad input names file, line
// and key.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "engine/preset.h"

using namespace decm;

namespace {
std::string write_temp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p.string();
}
std::string error_of(const std::string& path, const std::vector<std::string>& sets = {}) {
  try {
    load_preset(path, sets);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("every shipped preset loads", "[preset]") {
  const auto names = list_presets();
  REQUIRE(names.size() >= 3);
  for (const auto& n : names) {
    INFO(n);
    CHECK_NOTHROW(load_preset(resolve_preset(n)));
  }
}

TEST_CASE("the reference preset is Table 1", "[preset]") {
  const Config c = load_preset(resolve_preset("table1"));
  CHECK(c.pack.rows == 15);
  CHECK(c.pack.bottom_row == 600);
  CHECK(c.pack.radius_m == 38.0);
  CHECK(c.material.kn_N_m == 1e10);
  CHECK(c.material.mu == 0.5);
  CHECK(c.base.mu == 0.5);
  CHECK(c.material.damping == 0.01);
  CHECK(c.motion.shortening == 0.5);
}

TEST_CASE("table1 runs velocity Verlet at 33 times Table 1's time step and Table 1's backstop speed; "
          "table1-paper is the paper's setting",
          "[preset]") {
  // the fastest setting within the paper-exact ensemble's spread (docs/PERFORMANCE.md,
  // "Speed against error")
  const Config fast = load_preset(resolve_preset("table1"));
  const Config paper = load_preset(resolve_preset("table1-paper"));
  CHECK(paper.time.integrator == "paper");
  CHECK(paper.time.dt_over_period == Approx(0.01 / (2 * 3.14159265358979323846)).epsilon(1e-15));
  CHECK(paper.motion.step_m == 0.018);
  CHECK(fast.time.integrator == "verlet");
  CHECK(fast.time.dt_over_period / paper.time.dt_over_period == Approx(33.0).epsilon(1e-12));
  // the same speed in m/s: the step grows with the time step
  CHECK(fast.motion.step_m / fast.time.dt_over_period == Approx(paper.motion.step_m / paper.time.dt_over_period).epsilon(1e-12));
}

TEST_CASE("overrides (--set) reach any key and are checked like the file", "[preset]") {
  const std::string t1 = resolve_preset("table1");
  const Config c = load_preset(t1, {"base.mu=0.3", "time.integrator=verlet", "pack.rows=5"});
  CHECK(c.base.mu == 0.3);
  CHECK(c.time.integrator == "verlet");
  CHECK(c.pack.rows == 5);
  CHECK_THAT(error_of(t1, {"base.mu=-1"}), Catch::Contains("--set base.mu=-1") && Catch::Contains("'base.mu'"));
  CHECK_THAT(error_of(t1, {"base.mew=1"}), Catch::Contains("unknown key"));
  // a bare word becomes a string, which TOML wants in UTF-8 (it would not read back)
  CHECK_THAT(error_of(t1, {"description=\xff\xfe a\""}), Catch::Contains("'description'") && Catch::Contains("UTF-8"));
  CHECK(error_of(t1, {"description=caf\xc3\xa9"}).empty());
  CHECK_THAT(error_of(t1, {"nonsense"}), Catch::Contains("key=value"));
}

TEST_CASE("bad presets name the file, the line and the key", "[preset][errors]") {
  SECTION("missing file") { CHECK_THAT(error_of("/nonexistent/x.toml"), Catch::Contains("no such preset file")); }
  SECTION("syntax error") {
    const auto p = write_temp("decm-bad-syntax.toml", "[pack]\nrows = 15\nradius_m = = 3\n");
    CHECK_THAT(error_of(p), Catch::Contains(p + ":3") && Catch::Contains("syntax"));
  }
  SECTION("unknown key") {
    const auto p = write_temp("decm-bad-key.toml", "[pack]\nrows = 15\nradius = 38\n");
    CHECK_THAT(error_of(p),
               Catch::Contains(p + ":3") && Catch::Contains("'pack.radius'") && Catch::Contains("unknown key"));
  }
  SECTION("wrong type") {
    const auto p = write_temp("decm-bad-type.toml", "[material]\nmu = \"high\"\n");
    CHECK_THAT(error_of(p), Catch::Contains(p + ":2") && Catch::Contains("'material.mu'") && Catch::Contains("number"));
  }
  SECTION("negative friction") {
    const auto p = write_temp("decm-bad-mu.toml", "[base]\nmu = -0.2\n");
    CHECK_THAT(error_of(p), Catch::Contains(p + ":2") && Catch::Contains("'base.mu'"));
  }
  SECTION("zero radius") {
    const auto p = write_temp("decm-bad-r.toml", "[pack]\nradius_m = 0\n");
    CHECK_THAT(error_of(p), Catch::Contains(p + ":2") && Catch::Contains("'pack.radius_m'"));
  }
  SECTION("time step above the stability limit") {
    const auto p = write_temp("decm-bad-dt.toml", "[backstop]\nstep_m = 0.01\n[time]\ndt_over_period = 0.2\n");
    CHECK_THAT(error_of(p), Catch::Contains(p + ":4") && Catch::Contains("'time.dt_over_period'") &&
                                Catch::Contains("stability limit"));
  }
  SECTION("a pack that does not fit between the walls") {
    const auto p =
        write_temp("decm-bad-fit.toml", "[pack]\nbottom_row = 100\nlength_m = 5000\n[backstop]\nstep_m = 0.01\n");
    CHECK_THAT(error_of(p),
               Catch::Contains(p + ":3") && Catch::Contains("'pack.length_m'") && Catch::Contains("does not fit"));
  }
  SECTION("two backstop speeds") {
    const auto p = write_temp("decm-bad-speed.toml", "[backstop]\nstep_m = 0.01\nspeed_m_s = 3\n");
    CHECK_THAT(error_of(p), Catch::Contains("'backstop.speed_m_s'"));
  }
  SECTION("a measure interval that is not positive") {
    const auto p =
        write_temp("decm-bad-interval.toml", "[backstop]\nstep_m = 0.01\n[output]\nmeasure_interval_m = 0\n");
    CHECK_THAT(error_of(p), Catch::Contains(p + ":4") && Catch::Contains("'output.measure_interval_m'"));
    CHECK_THAT(error_of(p, {"output.measure_interval_m=-5"}), Catch::Contains("'output.measure_interval_m'"));
  }
  SECTION("extends a preset that is not there") {
    const auto p = write_temp("decm-bad-extends.toml", "extends = \"nope.toml\"\n");
    CHECK_THAT(error_of(p), Catch::Contains(p + ":1") && Catch::Contains("'extends'"));
  }
}

TEST_CASE("a preset extends another and overrides its keys; to_toml round-trips", "[preset]") {
  const auto dir = std::filesystem::temp_directory_path();
  const auto base = write_temp("decm-base.toml", "[pack]\nrows = 7\n[base]\nmu = 0.2\n[backstop]\nstep_m = 0.01\n");
  const auto child = write_temp("decm-child.toml", "extends = \"decm-base.toml\"\n[base]\nmu = 0.8\n");
  const Config c = load_preset(child);
  CHECK(c.pack.rows == 7);
  CHECK(c.base.mu == 0.8);
  const auto full = write_temp("decm-full.toml", to_toml(c));
  const Config d = load_preset(full);
  CHECK(to_toml(d).substr(to_toml(d).find('\n')) == to_toml(c).substr(to_toml(c).find('\n')));
  (void)dir;
  (void)base;
}

TEST_CASE("output.measure_interval_m: four metrics rows unless given", "[preset]") {
  const auto p = write_temp("decm-interval.toml", "[backstop]\nstep_m = 0.01\n[output]\nmetrics_every_m = 50\n");
  CHECK(load_preset(p).output.measure_interval_m == 200.0);
  CHECK(load_preset(p, {"output.measure_interval_m=120"}).output.measure_interval_m == 120.0);
  // the resolved value is written out, so a run directory's config.toml says what ran
  CHECK_THAT(to_toml(load_preset(p)), Catch::Contains("measure_interval_m = 200"));
}
