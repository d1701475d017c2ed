#pragma once
// Active faults over an interval, found from the recent neighbour shift (the paper's dark
// lines, Figs 5, 7, 9, 14, 18, 19) and the uplift. Pure functions of the fields they are
// given: any thread.
//
// Method (docs/OUTPUTS.md, "Faults: how they are found"):
//  1. An element is on a fault when its recent neighbour shift exceeds the threshold
//     max(min_shift_m, shift_fraction x interval convergence), and it is neither in the
//     layer rolling on the free surface (its top within surface_depth diameters of the
//     highest element top in its column, columns one diameter wide: the top element of
//     each column) nor touching a wall (the base, the left wall, the backstop: centre
//     nearer the wall than (1 + wall_margin) x its radius).
//  2. Those elements are clustered by adjacency: two are joined when they were
//     neighbours at the start of the interval.
//  3. In each cluster, straight segments are taken one at a time by a Hough search: the
//     straight band (half-width band_halfwidth diameters) holding the most elements not yet
//     in a segment; its elements are split where they are more than max_gap diameters
//     apart along the band and the part with the most new elements is a segment if it has
//     at least min_elements and is at least min_length long. Its direction is the principal
//     axis (PCA) of its elements' positions. The cluster's elements within two band
//     half-widths of it are then used up, so that a shear zone several elements thick
//     counts once. A single fault is a long thin cluster whose
//     principal axis is the fault; two faults that cross or meet (a pop-up) make one
//     cluster shaped like an X or a V whose principal axis is neither, so a cluster is
//     split into lines before PCA.
//  4. Sense of motion: mean uplift of the elements beside the segment above it (the
//     hanging wall) minus that below it (the footwall), within side_width diameters of the
//     band. Hanging wall up: a thrust (pro if it dips towards the backstop, retro if it
//     dips towards the foreland); hanging wall down: a normal fault. A segment whose two
//     sides moved by less than sense_fraction x its mean shift relative to each other has
//     no sense (a flat, or the inside of a shear zone) and is not reported. Nor is a band
//     with fewer than min_hanging_wall as many elements above it as below: that is the
//     sheet sliding down the free surface, not a fault; nor is a band within
//     surface_parallel_deg of the surface above it (least squares through the column tops
//     over its extent) whose centre lies within surface_sheet diameters of that surface:
//     the slope's sliding sheet when it is several elements thick. Segments flatter than min_dip_deg
//     (detachments: the base, the sheet sliding down the slope) or steeper than
//     max_dip_deg (shear along the backstop, where above and below mean nothing) are not
//     thrusts or normal faults and are not reported either.
//  5. A normal fault (the paper's down-going blocks near the crest, Fig. 19, section 3)
//     cuts down into the wedge: its hanging wall dropped against its footwall (step 4),
//     it dips more steeply than the free surface above it (the least-squares line through
//     the column tops over its extent, at least five columns wide) by normal_dip_margin_deg,
//     and its deepest element lies at least normal_min_depth diameters below the top of
//     its column. The base of a layer sliding down the slope, which dips about as the
//     slope does, fails the first; its head, as deep as the layer is thick, the second.
//     Such a segment is not reported.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "engine/fields.h"

namespace decm {

// One active fault segment over the interval.
struct FaultSegment {
  enum Kind : std::int32_t { Pro = 0, Retro = 1, Normal = 2 };
  Kind kind = Pro;
  double x_m = 0, y_m = 0;  // centroid of its elements (current positions) [m]
  double length_m = 0;      // extent of its element centres along it [m]
  double dip_deg = 0;       // 0 (flat) to 90 (vertical) [deg]
  int dip_direction = 1;    // +1: dips towards the backstop (+x), -1: towards the foreland (-x)
  double shift_m = 0;       // mean recent neighbour shift of its elements [m]
  double throw_m = 0;       // hanging wall uplift minus footwall uplift [m]
  int elements = 0;         // elements in it
};

const char* to_string(FaultSegment::Kind k);  // "pro", "retro", "normal"

// The thresholds; lengths in element diameters (2 x mean radius) where so named.
struct FaultOptions {
  double shift_fraction = 0.1;          // threshold: this fraction of the interval's convergence...
  double min_shift_m = 10.0;            // ...but at least this [m]
  double surface_depth = 0.75;          // [diameters] below the column's top: the rolling layer
  double wall_margin = 0.25;            // [radii] beyond touching: an element this near a wall is ignored
  double band_halfwidth = 1.0;          // [diameters] half-width of the band a segment's elements lie in
  double max_gap = 2.0;                 // [diameters] along the band: a wider gap ends a segment
  int min_elements = 8;                 // elements in a segment
  double min_length = 4.0;              // [diameters] and ...
  double min_length_h0 = 0.25;          // ... this fraction of the pack height h0: shorter is not a fault
  double side_width = 3.0;              // [diameters] of each wall block sampled for the sense of motion
  double sense_fraction = 0.1;          // |throw| below this x mean shift: no sense, not reported
  double min_hanging_wall = 0.5;        // fewer elements above than this x those below: surface flow
  double min_dip_deg = 10.0;            // flatter: a detachment (the base, the slope's sliding sheet)
  double surface_parallel_deg = 10.0;   // within this of the surface above it, and ...
  double surface_sheet = 4.0;           // ... [diameters] its centre this near the surface: a slide
  double max_dip_deg = 80.0;            // steeper: shear along a wall, no hanging wall to speak of
  double normal_dip_margin_deg = 20.0;  // a normal fault dips more than this steeper than the surface...
  double normal_min_depth = 4.0;        // ... [diameters] and reaches this far below it
};

// What the search needs; every per-element span has the same size n.
struct FaultInput {
  std::span<const float> x, y, r;        // positions now, radii [m]
  std::span<const float> shift, uplift;  // over the interval [m] (engine/fields.h)
  std::span<const NeighbourPair> pairs;  // neighbours at the start of the interval
  double interval_m = 0;                 // convergence over the interval [m]
  double h0_m = 0;                       // initial pack height [m]
  double left_x_m = 0;                   // left wall [m]
  double backstop_x_m = 0;               // backstop now [m]
  bool base = true;                      // a base at y = 0 (elements on it are ignored)
};

// The active segments, ordered by x of their centroid.
std::vector<FaultSegment> find_faults(const FaultInput& in, const FaultOptions& opt = {});

// The metrics.csv columns: counts of each kind and mean dips.
struct FaultCounts {
  int faults = 0, pro_thrusts = 0, retro_thrusts = 0, normal_faults = 0;
  double pro_dip_deg = 0, retro_dip_deg = 0;  // mean dips, 0 when none [deg]
};
FaultCounts count_faults(std::span<const FaultSegment> segments);

// Convenience for a run: fields from the positions at the start of the interval and now,
// then find_faults. x0/y0 at the start, x/y now, r radii [m].
std::vector<FaultSegment> faults_between(std::span<const float> x0, std::span<const float> y0, std::span<const float> x,
                                         std::span<const float> y, std::span<const float> r, double interval_m,
                                         double h0_m, double backstop_x_m, const FaultOptions& opt = {});

// DIR/faults.csv: the header, and one line per segment at a stage.
std::string faults_csv_header();
std::string faults_csv_rows(std::int64_t step, double convergence_m, std::span<const FaultSegment> segments);

}  // namespace decm
