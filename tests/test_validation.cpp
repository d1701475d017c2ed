// The measures of decm validate (engine/validation.h) on hand-made frames and series.
#include <catch2/catch.hpp>
#include <cmath>

#include "engine/frame.h"
#include "engine/validation.h"

using namespace decm;

namespace {
// rows x cols triangular lattice of discs of radius R [m], layer = row
Frame lattice(int rows, int cols, float R = 38) {
  Frame f;
  for (int row = 0; row < rows; ++row)
    for (int k = 0; k < cols; ++k) {
      f.x.push_back((row % 2 ? 2 * R : R) + 2 * R * k);
      f.y.push_back(R + row * R * std::sqrt(3.0f));
      f.r.push_back(R);
      f.layer.push_back(row);
    }
  f.backstop_x_m = 2.0 * R * cols + R;
  return f;
}
}  // namespace

TEST_CASE("power-law fit recovers y = 3 sqrt(x) and y = 2 x", "[validation]") {
  std::vector<double> x, y, y2;
  for (int k = 1; k <= 20; ++k) {
    x.push_back(100.0 * k);
    y.push_back(3.0 * std::sqrt(100.0 * k));
    y2.push_back(2.0 * 100.0 * k);
  }
  const PowerFit f = fit_power(x, y);
  CHECK(f.points == 20);
  CHECK(f.exponent == Approx(0.5).margin(1e-9));
  CHECK(f.a == Approx(3.0).epsilon(1e-9));
  CHECK(f.K == Approx(3.0).epsilon(1e-9));
  CHECK(f.r2_sqrt == Approx(1.0).margin(1e-12));
  const PowerFit g = fit_power(x, y2);
  CHECK(g.exponent == Approx(1.0).margin(1e-9));
  CHECK(g.r2_sqrt < 0.97);                                // a straight line is a poor square root
  CHECK(std::isnan(fit_power({1, 2}, {1, 2}).exponent));  // too few points
}

TEST_CASE("layer pairs: a layer sliding on the one below breaks pairs across, none within", "[validation]") {
  const Frame then = lattice(2, 20);
  Frame now = then;
  for (std::size_t i = 0; i < now.size(); ++i)
    if (now.layer[i] == 1) now.x[i] += 3 * 38.0f;  // the top layer slides 3 R
  const LayerPairs p = layer_pairs(then, now, 19.0);
  // within: 19 pairs per row; across: each top disc touches two below except at the end
  CHECK(p.within == 38);
  CHECK(p.within_broken == 0);
  CHECK(p.across == 39);
  CHECK(p.across_broken == 39);
  CHECK(std::isnan(p.ratio()));  // nothing broken within a layer: undefined, not infinite
  // the same slide plus one pair within the bottom layer pulled apart: ratio (39/39)/(1/38)
  now.x[0] -= 50;  // the first disc of the bottom layer
  const LayerPairs q = layer_pairs(then, now, 19.0);
  CHECK(q.within_broken == 1);
  CHECK(q.ratio() == Approx(38.0));
  // a rigid translation breaks nothing
  Frame moved = then;
  for (auto& v : moved.x) v += 500;
  const LayerPairs r = layer_pairs(then, moved, 19.0);
  CHECK(r.within_broken + r.across_broken == 0);
}

TEST_CASE("top share: one element carrying all, and an even spread", "[validation]") {
  std::vector<double> v(20, 0.0);
  v[7] = 5;
  CHECK(top_share(v, 0.1) == Approx(1.0));
  CHECK(top_share(std::vector<double>(20, 2.0), 0.1) == Approx(0.1));
  CHECK(top_share({-1, 3, 1}, 0.1) == Approx(0.75));  // negative shift counts as none; at least one element
  CHECK(std::isnan(top_share({0, 0}, 0.1)));
}

TEST_CASE("top indices and their overlap from one interval to the next", "[validation]") {
  const std::vector<double> a{0, 5, 1, 9, 3, 9}, b{7, 6, 0, 8, 0, 0};
  CHECK(top_indices(a, 2) == std::vector<std::size_t>{3, 5});  // the two 9s
  CHECK(top_indices(a, 3) == std::vector<std::size_t>{1, 3, 5});
  CHECK(top_indices(b, 3) == std::vector<std::size_t>{0, 1, 3});
  CHECK(overlap(top_indices(a, 3), top_indices(b, 3)) == Approx(2.0 / 4.0));  // {1, 3} of {0, 1, 3, 5}
  CHECK(overlap({2, 4}, {2, 4}) == Approx(1.0));
  CHECK(overlap({1}, {2}) == Approx(0.0));
  CHECK(std::isnan(overlap({}, {})));
}

TEST_CASE("uplift zones: the centre of a pop-up, none at the walls", "[validation]") {
  const Frame then = lattice(3, 100);
  Frame now = then;
  for (std::size_t i = 0; i < now.size(); ++i) {
    if (std::abs(now.x[i] - 3000.0f) < 300) now.y[i] += 50;  // a pop-up centred at 3 km
    if (now.x[i] < 200) now.y[i] += 50;                      // uplift at the left wall
    if (now.x[i] > 7400) now.y[i] += 50;                     // and at the backstop
  }
  const auto c = uplift_zone_centres(then, now, 4 * 38.0);
  REQUIRE(c.size() == 1);
  CHECK(c[0] == Approx(3000).margin(40));
}
