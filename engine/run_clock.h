#pragma once
// RunClock: where the run is (settling, compressing, done), its time step, the
// compression's time and steps, and the backstop's motion. Owned by World::Impl; the
// engine thread only.
#include <cstdint>

namespace decm {

enum class Phase : std::int32_t { Settling = 0, Compressing = 1, Done = 2 };

struct RunClock {
  Phase phase = Phase::Settling;
  double dt = 0;                           // time step [s]
  double time = 0;                         // compression time [s]
  std::int64_t step = 0, total_steps = 0;  // compression steps done, and for the full shortening
  double speed = 0;                        // the backstop's full speed [m/s]
  // The backstop's start-up (backstop.ramp_m): its speed rises from 0 to `speed` along a
  // half cosine over ramp_s [s] (0: a jump to full speed).
  double ramp_s = 0;

  // The moving walls' speed at `time` over their full speed (the ramp).
  double wall_rate() const;
  // The backstop's time [s]: the time a backstop at full speed from the start would have
  // taken to reach today's convergence, so that convergence = speed * backstop_time()
  // (= time without a ramp, to the bit).
  double backstop_time() const;
  double convergence() const { return speed * backstop_time(); }  // [m]
};

}  // namespace decm
