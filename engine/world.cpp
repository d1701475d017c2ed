// World: one step of the paper's Appendix A, and the World's public face.
//
// A step, in order (step_once): velocity Verlet's first half kick and drift; the walls
// moved to this step's time; the neighbour list rebuilt when an element or a wall has
// moved half its skin; the pair forces (A1-A6: the overlap, the normal force, the shear
// increment capped by Coulomb's law, into each pair's slots); the wall forces (the same
// law against each wall); then each element's forces summed with gravity and the
// scene's force terms, and its update (A7-A13, or Verlet's second half kick); the checks
// (a contact too deep, an element running away); the phase after it (settled? done?).
//
// The parallel phases run on the World's scheduler (engine/parallel/scheduler.h): each
// thread writes only its own pairs' slots, its own wall candidates and its own elements,
// and every sum has a fixed order (an element's slots in column order, reductions by
// max), so any thread count gives the same bits.
#include "engine/world.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "engine/checks.h"
#include "engine/integrate.h"
#include "engine/packing.h"
#include "engine/pair_kernel.h"
#include "engine/wall_forces.h"
#include "engine/world_impl.h"

namespace decm {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}
constexpr double kInf = std::numeric_limits<double>::infinity();

// Adds the time from its construction to its destruction to a phase's total [s].
class PhaseTimer {
 public:
  explicit PhaseTimer(double& total_s) : total_(total_s), t0_(Clock::now()) {}
  ~PhaseTimer() { total_ += seconds_between(t0_, Clock::now()); }
  PhaseTimer(const PhaseTimer&) = delete;
  PhaseTimer& operator=(const PhaseTimer&) = delete;

 private:
  double& total_;
  Clock::time_point t0_;
};
}  // namespace

// One step. World::step and World::run both come here, one step at a time.
Phase World::Impl::step_once() {
  if (phase == Phase::Done) return phase;
  if (phase == Phase::Compressing) check_backstop_speed(*this);
  const bool settling = phase == Phase::Settling;
  {
    const PhaseTimer timer(profile.integrate_s);
    if (verlet) {
      drift();  // velocity Verlet: v += dt/2 F/m, x += v dt
      if (!settling) time += dt;
    }
    move_walls(settling);  // where they are at this step's force evaluation
  }
  {
    const PhaseTimer timer(profile.neighbour_s);
    if (needs_rebuild()) rebuild();
  }
  // settling's criterion is taken on the net forces of every check_every-th step
  const bool check = settling && settle_steps % std::max<std::int64_t>(1, cfg.settle.check_every) == 0;
  forces_and_update(check);  // pair forces, wall forces, the sum and the update; timed inside
  if (!verlet && !settling) time += dt;
  ++profile.steps;
  settle_or_advance(check);
  return phase;
}

void World::Impl::drift() {
  const IntegrateArgs a = integrate_args(false);
  const IntegratePath path = integrate_path();
  tally.resize(std::max<std::size_t>(tally.size(), static_cast<std::size_t>(sched.threads())));
  int team = 1;
  sched.run_even(static_cast<std::int64_t>(n), [&](int t, int nt, Range e) {
    if (t == 0) team = nt;
    double m = max_disp_since_build;
    integrate_drift(path, a, e.begin, e.end, &m);
    tally[static_cast<std::size_t>(t)].maxd2 = m;
  });
  // the largest of the maxima: the same number in any order (squares, never -0)
  for (int t = 0; t < team; ++t)
    max_disp_since_build = std::max(max_disp_since_build, tally[static_cast<std::size_t>(t)].maxd2);
  packed_fresh = a.records != nullptr;
}

void World::Impl::move_walls(bool settling) {
  const double tau = backstop_time();
  wall_rate = time < ramp_s ? 0.5 * (1.0 - std::cos(std::numbers::pi * time / ramp_s)) : 1.0;
  for (auto& wa : walls) wa.pos = wa.pos0 + (settling ? 0.0 : wa.speed * tau);
}

bool World::Impl::needs_rebuild() const {
  // an element or a wall has moved more than half the skin since the last build
  if (max_disp_since_build > 0.25 * skin * skin) return true;
  for (std::size_t q = 0; q < walls.size(); ++q)
    if (std::abs(walls[q].pos - wall_pos_ref[q]) > 0.5 * skin) return true;
  return false;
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

IntegratePath World::Impl::integrate_path() const {
  // the pair kernel's path names the instruction set; any vector path implies AVX2
  return std::string(pair_kernel_name()) != "generic" ? IntegratePath::Avx2 : IntegratePath::Portable;
}

IntegrateArgs World::Impl::integrate_args(bool check_settled) {
  IntegrateArgs a{};
  a.sfx = pairs.sfx.data();
  a.sfy = pairs.sfy.data();
  a.st = pairs.st.data();
  a.slot_cols = pairs.slot_cols;
  a.rows = static_cast<std::int64_t>(n);
  a.wall_mask = wall_mask.data();
  a.wfx = wall_fx.data();
  a.wfy = wall_fy.data();
  a.wtq = wall_tq.data();
  a.mass = mass.data();
  a.inv_m = inv_m.data();
  a.inv_i = inv_i.data();
  a.r = r.data();
  a.x_ref = pairs.x_ref.data();
  a.y_ref = pairs.y_ref.data();
  a.x = x.data();
  a.y = y.data();
  a.th = th.data();
  a.vx = vx.data();
  a.vy = vy.data();
  a.w = w.data();
  a.dx = dx.data();
  a.dy = dy.data();
  a.dth = dth.data();
  a.fx = fx.data();
  a.fy = fy.data();
  a.tq = tq.data();
  // the records the next pair phase reads, when the kernel path reads them: the paper's
  // update and the drift write them (Verlet's kick does not, and its drift follows)
  if (pair_kernel_reads_packed()) {
    packed.resize(static_cast<std::size_t>(kPackedStride) * n);
    a.records = packed.data();
  }
  a.g = cfg.time.gravity_m_s2;
  a.dt = dt;
  a.v2_limit = speed_limit * speed_limit;
  a.verlet = verlet;
  a.top_stress_Pa = top_stress;
  a.top_y_m = top_y;
  a.work_J = elem_work_J.data();
  a.drag_per_s = phase == Phase::Settling && settle_free_since < 0 ? settle_gamma : 0.0;
  a.force_ratio = check_settled ? scratch.data() : nullptr;
  return a;
}

void World::Impl::forces_and_update(bool check_settled) {
  // this step's arguments of the three phases
  PairKernelArgs pk = pair_kernel_args();
  const bool pack = pair_kernel_reads_packed();
  if (pack) packed.resize(static_cast<std::size_t>(kPackedStride) * n);
  pk.packed = pack ? packed.data() : nullptr;
  const bool repack = pack && !packed_fresh;  // the records unless the last update or the drift wrote them
  IntegrateArgs ia = integrate_args(check_settled);
  if (verlet) ia.records = nullptr;  // Verlet's kick leaves them stale
  const IntegratePath path = integrate_path();
  WallForceArgs wa{};
  wa.candidates = wall_cand.data();
  wa.mask = wall_mask.data();
  wa.walls = walls.data();
  wa.n_walls = walls.size();
  wa.foot = foot();  // (after this step's walls were placed)
  wa.n = static_cast<std::int64_t>(n);
  wa.x = x.data(), wa.y = y.data(), wa.vx = vx.data(), wa.vy = vy.data(), wa.w = w.data();
  wa.dx = dx.data(), wa.dy = dy.data(), wa.dth = dth.data(), wa.r = r.data();
  wa.shear = wall_shear.data();
  wa.friction_J = wall_friction_J.data();
  wa.damping_J = elem_damping_J.data();
  wa.work_J = elem_work_J.data();
  wa.fx = wall_fx.data(), wa.fy = wall_fy.data(), wa.tq = wall_tq.data();
  wa.rate = wall_rate;
  wa.settling = phase == Phase::Settling;
  wa.dt = dt;
  wa.ks_inv = cfg.material.ks_N_m > 0 ? 1.0 / cfg.material.ks_N_m : 0.0;

  sched.split(pairs.i.data(), static_cast<std::int64_t>(pairs.size()), static_cast<std::int64_t>(n), wall_cand.data(),
              static_cast<std::int64_t>(wall_cand.size()));
  const Partition& part = sched.partition();
  const int team = part.threads();
  tally.assign(static_cast<std::size_t>(team), ThreadTally{});
  Clock::time_point t_start{}, t_pairs{}, t_walls{}, t_wait{}, t_end{};
  sched.run([&](int t, int) {
    ThreadTally& mine = tally[static_cast<std::size_t>(t)];
    const Range elements = part.elements(t), my_pairs = part.pairs(t), cand = part.candidates(t);
    const auto t0 = Clock::now();
    if (repack) {
      pack_elements(pk, packed.data(), elements.begin, elements.end);
      sched.barrier();  // every pair may read any element's record
    }
    // pair forces, in blocks of kernel calls
    double excess = -kInf;
    for (std::int64_t p = my_pairs.begin; p < my_pairs.end; p += Partition::kBlock)
      excess = std::max(excess, pair_forces(pk, p, std::min(my_pairs.end, p + Partition::kBlock)));
    mine.excess = excess;
    const auto t1 = Clock::now();
    // wall forces (they read no pair's slots: before the wait)
    mine.max_ratio = wall_forces(wa, cand.begin, cand.end);
    const auto t2 = Clock::now();
    sched.barrier();  // every slot written before any element sums its slots
    const auto t3 = Clock::now();
    // a contact too deep stops the run: no element moves once one is seen
    double deepest = -kInf;
    for (const ThreadTally& other : tally) deepest = std::max(deepest, other.excess);
    mine.maxd2 = max_disp_since_build;
    if (deepest <= 0) integrate_update(path, ia, elements.begin, elements.end, &mine.maxd2, &mine.runaway);
    const auto t4 = Clock::now();
    mine.busy_s = seconds_between(t0, t2) + seconds_between(t3, t4);
    if (t == 0) t_start = t0, t_pairs = t1, t_walls = t2, t_wait = t3, t_end = t4;
  });
  // the phases as thread 0 saw them; its wait for the other threads counts with the pairs
  profile.pairs_s += seconds_between(t_start, t_pairs) + seconds_between(t_walls, t_wait);
  profile.walls_s += seconds_between(t_pairs, t_walls);
  profile.integrate_s += seconds_between(t_wait, t_end);
  double excess = -kInf, max_ratio = 0;
  int runaway = 0;
  busy_s.resize(static_cast<std::size_t>(team));
  for (int t = 0; t < team; ++t) {
    const ThreadTally& mine = tally[static_cast<std::size_t>(t)];
    excess = std::max(excess, mine.excess);
    max_disp_since_build = std::max(max_disp_since_build, mine.maxd2);
    max_ratio = std::max(max_ratio, mine.max_ratio);
    runaway |= mine.runaway;
    busy_s[static_cast<std::size_t>(t)] = mine.busy_s;
  }
  sched.rebalance(busy_s);

  // the checks: a pair too deep, an element running away, an element pressed through a
  // wall (against a rigid wall the whole overlap is the element's own, and an element
  // jammed in the corner of the base and a rough backstop is pressed in by half its
  // radius in runs that are otherwise sound: the limit is where it is about to pass
  // through the wall)
  if (!(excess <= 0)) throw_pair_too_deep(*this);
  if (runaway) throw_runaway(*this);
  if (!(max_ratio <= wall_overlap_limit)) throw_wall_too_deep(*this);
  if (check_settled) {
    double m = 0;
    for (std::size_t k = 0; k < n; ++k) m = std::max(m, scratch[k]);
    last_max_force_ratio = m;
  }
  packed_fresh = ia.records != nullptr;  // every element's record written by its update
}

void World::Impl::settle_or_advance(bool checked) {
  if (phase == Phase::Settling) {
    ++settle_steps;
    // Two stages: with the extra damping until the paper's criterion holds, then without
    // it until the criterion holds again (the drag alone would hold part of the weight:
    // a pack creeping down against it is not at rest).
    const std::int64_t min_free = 5 * std::max<std::int64_t>(1, cfg.settle.check_every);
    if (checked && last_max_force_ratio < cfg.settle.force_ratio) {
      if (settle_free_since < 0 && settle_gamma > 0)
        settle_free_since = settle_steps;
      else if (settle_steps - std::max<std::int64_t>(settle_free_since, 0) >= min_free || settle_gamma == 0)
        begin_compression();
    } else if (settle_steps >= cfg.settle.max_steps) {
      throw_not_settled(*this);
    }
  } else {
    ++step;
    if (step >= total_steps) phase = Phase::Done;
  }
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
  impl_->sched.host([&] { impl_->step_once(); });
  return impl_->phase;
}

std::int64_t World::run(std::int64_t steps) { return run_steps(steps, false); }
std::int64_t World::settle(std::int64_t steps) { return run_steps(steps, true); }

std::int64_t World::run_steps(std::int64_t steps, bool settling_only) {
  Impl& w = *impl_;
  w.packed_fresh = false;
  std::int64_t done = 0;
  // the steps on one team (engine/parallel/scheduler.h), not a region each
  w.sched.host([&] {
    while (done < steps && w.phase != Phase::Done && (!settling_only || w.phase == Phase::Settling)) {
      w.step_once();
      ++done;
    }
  });
  return done;
}

Metrics World::metrics() const { return impl_->metrics(); }

void World::keep_measure_reference() {
  Impl& s = *impl_;
  if (s.phase != Phase::Settling) s.measure.keep(s.step, s.convergence(), s.x, s.y, s.measure_interval());
}
const MeasureTracker::Reference* World::measure_reference() const { return impl_->measure_reference(); }
double World::measure_interval_m() const { return impl_->measure_interval(); }

}  // namespace decm
