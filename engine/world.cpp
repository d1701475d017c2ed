// World: building the pack and the phases of one step, in the order they run:
//   drift (velocity Verlet only) -> neighbour rebuild when needed -> pair forces ->
//   wall contacts -> element forces (sum of pair forces, walls, gravity) and update.
// Every loop runs on OpenMP threads over a fixed static partition and writes only its
// own elements or pairs, and every sum has a fixed order (pairs in list order,
// reductions only by max), so any thread count gives the same bits.
#include "engine/world.h"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "engine/element_kernel.h"
#include "engine/packing.h"
#include "engine/pair_kernel.h"
#include "engine/preset.h"
#include "engine/spin_barrier.h"
#include "engine/team.h"
#include "engine/world_impl.h"

// The element arrays as restrict pointers for the step loops, declared by one macro so
// that every loop uses the same names and the compiler knows that they do not alias.
#define DECM_ELEMENT_POINTERS                                          \
  [[maybe_unused]] double* __restrict X = x.data();                    \
  [[maybe_unused]] double* __restrict Y = y.data();                    \
  [[maybe_unused]] double* __restrict TH = th.data();                  \
  [[maybe_unused]] double* __restrict VX = vx.data();                  \
  [[maybe_unused]] double* __restrict VY = vy.data();                  \
  [[maybe_unused]] double* __restrict W = w.data();                    \
  [[maybe_unused]] double* __restrict DX = dx.data();                  \
  [[maybe_unused]] double* __restrict DY = dy.data();                  \
  [[maybe_unused]] double* __restrict DTH = dth.data();                \
  [[maybe_unused]] double* __restrict FX = fx.data();                  \
  [[maybe_unused]] double* __restrict FY = fy.data();                  \
  [[maybe_unused]] double* __restrict TQ = tq.data();                  \
  [[maybe_unused]] const double* __restrict RAD = r.data();            \
  [[maybe_unused]] const double* __restrict INV_M = inv_m.data();      \
  [[maybe_unused]] const double* __restrict INV_I = inv_i.data();      \
  [[maybe_unused]] const double* __restrict MASS = mass.data();        \
  [[maybe_unused]] double* __restrict W_FRIC = wall_friction_J.data(); \
  [[maybe_unused]] double* __restrict E_DAMP = elem_damping_J.data();  \
  [[maybe_unused]] double* __restrict E_WORK = elem_work_J.data();     \
  [[maybe_unused]] double* __restrict SCRATCH = scratch.data();        \
  [[maybe_unused]] const double* __restrict XR = pairs.x_ref.data();   \
  [[maybe_unused]] const double* __restrict YR = pairs.y_ref.data()

namespace decm {

namespace {
// pairs per call of the pair kernel (engine/pair_kernel.h), so that the dispatch costs
// nothing per pair
constexpr std::int64_t kPairBlock = 256;
// The shortest interval between rebuilds [steps] at which the threads' stores are used
// (World::Impl::stores, within World::run calls of World::kOwnStoresMinRun steps or more:
// the viewer's batches of about 5 ms are shorter): each rebuild parks them and the next
// step enters them again, some 0.1 ms with Table 1's pack. `table1` rebuilds every ~13
// steps: with the stores there (this bound 8, it was 64) `decm bench table1 --threads 2`
// did 35.4-43.8 M element-steps/s against 31.6-39.1 M without, alternating, faster in 8
// of 8 rounds.
constexpr std::int64_t kStoresMinInterval = 8;

// How an array a step writes is indexed: by element, as slot columns (q * n + e), per wall
// (wall * n + e), by pair, or as the element records (kPackedStride per element).
enum class Indexed { Element, Slots, Walls, Pairs, Records };
// f(the store's array, the World's, how indexed) for every array a compression step writes:
// the one list of what a ThreadStore holds (World::Impl::stores)
template <class Store, class Impl, class F>
void each_written_array(Store& st, Impl& w, F&& f) {
  for (auto [mine, world] : {std::pair{&st.x, &w.x}, {&st.y, &w.y}, {&st.th, &w.th}, {&st.vx, &w.vx}, {&st.vy, &w.vy},
                             {&st.w, &w.w}, {&st.dx, &w.dx}, {&st.dy, &w.dy}, {&st.dth, &w.dth}, {&st.fx, &w.fx},
                             {&st.fy, &w.fy}, {&st.tq, &w.tq}, {&st.elem_damping_J, &w.elem_damping_J},
                             {&st.elem_work_J, &w.elem_work_J}, {&st.wall_fx, &w.wall_fx}, {&st.wall_fy, &w.wall_fy},
                             {&st.wall_tq, &w.wall_tq}})
    f(*mine, *world, Indexed::Element);
  for (auto [mine, world] : {std::pair{&st.sfx, &w.pairs.sfx}, {&st.sfy, &w.pairs.sfy}, {&st.st, &w.pairs.st}})
    f(*mine, *world, Indexed::Slots);
  for (auto [mine, world] : {std::pair{&st.wall_shear, &w.wall_shear}, {&st.wall_friction_J, &w.wall_friction_J}})
    f(*mine, *world, Indexed::Walls);
  for (auto [mine, world] :
       {std::pair{&st.shear, &w.pairs.shear}, {&st.friction_J, &w.pairs.friction_J}, {&st.damping_J, &w.pairs.damping_J}})
    f(*mine, *world, Indexed::Pairs);
  f(st.packed, w.packed, Indexed::Records);
}
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
constexpr double kInf = std::numeric_limits<double>::infinity();

// The speed at which the pack responds: one element's width per response time
// 1 / sqrt(kn / m) [m/s] (Table 1: 2,257 m/s).
double response_speed(const Config& c) {
  const double R = c.pack.radius_m;
  const double m = c.pack.density_kg_m2 * std::numbers::pi * R * R;
  return 2.0 * R * std::sqrt(c.material.kn_N_m / m);
}

// A backstop faster than this fraction of the response speed strikes the pack faster
// than it can get out of the way: no run is quasi-static. Table 1 moves at 0.023 of it,
// the classroom at 0.025; at 4 x Table 1's speed (0.094) the speed-against-error runs
// finished with larger errors (docs/PERFORMANCE.md), at 10 x (0.24) the pack was thrown
// about, with contacts 0.76 R deep and a kinetic energy that grew all the way.
constexpr double kMaxBackstopFraction = 0.1;

// What most likely drove an overlap past its limit at element k, for the Unstable message
// (rare path): each hard case of docs/PERFORMANCE.md "Hard cases" has its own cause. (A
// backstop too fast never gets here: step_once refuses it before any force.)
std::string overlap_cause(const World::Impl& w, std::size_t k) {
  const Config& c = w.cfg;
  const double R = c.pack.radius_m;
  char b[640];
  if (w.phase == Phase::Settling) {
    std::snprintf(b, sizeof b,
                  "while settling: the pile's own weight (%d rows) presses the elements together by too large a "
                  "fraction of R for kn = %.3g N/m (material.kn_N_m), or the time step is too large",
                  c.pack.rows, c.material.kn_N_m);
    return b;
  }
  for (const Wall& wa : w.walls)
    if (wa.vertical && wa.speed != 0 && std::abs(w.x[k] - wa.pos) < 4.0 * R && w.y[k] < 3.0 * R) {
      // Two ways in (docs/validation-notes.md, "Stiffness"): the load of the underthrust
      // sheet, which a stiffer contact carries at a proportionally smaller overlap, and a
      // bottom row welded to the base (mu_b far above mu_e), which only a crush can shorten.
      if (w.foot_radius > 0 && c.base.mu >= 10.0)
        std::snprintf(b, sizeof b,
                      "the element is jammed in the corner, at the backstop's rounded foot: the base (mu %.3g, far "
                      "above the elements' %.3g) welds the bottom row, which cannot slide along it, and the backstop "
                      "can move it only by crushing it against the foot; the overlap under a given load falls as "
                      "1/kn (material.kn_N_m and ks_N_m)",
                      c.base.mu, c.material.mu);
      else if (w.foot_radius > 0)
        std::snprintf(b, sizeof b,
                      "the element is jammed in the corner, at the backstop's rounded foot (radius %.3g m), between the base "
                      "(mu %.3g) and the backstop (mu %.3g); the overlap under a given load falls as 1/kn "
                      "(material.kn_N_m and ks_N_m)",
                      w.foot_radius, c.base.mu, c.backstop.mu);
      else
        std::snprintf(b, sizeof b,
                      "the element is jammed in the corner of the base (mu %.3g) and the backstop (mu %.3g), a sharp one: "
                      "held by friction on both walls it can neither slide nor roll with mu >= 1 on both, and the "
                      "bottom row pushed into the corner can only be bulldozed along the base; a rounded foot "
                      "(backstop.foot_radius_m, e.g. %.3g) turns it up the backstop (docs/PHYSICS.md, \"The corner\")",
                      c.base.mu, c.backstop.mu, 2.0 * R);
      return b;
    }
  return "the time step is too large for this stiffness, the backstop too fast, or elements jammed against a wall";
}
}  // namespace

// Dashpots: a fraction of the critical value 2 sqrt(k m) of an element of radius R; for
// a pair of equal elements and for a wall it is the same dashpot (as in the paper).
static ContactLaw law_for(const Config& c, double mu, double cohesion) {
  const double R = c.pack.radius_m;
  const double m = c.pack.density_kg_m2 * std::numbers::pi * R * R;
  const double kn = c.material.kn_N_m, ks = c.material.ks_N_m;
  return {kn, ks,      2.0 * c.material.damping * std::sqrt(kn * m), 2.0 * c.material.damping * std::sqrt(ks * m),
          mu, cohesion};
}

void World::Impl::init(const Config& c) { init(c, make_pack(c)); }

void World::Impl::init(const Config& c, Pack pk) {
  cfg = c;
  n = pk.x.size();
  if (n == 0) throw ConfigError(c.source, 0, "pack", "the pack has no elements");
  x = std::move(pk.x);
  y = std::move(pk.y);
  r = std::move(pk.r);
  layer = std::move(pk.layer);
  rng = pk.rng;
  length0 = pk.length_m;
  height0 = pk.height_m;
  th.assign(n, 0.0);
  vx.assign(n, 0.0);
  vy.assign(n, 0.0);
  w.assign(n, 0.0);
  dx.assign(n, 0.0);
  dy.assign(n, 0.0);
  dth.assign(n, 0.0);
  fx.assign(n, 0.0);
  fy.assign(n, 0.0);
  tq.assign(n, 0.0);
  mass.resize(n);
  inv_m.resize(n);
  inv_i.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    mass[k] = c.pack.density_kg_m2 * std::numbers::pi * r[k] * r[k];
    inv_m[k] = 1.0 / mass[k];
    inv_i[k] = 1.0 / (0.5 * mass[k] * r[k] * r[k]);
  }
  x0 = x;
  y0 = y;
  elem_work_J.assign(n, 0.0);
  elem_damping_J.assign(n, 0.0);
  scratch.assign(n, 0.0);

  const double R = c.pack.radius_m;
  const double m = c.pack.density_kg_m2 * std::numbers::pi * R * R;  // element of radius R
  const double kn = c.material.kn_N_m;
  // dt is a fraction of the period of a one-element oscillator, 2 pi sqrt(m/k)
  dt = c.time.dt_over_period * 2.0 * std::numbers::pi * std::sqrt(m / kn);
  verlet = c.time.integrator == "verlet";
  pair_law = law_for(c, c.material.mu, c.material.cohesion_N);
  settle_gamma = c.settle.damping * std::sqrt(kn / m);
  // runaway: faster than an elastic wave crosses two elements, or 50 x the free fall
  // from the pack's height, or 50 x the backstop
  speed_limit =
      std::max(2.0 * R * std::sqrt(kn / m), 50.0 * std::sqrt(2.0 * c.time.gravity_m_s2 * std::max(height0, R)));

  // backstop speed
  if (c.motion.speed_m_s > 0)
    speed = c.motion.speed_m_s;
  else if (c.motion.step_m > 0)
    speed = c.motion.step_m / dt;
  else
    speed = c.motion.strain_per_step * length0 / dt;
  speed_limit = std::max(speed_limit, 50.0 * speed);
  // The neighbour list's skin: a quarter of R, or room for about 25 steps of the
  // backstop (skin / 2 = 25 steps) when it moves farther than that per step, up to 0.75 R.
  // In a close pack the next shell of neighbours is 1.46 R beyond contact, so a wider
  // skin lists hardly more pairs, and the list is rebuilt 3 times less often at 33 x
  // Table 1's dt (docs/PERFORMANCE.md); the paper's and the classroom's steps keep 0.25 R.
  skin = std::clamp(50.0 * speed * dt, 0.25 * R, 0.75 * R);
  backstop_fraction = speed / response_speed(c);
  const double travel = c.shear_box.enabled ? c.shear_box.strain * length0 : c.motion.shortening * length0;
  // the start-up covers ramp_m in ramp_s, half the time at full speed would take
  ramp_s = speed > 0 ? 2.0 * c.motion.ramp_m / speed : 0.0;
  // no moving wall: the run goes on until stopped; the ramp's lag is travelled at the end
  total_steps = speed > 0 ? static_cast<std::int64_t>(std::ceil((travel + c.motion.ramp_m) / (speed * dt) - 1e-9))
                          : std::numeric_limits<std::int64_t>::max() / 2;

  place_walls();
  foot_radius = c.backstop.enabled && c.base.enabled && !c.shear_box.enabled ? c.motion.foot_radius_m : 0.0;
  wall_shear.assign(walls.size() * n, 0.0);
  wall_friction_J.assign(walls.size() * n, 0.0);
  wall_fx.assign(n, 0.0);
  wall_fy.assign(n, 0.0);
  wall_tq.assign(n, 0.0);
  top_stress = c.shear_box.enabled ? c.shear_box.top_stress_Pa : 0.0;
  top_y = height0 - 0.25 * R;
  rebuild();
  if (!c.settle.enabled) begin_compression();
  // velocity Verlet needs the forces of the starting state
  if (verlet) forces_and_update(false);
}

void World::Impl::place_walls() {
  walls.clear();
  const auto wall = [&](WallDraw::Kind kind, bool vertical, double pos, int side, const WallConfig& wc) {
    Wall wa;
    wa.kind = kind;
    wa.vertical = vertical;
    wa.pos = wa.pos0 = pos;
    wa.side = side;
    wa.law = law_for(cfg, wc.mu, wc.cohesion_N);
    return wa;
  };
  if (cfg.base.enabled) walls.push_back(wall(WallDraw::Base, false, 0.0, +1, cfg.base));
  if (cfg.left.enabled) walls.push_back(wall(WallDraw::Left, true, 0.0, +1, cfg.left));
  if (cfg.backstop.enabled) {
    if (cfg.shear_box.enabled) {
      // Cut the right wall at the top of a row, not through one: an element straddling
      // the cut would be jammed between the moving wall's lower end and the full lower
      // box and crushed (a real shear box leaves a gap between its two frames).
      const double R = cfg.pack.radius_m, dy_row = R * std::sqrt(3.0);
      const double row = std::round((cfg.shear_box.split_height * height0 - 2.0 * R) / dy_row);
      const double split = 2.0 * R + std::max(0.0, row) * dy_row;
      Wall lower = wall(WallDraw::Fixed, true, length0, -1, cfg.backstop);
      lower.hi = split;
      walls.push_back(lower);
      Wall upper = lower;
      upper.kind = WallDraw::UpperWall;
      upper.lo = split;
      upper.hi = kInf;
      upper.speed = -speed;
      walls.push_back(upper);
    } else {
      Wall bs = wall(WallDraw::Backstop, true, length0, -1, cfg.backstop);
      bs.speed = -speed;
      walls.push_back(bs);
    }
  }
}

void World::Impl::rebuild() {
  pairs.build(x, y, r, skin, pair_law.ks, &friction_J, &damping_J);
  // wall candidates: elements within a skin of a wall's plane (and so of its ends)
  wall_mask.resize(n);
  wall_pos_ref.resize(walls.size());
  for (std::size_t q = 0; q < walls.size(); ++q) wall_pos_ref[q] = walls[q].pos;
  parallel_region(n >= 1024, [&](int nt, int me) {
    for (std::size_t k = n * static_cast<std::size_t>(me) / static_cast<std::size_t>(nt),
                     k_end = n * static_cast<std::size_t>(me + 1) / static_cast<std::size_t>(nt);
         k < k_end; ++k) {
      std::uint8_t mask = 0;
      for (std::size_t q = 0; q < walls.size(); ++q) {
        const Wall& wa = walls[q];
        const double across = wa.vertical ? x[k] : y[k];
        const double reach = r[k] + skin;
        // the backstop's foot: elements that may reach the arc before the next rebuild
        const bool near_foot = wa.kind == WallDraw::Backstop && foot_radius > 0 &&
                               x[k] > wa.pos - foot_radius - reach && y[k] < foot_radius + reach;
        if (wa.side * (across - wa.pos) < reach || near_foot) mask |= static_cast<std::uint8_t>(1u << q);
      }
      wall_mask[k] = mask;
    }
  });
  refresh_wall_candidates();
  max_disp_since_build = 0;
  ++profile.rebuilds;
  if (phase == Phase::Compressing) {
    build_interval = build_step < 0 ? -1 : step - build_step;
    build_step = step;
  }
}

void World::Impl::refresh_wall_candidates() {
  wall_cand.clear();
  for (std::size_t k = 0; k < wall_mask.size(); ++k)
    if (wall_mask[k] != 0) wall_cand.push_back(static_cast<std::int32_t>(k));
}

std::size_t World::Impl::bytes() const {
  std::size_t b = sizeof(*this);
  const auto add = [&b](const auto& v) { b += v.capacity() * sizeof(v[0]); };
  for (const auto* v : {&x,
                        &y,
                        &th,
                        &vx,
                        &vy,
                        &w,
                        &dx,
                        &dy,
                        &dth,
                        &fx,
                        &fy,
                        &tq,
                        &r,
                        &inv_m,
                        &inv_i,
                        &mass,
                        &x0,
                        &y0,
                        &wall_shear,
                        &elem_work_J,
                        &wall_friction_J,
                        &elem_damping_J,
                        &scratch,
                        &wall_pos_ref,
                        &wall_fx,
                        &wall_fy,
                        &wall_tq,
                        &pairs.shear,
                        &pairs.sfx,
                        &pairs.sfy,
                        &pairs.st,
                        &pairs.friction_J,
                        &pairs.damping_J,
                        &pairs.x_ref,
                        &pairs.y_ref})
    add(*v);
  for (const auto* v :
       {&layer, &wall_cand, &pairs.i, &pairs.j, &pairs.slot_i, &pairs.slot_j, &pairs.inc_start, &pairs.inc})
    add(*v);
  b += pairs.scratch_bytes();
  add(initial_pairs);
  add(packed);
  add(wall_mask);
  add(walls);
  for (const auto& st : stores)
    if (st) each_written_array(*st, *this, [&](const auto& mine, const auto&, Indexed) { add(mine); });
  return b;
}

bool World::Impl::needs_rebuild() const {
  // an element or a wall has moved more than half the skin since the last build
  if (max_disp_since_build > 0.25 * skin * skin) return true;
  for (std::size_t q = 0; q < walls.size(); ++q)
    if (std::abs(walls[q].pos - wall_pos_ref[q]) > 0.5 * skin) return true;
  return false;
}

Foot World::Impl::foot() const {
  Foot f;
  if (foot_radius > 0)
    for (const Wall& wa : walls)
      if (wa.kind == WallDraw::Backstop) f = Foot{foot_radius, wa.pos - foot_radius};
  return f;
}

double World::Impl::backstop_time() const {
  if (time < ramp_s)  // the integral of the half-cosine rise of the speed
    return 0.5 * time - ramp_s / (2.0 * std::numbers::pi) * std::sin(std::numbers::pi * time / ramp_s);
  return time - 0.5 * ramp_s;
}

void World::Impl::begin_compression() {
  phase = Phase::Compressing;
  build_step = build_interval = -1;
  x0 = x;
  y0 = y;
  {
    std::vector<float> fx0(x.begin(), x.end()), fy0(y.begin(), y.end()), fr(r.begin(), r.end());
    initial_pairs = find_neighbours(fx0, fy0, fr, 1.5);
  }
  // the energy budget starts here
  friction_J = damping_J = 0;
  std::fill(pairs.friction_J.begin(), pairs.friction_J.end(), 0.0);
  std::fill(pairs.damping_J.begin(), pairs.damping_J.end(), 0.0);
  std::fill(elem_work_J.begin(), elem_work_J.end(), 0.0);
  std::fill(wall_friction_J.begin(), wall_friction_J.end(), 0.0);
  std::fill(elem_damping_J.begin(), elem_damping_J.end(), 0.0);
  time = 0;
  step = 0;
  energy0_J = mechanical_energy();
  measure.clear();
  measure.keep(0, 0.0, x, y, measure_interval());
}

void World::Impl::drift() {
  leave_stores();  // (never live here: a run's steps after its first drift in their updates)
  double maxd2 = max_disp_since_build;
  const auto N = static_cast<std::int64_t>(n);
  DECM_ELEMENT_POINTERS;
  ElementKernelArgs a{};
  a.fx = FX, a.fy = FY, a.tq = TQ, a.inv_m = INV_M, a.inv_i = INV_I, a.x_ref = XR, a.y_ref = YR;
  a.x = X, a.y = Y, a.th = TH, a.vx = VX, a.vy = VY, a.w = W, a.dx = DX, a.dy = DY, a.dth = DTH;
  a.dt = dt;
  // the records of the force evaluation that follows (see packed)
  const bool pack = pair_kernel_reads_packed();
  if (pack) packed.resize(static_cast<std::size_t>(kPackedStride) * n);
  a.packed = pack ? packed.data() : nullptr;
  // each thread its block of schedule(static)'s split; the largest of the maxima is the
  // same number in any order (squares, never -0)
  const int team = omp_get_max_threads();
  tally.resize(std::max(tally.size(), static_cast<std::size_t>(team)));
  int ran_threads = 1;
  parallel_region(team > 1, [&](int nt, int id) {
    if (id == 0) ran_threads = nt;
    double m = maxd2;
    element_drift(a, N * id / nt, N * (id + 1) / nt, &m);
    tally[static_cast<std::size_t>(id)].maxd2 = m;
  });
  for (int t = 0; t < ran_threads; ++t) maxd2 = std::max(maxd2, tally[static_cast<std::size_t>(t)].maxd2);
  max_disp_since_build = maxd2;
  packed_fresh = pack;
}

void World::Impl::rebalance_pairs() {
  // Thread t's share moves a tenth of the way towards its blocks per second over all
  // threads' (the split at which every thread takes the same time, walls and the update
  // of its elements included);
  // a tenth, so that one step disturbed by the system (an interrupt, a preempted
  // thread) shifts little.
  const std::size_t team = pair_share.size();
  double total_rate = 0;
  for (std::size_t t = 0; t < team; ++t) {
    if (!(tally[t].busy_s > 0)) return;  // a thread did not take part: keep the split
    total_rate += pair_share[t] / tally[t].busy_s;
  }
  double sum = 0;
  for (std::size_t t = 0; t < team; ++t) {
    const double target = pair_share[t] / tally[t].busy_s / total_rate;
    pair_share[t] = std::clamp(pair_share[t] + 0.1 * (target - pair_share[t]), 0.25 / team, 4.0 / team);
    sum += pair_share[t];
  }
  for (auto& s : pair_share) s /= sum;
}

PairKernelArgs World::Impl::pair_kernel_args() {
  PairKernelArgs a{};
  a.i = pairs.i.data();
  a.j = pairs.j.data();
  a.slot_i = pairs.slot_i.data();
  a.slot_j = pairs.slot_j.data();
  a.shear = pairs.shear.data();
  a.sfx = pairs.sfx.data();
  a.sfy = pairs.sfy.data();
  a.st = pairs.st.data();
  a.friction_J = pairs.friction_J.data();
  a.damping_J = pairs.damping_J.data();
  a.x = x.data();
  a.y = y.data();
  a.vx = vx.data();
  a.vy = vy.data();
  a.w = w.data();
  a.dx = dx.data();
  a.dy = dy.data();
  a.dth = dth.data();
  a.r = r.data();
  a.packed = nullptr;
  a.law = pair_law;
  a.ks_inv = pair_law.ks > 0 ? 1.0 / pair_law.ks : 0.0;
  a.dt = dt;
  a.limit = max_overlap_limit;
  return a;
}

namespace {
template <class V, class W>
void copy_span(V& to, const W& from, std::int64_t a, std::int64_t b) {
  if (b > a) std::copy(from.begin() + a, from.begin() + b, to.begin() + a);
}
// the kinds of array (Indexed) a copy takes, as bits
constexpr unsigned bit(Indexed how) { return 1u << static_cast<unsigned>(how); }
constexpr unsigned kEveryKind = ~0u;
// what a parked store keeps (World::Impl::park_stores): the arrays indexed by element
constexpr unsigned kElementKinds = bit(Indexed::Element) | bit(Indexed::Walls) | bit(Indexed::Records);
// Copies the ranges of thread t (elements [e0, e1), pairs [p0, p1)) of the arrays a step
// writes of the given kinds, between the World's arrays (w) and a store (st), in the
// direction of `in`.
void copy_ranges(World::Impl& w, ThreadStore& st, std::int64_t e0, std::int64_t e1, std::int64_t p0, std::int64_t p1,
                 bool in, unsigned kinds = kEveryKind) {
  const auto n = static_cast<std::int64_t>(w.n);
  each_written_array(st, w, [&](auto& mine, auto& world, Indexed how) {
    if (!(kinds & bit(how))) return;
    const auto span = [&](std::int64_t a, std::int64_t b) {
      if (in)
        copy_span(mine, world, a, b);
      else
        copy_span(world, mine, a, b);
    };
    switch (how) {
      case Indexed::Element:
        span(e0, e1);
        break;
      case Indexed::Slots:
        for (std::int64_t q = 0; q < w.pairs.slot_cols; ++q) span(q * n + e0, q * n + e1);
        break;
      case Indexed::Walls:
        for (std::int64_t q = 0; q < static_cast<std::int64_t>(w.walls.size()); ++q) span(q * n + e0, q * n + e1);
        break;
      case Indexed::Pairs:
        span(p0, p1);
        break;
      case Indexed::Records:
        if (!world.empty()) span(kPackedStride * e0, kPackedStride * e1);
        break;
    }
  });
}
}  // namespace

bool World::Impl::split_lists() {
  const int team = static_cast<int>(elem_start.size()) - 1;
  const auto P = static_cast<std::int64_t>(pairs.size());
  if (stores.size() != static_cast<std::size_t>(team)) stores.resize(static_cast<std::size_t>(team));
  // the split's hand-over lists: the elements of thread t that thread t - 1's pairs (its
  // tail) reach, and their slots those pairs write; none if a tail reaches further
  for (int t = 1; t < team; ++t) {
    const auto u = static_cast<std::size_t>(t);
    if (!stores[u]) stores[u] = std::make_unique<ThreadStore>();
    ThreadStore& st = *stores[u];
    st.ghosts.clear();
    st.handed_slots.clear();
    const std::int64_t e_lo = elem_start[u], e_hi = elem_start[u + 1];
    const std::int64_t p_hi = std::min(P, block_start[u] * kPairBlock);
    for (std::int64_t p = std::min(P, tail_block[u - 1] * kPairBlock); p < p_hi; ++p)
      for (const auto& [e, slot] : {std::pair{pairs.i[static_cast<std::size_t>(p)], pairs.slot_i[static_cast<std::size_t>(p)]},
                                    {pairs.j[static_cast<std::size_t>(p)], pairs.slot_j[static_cast<std::size_t>(p)]}}) {
        if (e < e_lo) continue;
        if (e >= e_hi) return false;
        st.ghosts.push_back(e);
        st.handed_slots.push_back(slot);
      }
    std::sort(st.ghosts.begin(), st.ghosts.end());
    st.ghosts.erase(std::unique(st.ghosts.begin(), st.ghosts.end()), st.ghosts.end());
  }
  return true;
}

void World::Impl::enter_stores() {
  const auto P = static_cast<std::int64_t>(pairs.size());
  if (!split_lists()) {  // a tail past the next thread's elements: not used
    leave_stores();
    return;
  }
  // parked (after a rebuild): the element arrays are in the stores already
  const unsigned kinds = stores_parked ? ~kElementKinds : kEveryKind;
  // each thread its own store's size (allocated, and so first touched, by it) and ranges
  parallel_region(true, [&](int, int me) {
    if (me == 0) return;
    ThreadStore& st = *stores[static_cast<std::size_t>(me)];
    // as long as the World's array at least; grown only, with room for the list to grow (a
    // rebuild changes its length; a new allocation would be new pages, each faulted in on
    // first touch)
    each_written_array(st, *this, [](auto& mine, const auto& world, Indexed) {
      if (mine.size() < world.size()) mine.resize(world.size() + world.size() / 8);
    });
    const auto u = static_cast<std::size_t>(me);
    copy_ranges(*this, st, elem_start[u], elem_start[u + 1], std::min(P, block_start[u] * kPairBlock),
                std::min(P, block_start[u + 1] * kPairBlock), true, kinds);
  });
  stores_reentered += stores_parked;
  stores_parked = false;
  stores_live = true;
  ++stores_entered;
}

void World::Impl::leave_stores() {
  if (!stores_live && !stores_parked) return;
  const auto P = static_cast<std::int64_t>(pairs.size());
  const unsigned kinds = stores_parked ? kElementKinds : kEveryKind;
  parallel_region(true, [&](int, int me) {
    if (me == 0) return;
    const auto u = static_cast<std::size_t>(me);
    copy_ranges(*this, *stores[u], elem_start[u], elem_start[u + 1], std::min(P, block_start[u] * kPairBlock),
                std::min(P, block_start[u + 1] * kPairBlock), false, kinds);
  });
  stores_live = stores_parked = false;
}

void World::Impl::park_stores() {
  if (!stores_live) return;
  const auto P = static_cast<std::int64_t>(pairs.size());
  parallel_region(true, [&](int, int me) {
    if (me == 0) return;
    const auto u = static_cast<std::size_t>(me);
    ThreadStore& st = *stores[u];
    const std::int64_t e0 = elem_start[u], e1 = elem_start[u + 1];
    // the pairs' arrays, which the rebuild replaces with those of its list (the history
    // carried over), and the positions, which it reads
    copy_ranges(*this, st, e0, e1, std::min(P, block_start[u] * kPairBlock),
                std::min(P, block_start[u + 1] * kPairBlock), false, ~kElementKinds);
    copy_span(x, st.x, e0, e1);
    copy_span(y, st.y, e0, e1);
  });
  stores_live = false;
  stores_parked = true;
}

void World::Impl::forces_and_update(bool check_settled, bool drift_next) {
  // pairs
  const auto P = static_cast<std::int64_t>(pairs.size());
  const std::int32_t* pi = pairs.i.data();
  const std::int32_t* pj = pairs.j.data();
  const double* sfx = pairs.sfx.data();
  const double* sfy = pairs.sfy.data();
  const double* st = pairs.st.data();
  // the kernel takes the pairs in blocks: one call per block of kPairBlock pairs
  PairKernelArgs kargs = pair_kernel_args();
  const std::int64_t pair_blocks = (P + kPairBlock - 1) / kPairBlock;
  // largest overlap beyond the limit, overlap - limit * smaller radius [m] (no division
  // per pair; positive means a pair is too deep)
  double pair_excess = -kInf;
  // elements and walls
  const auto N = static_cast<std::int64_t>(n);
  const double h = dt;
  const double g = cfg.time.gravity_m_s2;
  const bool settling = phase == Phase::Settling;
  const double gamma = settling && settle_free_since < 0 ? settle_gamma : 0.0;
  const double rate = wall_rate;  // the moving walls' speed now over their full speed (the ramp)
  const bool update_paper = !verlet;
  const std::int64_t cols = pairs.slot_cols;
  const std::uint8_t* WMASK = wall_mask.data();
  const std::int32_t* cand = wall_cand.data();
  double* __restrict WFX = wall_fx.data();
  double* __restrict WFY = wall_fy.data();
  double* __restrict WTQ = wall_tq.data();
  const std::size_t nw = walls.size();
  const Wall* wl = walls.data();
  const Foot foot_at = foot();  // (after this step's walls were placed)
  double* wshear = wall_shear.data();
  const double top_s = top_stress, top_h = top_y;
  const double ks_inv_w = cfg.material.ks_N_m > 0 ? 1.0 / cfg.material.ks_N_m : 0.0;
  double maxd2 = max_disp_since_build;
  double max_ratio = 0;
  const double v2_limit = speed_limit * speed_limit;  // runaway above this [m2/s2]
  int runaway = 0;

  DECM_ELEMENT_POINTERS;
  const bool pack = pair_kernel_reads_packed();
  if (pack) packed.resize(static_cast<std::size_t>(kPackedStride) * n);
  kargs.packed = pack ? packed.data() : nullptr;
  // the records are copied here unless the last update or this step's drift wrote them
  const bool repack = pack && !packed_fresh;
  packed_fresh = false;
  const bool fast_update = !check_settled && gamma == 0 && !(top_s > 0);
  ElementKernelArgs eargs{};
  eargs.sfx = sfx;
  eargs.sfy = sfy;
  eargs.st = st;
  eargs.slot_cols = cols;
  eargs.rows = N;
  eargs.wall_mask = WMASK;
  eargs.wfx = WFX;
  eargs.wfy = WFY;
  eargs.wtq = WTQ;
  eargs.mass = MASS;
  eargs.inv_m = INV_M;
  eargs.inv_i = INV_I;
  eargs.x_ref = XR;
  eargs.y_ref = YR;
  eargs.x = X;
  eargs.y = Y;
  eargs.th = TH;
  eargs.vx = VX;
  eargs.vy = VY;
  eargs.w = W;
  eargs.dx = DX;
  eargs.dy = DY;
  eargs.dth = DTH;
  eargs.fx = FX;
  eargs.fy = FY;
  eargs.tq = TQ;
  eargs.g = g;
  eargs.dt = h;
  eargs.v2_limit = v2_limit;
  eargs.verlet = !update_paper;
  eargs.drift_next = drift_next && !update_paper && fast_update;
  // Verlet's kick alone does not write them
  eargs.packed = pack && (update_paper || eargs.drift_next) ? packed.data() : nullptr;
  // this step's split of the pair blocks (see pair_share)
  const int team = omp_get_max_threads();
  if (pair_share.size() != static_cast<std::size_t>(team))
    pair_share.assign(static_cast<std::size_t>(team), 1.0 / team);
  tally.assign(static_cast<std::size_t>(team), ThreadTally{});
  if (team_barrier.size() != team) team_barrier.reset(team);
  // A boundary moves only when the share wants it a whole block away: rounded, it
  // flipped between two neighbouring blocks on every few steps (0.1-0.6 times a step),
  // and each flip hands the elements of a block (about 90) and their lines to the other
  // core. With far-apart cores (230 ns one way) this saved 0.7-0.9 % of the step time,
  // measured in one run alternating 50 steps with and without (docs/PERFORMANCE.md).
  if (block_start.size() != static_cast<std::size_t>(team) + 1)
    block_start.assign(static_cast<std::size_t>(team) + 1, -1);
  // The stores (see stores) only for compression steps on World::run's hosted team, when
  // rebuilds are rare enough that their copies pay (kStoresMinInterval).
  const bool hosted_team = team == 2 && team_detail::hosted != nullptr && team_detail::hosted->n == team;
  const bool use_stores =
      stores_allowed && hosted_team && fast_update && (build_interval < 0 || build_interval >= kStoresMinInterval);
  if (!use_stores) leave_stores();
  // the split of the last step, for the stores' hand-over of what changes thread
  const std::int64_t old_e1 = elem_start.size() > 2 ? elem_start[1] : -1;
  const std::int64_t old_p1 = block_start.size() > 2 ? std::min(P, block_start[1] * kPairBlock) : -1;
  {
    double acc = 0;
    block_start[0] = 0;
    for (int t = 0; t + 1 < team; ++t) {
      acc += pair_share[static_cast<std::size_t>(t)];
      const double want = acc * static_cast<double>(pair_blocks);
      std::int64_t& at = block_start[static_cast<std::size_t>(t) + 1];
      if (at < 0 || !(std::abs(want - static_cast<double>(at)) < 1.0)) at = std::llround(want);
      at = std::clamp<std::int64_t>(at, block_start[static_cast<std::size_t>(t)], pair_blocks);
    }
    block_start[static_cast<std::size_t>(team)] = pair_blocks;
  }
  // Each thread's elements (packed, their walls, summed and updated) start at the first
  // element i of its pairs, so that the forces and records that cross from one core to
  // the other are those of the pairs that join two threads' elements only.
  const auto n_cand = static_cast<std::int64_t>(wall_cand.size());
  elem_start.assign(static_cast<std::size_t>(team) + 1, N);
  cand_start.assign(elem_start.size(), n_cand);
  for (int t = 0; t < team; ++t) {
    const auto u = static_cast<std::size_t>(t);
    const std::int64_t p = block_start[u] * kPairBlock;
    elem_start[u] = P == 0 ? N * t / team : t == 0 ? 0 : p < P ? std::max<std::int64_t>(elem_start[u - 1], pi[p]) : N;
    cand_start[u] = std::lower_bound(cand, cand + n_cand, static_cast<std::int32_t>(elem_start[u])) - cand;
  }
  // each thread's tail (see handoff): from the block of its first pair whose i is within
  // pair_gap of the next thread's first element
  if (pair_gap_builds != pairs.builds || pair_gap_pairs != P) {
    std::int64_t gap = 0;
    for (std::int64_t p = 0; p < P; ++p) gap = std::max<std::int64_t>(gap, pj[p] - pi[p]);
    pair_gap = gap, pair_gap_builds = pairs.builds, pair_gap_pairs = P;
  }
  tail_block.assign(static_cast<std::size_t>(team), 0);
  for (int t = 0; t < team; ++t) {
    const auto u = static_cast<std::size_t>(t);
    const std::int64_t lo = std::min(P, block_start[u] * kPairBlock), hi = std::min(P, block_start[u + 1] * kPairBlock);
    const std::int64_t p_tail =
        t + 1 == team ? hi : std::lower_bound(pi + lo, pi + hi, elem_start[u + 1] - pair_gap) - pi;
    tail_block[u] = std::clamp<std::int64_t>(p_tail / kPairBlock, block_start[u], block_start[u + 1]);
  }
  if (handoff.size() != static_cast<std::size_t>(team)) handoff = std::vector<Handoff>(static_cast<std::size_t>(team));
  if ((stores_live || stores_parked) &&
      (elem_start[1] != old_e1 || std::min(P, block_start[1] * kPairBlock) != old_p1)) {
    // the split moved (by a block, every few dozen steps, and at rebuilds): the elements
    // and pairs that change thread go from the store to the World's arrays or back (this
    // thread, between steps, while the other waits), and the hand-over lists follow the
    // new split. Parked, after a rebuild: the elements only (the pairs are a new list, in
    // the World's arrays until the entry that follows).
    const std::int64_t e1 = elem_start[1], p1 = std::min(P, block_start[1] * kPairBlock);
    const unsigned kinds = stores_live ? kEveryKind : kElementKinds;
    ThreadStore& s1 = *stores[1];
    if (e1 < old_e1 || p1 < old_p1)
      copy_ranges(*this, s1, std::min(e1, old_e1), old_e1, std::min(p1, old_p1), old_p1, true, kinds);
    if (e1 > old_e1 || p1 > old_p1)
      copy_ranges(*this, s1, old_e1, std::max(e1, old_e1), old_p1, std::max(p1, old_p1), false, kinds);
    if (stores_live && !split_lists()) leave_stores();
    ++stores_moved;
  }
  if (use_stores && !stores_live) enter_stores();
  const std::uint32_t seq = ++region_seq;
  Clock::time_point t_pairs_done{}, t_walls_done{}, t_forces_done{};
  double chunk_walls_s = -1, chunk_elements_s = 0;  // thread 0's, when it ran in chunks
  int ran_threads = 1;
  const auto t0 = Clock::now();
  // One region per step (on World::run's team, engine/team.h). Each thread packs its
  // elements (unless the last update or the drift wrote their records: then the pairs
  // start at once), evaluates its share of the pairs (its tail first, handed over to the
  // next threads) and then the wall contacts of its elements; once the earlier threads'
  // tails are in, it sums and updates its elements. During compression it does so chunk
  // by chunk of its pairs (chunk_blocks; against one pass of each, alternating on Table
  // 1's pack with the cores 220-270 ns apart: 2 threads 56.0-57.8 -> 57.8-61.8 M
  // element-steps/s, faster in 6 of 6 rounds; 1 thread about 1 % faster). One thread
  // runs the same code without a region (libgomp's barriers make a system call even
  // then). A team smaller than asked for (a nested region) splits evenly and waits at a
  // barrier instead.
  const auto region = [&](int nthreads, int me) {
    const bool shared_split = nthreads == team;
    const auto sync = [&] {
      if (nthreads == 1) return;
      if (shared_split) {
        team_barrier.wait();
      } else {
#pragma omp barrier
      }
    };
    if (me == 0) ran_threads = nthreads;
    const auto u = static_cast<std::size_t>(me);
    const std::int64_t k0 = shared_split ? elem_start[u] : N * me / nthreads;
    const std::int64_t k1 = shared_split ? elem_start[u + 1] : N * (me + 1) / nthreads;
    double my_maxd2 = max_disp_since_build, my_max_ratio = 0;
    int my_runaway = 0;
    // the arrays this thread writes: its store (stores), or the World's own
    const bool own = stores_live && shared_split && me > 0;
    ThreadStore* const S = own ? stores[u].get() : nullptr;
    double* const mX = own ? S->x.data() : X;
    double* const mY = own ? S->y.data() : Y;
    double* const mVX = own ? S->vx.data() : VX;
    double* const mVY = own ? S->vy.data() : VY;
    double* const mW = own ? S->w.data() : W;
    double* const mDX = own ? S->dx.data() : DX;
    double* const mDY = own ? S->dy.data() : DY;
    double* const mDTH = own ? S->dth.data() : DTH;
    double* const mWSHEAR = own ? S->wall_shear.data() : wshear;
    double* const mW_FRIC = own ? S->wall_friction_J.data() : W_FRIC;
    double* const mE_DAMP = own ? S->elem_damping_J.data() : E_DAMP;
    double* const mE_WORK = own ? S->elem_work_J.data() : E_WORK;
    double* const mWFX = own ? S->wall_fx.data() : WFX;
    double* const mWFY = own ? S->wall_fy.data() : WFY;
    double* const mWTQ = own ? S->wall_tq.data() : WTQ;
    double* const mPACKED = own ? S->packed.data() : packed.data();
    PairKernelArgs ka = kargs;
    ElementKernelArgs ea = eargs;
    if (own) {
      ka.x = mX, ka.y = mY, ka.vx = mVX, ka.vy = mVY, ka.w = mW, ka.dx = mDX, ka.dy = mDY, ka.dth = mDTH;
      ka.shear = S->shear.data(), ka.friction_J = S->friction_J.data(), ka.damping_J = S->damping_J.data();
      ka.sfx = S->sfx.data(), ka.sfy = S->sfy.data(), ka.st = S->st.data();
      ka.packed = kargs.packed ? mPACKED : nullptr;
      ea.sfx = ka.sfx, ea.sfy = ka.sfy, ea.st = ka.st, ea.wfx = mWFX, ea.wfy = mWFY, ea.wtq = mWTQ;
      ea.x = mX, ea.y = mY, ea.th = S->th.data(), ea.vx = mVX, ea.vy = mVY, ea.w = mW;
      ea.dx = mDX, ea.dy = mDY, ea.dth = mDTH, ea.fx = S->fx.data(), ea.fy = S->fy.data(), ea.tq = S->tq.data();
      ea.packed = eargs.packed ? mPACKED : nullptr;
    }
    if (repack) {
      // each thread packs its own elements; every pair may read any element, so all wait
      pack_elements(ka, mPACKED, k0, k1);
      sync();
    }
    // the next thread's elements that this thread's pairs read: their records as that
    // thread's last update left them (in its store), before any of this thread's pairs
    if (stores_live && shared_split && me + 1 < nthreads) {
      const ThreadStore& next = *stores[u + 1];
      const bool rec = kargs.packed != nullptr;
      for (const std::int32_t ghost : next.ghosts) {
        const auto e = static_cast<std::size_t>(ghost);
        mX[e] = next.x[e], mY[e] = next.y[e], mVX[e] = next.vx[e], mVY[e] = next.vy[e], mW[e] = next.w[e];
        mDX[e] = next.dx[e], mDY[e] = next.dy[e], mDTH[e] = next.dth[e];
        if (rec)
          std::copy_n(next.packed.data() + kPackedStride * e, kPackedStride, mPACKED + kPackedStride * e);
      }
    }
    const auto t_start = Clock::now();
    const bool hand_over = shared_split && nthreads > 1;
    const std::int64_t b0 = shared_split ? block_start[static_cast<std::size_t>(me)] : pair_blocks * me / nthreads;
    const std::int64_t b1 =
        shared_split ? block_start[static_cast<std::size_t>(me) + 1] : pair_blocks * (me + 1) / nthreads;
    // compression with this step's split: the pairs in chunks, each followed by the walls
    // and the update of the elements it completes (see chunk_blocks)
    const bool chunked = fast_update && shared_split;
    const std::int64_t bt = hand_over ? tail_block[u] : chunked ? b1 : b0;
    const auto blocks = [&](std::int64_t from, std::int64_t to) {
      double e = -kInf;
      for (std::int64_t b = from; b < to; ++b)
        e = std::max(e, pair_forces(ka, b * kPairBlock, std::min(P, (b + 1) * kPairBlock)));
      return e;
    };
    double excess = blocks(bt, b1);
    if (hand_over && me + 1 < nthreads) {
      handoff[u].excess = excess;
      handoff[u].seq.store(seq);  // seq_cst: ordered before notify_all's look for sleepers
      handoff[u].seq.notify_all();
    }
    // the wall contacts of the wall candidates [c, c_end) (indices into cand): each wall
    // acts like a contact neighbour moving with the wall
    const std::int64_t cand_lo = shared_split ? cand_start[u] : n_cand * me / nthreads;
    const std::int64_t cand_hi = shared_split ? cand_start[u + 1] : n_cand * (me + 1) / nthreads;
    const auto walls_of = [&](std::int64_t c, std::int64_t c_end) {
      for (; c < c_end; ++c) {
        const auto k = static_cast<std::size_t>(cand[c]);
        const unsigned wmask = WMASK[k];
        double Fx = 0, Fy = 0, T = 0;
        for (std::size_t q = 0; q < nw; ++q) {
          if (!((wmask >> q) & 1u)) continue;  // not near this wall: no contact, no history
          const Wall& wa = wl[q];
          const double along = wa.vertical ? mY[k] : mX[k];
          const double across = wa.vertical ? mX[k] : mY[k];
          const double dist_plane = wa.side * (across - wa.pos);
          const std::size_t qk = q * n + k;
          double& s = mWSHEAR[qk];
          // the backstop's rounded foot holds this element: the arc replaces the base and
          // the backstop's plane (engine/wall_contact.h)
          const bool on_foot = foot_at.holds(mX[k], mY[k]) && (wa.kind == WallDraw::Base || wa.kind == WallDraw::Backstop);
          const WallGeometry arc =
              on_foot && wa.kind == WallDraw::Backstop ? foot_contact(foot_at, mX[k], mY[k], RAD[k]) : WallGeometry{};
          if (on_foot ? !arc.touching : dist_plane >= RAD[k]) {  // clear of the wall: most elements
            if (s != 0.0) {
              mW_FRIC[qk] += 0.5 * s * s * ks_inv_w;
              s = 0.0;
            }
            continue;
          }
          double nx, ny, dist;
          if (on_foot) {
            dist = arc.dist;
            nx = arc.nx;
            ny = arc.ny;
          } else if (along >= wa.lo && along <= wa.hi) {
            dist = dist_plane;
            nx = wa.vertical ? -wa.side : 0.0;
            ny = wa.vertical ? 0.0 : -wa.side;
          } else {
            if (dist_plane < 0) {  // beyond a finite wall's end, on its far side
              s = 0.0;
              continue;
            }
            const double e = std::clamp(along, wa.lo, wa.hi);
            const double px = wa.vertical ? wa.pos : e, py = wa.vertical ? e : wa.pos;
            const double ex = px - mX[k], ey = py - mY[k];
            dist = std::sqrt(ex * ex + ey * ey);
            if (dist <= 0) continue;
            nx = ex / dist;
            ny = ey / dist;
          }
          if (dist >= RAD[k]) {
            if (s != 0.0) {
              mW_FRIC[qk] += 0.5 * s * s * ks_inv_w;
              s = 0.0;
            }
            continue;
          }
          const double overlap = RAD[k] - dist;
          const double tx = -ny, ty = nx;
          const double wvx = wa.vertical && !settling ? wa.speed * rate : 0.0;
          const double wvy = !wa.vertical && !settling ? wa.speed * rate : 0.0;
          const double rvx = mVX[k] - wvx, rvy = mVY[k] - wvy;
          const double vn = rvx * nx + rvy * ny;
          const double vt = rvx * tx + rvy * ty + mW[k] * dist;
          const double slip = (mDX[k] - wvx * h) * tx + (mDY[k] - wvy * h) * ty + mDTH[k] * dist;
          const ContactForce f = contact_force(wa.law, overlap, vn, vt, slip, s, h);
          const double cfx = -f.fn * nx + f.ft * tx, cfy = -f.fn * ny + f.ft * ty;
          Fx += cfx;
          Fy += cfy;
          T += dist * f.ft;
          mW_FRIC[qk] += f.friction_J;
          mE_DAMP[k] += f.damping_J;
          mE_WORK[k] += (cfx * wvx + cfy * wvy) * h;
          my_max_ratio = std::max(my_max_ratio, overlap / RAD[k]);
        }
        mWFX[k] = Fx;
        mWFY[k] = Fy;
        mWTQ[k] = T;
      }
    };
    // Before this thread moves any element: the earlier threads' tails, which read its
    // first records and write its first slots, and their deepest overlap.
    const auto wait_for_tails = [&](double& deepest) {
      for (int t = 0; t < me; ++t) {
        wait_for_value(handoff[static_cast<std::size_t>(t)].seq, seq);
        deepest = std::max(deepest, handoff[static_cast<std::size_t>(t)].excess);
      }
    };
    if (chunked) {
      // The pairs of blocks [b0, bt) in chunks of chunk_blocks blocks. A pair (i, j) has
      // i < j and the pairs are sorted by i, so once a chunk's pairs are in, every element
      // below the first i of the next block has all its pairs in (those that join it to an
      // earlier thread's elements come with that thread's hand-over): its walls and its
      // update follow at once, while its slots and records are still in this core's
      // caches, and no pair evaluated later reads it (they read elements from their own i
      // on). The tail's elements, whose pairs came first, are the last. Every element gets
      // the sums and the update it gets in one pass, so the same bits.
      std::int64_t k_done = k0, c_done = cand_lo;
      double deepest = excess, waited_s = 0, walls_s = 0, elements_s = 0;
      bool first = true;
      const auto finish_to = [&](std::int64_t k_end) {
        if (k_end <= k_done) return;
        const auto t_w = Clock::now();
        const std::int64_t c_end =
            std::lower_bound(cand + c_done, cand + cand_hi, static_cast<std::int32_t>(k_end)) - cand;
        walls_of(c_done, c_end);
        c_done = c_end;
        auto t_e = Clock::now();
        walls_s += std::chrono::duration<double>(t_e - t_w).count();
        if (first) {
          first = false;
          if (hand_over) wait_for_tails(deepest);
          // the slots of this thread's elements that thread 0's pairs wrote (in the World's
          // arrays: the stores are for two threads)
          if (own)
            for (const std::int32_t q : S->handed_slots) {
              const auto qs = static_cast<std::size_t>(q);
              S->sfx[qs] = sfx[qs], S->sfy[qs] = sfy[qs], S->st[qs] = st[qs];
            }
          const auto t_now = Clock::now();
          waited_s = std::chrono::duration<double>(t_now - t_e).count();
          t_e = t_now;
        }
        // a pair too deep stops the run: no element moves once one is seen
        if (deepest <= 0) element_update(ea, k_done, k_end, &my_maxd2, &my_runaway);
        k_done = k_end;
        elements_s += seconds_since(t_e);
      };
      for (std::int64_t b = b0; b < bt; b += chunk_blocks) {
        const std::int64_t b_end = std::min(b + chunk_blocks, bt);
        const double e = blocks(b, b_end);
        excess = std::max(excess, e);
        deepest = std::max(deepest, e);
        const std::int64_t p_end = b_end * kPairBlock;
        finish_to(p_end < P ? std::clamp<std::int64_t>(pi[p_end], k_done, k1) : k1);
      }
      finish_to(k1);
      tally[u].excess = excess;
      // the thread's time at work, its wait for the hand-over left out (rebalance_pairs)
      tally[u].busy_s = seconds_since(t_start) - waited_s;
      if (me == 0) chunk_walls_s = walls_s, chunk_elements_s = elements_s;
    } else {
      excess = std::max(excess, blocks(b0, bt));
      tally[u].excess = excess;
      if (me == 0) t_pairs_done = Clock::now();
      walls_of(cand_lo, cand_hi);
      const double busy_forces_s = seconds_since(t_start);
      if (me == 0) t_walls_done = Clock::now();
      // A pair too deep stops the run (the message names the pair as it is): a thread
      // whose pairs, or the tails handed to it, hold one does not move its elements.
      double deepest = excess;
      if (hand_over) {
        wait_for_tails(deepest);
      } else {
        sync();
        for (int t = 0; t < nthreads; ++t) deepest = std::max(deepest, tally[static_cast<std::size_t>(t)].excess);
      }
      if (me == 0) t_forces_done = Clock::now();
      const auto t_elements = Clock::now();
      if (deepest <= 0) {
        // this thread's elements (elem_start)
        if (fast_update) {
          // compression: the slot sums, walls, gravity and update in one pass
          // (engine/element_kernel.h)
          element_update(eargs, k0, k1, &my_maxd2, &my_runaway);
        } else {
          // settling or the shear box: the same sums and update, with the force-ratio check,
          // the extra damping and the top stress
          for (std::int64_t k = k0; k < k1; ++k) {
            double Fx = 0, Fy = 0, T = 0;
            for (std::int64_t q = 0; q < cols; ++q) {
              Fx += sfx[q * N + k];
              Fy += sfy[q * N + k];
              T += st[q * N + k];
            }
            if (WMASK[k] != 0) {
              Fx += WFX[k];
              Fy += WFY[k];
              T += WTQ[k];
            }
            // shear box: constant stress on the elements that reach above the top plate
            if (top_s > 0 && Y[k] + RAD[k] > top_h) {
              const double f_top = -top_s * 2.0 * RAD[k];
              Fy += f_top;
              E_WORK[k] += f_top * VY[k] * h;
            }
            Fy -= MASS[k] * g;
            if (check_settled) SCRATCH[k] = std::hypot(Fx, Fy) / (MASS[k] * g);
            // extra global damping while settling only (not part of the net force criterion);
            // skipped, with its division, when there is none
            if (gamma != 0) {
              Fx += -gamma * MASS[k] * VX[k];
              Fy += -gamma * MASS[k] * VY[k];
              T += -gamma * W[k] / INV_I[k];
            }
            FX[k] = Fx;
            FY[k] = Fy;
            TQ[k] = T;
          }
          // the update (engine/element_kernel.h, the same as compression's)
          element_integrate(eargs, k0, k1, &my_maxd2, &my_runaway);
        }
      }
      // the thread's time at work, its wait for the hand-over left out (rebalance_pairs)
      if (shared_split) tally[u].busy_s = busy_forces_s + seconds_since(t_elements);
    }
    tally[u].maxd2 = my_maxd2;
    tally[u].max_ratio = my_max_ratio;
    tally[u].runaway = my_runaway;
  };
  parallel_region(team > 1, region);
  for (int t = 0; t < ran_threads; ++t) {
    const ThreadTally& mine = tally[static_cast<std::size_t>(t)];
    pair_excess = std::max(pair_excess, mine.excess);
    maxd2 = std::max(maxd2, mine.maxd2);
    max_ratio = std::max(max_ratio, mine.max_ratio);
    runaway |= mine.runaway;
  }
  const auto t_end = Clock::now();
  // as thread 0 saw it: its pairs; its walls; the wait for the other threads' pairs and
  // walls (counted with the pairs); its elements
  const auto span = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  };
  if (chunk_walls_s >= 0) {
    // in chunks: the walls and the elements as timed, the rest (the pairs, the wait for
    // the hand-over and for the other threads) counted with the pairs
    profile.walls_s += chunk_walls_s;
    profile.integrate_s += chunk_elements_s;
    profile.pairs_s += span(t0, t_end) - chunk_walls_s - chunk_elements_s;
  } else {
    profile.pairs_s += span(t0, t_pairs_done) + span(t_walls_done, t_forces_done);
    profile.walls_s += span(t_pairs_done, t_walls_done);
    profile.integrate_s += span(t_forces_done, t_end);
  }
  rebalance_pairs();
  // a step that stops the run: its messages read the World's arrays
  if (!(pair_excess <= 0) || runaway || !(max_ratio <= wall_overlap_limit)) leave_stores();

  if (!(pair_excess <= 0)) {
    // find the worst pair for the message (rare path, serial)
    std::size_t worst = 0;
    double wr = -1;
    for (std::size_t p = 0; p < pairs.size(); ++p) {
      const auto a = static_cast<std::size_t>(pi[p]), b = static_cast<std::size_t>(pj[p]);
      const double ov = RAD[a] + RAD[b] - std::hypot(X[b] - X[a], Y[b] - Y[a]);
      const double rr = ov / std::min(RAD[a], RAD[b]);
      if (!(rr <= wr)) {
        wr = rr;
        worst = p;
      }
    }
    const auto a = static_cast<std::size_t>(pi[worst]), b = static_cast<std::size_t>(pj[worst]);
    char msg[1024];
    std::snprintf(msg, sizeof msg,
                  "overlap of elements %zu and %zu is %.3g of the radius (limit %.3g) at step %lld (t = %.4g s), "
                  "near x = %.1f m, y = %.1f m: %s",
                  a, b, wr, max_overlap_limit, static_cast<long long>(phase == Phase::Settling ? settle_steps : step),
                  time, X[a], Y[a], overlap_cause(*this, a).c_str());
    throw Unstable(msg);
  }
  max_disp_since_build = maxd2;
  if (runaway) {
    // the first element too fast (rare path, serial)
    std::size_t k = 0;
    while (k + 1 < n && VX[k] * VX[k] + VY[k] * VY[k] <= v2_limit) ++k;
    char msg[512];
    std::snprintf(msg, sizeof msg,
                  "element %zu moves at %.4g m/s (limit %.4g m/s, %s) at step %lld (t = %.4g s), near x = %.1f m, "
                  "y = %.1f m: the kinetic energy ran away; the time step is too large or the damping too small",
                  k, std::sqrt(VX[k] * VX[k] + VY[k] * VY[k]), speed_limit,
                  std::isfinite(VX[k] + VY[k]) ? "finite" : "not a number",
                  static_cast<long long>(phase == Phase::Settling ? settle_steps : step), time, X[k], Y[k]);
    throw Unstable(msg);
  }
  // Against a rigid wall the whole overlap is the element's own, and an element jammed in
  // the corner of the base and a rough backstop is pressed in by half its radius in
  // runs that are otherwise sound (classroom, mu_b >= 0.8): the limit for walls is the
  // point where the element is about to pass through the wall.
  if (!(max_ratio <= wall_overlap_limit)) {
    // an element pressed into a wall beyond the limit: find it for the message (rare)
    std::size_t worst = 0, worst_wall = 0;
    double wr = -1;
    const Foot ft = foot();
    for (std::size_t q = 0; q < walls.size(); ++q)
      for (std::size_t k = 0; k < n; ++k) {
        const WallGeometry gk = wall_contact(walls[q], ft, x[k], y[k], r[k]);
        const double rr = gk.touching ? (r[k] - gk.dist) / r[k] : 0.0;
        if (!(rr <= wr)) {
          wr = rr;
          worst = k;
          worst_wall = q;
        }
      }
    char msg[1024];
    std::snprintf(msg, sizeof msg,
                  "element %zu is pressed %.3g of its radius into wall %zu (limit %.3g) at step %lld (t = %.4g s), "
                  "near x = %.1f m, y = %.1f m: %s",
                  worst, wr, worst_wall, wall_overlap_limit,
                  static_cast<long long>(phase == Phase::Settling ? settle_steps : step), time, x[worst], y[worst],
                  overlap_cause(*this, worst).c_str());
    throw Unstable(msg);
  }
  if (check_settled) {
    double m = 0;
    for (std::size_t k = 0; k < n; ++k) m = std::max(m, SCRATCH[k]);
    last_max_force_ratio = m;
  }
  packed_fresh = eargs.packed != nullptr;  // every element's record written by its update
  drifted = eargs.drift_next;
}

Phase World::Impl::step_once(bool another_follows) {
  if (phase == Phase::Done) return phase;
  if (phase == Phase::Compressing && backstop_fraction > kMaxBackstopFraction) {
    char msg[400];
    std::snprintf(msg, sizeof msg,
                  "the backstop moves at %.4g m/s, %.2g of the speed 2R sqrt(kn/m) = %.4g m/s at which the pack "
                  "responds (at most %.2g for a quasi-static run): it strikes faster than the pack can get out of "
                  "the way (backstop.step_m)",
                  speed, backstop_fraction, response_speed(cfg), kMaxBackstopFraction);
    throw Unstable(msg);
  }
  const bool settling = phase == Phase::Settling;
  // walls at the time of this step's force evaluation
  auto t0 = Clock::now();
  if (verlet) {
    if (!drifted) drift();
    drifted = false;
    if (!settling) time += dt;
  }
  const double tau = backstop_time();
  wall_rate = time < ramp_s ? 0.5 * (1.0 - std::cos(std::numbers::pi * time / ramp_s)) : 1.0;
  for (auto& wa : walls) wa.pos = wa.pos0 + (settling ? 0.0 : wa.speed * tau);
  profile.integrate_s += seconds_since(t0);

  t0 = Clock::now();
  if (needs_rebuild()) {
    park_stores();  // the rebuild reads the positions and replaces the pairs' arrays
    rebuild();
  }
  profile.neighbour_s += seconds_since(t0);

  // pairs, walls and the update (timed inside)
  const bool check = settling && (settle_steps % std::max<std::int64_t>(1, cfg.settle.check_every) == 0);
  // Verlet: when another step of compression follows at once, this update makes its drift
  // too (one pass over the elements and one parallel region less per step, the same bits)
  forces_and_update(check, verlet && another_follows && !settling && step + 1 < total_steps);
  if (!verlet && !settling) time += dt;
  ++profile.steps;

  if (settling) {
    ++settle_steps;
    // Two stages: with the extra damping until the paper's criterion holds, then without
    // it until the criterion holds again (the drag alone would hold part of the weight:
    // a pack creeping down against it is not at rest).
    const std::int64_t min_free = 5 * std::max<std::int64_t>(1, cfg.settle.check_every);
    if (check && last_max_force_ratio < cfg.settle.force_ratio) {
      if (settle_free_since < 0 && settle_gamma > 0)
        settle_free_since = settle_steps;
      else if (settle_steps - std::max<std::int64_t>(settle_free_since, 0) >= min_free || settle_gamma == 0)
        begin_compression();
    } else if (settle_steps >= cfg.settle.max_steps) {
      char msg[256];
      std::snprintf(msg, sizeof msg,
                    "the pack did not settle in %lld steps (largest net force %.3g of the weight, criterion %.3g; "
                    "dt is %.3g of the %s integrator's stability limit)",
                    static_cast<long long>(settle_steps), last_max_force_ratio, cfg.settle.force_ratio,
                    dt / decm::stability_limit_s(cfg), cfg.time.integrator.c_str());
      throw Unstable(msg);
    }
  } else {
    ++step;
    if (step >= total_steps) phase = Phase::Done;
  }
  return phase;
}

// ---- World: the public face ------------------------------------------------------------

World::World(const Config& c) : impl_(std::make_unique<Impl>()) { impl_->init(c); }
World::World(const Config& c, const Pack& pack) : impl_(std::make_unique<Impl>()) { impl_->init(c, pack); }
World::World(std::unique_ptr<Impl> p) : impl_(std::move(p)) {}
World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

const Config& World::config() const { return impl_->cfg; }
Phase World::phase() const { return impl_->phase; }
std::size_t World::size() const { return impl_->n; }
double World::dt_s() const { return impl_->dt; }
double World::speed_m_s() const { return impl_->speed; }
double World::length0_m() const { return impl_->length0; }
double World::height0_m() const { return impl_->height0; }
double World::element_mass_kg() const {
  const double R = impl_->cfg.pack.radius_m;
  return impl_->cfg.pack.density_kg_m2 * std::numbers::pi * R * R;
}
double World::stability_limit_s() const { return decm::stability_limit_s(impl_->cfg); }
std::int64_t World::step_count() const { return impl_->step; }
std::int64_t World::settle_steps() const { return impl_->settle_steps; }
std::int64_t World::total_steps() const { return impl_->total_steps; }
double World::convergence_m() const { return impl_->convergence(); }
const StepProfile& World::profile() const { return impl_->profile; }
const std::vector<double>& World::x() const { return impl_->x; }
const std::vector<double>& World::y() const { return impl_->y; }
const std::vector<double>& World::radius() const { return impl_->r; }

Phase World::step() {
  impl_->packed_fresh = false;
  return impl_->step_once();
}

std::vector<double> World::time_pair_kernel(int threads, int reps, bool private_copies) {
  Impl& m = *impl_;
  threads = std::max(1, threads);
  const auto P = static_cast<std::int64_t>(m.pairs.size());
  const PairKernelArgs base = m.pair_kernel_args();
  using Doubles = std::vector<double, CacheLineAllocator<double>>;
  using Ints = std::vector<std::int32_t, CacheLineAllocator<std::int32_t>>;
  // the records from the current state, and the arrays the kernel writes, as copies
  Doubles packed;
  const bool pack = pair_kernel_reads_packed();
  if (pack) {
    packed.resize(static_cast<std::size_t>(kPackedStride) * m.n);
    pack_elements(base, packed.data(), 0, static_cast<std::int64_t>(m.n));
  }
  Doubles shear(m.pairs.shear.begin(), m.pairs.shear.end()), fric(m.pairs.size()), damp(m.pairs.size());
  Doubles sfx(m.pairs.sfx.size()), sfy(m.pairs.sfx.size()), st(m.pairs.sfx.size());
  // the arrays the kernel writes: its shear springs, tallies and force slots
  const auto writes_into = [](PairKernelArgs& a, Doubles& sh, Doubles& fr, Doubles& dm, Doubles& fx, Doubles& fy,
                              Doubles& t) {
    a.shear = sh.data(), a.friction_J = fr.data(), a.damping_J = dm.data();
    a.sfx = fx.data(), a.sfy = fy.data(), a.st = t.data();
  };
  PairKernelArgs shared = base;
  shared.packed = pack ? packed.data() : nullptr;
  writes_into(shared, shear, fric, damp, sfx, sfy, st);
  const std::int64_t blocks = (P + kPairBlock - 1) / kPairBlock;
  std::vector<double> ns(static_cast<std::size_t>(threads), 0.0);
#pragma omp parallel num_threads(threads)
  {
    const int me = omp_get_thread_num(), team = omp_get_num_threads();
    const std::int64_t p0 = std::min(P, blocks * me / team * kPairBlock);
    const std::int64_t p1 = std::min(P, blocks * (me + 1) / team * kPairBlock);
    // private copies: this thread's range of the pair arrays from 0, whole element and
    // slot arrays (the slots are indexed by element)
    Ints ci, cj, csi, csj;
    Doubles csh, cfr, cdm, cfx, cfy, cst, cpk, cr;
    PairKernelArgs a = shared;
    std::int64_t q0 = p0, q1 = p1;
    if (private_copies) {
      ci.assign(base.i + p0, base.i + p1);
      cj.assign(base.j + p0, base.j + p1);
      csi.assign(base.slot_i + p0, base.slot_i + p1);
      csj.assign(base.slot_j + p0, base.slot_j + p1);
      csh.assign(shear.begin() + p0, shear.begin() + p1);
      cfr.assign(static_cast<std::size_t>(p1 - p0), 0.0);
      cdm.assign(static_cast<std::size_t>(p1 - p0), 0.0);
      for (Doubles* v : {&cfx, &cfy, &cst}) v->assign(sfx.size(), 0.0);
      cpk.assign(packed.begin(), packed.end());
      cr.assign(m.r.begin(), m.r.end());
      a.i = ci.data(), a.j = cj.data(), a.slot_i = csi.data(), a.slot_j = csj.data();
      writes_into(a, csh, cfr, cdm, cfx, cfy, cst);
      a.packed = pack ? cpk.data() : nullptr;
      a.r = cr.data();
      q0 = 0;
      q1 = p1 - p0;
    }
    const auto pass = [&] {
      for (std::int64_t b = q0; b < q1; b += kPairBlock) pair_forces(a, b, std::min(q1, b + kPairBlock));
    };
    for (int k = 0; k < std::max(3, reps / 10); ++k) pass();  // into the caches
#pragma omp barrier
    const auto t0 = Clock::now();
    for (int k = 0; k < reps; ++k) pass();
    const double s = seconds_since(t0);
    ns[static_cast<std::size_t>(me)] = q1 > q0 ? 1e9 * s / reps / static_cast<double>(q1 - q0) : 0.0;
  }
  return ns;
}

std::int64_t World::run(std::int64_t steps) { return run_steps(steps, false); }
std::int64_t World::settle(std::int64_t steps) { return run_steps(steps, true); }

std::int64_t World::run_steps(std::int64_t steps, bool settling_only) {
  impl_->packed_fresh = false;
  std::int64_t done = 0;
  const auto going = [&] {
    return done < steps && impl_->phase != Phase::Done && (!settling_only || impl_->phase == Phase::Settling);
  };
  const auto loop = [&] {
    while (going()) {
      impl_->step_once(done + 1 < steps);
      ++done;
    }
  };
  // the steps' parallel phases on one team (engine/team.h), not a region each; there the
  // threads may step in stores of their own (World::Impl::stores), copied back at the end
  const int threads = omp_get_max_threads();
  if (threads > 1 && steps > 1 && !omp_in_parallel()) {
    host_team(threads, [&] {
      // the stores copied back however the loop ends (an error's message reads the arrays)
      struct StoresWithin {
        Impl& w;
        ~StoresWithin() {
          w.leave_stores();
          w.stores_allowed = false;
        }
      } within{*impl_};
      impl_->stores_allowed = steps >= World::kOwnStoresMinRun;
      loop();
    });
  } else {
    loop();
  }
  return done;
}

Metrics World::metrics() const { return impl_->metrics(); }

double World::Impl::measure_interval() const {
  return cfg.output.measure_interval_m > 0 ? cfg.output.measure_interval_m : 4.0 * cfg.output.metrics_every_m;
}
const MeasureTracker::Reference* World::Impl::measure_reference() const {
  return phase == Phase::Settling ? nullptr : measure.reference(step, convergence(), measure_interval());
}
void World::keep_measure_reference() {
  Impl& s = *impl_;
  if (s.phase != Phase::Settling) s.measure.keep(s.step, s.convergence(), s.x, s.y, s.measure_interval());
}
const MeasureTracker::Reference* World::measure_reference() const { return impl_->measure_reference(); }
double World::measure_interval_m() const { return impl_->measure_interval(); }

std::shared_ptr<Frame> World::make_frame() const {
  const Impl& s = *impl_;
  auto f = std::make_shared<Frame>();
  f->title = s.cfg.name;
  f->mu_e = s.cfg.material.mu;
  f->mu_b = s.cfg.base.mu;
  f->step = s.step;
  f->time_s = s.time;
  f->convergence_m = s.convergence();
  f->length0_m = s.length0;
  f->height0_m = s.height0;
  f->settling = s.phase == Phase::Settling;
  f->backstop_x_m = s.length0;
  const double top = s.height0 * 1.5 + 4.0 * s.cfg.pack.radius_m;
  for (const auto& wa : s.walls) {
    WallDraw d;
    d.kind = wa.kind;
    if (wa.vertical) {
      d.x0 = d.x1 = static_cast<float>(wa.pos);
      d.y0 = static_cast<float>(std::max(wa.lo, 0.0));
      d.y1 = static_cast<float>(std::min(wa.hi, top));
      if (wa.kind == WallDraw::Backstop || wa.kind == WallDraw::UpperWall) f->backstop_x_m = wa.pos;
    } else {
      d.y0 = d.y1 = static_cast<float>(wa.pos);
      d.x0 = static_cast<float>(std::max(wa.lo, 0.0));
      d.x1 = static_cast<float>(std::min(wa.hi, s.length0));
    }
    f->walls.push_back(d);
  }
  if (const Foot ft = s.foot(); ft.radius > 0) {
    // the rounded foot as a polyline; the backstop's plane starts above it
    for (auto& d : f->walls)
      if (d.kind == WallDraw::Backstop) d.y0 = static_cast<float>(ft.radius);
    constexpr int kSegments = 5;
    for (int i = 0; i < kSegments; ++i) {
      const double a0 = -0.5 * std::numbers::pi * (1.0 - double(i) / kSegments);
      const double a1 = -0.5 * std::numbers::pi * (1.0 - double(i + 1) / kSegments);
      WallDraw d;
      d.kind = WallDraw::Fixed;
      d.x0 = static_cast<float>(ft.x + ft.radius * std::cos(a0));
      d.y0 = static_cast<float>(ft.radius + ft.radius * std::sin(a0));
      d.x1 = static_cast<float>(ft.x + ft.radius * std::cos(a1));
      d.y1 = static_cast<float>(ft.radius + ft.radius * std::sin(a1));
      f->walls.push_back(d);
    }
  }
  if (s.top_stress > 0) {
    WallDraw d;
    d.kind = WallDraw::TopPlate;
    d.x0 = 0;
    d.x1 = static_cast<float>(s.length0);
    d.y0 = d.y1 = static_cast<float>(s.top_y);
    f->walls.push_back(d);
  }
  const std::size_t n = s.n;
  f->x.resize(n);
  f->y.resize(n);
  f->r.resize(n);
  f->theta.resize(n);
  f->x0.resize(n);
  f->y0.resize(n);
  f->speed.resize(n);
  f->force.resize(n);
  f->layer = s.layer;
  // On the OpenMP threads (a frame is made at every stage of a run). The force on an
  // element is summed over its pairs in pair order (its incidence range lists them so),
  // as the serial loop over the pairs did: the same bits for any thread count.
  const std::size_t np = s.pairs.size();
  thread_local std::vector<float> pair_force;  // |force| of each pair [N]
  pair_force.resize(np);
  float* pf = pair_force.data();
  const auto snp = static_cast<std::int64_t>(np), sn = static_cast<std::int64_t>(n);
  // (no incidence before the first neighbour-list build: then there are no pairs either)
  const bool have_incidence = s.pairs.inc_start.size() == n + 1 && s.pairs.inc.size() == 2 * np;
  const Foot foot = s.foot();
#pragma omp parallel if (n >= 1024)
  {
#pragma omp for schedule(static)
    for (std::int64_t p = 0; p < snp; ++p)
      pf[p] = static_cast<float>(
          std::hypot(s.pairs.fx(static_cast<std::size_t>(p)), s.pairs.fy(static_cast<std::size_t>(p))));
#pragma omp for schedule(static)
    for (std::int64_t sk = 0; sk < sn; ++sk) {
      const auto k = static_cast<std::size_t>(sk);
      f->x[k] = static_cast<float>(s.x[k]);
      f->y[k] = static_cast<float>(s.y[k]);
      f->r[k] = static_cast<float>(s.r[k]);
      f->theta[k] = static_cast<float>(s.th[k]);
      f->x0[k] = static_cast<float>(s.x0[k]);
      f->y0[k] = static_cast<float>(s.y0[k]);
      f->speed[k] = static_cast<float>(std::hypot(s.vx[k], s.vy[k]));
      float sum = 0.0f;
      if (have_incidence)
        for (auto e = s.pairs.inc_start[k]; e < s.pairs.inc_start[k + 1]; ++e)
          sum += pf[s.pairs.inc[static_cast<std::size_t>(e)] >> 1];
      // and each wall's contact (its spring's force): in a jammed corner the two walls'
      // forces cancel, and their sum says how hard the element is squeezed
      if (k < s.wall_mask.size() && s.wall_mask[k] != 0)
        for (std::size_t q = 0; q < s.walls.size(); ++q)
          if (const WallGeometry g = wall_contact(s.walls[q], foot, s.x[k], s.y[k], s.r[k]); g.touching)
            sum += static_cast<float>(std::hypot(s.walls[q].law.kn * (s.r[k] - g.dist), s.wall_shear[q * n + k]));
      f->force[k] = sum;
    }
  }
  return f;
}

std::vector<World::ContactInfo> World::contacts_of(std::size_t e) const {
  const Impl& s = *impl_;
  std::vector<ContactInfo> out;
  if (e >= s.n) return out;
  for (auto q = s.pairs.inc_start[e]; q < s.pairs.inc_start[e + 1]; ++q) {
    const auto p = static_cast<std::size_t>(s.pairs.inc[static_cast<std::size_t>(q)] >> 1);
    const bool is_j = s.pairs.inc[static_cast<std::size_t>(q)] & 1;
    const auto other = is_j ? s.pairs.i[p] : s.pairs.j[p];
    const double fxp = s.pairs.fx(p), fyp = s.pairs.fy(p);
    if (fxp == 0.0 && fyp == 0.0) continue;
    const auto a = static_cast<std::size_t>(s.pairs.i[p]), b = static_cast<std::size_t>(s.pairs.j[p]);
    const double ex = s.x[b] - s.x[a], ey = s.y[b] - s.y[a], d = std::hypot(ex, ey);
    const double nx = ex / d, ny = ey / d;
    out.push_back({other, -(fxp * nx + fyp * ny), -fxp * ny + fyp * nx});
  }
  const Foot ft = s.foot();
  for (std::size_t q = 0; q < s.walls.size(); ++q) {
    const WallGeometry g = wall_contact(s.walls[q], ft, s.x[e], s.y[e], s.r[e]);
    if (g.touching)
      out.push_back(
          {-1 - static_cast<std::int32_t>(q), s.walls[q].law.kn * (s.r[e] - g.dist), s.wall_shear[q * s.n + e]});
  }
  return out;
}

}  // namespace decm
