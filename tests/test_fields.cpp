// The paper's fields (section 2.5) on hand-made stages.
#include <catch2/catch.hpp>

#include "engine/fields.h"
#include "engine/frame.h"

using namespace decm;

TEST_CASE("neighbours are the pairs within 1.5 (ri + rj)", "[fields]") {
  const std::vector<float> x{0, 100, 200, 500}, y{0, 0, 0, 0}, r{38, 38, 38, 38};
  const auto p = find_neighbours(x, y, r, 1.5);  // reach 114 m
  REQUIRE(p.size() == 2);
  CHECK(p[0].i == 0);
  CHECK(p[0].j == 1);
  CHECK(p[1].i == 1);
  CHECK(p[1].j == 2);
  CHECK(p[0].d0 == Approx(100));
}

TEST_CASE("recent neighbour shift is the largest change of separation, signed", "[fields]") {
  // a row of three: the middle one stays, the right one moves away 30 m, the left one
  // comes 10 m closer
  const std::vector<float> x0{0, 76, 152}, y0{0, 0, 0}, r{38, 38, 38};
  const auto pairs = find_neighbours(x0, y0, r, 1.5);
  const std::vector<float> x1{10, 76, 182};
  const auto s = neighbour_shift(pairs, x1, y0, 3);
  CHECK(s[0] == Approx(-10));  // all its neighbours came closer: negative (light grey)
  CHECK(s[1] == Approx(30));
  CHECK(s[2] == Approx(30));
  // ANS over the initial pairs: (|-10| + |30|) / 2
  CHECK(average_neighbour_shift(pairs, std::span<const float>(x1), std::span<const float>(y0)) == Approx(20));
}

TEST_CASE("uplift is the vertical displacement in the frame of the base", "[fields]") {
  const std::vector<float> y0{10, 20, 30}, y1{15, 20, 25};
  const auto u = uplift(y0, y1);
  CHECK(u[0] == Approx(5));
  CHECK(u[1] == Approx(0));
  CHECK(u[2] == Approx(-5));
}

TEST_CASE("the interval tracker colours by the change over the last interval", "[fields]") {
  IntervalTracker t(100.0);
  auto frame = [](double conv, float xr) {
    Frame f;
    f.convergence_m = conv;
    f.x = {0, xr};
    f.y = {0, 0};
    f.r = {38, 38};
    return f;
  };
  for (int k = 0; k <= 20; ++k) {
    Frame f = frame(25.0 * k, 76.0f + 1.0f * k);  // the pair separates 1 m per 25 m
    t.apply(f);
    if (k >= 4) {
      CHECK(f.interval_m == Approx(100.0));
      CHECK(f.shift[1] == Approx(4.0));
    }
  }
}
