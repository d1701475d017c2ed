#include "engine/faults.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <numeric>

namespace decm {

const char* to_string(FaultSegment::Kind k) {
  switch (k) {
    case FaultSegment::Pro:
      return "pro";
    case FaultSegment::Retro:
      return "retro";
    case FaultSegment::Normal:
      return "normal";
  }
  return "?";
}

namespace {

struct Pt {
  double x, y;
};

// A straight line through (cx, cy) along the unit vector (tx, ty), tx >= 0.
struct Line {
  double cx, cy, tx, ty;
  double along(Pt p) const { return (p.x - cx) * tx + (p.y - cy) * ty; }
  double across(Pt p) const { return -(p.x - cx) * ty + (p.y - cy) * tx; }  // > 0 above when tx > 0
};

// Principal axis of the points: centroid and the eigenvector of the larger eigenvalue
// of their covariance, pointing to +x.
Line principal_axis(const std::vector<Pt>& pts) {
  double cx = 0, cy = 0;
  for (const Pt& p : pts) {
    cx += p.x;
    cy += p.y;
  }
  cx /= double(pts.size());
  cy /= double(pts.size());
  double sxx = 0, syy = 0, sxy = 0;
  for (const Pt& p : pts) {
    sxx += (p.x - cx) * (p.x - cx);
    syy += (p.y - cy) * (p.y - cy);
    sxy += (p.x - cx) * (p.y - cy);
  }
  // angle of the major axis of a 2x2 symmetric matrix
  const double phi = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
  double tx = std::cos(phi), ty = std::sin(phi);
  if (tx < 0 || (tx == 0 && ty < 0)) {
    tx = -tx;
    ty = -ty;
  }
  return {cx, cy, tx, ty};
}

struct UnionFind {
  std::vector<std::int32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::int32_t find(std::int32_t a) {
    while (parent[static_cast<std::size_t>(a)] != a) {
      parent[static_cast<std::size_t>(a)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(a)])];
      a = parent[static_cast<std::size_t>(a)];
    }
    return a;
  }
  void join(std::int32_t a, std::int32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }
};

// Hough search over directions 0..177 deg in steps of 3 deg (a band two diameters wide
// and twenty long fits a line within 6 deg; the PCA that follows sets the direction).
constexpr int kBandAngles = 60;

// The cluster's points in order of their offset across the line at each direction, with
// the offsets: the order does not depend on which points are used, so it is sorted once
// per cluster rather than once per pass (a cluster takes up to 16 passes; the sorts were
// 60-90 % of the fault finder, callgrind, docs/PERFORMANCE.md). Points of equal offset
// may come in any order: best_band's answer does not depend on it (below).
struct BandOrder {
  std::vector<double> rho;        // [angle * n + rank] offset across the line [m]
  std::vector<std::int32_t> idx;  // [angle * n + rank] the point
  std::size_t n = 0;
};
BandOrder band_order(const std::vector<Pt>& pts) {
  BandOrder b;
  b.n = pts.size();
  b.rho.resize(kBandAngles * b.n);
  b.idx.resize(kBandAngles * b.n);
  std::vector<std::pair<double, std::int32_t>> tmp(b.n);
  for (int q = 0; q < kBandAngles; ++q) {
    const double a = (3 * q) * std::numbers::pi / 180.0;
    const Line l{0, 0, std::cos(a), std::sin(a)};
    for (std::size_t k = 0; k < b.n; ++k) tmp[k] = {l.across(pts[k]), static_cast<std::int32_t>(k)};
    std::sort(tmp.begin(), tmp.end());
    for (std::size_t k = 0; k < b.n; ++k) {
      b.rho[static_cast<std::size_t>(q) * b.n + k] = tmp[k].first;
      b.idx[static_cast<std::size_t>(q) * b.n + k] = tmp[k].second;
    }
  }
  return b;
}

// The band of half-width h holding the most points not yet used. Returns the number of
// such points and the band's line: the first direction, and in it the lowest offset,
// where the window [rho[lo], rho[lo] + 2h] holds that many. Within a run of equal
// offsets the window's far end is the same for each, so the count is largest at the run's
// first member and is the sum over the same members whatever their order: the answer is
// that of a sort with any tie order (the earlier code sorted by (offset, unused)).
// bound[q] is at least the largest count at direction q (INT_MAX before the first pass):
// points only ever become used, so the largest count found at q in one pass bounds it in
// every later pass. Directions are scanned from the largest bound down and one whose
// bound cannot beat the best so far (ties go to the earlier direction) is skipped: the
// answer is that of scanning every direction in order, at a fraction of the cost.
int best_band(const BandOrder& b, const std::vector<char>& used, double h, std::vector<int>& bound, Line& out) {
  int best = 0, best_q = kBandAngles;
  std::array<int, kBandAngles> by_bound;
  std::iota(by_bound.begin(), by_bound.end(), 0);
  std::stable_sort(by_bound.begin(), by_bound.end(), [&](int p, int q) {
    return bound[static_cast<std::size_t>(p)] > bound[static_cast<std::size_t>(q)];
  });
  for (const int q : by_bound) {
    const int ub = bound[static_cast<std::size_t>(q)];
    if (ub < best || (ub == best && q > best_q)) continue;
    const double a = (3 * q) * std::numbers::pi / 180.0;
    const Line l{0, 0, std::cos(a), std::sin(a)};
    const double* rho = b.rho.data() + static_cast<std::size_t>(q) * b.n;
    const std::int32_t* idx = b.idx.data() + static_cast<std::size_t>(q) * b.n;
    // sliding window [rho[lo], rho[lo] + 2h]
    int count = 0, most = 0;
    std::size_t hi = 0;
    for (std::size_t lo = 0; lo < b.n; ++lo) {
      while (hi < b.n && rho[hi] <= rho[lo] + 2.0 * h) count += used[static_cast<std::size_t>(idx[hi++])] ? 0 : 1;
      most = std::max(most, count);
      // the first window of the best count in (direction, offset) order
      if (count > best || (count == best && count > 0 && q < best_q)) {
        best = count;
        best_q = q;
        const double mid = rho[lo] + h;  // the band's centre line, offset along the normal
        out = {-mid * l.ty, mid * l.tx, l.tx, l.ty};
        if (out.tx < 0) out = {out.cx, out.cy, -out.tx, -out.ty};
      }
      count -= used[static_cast<std::size_t>(idx[lo])] ? 0 : 1;
    }
    bound[static_cast<std::size_t>(q)] = most;
  }
  return best;
}

// Indices (into pts) within h of the line, split where consecutive ones along it are
// more than gap apart; returns the run with the most unused points.
std::vector<std::size_t> best_run(const std::vector<Pt>& pts, const std::vector<char>& used, const Line& l, double h,
                                  double gap) {
  std::vector<std::pair<double, std::size_t>> in;
  for (std::size_t k = 0; k < pts.size(); ++k)
    if (std::abs(l.across(pts[k])) <= h) in.push_back({l.along(pts[k]), k});
  std::sort(in.begin(), in.end());
  std::vector<std::size_t> best, cur;
  int best_new = -1, cur_new = 0;
  auto close = [&]() {
    if (cur_new > best_new) {
      best_new = cur_new;
      best = cur;
    }
    cur.clear();
    cur_new = 0;
  };
  for (std::size_t q = 0; q < in.size(); ++q) {
    if (q > 0 && in[q].first - in[q - 1].first > gap) close();
    cur.push_back(in[q].second);
    cur_new += used[in[q].second] ? 0 : 1;
  }
  close();
  return best;
}

// The free surface over a segment: the least-squares line through the column tops over
// its horizontal extent (widened to at least five columns about its centre, so that a
// steep segment has a surface too): its slope, its angle to the segment and its height
// above the segment's centre. ok = false with fewer than three columns holding elements.
struct SurfaceFit {
  bool ok = false;
  double slope_deg = 0;  // of the surface, 0..90 either way [deg]
  double angle_deg = 0;  // between the segment and the surface, 0..90 [deg]
  double height_m = 0;   // surface above the segment's centre minus the centre's y [m]
};
SurfaceFit surface_fit(const std::vector<double>& top, double xmin, double d, const Line& l, double lo, double hi) {
  double xa = std::min(l.cx + lo * l.tx, l.cx + hi * l.tx), xb = std::max(l.cx + lo * l.tx, l.cx + hi * l.tx);
  if (xb - xa < 5 * d) {
    xa = std::min(xa, l.cx - 2.5 * d);
    xb = std::max(xb, l.cx + 2.5 * d);
  }
  const auto c0 = static_cast<std::int64_t>(std::floor((xa - xmin) / d));
  const auto c1 = static_cast<std::int64_t>(std::floor((xb - xmin) / d));
  double sx = 0, sy = 0, sxx = 0, sxy = 0, cnt = 0;
  for (std::int64_t c = std::max<std::int64_t>(0, c0); c <= c1 && c < static_cast<std::int64_t>(top.size()); ++c) {
    if (top[static_cast<std::size_t>(c)] < -1e299) continue;  // empty column
    const double xc = xmin + (double(c) + 0.5) * d, yc = top[static_cast<std::size_t>(c)];
    sx += xc;
    sy += yc;
    sxx += xc * xc;
    sxy += xc * yc;
    cnt += 1;
  }
  SurfaceFit f;
  if (cnt < 3) return f;
  const double slope = (cnt * sxy - sx * sy) / (cnt * sxx - sx * sx);
  double angle = std::abs(std::atan(slope) - std::atan2(l.ty, l.tx)) * 180.0 / std::numbers::pi;
  if (angle > 90) angle = 180 - angle;  // lines, not directions
  f.ok = true;
  f.slope_deg = std::abs(std::atan(slope)) * 180.0 / std::numbers::pi;
  f.angle_deg = angle;
  f.height_m = (sy + slope * (l.cx * cnt - sx)) / cnt - l.cy;
  return f;
}

// The scales a cluster's segments are found at [m]: the mean element diameter, the
// band's half-width, the largest gap along a run, the shortest segment, the strip beside
// it that gives the sense of motion.
struct SegmentScales {
  double d, h, gap, min_len, side;
};
// The surface: the highest element top in columns one diameter wide from xmin [m].
struct Columns {
  double xmin, d;
  std::vector<double> top;
  std::size_t col_of(double x) const {
    return std::min(top.size() - 1, static_cast<std::size_t>(std::max(0.0, (x - xmin) / d)));
  }
};

// The fault segments of one cluster of elements on faults (indices into `in`), in the
// order they are found.
std::vector<FaultSegment> segments_of(const FaultInput& in, const FaultOptions& opt, const SegmentScales& sc,
                                      const Columns& cols, const std::vector<std::size_t>& cl) {
  const std::size_t n = in.x.size();
  const double d = sc.d, h = sc.h, gap = sc.gap, min_len = sc.min_len, side = sc.side, xmin = cols.xmin;
  const std::vector<double>& top = cols.top;
  const auto col_of = [&](double x) { return cols.col_of(x); };
  std::vector<FaultSegment> found;
  std::vector<Pt> pts(cl.size());
  for (std::size_t q = 0; q < cl.size(); ++q) pts[q] = {in.x[cl[q]], in.y[cl[q]]};
  std::vector<char> used(cl.size(), 0);
  const BandOrder order = band_order(pts);
  std::vector<int> bound(kBandAngles, std::numeric_limits<int>::max());
  // each pass uses at least min_elements points, so the loop ends; the cap bounds the
  // cost of a large chaotic cluster
  for (int pass = 0; pass < 16; ++pass) {
    Line band{0, 0, 1, 0};
    if (best_band(order, used, h, bound, band) < opt.min_elements) break;
    std::vector<std::size_t> run = best_run(pts, used, band, h, gap);
    int fresh = 0;
    for (std::size_t q : run) fresh += used[q] ? 0 : 1;
    if (fresh < opt.min_elements) break;
    for (std::size_t q : run) used[q] = 1;
    // 3. refine: principal axis of the run, then of the cluster's points within the band
    // about that axis and along the run's extent
    std::vector<Pt> rp;
    for (std::size_t q : run) rp.push_back(pts[q]);
    Line l = principal_axis(rp);
    double lo = 1e300, hi = -1e300;
    for (const Pt& p : rp) {
      lo = std::min(lo, l.along(p));
      hi = std::max(hi, l.along(p));
    }
    std::vector<Pt> fp;
    double shift_sum = 0;
    for (std::size_t q = 0; q < pts.size(); ++q) {
      const double t = l.along(pts[q]);
      if (std::abs(l.across(pts[q])) <= h && t >= lo - gap && t <= hi + gap) {
        fp.push_back(pts[q]);
        shift_sum += in.shift[cl[q]];
      }
    }
    if (static_cast<int>(fp.size()) < opt.min_elements) continue;
    l = principal_axis(fp);
    lo = 1e300;
    hi = -1e300;
    for (const Pt& p : fp) {
      lo = std::min(lo, l.along(p));
      hi = std::max(hi, l.along(p));
    }
    // a thick shear zone gives parallel bands side by side: consume what lies within
    // two band half-widths of this one so that it counts once
    for (std::size_t q = 0; q < pts.size(); ++q) {
      const double t = l.along(pts[q]);
      if (std::abs(l.across(pts[q])) <= 2.0 * h && t >= lo - gap && t <= hi + gap) used[q] = 1;
    }
    if (hi - lo < min_len) continue;
    const double dip = std::atan2(std::abs(l.ty), std::abs(l.tx)) * 180.0 / std::numbers::pi;
    if (dip < opt.min_dip_deg || dip > opt.max_dip_deg) continue;
    // the sheet sliding down the slope: parallel to the surface and just under it
    const SurfaceFit surf = surface_fit(top, xmin, d, l, lo, hi);
    if (surf.ok && surf.angle_deg < opt.surface_parallel_deg && surf.height_m < opt.surface_sheet * d) continue;
    // 4. sense of motion: uplift of the block above the segment minus the block below,
    // beside it (beyond the band, within `side`), along its extent
    double up_sum = 0, down_sum = 0;
    int up_n = 0, down_n = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const Pt p{in.x[k], in.y[k]};
      const double t = l.along(p), a = l.across(p);
      if (t < lo || t > hi || std::abs(a) <= h || std::abs(a) > h + side) continue;
      if (a > 0) {
        up_sum += in.uplift[k];
        ++up_n;
      } else {
        down_sum += in.uplift[k];
        ++down_n;
      }
    }
    // a band along the free surface (the sheet sliding down the slope) has no block
    // above it, or one much thinner than the strip sampled beside it
    if (up_n < 3 || down_n < 3 || up_n < opt.min_hanging_wall * down_n) continue;
    FaultSegment s;
    s.elements = static_cast<int>(fp.size());
    s.shift_m = shift_sum / double(fp.size());
    s.throw_m = up_sum / up_n - down_sum / down_n;
    if (std::abs(s.throw_m) < opt.sense_fraction * s.shift_m) continue;
    s.x_m = l.cx;
    s.y_m = l.cy;
    s.length_m = hi - lo;
    s.dip_deg = dip;
    // going right (tx >= 0) and down: deeper towards the backstop
    s.dip_direction = l.ty < 0 ? 1 : -1;
    if (s.throw_m < 0) {
      // a normal fault cuts down into the wedge: steeper than the surface above it by a
      // margin and reaching well below it (the base of a layer sliding down the slope
      // does neither, its head, as deep as the layer is thick, only the first)
      double depth = 0;  // of its deepest element below the top of its column [m]
      for (const Pt& p : fp) depth = std::max(depth, top[col_of(p.x)] - p.y);
      if (!surf.ok || dip < surf.slope_deg + opt.normal_dip_margin_deg || depth < opt.normal_min_depth * d) continue;
      s.kind = FaultSegment::Normal;
    } else {
      s.kind = s.dip_direction > 0 ? FaultSegment::Pro : FaultSegment::Retro;
    }
    found.push_back(s);
  }
  return found;
}

}  // namespace

std::vector<FaultSegment> find_faults(const FaultInput& in, const FaultOptions& opt) {
  const std::size_t n = in.x.size();
  std::vector<FaultSegment> out;
  if (n == 0) return out;
  double rsum = 0;
  for (float v : in.r) rsum += v;
  const double d = 2.0 * rsum / double(n);  // mean diameter [m]
  const double threshold = std::max(opt.min_shift_m, opt.shift_fraction * in.interval_m);

  // 1. elements on a fault: high shift, not rolling on the surface, not on a wall.
  // The surface: the highest element top in columns one diameter wide.
  double xmin = in.x[0], xmax = in.x[0];
  for (std::size_t k = 0; k < n; ++k) {
    xmin = std::min<double>(xmin, in.x[k]);
    xmax = std::max<double>(xmax, in.x[k]);
  }
  const auto ncol = static_cast<std::size_t>((xmax - xmin) / d) + 1;
  const auto col_of = [&](double x) {
    return std::min(ncol - 1, static_cast<std::size_t>(std::max(0.0, (x - xmin) / d)));
  };
  const auto col = [&](std::size_t k) { return col_of(in.x[k]); };
  std::vector<double> top(ncol, -1e300);
  for (std::size_t k = 0; k < n; ++k) top[col(k)] = std::max(top[col(k)], double(in.y[k]) + in.r[k]);
  std::vector<char> on(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const double rk = in.r[k], reach = (1.0 + opt.wall_margin) * rk;
    if (!(in.shift[k] > threshold)) continue;
    if (double(in.y[k]) + rk > top[col(k)] - opt.surface_depth * d) continue;
    if (in.x[k] < in.left_x_m + reach || in.x[k] > in.backstop_x_m - reach) continue;
    if (in.base && in.y[k] < reach) continue;
    on[k] = 1;
  }

  // 2. clusters: joined when neighbours at the start of the interval
  UnionFind uf(n);
  for (const auto& p : in.pairs)
    if (on[static_cast<std::size_t>(p.i)] && on[static_cast<std::size_t>(p.j)]) uf.join(p.i, p.j);
  std::vector<std::vector<std::size_t>> clusters;
  {
    std::vector<std::int32_t> id(n, -1);
    for (std::size_t k = 0; k < n; ++k) {
      if (!on[k]) continue;
      const auto root = static_cast<std::size_t>(uf.find(static_cast<std::int32_t>(k)));
      if (id[root] < 0) {
        id[root] = static_cast<std::int32_t>(clusters.size());
        clusters.emplace_back();
      }
      clusters[static_cast<std::size_t>(id[root])].push_back(k);
    }
  }

  const double h = opt.band_halfwidth * d, gap = opt.max_gap * d;
  const double min_len = std::max(opt.min_length * d, opt.min_length_h0 * in.h0_m);
  const double side = opt.side_width * d;
  const SegmentScales scales{d, h, gap, min_len, side};
  const Columns cols{xmin, d, top};
  // The clusters are independent: each on its own OpenMP thread (dynamic: their sizes
  // differ by orders of magnitude), their segments joined in cluster order, so the result
  // is the same for any thread count.
  std::vector<std::vector<FaultSegment>> per_cluster(clusters.size());
  const auto nclusters = static_cast<std::int64_t>(clusters.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (std::int64_t c = 0; c < nclusters; ++c) {
    const auto& cl = clusters[static_cast<std::size_t>(c)];
    if (static_cast<int>(cl.size()) >= opt.min_elements)
      per_cluster[static_cast<std::size_t>(c)] = segments_of(in, opt, scales, cols, cl);
  }
  for (const auto& f : per_cluster) out.insert(out.end(), f.begin(), f.end());
  std::sort(out.begin(), out.end(), [](const FaultSegment& a, const FaultSegment& b) {
    return a.x_m != b.x_m ? a.x_m < b.x_m : a.y_m < b.y_m;
  });
  return out;
}

FaultCounts count_faults(std::span<const FaultSegment> segments) {
  FaultCounts c;
  for (const auto& s : segments) {
    ++c.faults;
    if (s.kind == FaultSegment::Pro) {
      ++c.pro_thrusts;
      c.pro_dip_deg += s.dip_deg;
    } else if (s.kind == FaultSegment::Retro) {
      ++c.retro_thrusts;
      c.retro_dip_deg += s.dip_deg;
    } else {
      ++c.normal_faults;
    }
  }
  if (c.pro_thrusts) c.pro_dip_deg /= c.pro_thrusts;
  if (c.retro_thrusts) c.retro_dip_deg /= c.retro_thrusts;
  return c;
}

std::vector<FaultSegment> faults_between(std::span<const float> x0, std::span<const float> y0, std::span<const float> x,
                                         std::span<const float> y, std::span<const float> r, double interval_m,
                                         double h0_m, double backstop_x_m, const FaultOptions& opt) {
  const auto pairs = find_neighbours(x0, y0, r);
  const auto shift = neighbour_shift(pairs, x, y, x.size());
  const auto up = uplift(y0, y);
  FaultInput in;
  in.x = x;
  in.y = y;
  in.r = r;
  in.shift = shift;
  in.uplift = up;
  in.pairs = pairs;
  in.interval_m = interval_m;
  in.h0_m = h0_m;
  in.backstop_x_m = backstop_x_m;
  return find_faults(in, opt);
}

std::string faults_csv_header() { return "step,convergence_m,kind,x_m,y_m,length_m,dip_deg,shift_m\n"; }

std::string faults_csv_rows(std::int64_t step, double convergence_m, std::span<const FaultSegment> segments) {
  std::string out;
  char b[256];
  for (const auto& s : segments) {
    std::snprintf(b, sizeof b, "%lld,%.4f,%s,%.2f,%.2f,%.2f,%.2f,%.3f\n", static_cast<long long>(step), convergence_m,
                  to_string(s.kind), s.x_m, s.y_m, s.length_m, s.dip_deg, s.shift_m);
    out += b;
  }
  return out;
}

}  // namespace decm
