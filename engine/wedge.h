#pragma once
// Wedge measures of the paper's sections 3 and 4: the surface profile, toe, crest and
// slope of the wedge, where it uplifts over the measure interval and so its mode of
// growth, the critical basal friction of the work-minimisation theory (eqs 12, 17, 19)
// and Dahlen's (1984) critical Coulomb taper. Pure functions on hand-made or measured
// inputs (any thread), plus MeasureTracker, the positions at past metrics rows.
// Geometry: the left wall at x = 0, the backstop on the right moving left; the foreland
// is on the left. Units SI, per metre of thickness.
#include <cstdint>
#include <span>
#include <vector>

namespace decm {

// The surface: the highest element top in columns 2R wide from x = 0 to the backstop.
// Plain value.
struct SurfaceProfile {
  double column_m = 0;        // column width [m]
  std::vector<double> top_m;  // highest element top in each column [m] (0: empty column)
  double column_x(std::size_t c) const { return (static_cast<double>(c) + 0.5) * column_m; }
};

// Elements with resting[k] != 0 count (empty span: all); those outside [0, backstop) are
// left out. R is the element radius that sets the column width (2R).
SurfaceProfile surface_profile(std::span<const double> x, std::span<const double> y, std::span<const double> r,
                               std::span<const std::uint8_t> resting, double backstop_x_m, double R);

// The wedge on a surface profile. The crest is the highest column; the wedge is the run
// of columns above h0 + R that holds the crest, from its leftmost column (the toe) to the
// crest. alpha is the least-squares slope of the column tops from the toe to the crest
// (at least four columns; 0 otherwise). With no column above h0 + R there is no wedge:
// the toe is at the backstop. Plain value.
struct WedgeShape {
  bool exists = false;
  double toe_x_m = 0;    // left edge of the toe column [m] (the backstop if no wedge)
  double crest_x_m = 0;  // centre of the crest column [m]
  double h0_m = 0;       // initial pack height [m]
  double h1_m = 0;       // crest top above h0 [m], >= 0
  double alpha_deg = 0;  // surface slope [deg], >= 0
};
WedgeShape wedge_shape(const SurfaceProfile& p, double h0_m, double R, double backstop_x_m);

// Where the wedge uplifts over the measure interval, and its mode of growth.
//
// The uplift field u (y_now - y_then per element, frame of the base) is first cleaned of
// noise: only u > 0.25 R counts (elastic settling under the pack's own weight is a few
// decimetres for Table 1's stiffness; an element rocking in its seat moves less than a
// quarter radius; a pop-up rises tens of metres over 100 m of convergence). Column
// uplift U(x) is the area-weighted mean of that clipped uplift over the elements in each
// 2R column (how far the column's centre of mass rose); the uplifted area is
// A = sum U 2R [m^2].
//
// The rule:
//  - mode 0 (undetermined) when the interval has no convergence, there are no elements,
//    or A < 0.25 h0 D: an incompressible pack shortened by D must lift an area of at
//    least h0 D (eqs 3, 4); less than a quarter of it is not a mode of growth but
//    compaction, rocking and noise.
//  - mode 1 (frontal accretion) when the uplift's centre uplift_x lies ahead of the toe
//    or less than h0 behind it: a pop-up through a pack of height h0 bounded by thrusts
//    dipping 30-45 deg is about 2 h0 wide, so its centre is within h0 of its front edge,
//    which is the toe once it has joined the wedge (or ahead of the toe before that; a
//    pop-up far ahead, at the left wall, is frontal accretion too, section 4.2).
//  - mode 2 (underthrusting) when the centre lies more than h0 behind the toe and the
//    uplift reaches the backstop: 90 % of it lies left of a point within h0 of the
//    backstop (the rear of the wedge rises over material pushed under it, Fig. 16).
//  - mode 0 otherwise: uplift inside the wedge that touches neither the toe nor the
//    backstop is neither of the paper's two modes.
// x_w is measured from the backstop to where 10 % of the uplift lies further left (so
// that a few stray elements do not set it); x_t = max(0, (backstop - toe) - x_w).
// With mode 0 for too little uplift x_w = 0, x_t = backstop - toe, uplift_x = 0.
struct GrowthMode {
  int mode = 0;
  double x_w_m = 0, x_t_m = 0;  // [m]
  double uplift_x_m = 0;        // uplift-weighted mean x of the clipped uplift [m]
  double uplift_area_m2 = 0;    // A [m^2]
  double expected_area_m2 = 0;  // h0 D [m^2]
};
GrowthMode growth_mode(std::span<const double> x, std::span<const double> uplift, std::span<const double> r,
                       double toe_x_m, double backstop_x_m, double h0_m, double R, double interval_convergence_m);

// Critical basal friction of the work-minimisation theory (paper, section 4.1), with no
// difference in internal work between the modes (delta w_f = 0). alpha in degrees.
// eq. (12): uplift under the whole wedge, tan(alpha) (h1/h0 + 3) / (h1/h0 + 2).
double mub_crit_eq12(double alpha_deg, double h0_m, double h1_m);
// eq. (17): partial uplift (x_w uplifts, x_t only slides), in h0, h1, x_w, x_t, alpha.
double mub_crit_eq17(double alpha_deg, double h0_m, double h1_m, double x_w_m, double x_t_m);
// eq. (19): eq. (17) with tan(alpha) = h1 / (x_w + x_t) used to eliminate the lengths
// but x_t, as the paper prints it. Equals eq. (12) for x_t = 0. NaN when x_w <= 0,
// h0 <= 0, or h1 <= 0 with x_t > 0 (the ratio x_t / h1 is then undefined).
double mub_crit_eq19(double alpha_deg, double h0_m, double h1_m, double x_w_m, double x_t_m);
// The predicted mode: 2 (underthrusting needs less work) if mu_b > mub_crit, else 1;
// 0 if mub_crit is not a number.
int predicted_mode(double mu_b, double mub_crit);

// Critical taper of a dry, non-cohesive Coulomb wedge (Dahlen 1984, exact form):
//   alpha + beta = psi_b - psi_0,
//   psi_b = 1/2 asin(sin phi_b' / sin phi) - 1/2 phi_b',
//   psi_0 = 1/2 asin(sin alpha' / sin phi) - 1/2 alpha',
// with phi = atan(mu_internal), phi_b' = atan(mu_base) (the pore-fluid ratio lambda of
// the wedge and of the base taken equal), alpha' = atan(tan alpha / (1 - lambda))
// (subaerial), beta the dip of the base [deg]. Solved for the surface slope alpha [deg]
// by bisection on the compressional branch (principal asin), where the left side minus
// the right increases monotonically with alpha.
// mu_base > mu_internal: NaN. The base is then stronger than the wedge, which fails
// internally rather than sliding on it: no critical taper exists. At mu_base =
// mu_internal the limit is returned (tan alpha = sin phi cos phi / (1 + sin^2 phi) for
// beta = 0, lambda = 0). Also NaN for mu_internal <= 0, mu_base < 0 or lambda outside [0, 1).
double critical_taper_deg(double mu_internal, double mu_base, double beta_deg = 0, double lambda = 0);

// Positions at past metrics rows (compression only), so that uplift and neighbour shift
// can be taken over the last measure interval of convergence. Owned by World::Impl and
// saved in its snapshot, so that a resumed run measures from the same references as an
// uninterrupted one. One thread.
class MeasureTracker {
 public:
  struct Reference {
    std::int64_t step = 0;
    double convergence_m = 0;
    std::vector<double> x, y;  // [m]
  };
  // Keeps the positions at `step` (a later step than the last kept; the same step is
  // ignored) and drops the references that no later query can need.
  void keep(std::int64_t step, double convergence_m, std::span<const double> x, std::span<const double> y,
            double interval_m);
  // The reference to measure from at `step`: among those kept before `step`, the one
  // nearest to convergence_m - interval_m (the earliest while the run is younger than an
  // interval). nullptr if none.
  const Reference* reference(std::int64_t step, double convergence_m, double interval_m) const;
  std::vector<Reference>& references() { return refs_; }
  const std::vector<Reference>& references() const { return refs_; }
  void clear() { refs_.clear(); }

 private:
  std::vector<Reference> refs_;
};

}  // namespace decm
