// RunClock: the backstop's start-up (run_clock.h).
#include "engine/run_clock.h"

#include <cmath>
#include <numbers>

namespace decm {

double RunClock::wall_rate() const {
  return time < ramp_s ? 0.5 * (1.0 - std::cos(std::numbers::pi * time / ramp_s)) : 1.0;
}

double RunClock::backstop_time() const {
  if (time < ramp_s)  // the integral of the half-cosine rise of the speed
    return 0.5 * time - ramp_s / (2.0 * std::numbers::pi) * std::sin(std::numbers::pi * time / ramp_s);
  return time - 0.5 * ramp_s;
}

}  // namespace decm
