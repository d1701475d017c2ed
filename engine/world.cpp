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
// max), so any thread count gives the same bits. Within the forces phase each thread
// takes its pairs in chunks and sums and updates the elements a chunk completes, while
// their slots are in its cache (forces_of_thread); the result is that of one pass of
// each phase after the other.
#include "engine/world.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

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
// Pairs per chunk of the forces phase: a chunk's elements are summed and updated while
// their slots are in the core's cache (sixteen kernel calls, about 1,400 elements).
constexpr std::int64_t kChunk = 16 * Partition::kBlock;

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
  if (clock.phase == Phase::Done) return clock.phase;
  if (clock.phase == Phase::Compressing) check_backstop_speed(*this);
  const bool settling = clock.phase == Phase::Settling;
  {
    const PhaseTimer timer(profile.integrate_s);
    if (verlet) {
      drift();  // velocity Verlet: v += dt/2 F/m, x += v dt
      if (!settling) clock.time += clock.dt;
    }
    move_walls(settling);  // where they are at this step's force evaluation
  }
  {
    const PhaseTimer timer(profile.neighbour_s);
    if (needs_rebuild()) rebuild();
  }
  // settling's criterion is taken on the net forces of every check_every-th step
  const bool check = settling && settle.steps % std::max<std::int64_t>(1, cfg.settle.check_every) == 0;
  forces_and_update(check);  // pair forces, wall forces, the sum and the update; timed inside
  if (!verlet && !settling) clock.time += clock.dt;
  ++profile.steps;
  settle_or_advance(check);
  return clock.phase;
}

void World::Impl::drift() {
  const IntegrateArgs a = integrate_args(false);
  const IntegratePath path = integrate_path();
  tally.resize(std::max<std::size_t>(tally.size(), static_cast<std::size_t>(sched.threads())));
  int team = 1;
  double& maxd2 = contacts.max_disp2_since_build;
  // each thread its elements of the last step's split (their forces are in its caches)
  const Partition& part = sched.partition();
  const bool last_split = part.threads() == sched.team();
  const auto n = static_cast<std::int64_t>(particles.n);
  sched.run([&](int t, int nt) {
    if (t == 0) team = nt;
    const Range e = last_split ? part.elements(t) : Range{n * t / nt, n * (t + 1) / nt};
    double m = maxd2;
    integrate_drift(path, a, e.begin, e.end, &m);
    tally[static_cast<std::size_t>(t)].maxd2 = m;
  });
  // the largest of the maxima: the same number in any order (squares, never -0)
  for (int t = 0; t < team; ++t) maxd2 = std::max(maxd2, tally[static_cast<std::size_t>(t)].maxd2);
  contacts.packed_fresh = a.records != nullptr;
}

void World::Impl::move_walls(bool settling) {
  walls.rate = clock.wall_rate();
  walls.move(clock.backstop_time(), settling);
}

bool World::Impl::needs_rebuild() const {
  // an element or a wall has moved more than half the skin since the last build
  return contacts.moved_half_skin() || walls.moved_half_skin(contacts.skin);
}

namespace {
PairKernelArgs pair_kernel_args_of(const Particles& e, ContactTable& c, double dt, double limit) {
  NeighbourList& pairs = c.pairs;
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
  a.x = e.x.data();
  a.y = e.y.data();
  a.vx = e.vx.data();
  a.vy = e.vy.data();
  a.w = e.w.data();
  a.dx = e.dx.data();
  a.dy = e.dy.data();
  a.dth = e.dth.data();
  a.r = e.r.data();
  a.packed = nullptr;
  a.law = c.law;
  a.ks_inv = c.law.ks > 0 ? 1.0 / c.law.ks : 0.0;
  a.dt = dt;
  a.limit = limit;
  return a;
}

// The element phase's arguments: each element's slots and wall forces summed, its
// update written back into the particles (and the records, when the kernel reads them).
IntegrateArgs integrate_args_of(Particles& e, ContactTable& c, Walls& wl) {
  const NeighbourList& pairs = c.pairs;
  IntegrateArgs a{};
  a.sfx = pairs.sfx.data();
  a.sfy = pairs.sfy.data();
  a.st = pairs.st.data();
  a.slot_cols = pairs.slot_cols;
  a.rows = static_cast<std::int64_t>(e.n);
  a.wall_mask = wl.mask.data();
  a.wfx = wl.fx.data();
  a.wfy = wl.fy.data();
  a.wtq = wl.tq.data();
  a.mass = e.mass.data();
  a.inv_m = e.inv_m.data();
  a.inv_i = e.inv_i.data();
  a.r = e.r.data();
  a.x_ref = pairs.x_ref.data();
  a.y_ref = pairs.y_ref.data();
  a.x = e.x.data();
  a.y = e.y.data();
  a.th = e.th.data();
  a.vx = e.vx.data();
  a.vy = e.vy.data();
  a.w = e.w.data();
  a.dx = e.dx.data();
  a.dy = e.dy.data();
  a.dth = e.dth.data();
  a.fx = e.fx.data();
  a.fy = e.fy.data();
  a.tq = e.tq.data();
  // the records the next pair phase reads, when the kernel path reads them: the paper's
  // update and the drift write them (Verlet's kick does not, and its drift follows)
  if (pair_kernel_reads_packed()) {
    c.packed.resize(static_cast<std::size_t>(kPackedStride) * e.n);
    a.records = c.packed.data();
  }
  return a;
}
}  // namespace

PairKernelArgs World::Impl::pair_kernel_args() {
  return pair_kernel_args_of(particles, contacts, clock.dt, limits.max_overlap);
}

IntegratePath World::Impl::integrate_path() const {
  // the pair kernel's path names the instruction set; any vector path implies AVX2
  return std::string(pair_kernel_name()) != "generic" ? IntegratePath::Avx2 : IntegratePath::Portable;
}

IntegrateArgs World::Impl::integrate_args(bool check_settled) {
  IntegrateArgs a = integrate_args_of(particles, contacts, walls);
  a.g = cfg.time.gravity_m_s2;
  a.dt = clock.dt;
  a.v2_limit = limits.speed_m_s * limits.speed_m_s;
  a.verlet = verlet;
  a.top_stress_Pa = walls.top_stress_Pa;
  a.top_y_m = walls.top_y_m;
  a.work_J = energy.work_J.data();
  a.drag_per_s = settle.drag_per_s(clock.phase == Phase::Settling);
  a.force_ratio = check_settled ? settle.force_ratio.data() : nullptr;
  return a;
}

namespace {
// This step's arguments of the forces phase, one for all its threads.
struct ForcesStep {
  PairKernelArgs pk;
  IntegrateArgs ia;
  WallForceArgs wa;
  IntegratePath path;
  const Partition* part;
  const NeighbourList* pairs;
  const std::int32_t* cand;  // the wall candidates, in element order
  double* records;           // the pair kernel's records (pk.packed), or null
  bool repack;               // the records copied from the arrays first
  double max_disp2;          // since the last build, before this step's update [m2]
};

// One thread's share of the forces phase: its pairs in chunks, and after each chunk the
// wall forces and the update of the elements the chunk completed (a pair (i, j) has
// i < j, and the pairs are sorted by i: once the pairs up to the next pair's i are in,
// every element below it has all its slots). Elements from `shared` on get slots from
// this thread's pairs only, and no other thread's pair reads them: they are updated at
// once, while their slots are still in this core's cache. Those below `shared` may get
// slots from the earlier threads' pairs, and those pairs read their records: they wait
// for the barrier. The same sums in the same order as one pass after all the pairs.
void forces_of_thread(const ForcesStep& s, Scheduler& sched, World::Impl::ThreadTally& mine,
                      const std::vector<World::Impl::ThreadTally>& tally, int t) {
  const Partition& part = *s.part;
  const Range elements = part.elements(t), my_pairs = part.pairs(t), cand = part.candidates(t);
  const auto t0 = Clock::now();
  if (s.repack) {
    pack_elements(s.pk, s.records, elements.begin, elements.end);
    sched.barrier();  // every pair may read any element's record
  }
  const std::int64_t first_block = (my_pairs.begin + Partition::kBlock - 1) / Partition::kBlock;
  const std::int64_t shared =
      t == 0 ? elements.begin
             : std::clamp<std::int64_t>(s.pairs->block_reach[static_cast<std::size_t>(first_block)], elements.begin,
                                        elements.end);
  double excess = -kInf, max_ratio = 0;
  mine.pairs_s = seconds_between(t0, Clock::now());
  mine.maxd2 = s.max_disp2;
  std::int64_t k_done = elements.begin, c_done = cand.begin;
  // the wall forces of elements [k_done, k_end), and the update of those from `shared` on
  const auto finish_to = [&](std::int64_t k_end) {
    const auto a = Clock::now();
    const std::int64_t c_end =
        std::lower_bound(s.cand + c_done, s.cand + cand.end, static_cast<std::int32_t>(k_end)) - s.cand;
    max_ratio = std::max(max_ratio, wall_forces(s.wa, c_done, c_end));
    c_done = c_end;
    const auto b = Clock::now();
    // a contact too deep stops the run after this step: no more elements move on this
    // thread once it has seen one
    if (excess <= 0) integrate_update(s.path, s.ia, std::max(k_done, shared), k_end, &mine.maxd2, &mine.runaway);
    k_done = std::max(k_done, k_end);
    mine.walls_s += seconds_between(a, b);
    mine.update_s += seconds_between(b, Clock::now());
  };
  const std::int32_t* const pair_i = s.pairs->i.data();
  for (std::int64_t p = my_pairs.begin; p < my_pairs.end; p += kChunk) {
    const auto a = Clock::now();
    const std::int64_t pe = std::min(my_pairs.end, p + kChunk);
    for (std::int64_t q = p; q < pe; q += Partition::kBlock)
      excess = std::max(excess, pair_forces(s.pk, q, std::min(pe, q + Partition::kBlock)));
    mine.pairs_s += seconds_between(a, Clock::now());
    finish_to(pe < my_pairs.end ? std::min<std::int64_t>(pair_i[pe], elements.end) : elements.end);
  }
  finish_to(elements.end);
  mine.excess = excess;
  mine.max_ratio = max_ratio;
  const auto t2 = Clock::now();
  sched.barrier();  // every slot written and every record read before the elements below `shared` move
  const auto t3 = Clock::now();
  double deepest = -kInf;
  for (const World::Impl::ThreadTally& other : tally) deepest = std::max(deepest, other.excess);
  if (deepest <= 0) integrate_update(s.path, s.ia, elements.begin, shared, &mine.maxd2, &mine.runaway);
  const auto t4 = Clock::now();
  mine.update_s += seconds_between(t3, t4);
  mine.wait_s = seconds_between(t2, t3);
  mine.busy_s = seconds_between(t0, t2) + seconds_between(t3, t4);
}
}  // namespace

void World::Impl::forces_and_update(bool check_settled) {
  // this step's arguments of the three phases
  ForcesStep s{};
  s.pk = pair_kernel_args();
  const bool pack = pair_kernel_reads_packed();
  if (pack) contacts.packed.resize(static_cast<std::size_t>(kPackedStride) * particles.n);
  s.records = pack ? contacts.packed.data() : nullptr;
  s.pk.packed = s.records;
  s.repack = pack && !contacts.packed_fresh;  // the records unless the last update or the drift wrote them
  s.ia = integrate_args(check_settled);
  if (verlet) s.ia.records = nullptr;  // Verlet's kick leaves them stale
  s.path = integrate_path();
  s.wa = walls.force_args(particles, energy, cfg, clock.dt, clock.phase == Phase::Settling);
  s.pairs = &contacts.pairs;
  s.cand = walls.candidates.data();
  s.max_disp2 = contacts.max_disp2_since_build;
  static_assert(NeighbourList::kReachBlock == Partition::kBlock);

  sched.split(contacts.pairs.i.data(), static_cast<std::int64_t>(contacts.pairs.size()),
              static_cast<std::int64_t>(particles.n), walls.candidates.data(),
              static_cast<std::int64_t>(walls.candidates.size()));
  s.part = &sched.partition();
  const int team = s.part->threads();
  tally.assign(static_cast<std::size_t>(team), ThreadTally{});
  sched.run([&](int t, int) { forces_of_thread(s, sched, tally[static_cast<std::size_t>(t)], tally, t); });
  // the phases as thread 0 saw them; its wait for the other threads counts with the pairs
  profile.pairs_s += tally[0].pairs_s + tally[0].wait_s;
  profile.walls_s += tally[0].walls_s;
  profile.integrate_s += tally[0].update_s;
  double excess = -kInf, max_ratio = 0;
  int runaway = 0;
  double& max_disp2 = contacts.max_disp2_since_build;
  busy_s.resize(static_cast<std::size_t>(team));
  for (int t = 0; t < team; ++t) {
    const ThreadTally& mine = tally[static_cast<std::size_t>(t)];
    excess = std::max(excess, mine.excess);
    max_disp2 = std::max(max_disp2, mine.maxd2);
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
  if (!(max_ratio <= limits.wall_overlap)) throw_wall_too_deep(*this);
  if (check_settled) {
    double m = 0;
    for (std::size_t k = 0; k < particles.n; ++k) m = std::max(m, settle.force_ratio[k]);
    settle.last_max_force_ratio = m;
  }
  contacts.packed_fresh = s.ia.records != nullptr;  // every element's record written by its update
}

void World::Impl::settle_or_advance(bool checked) {
  if (clock.phase == Phase::Settling) {
    ++settle.steps;
    // Two stages: with the extra damping until the paper's criterion holds, then without
    // it until the criterion holds again (the drag alone would hold part of the weight:
    // a pack creeping down against it is not at rest).
    const std::int64_t min_free = 5 * std::max<std::int64_t>(1, cfg.settle.check_every);
    if (checked && settle.last_max_force_ratio < cfg.settle.force_ratio) {
      if (settle.free_since < 0 && settle.gamma_per_s > 0)
        settle.free_since = settle.steps;
      else if (settle.steps - std::max<std::int64_t>(settle.free_since, 0) >= min_free || settle.gamma_per_s == 0)
        begin_compression();
    } else if (settle.steps >= cfg.settle.max_steps) {
      throw_not_settled(*this);
    }
  } else {
    ++clock.step;
    if (clock.step >= clock.total_steps) clock.phase = Phase::Done;
    // an output row's reference, as the runner would have kept it after the row
    if (measures.keep_at_rows && clock.step % measures.every_steps == 0) keep_measure_reference();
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
Phase World::phase() const { return impl_->clock.phase; }
std::size_t World::size() const { return impl_->particles.n; }
double World::dt_s() const { return impl_->clock.dt; }
double World::speed_m_s() const { return impl_->clock.speed; }
double World::length0_m() const { return impl_->length0; }
double World::height0_m() const { return impl_->height0; }
double World::element_mass_kg() const {
  const double R = impl_->cfg.pack.radius_m;
  return impl_->cfg.pack.density_kg_m2 * std::numbers::pi * R * R;
}
double World::stability_limit_s() const { return decm::stability_limit_s(impl_->cfg); }
std::int64_t World::step_count() const { return impl_->clock.step; }
std::int64_t World::settle_steps() const { return impl_->settle.steps; }
std::int64_t World::total_steps() const { return impl_->clock.total_steps; }
double World::convergence_m() const { return impl_->clock.convergence(); }
const StepProfile& World::profile() const { return impl_->profile; }
const std::vector<double>& World::x() const { return impl_->particles.x; }
const std::vector<double>& World::y() const { return impl_->particles.y; }
const std::vector<double>& World::radius() const { return impl_->particles.r; }
const std::vector<double>& World::vx() const { return impl_->particles.vx; }
const std::vector<double>& World::vy() const { return impl_->particles.vy; }
const std::vector<double>& World::spin() const { return impl_->particles.w; }
std::size_t World::pair_count() const { return impl_->contacts.pairs.size(); }
std::size_t World::state_bytes() const { return impl_->bytes(); }
std::int64_t World::damped_settle_steps() const {
  return impl_->settle.free_since >= 0 ? impl_->settle.free_since : impl_->settle.steps;
}

void World::set_velocity(std::size_t i, double vx_m_s, double vy_m_s, double spin_rad_s) {
  Particles& p = impl_->particles;
  p.vx.at(i) = vx_m_s;
  p.vy[i] = vy_m_s;
  p.w[i] = spin_rad_s;
}

void World::clear_shear_history() {
  std::fill(impl_->contacts.pairs.shear.begin(), impl_->contacts.pairs.shear.end(), 0.0);
  std::fill(impl_->walls.shear.begin(), impl_->walls.shear.end(), 0.0);
}

void World::begin_compression() {
  if (impl_->clock.phase == Phase::Settling) impl_->begin_compression();
}

Phase World::step() {
  impl_->contacts.packed_fresh = false;
  impl_->step_once();
  return impl_->clock.phase;
}

std::int64_t World::run(std::int64_t steps) { return run_steps(steps, false); }
std::int64_t World::settle(std::int64_t steps) { return run_steps(steps, true); }

std::int64_t World::run_steps(std::int64_t steps, bool settling_only) {
  Impl& w = *impl_;
  w.contacts.packed_fresh = false;
  std::int64_t done = 0;
  while (done < steps && w.clock.phase != Phase::Done && (!settling_only || w.clock.phase == Phase::Settling)) {
    w.step_once();
    ++done;
  }
  return done;
}

Metrics World::metrics() const { return impl_->metrics(); }

void World::keep_measure_references(bool on) { impl_->measures.keep_at_rows = on; }
std::int64_t World::metrics_every_steps() const { return impl_->measures.every_steps; }
const MeasureTracker::Reference* World::measure_reference() const { return impl_->measure_reference(); }
double World::measure_interval_m() const { return impl_->measure_interval(); }

}  // namespace decm
