// The classroom caption's rule (app/viewer/mode_caption.h) on synthetic wedges: strong
// recent uplift near the toe reads as frontal accretion, near the backstop as
// underthrusting; the toe is found from the surface, not from a stray disc.
#include <catch2/catch.hpp>

#include <cmath>

#include "app/viewer/mode_caption.h"

using decm::Frame;
using decm::app::classify_mode;
using decm::app::ModeCaption;
using decm::app::wedge_toe_x;

namespace {
// A pack 20 km long, 500 m high (R = 25 m), with a triangular wedge rising from x = 14 km
// to 1.5 km at the backstop (x = 18 km); uplift of 300 m given to the discs within 400 m
// of x_uplift, 20 m elsewhere in the wedge.
Frame wedge(double x_uplift) {
  Frame f;
  f.height0_m = 500;
  f.backstop_x_m = 18000;
  f.convergence_m = 2000;
  const float r = 25;
  for (double x = r; x < f.backstop_x_m; x += 2 * r) {
    const double top = x < 14000 ? 500 : 500 + 1000 * (x - 14000) / 4000;
    for (double y = r; y + r <= top; y += 2 * r) {
      f.x.push_back(static_cast<float>(x));
      f.y.push_back(static_cast<float>(y));
      f.r.push_back(r);
      const bool in_wedge = x >= 14000;
      f.uplift.push_back(in_wedge ? (std::fabs(x - x_uplift) < 400 ? 300.f : 20.f) : 0.f);
    }
  }
  return f;
}
}  // namespace

TEST_CASE("caption: the toe is where the surface leaves the pack height") {
  Frame f = wedge(15000);
  CHECK(wedge_toe_x(f) == Approx(14000).margin(500));
  // one disc popped up far in front of the wedge does not move the toe
  f.x.push_back(3000);
  f.y.push_back(700);
  f.r.push_back(25);
  f.uplift.push_back(0);
  CHECK(wedge_toe_x(f) == Approx(14000).margin(500));
}

TEST_CASE("caption: uplift near the toe is frontal accretion, near the backstop underthrusting") {
  const ModeCaption front = classify_mode(wedge(14600));
  CHECK(front.kind == ModeCaption::Frontal);
  CHECK(front.position < 0.5);
  const ModeCaption back = classify_mode(wedge(17600));
  CHECK(back.kind == ModeCaption::Underthrusting);
  CHECK(back.position > 0.8);
  CHECK(back.text.find("backstop") != std::string::npos);
  // a smoothed position given by the viewer decides
  CHECK(classify_mode(wedge(17600), 0.2).kind == ModeCaption::Frontal);
}

TEST_CASE("caption: settling and the first steps say so") {
  Frame f = wedge(15000);
  f.settling = true;
  CHECK(classify_mode(f).kind == ModeCaption::Settling);
  f.settling = false;
  f.uplift.clear();
  CHECK(classify_mode(f).kind == ModeCaption::Starting);
}
