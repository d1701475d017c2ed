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

// The toe of the wedge: walking left from the backstop along the surface (the highest
// element top in bins of one diameter), the first place where the surface stays below
// h0 + max(2R, a tenth of the wedge's relief above h0) for three bins. A single disc
// popped up far from the wedge does not move it (Metrics::toe_x_m, the leftmost rise
// above h0, does). Returns the backstop position if there is no wedge yet.
double wedge_toe_x(const Frame& f);

// Classifies f from its uplift field (IntervalTracker must have filled it): where the
// strongly uplifted elements are, between the toe (wedge_toe_x) and the backstop.
// `position_hint` >= 0 replaces the measured position (the viewer passes a smoothed one
// so that the caption does not flicker between frames).
ModeCaption classify_mode(const Frame& f, double position_hint = -1);

}  // namespace decm::app
