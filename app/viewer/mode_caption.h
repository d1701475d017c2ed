#pragma once
// The classroom caption: names what the wedge is doing from where the recent uplift is.
// Frontal accretion makes pop-ups near the toe; underthrusting lifts the material next
// to the backstop (paper, section 3). Pure functions; any thread.
#include <string>

#include "engine/frame.h"

namespace decm::app {

// The mode of growth seen in one frame. Plain value.
struct ModeCaption {
  enum Kind { Settling, Starting, Frontal, Underthrusting } kind = Starting;
  double uplift_x_m = 0;   // uplift-weighted x of the strongly uplifted elements [m]
  double position = 0;     // that x between the toe (0) and the backstop (1)
  std::string text;        // one line for the caption
};

// Classifies f from its uplift field (IntervalTracker must have filled it). toe_x_m is
// the toe of the wedge (Metrics::toe_x_m); if it is not known (<= 0) the toe is taken as
// the leftmost element lifted by more than a tenth of the largest uplift.
ModeCaption classify_mode(const Frame& f, double toe_x_m);

}  // namespace decm::app
