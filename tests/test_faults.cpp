// Fault detection (engine/faults.h) on hand-made fields: a Table 1 lattice cut by straight
// faults of known dip whose hanging walls are moved along them, the shift and uplift
// computed by the real engine/fields functions.
#include <omp.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <numbers>
#include <random>

#include "engine/config.h"
#include "engine/faults.h"
#include "engine/fields.h"
#include "engine/packing.h"

using namespace decm;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kInterval = 182.4;  // convergence over the interval [m]: threshold 18.24 m

// A straight fault through (x_base, 0) at `dip_deg`; towards_backstop: its plane goes
// deeper to the right (+x).
struct Plane {
  double x_base, dip_deg;
  bool towards_backstop;
  // height of the plane at x [m]
  double y_at(double x) const {
    const double t = std::tan(dip_deg * kPi / 180.0);
    return towards_backstop ? t * (x_base - x) : t * (x - x_base);
  }
  bool above(double x, double y) const { return y > y_at(x); }
  // unit vector up the plane (the way a thrust's hanging wall moves)
  std::array<double, 2> up_dip() const {
    const double a = dip_deg * kPi / 180.0;
    return {towards_backstop ? -std::cos(a) : std::cos(a), std::sin(a)};
  }
  // distance of a point from the plane [m]
  double distance(double x, double y) const {
    const double a = dip_deg * kPi / 180.0;
    return std::abs(y - y_at(x)) * std::cos(a);
  }
};

// Table 1's lattice (R = 38 m, 15 rows, h0 = 998 m), 160 discs long (12.2 km); or
// `rows` rows keeping only the discs for which keep(x, y) holds.
struct Scene {
  Pack pack;
  std::vector<float> x0, y0, r, x, y;
  double length_m = 0, h0_m = 0;
  explicit Scene(int rows = 15, const std::function<bool(double, double)>& keep = {}) {
    Config c;
    c.pack.rows = rows;
    c.pack.bottom_row = 160;
    pack = make_pack(c);
    for (std::size_t k = 0; k < pack.x.size(); ++k) {
      if (keep && !keep(pack.x[k], pack.y[k])) continue;
      x0.push_back(static_cast<float>(pack.x[k]));
      y0.push_back(static_cast<float>(pack.y[k]));
      r.push_back(static_cast<float>(pack.r[k]));
    }
    x = x0;
    y = y0;
    length_m = pack.length_m;
    h0_m = pack.height_m;
  }
  // moves every element for which `moves` is true by (dx, dy) [m]
  void move(const std::function<bool(double, double)>& moves, double dx, double dy) {
    for (std::size_t k = 0; k < x.size(); ++k)
      if (moves(x0[k], y0[k])) {
        x[k] += static_cast<float>(dx);
        y[k] += static_cast<float>(dy);
      }
  }
  std::vector<FaultSegment> faults() const { return faults_between(x0, y0, x, y, r, kInterval, h0_m, length_m); }
};

// The segment lies on the plane: centroid within a diameter of it, dip within 5 deg,
// and it spans most of the pack (the top element of each column and the base row are
// ignored, so 70 % of the plane through the pack).
void check_on(const FaultSegment& s, const Plane& p, double h0) {
  INFO("segment at x " << s.x_m << " y " << s.y_m << " dip " << s.dip_deg << " length " << s.length_m);
  CHECK(p.distance(s.x_m, s.y_m) < 76.0);
  CHECK(s.dip_deg == Approx(p.dip_deg).margin(5.0));
  CHECK(s.dip_direction == (p.towards_backstop ? 1 : -1));
  CHECK(s.length_m > 0.7 * h0 / std::sin(p.dip_deg * kPi / 180.0));
  CHECK(s.length_m < 1.1 * h0 / std::sin(p.dip_deg * kPi / 180.0));
}

}  // namespace

TEST_CASE("a pro-thrust at 30 deg dipping towards the backstop is one pro segment", "[faults]") {
  Scene sc;
  const Plane p{7000.0, 30.0, true};
  const auto u = p.up_dip();
  const double slip = 80.0;  // [m]
  sc.move([&](double x, double y) { return p.above(x, y); }, slip * u[0], slip * u[1]);
  const auto f = sc.faults();
  REQUIRE(f.size() == 1);
  CHECK(f[0].kind == FaultSegment::Pro);
  check_on(f[0], p, sc.h0_m);
  // the hanging wall rose by slip sin(dip) = 40 m against the footwall
  CHECK(f[0].throw_m == Approx(slip * 0.5).margin(4.0));
  const FaultCounts c = count_faults(f);
  CHECK(c.faults == 1);
  CHECK(c.pro_thrusts == 1);
  CHECK(c.retro_thrusts == 0);
  CHECK(c.pro_dip_deg == Approx(f[0].dip_deg));
}

TEST_CASE("a retro-thrust at 30 deg dipping towards the foreland is one retro segment", "[faults]") {
  Scene sc;
  const Plane p{4000.0, 30.0, false};
  const auto u = p.up_dip();
  sc.move([&](double x, double y) { return p.above(x, y); }, 80.0 * u[0], 80.0 * u[1]);
  const auto f = sc.faults();
  REQUIRE(f.size() == 1);
  CHECK(f[0].kind == FaultSegment::Retro);
  check_on(f[0], p, sc.h0_m);
  const FaultCounts c = count_faults(f);
  CHECK(c.retro_thrusts == 1);
  CHECK(c.retro_dip_deg == Approx(f[0].dip_deg));
  CHECK(c.pro_dip_deg == 0.0);
}

TEST_CASE("two crossing thrusts (a pop-up) are one pro and one retro segment", "[faults]") {
  Scene sc;
  // the planes cross at x = 5500 m, 491 m up; the block above both rises most
  const Plane pro{6350.0, 30.0, true}, retro{4650.0, 30.0, false};
  const auto a = pro.up_dip(), b = retro.up_dip();
  const double slip = 80.0;
  sc.move([&](double x, double y) { return pro.above(x, y); }, slip * a[0], slip * a[1]);
  sc.move([&](double x, double y) { return retro.above(x, y); }, slip * b[0], slip * b[1]);
  const auto f = sc.faults();
  REQUIRE(f.size() == 2);
  const FaultCounts c = count_faults(f);
  CHECK(c.pro_thrusts == 1);
  CHECK(c.retro_thrusts == 1);
  for (const auto& s : f) check_on(s, s.kind == FaultSegment::Pro ? pro : retro, sc.h0_m);
}

TEST_CASE("a normal fault at 60 deg with a down-dropped hanging wall is one normal segment", "[faults]") {
  Scene sc;
  const Plane p{6000.0, 60.0, true};
  const auto u = p.up_dip();
  const double slip = 60.0;  // down the plane [m]
  sc.move([&](double x, double y) { return p.above(x, y); }, -slip * u[0], -slip * u[1]);
  const auto f = sc.faults();
  REQUIRE(f.size() == 1);
  CHECK(f[0].kind == FaultSegment::Normal);
  check_on(f[0], p, sc.h0_m);
  CHECK(f[0].throw_m == Approx(-slip * std::sin(60.0 * kPi / 180.0)).margin(5.0));
  const FaultCounts c = count_faults(f);
  CHECK(c.normal_faults == 1);
  CHECK(c.pro_thrusts + c.retro_thrusts == 0);
}

TEST_CASE("no shift, or small random shuffles, are no faults", "[faults]") {
  Scene sc;
  CHECK(sc.faults().empty());
  // every element moved at random by up to 8 m each way: pair separations change by up
  // to 23 m, above the 18 m threshold for some elements, but scattered
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> jitter(-8.0f, 8.0f);
  for (std::size_t k = 0; k < sc.x.size(); ++k) {
    sc.x[k] += jitter(rng);
    sc.y[k] += jitter(rng);
  }
  const auto pairs = find_neighbours(sc.x0, sc.y0, sc.r);
  const auto shift = neighbour_shift(pairs, sc.x, sc.y, sc.x.size());
  std::size_t above = 0;
  for (float s : shift) above += s > 18.24f ? 1 : 0;
  INFO(above << " of " << shift.size() << " elements above the threshold");
  CHECK(above > 0);  // the noise does reach the threshold: the clustering must reject it
  CHECK(sc.faults().empty());
  // a uniform horizontal shortening of 2 % (thickening not modelled): neighbours come
  // closer, shift is negative, nothing is a fault
  Scene sq;
  for (std::size_t k = 0; k < sq.x.size(); ++k) sq.x[k] = sq.x0[k] * 0.98f;
  CHECK(sq.faults().empty());
}

TEST_CASE("faults.csv rows: one per segment, the agreed columns", "[faults]") {
  FaultSegment s;
  s.kind = FaultSegment::Retro;
  s.x_m = 1234.5;
  s.y_m = 456.25;
  s.length_m = 1500;
  s.dip_deg = 31.5;
  s.shift_m = 42.125;
  const std::vector<FaultSegment> v{s, s};
  CHECK(faults_csv_header() == "step,convergence_m,kind,x_m,y_m,length_m,dip_deg,shift_m\n");
  CHECK(
      faults_csv_rows(100, 91.2, v) ==
      "100,91.2000,retro,1234.50,456.25,1500.00,31.50,42.125\n100,91.2000,retro,1234.50,456.25,1500.00,31.50,42.125\n");
}

namespace {
// A wedge cut from a lattice of 30 rows (2R + 29 R sqrt 3 = 1,985 m high): 700 m of pack
// in front of x = 3 km (the foreland), the surface rising at 20 deg from there to the
// crest at x = 6.53 km, the lattice's flat top behind it to the backstop at 12.2 km.
constexpr double kSlopeDeg = 20.0, kToeX = 3000.0, kForeland = 700.0;
double wedge_surface(double x) { return kForeland + std::tan(kSlopeDeg * kPi / 180.0) * std::max(0.0, x - kToeX); }
Scene wedge_scene() {
  Scene sc(30, [](double x, double y) { return y + 38.0 <= wedge_surface(x); });
  sc.h0_m = kForeland;
  return sc;
}
}  // namespace

TEST_CASE("a 60 deg normal fault near the crest of a wedge is one normal segment", "[faults][normal]") {
  Scene sc = wedge_scene();
  // the plane dips towards the foreland and reaches the slope at x = 6.2 km, 330 m in
  // front of the crest; the block above it (the slope) drops 60 m down the plane
  const double xs = 6200.0, ys = wedge_surface(xs);
  const Plane p{xs - ys / std::tan(60.0 * kPi / 180.0), 60.0, false};
  const auto u = p.up_dip();
  sc.move([&](double x, double y) { return p.above(x, y); }, -60.0 * u[0], -60.0 * u[1]);
  const auto f = sc.faults();
  REQUIRE(f.size() == 1);
  INFO("segment at x " << f[0].x_m << " y " << f[0].y_m << " dip " << f[0].dip_deg << " length " << f[0].length_m);
  CHECK(f[0].kind == FaultSegment::Normal);
  CHECK(f[0].dip_deg == Approx(60.0).margin(5.0));
  CHECK(f[0].dip_direction == -1);
  CHECK(p.distance(f[0].x_m, f[0].y_m) < 76.0);
  // it runs from near the surface (1,903 m) most of the way to the base
  CHECK(f[0].length_m > 0.7 * ys / std::sin(60.0 * kPi / 180.0));
  CHECK(f[0].throw_m == Approx(-60.0 * std::sin(60.0 * kPi / 180.0)).margin(5.0));
  CHECK(count_faults(f).normal_faults == 1);
}

TEST_CASE("a surface layer sliding down a 20 deg slope is not a normal fault", "[faults][normal]") {
  // The layer under the slope between x = 3.5 and 6.3 km slides 40 m down it. It is up
  // to 5 diameters (380 m) thick, thinning to nothing over 1.5 km towards its head and
  // 0.5 km towards its foot, as a sheet sliding off a wedge does: its base dips up to
  // atan(380 / 1500 cos 20) = 15 deg more steeply than the slope. Under the old rule
  // (parallel within 10 deg and centre within 4 diameters of the surface) that base
  // counted as a normal fault (measured: one segment dipping 31.5 deg).
  for (const double thick : {3.0, 5.0}) {
    Scene sc = wedge_scene();
    const double a = kSlopeDeg * kPi / 180.0, d = 76.0;
    const auto in_layer = [&](double x, double y) {
      if (x < 3500 || x > 6300) return false;
      const double t = thick * d * std::min({1.0, (6300 - x) / 1500, (x - 3500) / 500});
      return (wedge_surface(x) - y) * std::cos(a) < t;
    };
    sc.move(in_layer, -40.0 * std::cos(a), -40.0 * std::sin(a));
    const auto f = sc.faults();
    for (const auto& s : f)
      INFO(to_string(s.kind) << " at x " << s.x_m << " y " << s.y_m << " dip " << s.dip_deg << " length " << s.length_m
                             << " throw " << s.throw_m);
    INFO(thick << " diameters thick");
    CHECK(count_faults(f).normal_faults == 0);
    // it is found at all, with the old rule: a normal-sense segment along its base
    FaultOptions old;
    old.normal_dip_margin_deg = -90;
    old.normal_min_depth = 0;
    if (thick == 5.0)
      CHECK(count_faults(faults_between(sc.x0, sc.y0, sc.x, sc.y, sc.r, kInterval, sc.h0_m, sc.length_m, old))
                .normal_faults >= 1);
  }
}

TEST_CASE("neighbour pairs and segments are the same for 1 and 2 threads", "[faults][fields][determinism]") {
  // a pop-up and, behind it, a pro-thrust: several clusters, 2,400 elements (the pair
  // search takes its OpenMP path from 1,024)
  Scene sc;
  const Plane pro{6350.0, 30.0, true}, retro{4650.0, 30.0, false}, back{10500.0, 35.0, true};
  for (const Plane& p : {pro, retro, back}) {
    const auto u = p.up_dip();
    sc.move([&](double x, double y) { return p.above(x, y); }, 80.0 * u[0], 80.0 * u[1]);
  }
  REQUIRE(sc.x.size() >= 1024);
  // the pairs by brute force: every i < j within 1.5 (ri + rj), in (i, j) order
  std::vector<NeighbourPair> want;
  for (std::size_t i = 0; i < sc.x0.size(); ++i)
    for (std::size_t j = i + 1; j < sc.x0.size(); ++j) {
      const double dx = double(sc.x0[j]) - double(sc.x0[i]), dy = double(sc.y0[j]) - double(sc.y0[i]);
      const double reach = 1.5 * (double(sc.r[i]) + sc.r[j]);
      if (dx * dx + dy * dy < reach * reach)
        want.push_back({static_cast<std::int32_t>(i), static_cast<std::int32_t>(j),
                        static_cast<float>(std::sqrt(dx * dx + dy * dy))});
    }
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    const auto got = find_neighbours(sc.x0, sc.y0, sc.r);
    INFO(threads << " threads");
    REQUIRE(got.size() == want.size());
    bool same = true;
    for (std::size_t q = 0; q < got.size(); ++q)
      same = same && got[q].i == want[q].i && got[q].j == want[q].j && got[q].d0 == want[q].d0;
    CHECK(same);
  }
  omp_set_num_threads(1);
  const auto f1 = sc.faults();
  omp_set_num_threads(2);
  const auto f2 = sc.faults();
  omp_set_num_threads(omp_get_num_procs());
  REQUIRE(f1.size() == 3);
  REQUIRE(f2.size() == f1.size());
  for (std::size_t q = 0; q < f1.size(); ++q) {
    CHECK(f1[q].kind == f2[q].kind);
    CHECK(f1[q].x_m == f2[q].x_m);
    CHECK(f1[q].y_m == f2[q].y_m);
    CHECK(f1[q].length_m == f2[q].length_m);
    CHECK(f1[q].dip_deg == f2[q].dip_deg);
    CHECK(f1[q].shift_m == f2[q].shift_m);
    CHECK(f1[q].throw_m == f2[q].throw_m);
  }
  const FaultCounts c = count_faults(f2);
  CHECK(c.pro_thrusts == 2);
  CHECK(c.retro_thrusts == 1);
}
