#pragma once
// Frame: an immutable picture of the world at one instant, made by the engine (or read
// back from a stage file) for renderers, recorders and the viewer. It is published as
// std::shared_ptr<const Frame>: once made nobody writes it, so any thread may read it.
#include <cstdint>
#include <string>
#include <vector>

#include "engine/wall_kind.h"

namespace decm {

// A straight rigid wall at one instant: the base, the left wall, the backstop, the shear
// box's walls and top plate. Its plane from end to end, as far as the wall reaches: an end
// the wall does not have is at infinity (the base runs from x = -inf to +inf). What of it
// is drawn, and how the backstop's foot is drawn, is the renderer's (render/walls.h).
// Coordinates in metres, y up, base at y = 0. Stage files hold it as raw bytes.
struct WallSegment {
  WallKind kind = WallKind::Fixed;
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // m
};
static_assert(sizeof(WallSegment) == 20);

// Per-element fields that renderers colour by. A field that was not computed is empty.
struct Frame {
  // what and when
  std::string title;          // experiment name, e.g. "table1"
  double mu_e = 0, mu_b = 0;  // inter-element and base friction
  std::int64_t step = 0;      // compression steps done (0 while settling)
  double time_s = 0;          // simulated time since compression started [s]
  double convergence_m = 0;   // backstop displacement so far [m]
  double length0_m = 0;       // initial length between left wall and backstop [m]
  double height0_m = 0;       // initial pack height [m]
  double backstop_x_m = 0;    // current backstop position [m]
  bool settling = false;      // true while the pack relaxes before compression
  std::vector<WallSegment> walls;
  // the backstop's rounded foot (backstop.foot_radius_m): a quarter circle of this radius
  // centred at (foot_x_m, foot_radius_m), joining the base to the backstop's plane, which
  // starts above it; 0 for a sharp corner (and in stage files before format 3)
  double foot_radius_m = 0, foot_x_m = 0;

  // elements (structure of arrays, all of size n)
  std::vector<float> x, y;          // centre [m]
  std::vector<float> r;             // radius [m]
  std::vector<float> theta;         // rotation [rad]
  std::vector<float> x0, y0;        // position at the start of compression [m]
  std::vector<std::int32_t> layer;  // initial layer (row) index, 0 at the base

  // colour fields
  double interval_m = 0;      // convergence over which shift and uplift are taken [m]
  std::vector<float> shift;   // recent neighbour shift over the interval [m]
  std::vector<float> uplift;  // vertical displacement over the interval [m]
  std::vector<float> speed;   // |v| [m/s]
  std::vector<float> vx, vy;  // velocity [m/s] (empty in stage files before format 3)
  std::vector<float> force;   // sum of |contact force| over its pairs and walls [N]

  std::size_t size() const { return x.size(); }
};

}  // namespace decm
