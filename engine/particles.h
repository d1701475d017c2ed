#pragma once
// Particles: the elements as structure of arrays, the data every step walks, and
// ParticleOrigins, what the diagnostics and frames read of where each element began.
// Owned by World::Impl; written by the engine thread between phases, and inside a step
// by each of its threads on its own elements only.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace decm {

struct Pack;
struct Config;

// Hot: read or written by every step's phases, element k at index k of each array.
struct Particles {
  std::size_t n = 0;                // elements
  std::vector<double> x, y, th;     // centre [m], rotation [rad]
  std::vector<double> vx, vy, w;    // velocity [m/s] (used for damping), spin [rad/s]
  std::vector<double> dx, dy, dth;  // displacement over the last step [m], [rad] (the paper's scheme)
  std::vector<double> fx, fy, tq;   // total force [N] and torque [N m] of the last evaluation
  std::vector<double> r;            // radius [m]
  std::vector<double> inv_m;        // 1 / mass [1/kg]
  std::vector<double> inv_i;        // 1 / moment of inertia [1/(kg m^2)]
  std::vector<double> mass;         // [kg per metre of depth]

  // Takes the pack's positions and radii; everything else at rest, masses from density.
  void init(const Config& c, Pack& pk);
  std::size_t bytes() const;  // held by the arrays (their capacity)
};

// Cold: per element, read only at output rows (frames, metrics) and at the start of
// compression.
struct ParticleOrigins {
  std::vector<double> x0, y0;       // centre at the start of compression [m]
  std::vector<std::int32_t> layer;  // the pack's layer the element was placed in
  std::size_t bytes() const;
};

}  // namespace decm
