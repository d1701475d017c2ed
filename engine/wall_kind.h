#pragma once
// Which wall a wall is: the physics (the backstop's foot), the measures (basal friction,
// the backstop's force) and the pictures tell them apart. The values are those the
// snapshot and stage files hold.
#include <cstdint>

namespace decm {

enum class WallKind : std::int32_t { Base = 0, Left = 1, Backstop = 2, UpperWall = 3, TopPlate = 4, Fixed = 5 };

}  // namespace decm
