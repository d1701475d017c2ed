#pragma once
// The walls as a picture draws them: a frame holds each wall as far as it reaches
// (engine/frame.h); a picture shows the part beside the pack, and the backstop's rounded
// foot as a polyline. Plain functions; any thread.
#include <vector>

#include "engine/frame.h"

namespace decm::render {

// Frame f's walls cut to the picture: vertical walls from the base to 1.5 pack heights
// and four radii above it, horizontal ones from x = 0 to the pack's initial length (the
// shear box's top plate as it is); with a rounded foot, the backstop's plane from the
// foot's top and the foot as kFootSegments Fixed segments. Idempotent on walls already
// cut so (stage files before format 3 hold them drawn).
std::vector<WallSegment> drawn_walls(const Frame& f);
inline constexpr int kFootSegments = 5;

}  // namespace decm::render
