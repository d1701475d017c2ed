// What a World shows between steps: frames for the renderer and the viewer's contact
// inspector, and the pair kernel timed alone for the bench.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "engine/world_impl.h"

namespace decm {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
constexpr std::int64_t kPairBlock = Partition::kBlock;
}  // namespace

std::shared_ptr<Frame> World::make_frame() const {
  const Impl& s = *impl_;
  auto f = std::make_shared<Frame>();
  f->title = s.cfg.name;
  f->mu_e = s.cfg.material.mu;
  f->mu_b = s.cfg.base.mu;
  f->step = s.clock.step;
  f->time_s = s.clock.time;
  f->convergence_m = s.clock.convergence();
  f->length0_m = s.length0;
  f->height0_m = s.height0;
  f->settling = s.clock.phase == Phase::Settling;
  f->backstop_x_m = s.length0;
  // each wall as far as it reaches; the picture's choice of how much to draw is render/'s
  for (const auto& wa : s.walls.list) {
    WallSegment d;
    d.kind = wa.kind;
    const auto pos = static_cast<float>(wa.pos), lo = static_cast<float>(wa.lo), hi = static_cast<float>(wa.hi);
    if (wa.vertical) {
      d.x0 = d.x1 = pos;
      d.y0 = lo;
      d.y1 = hi;
      if (wa.kind == WallKind::Backstop || wa.kind == WallKind::UpperWall) f->backstop_x_m = wa.pos;
    } else {
      d.y0 = d.y1 = pos;
      d.x0 = lo;
      d.x1 = hi;
    }
    f->walls.push_back(d);
  }
  if (const Foot ft = s.walls.foot(); ft.radius > 0) {
    f->foot_radius_m = ft.radius;
    f->foot_x_m = ft.x;
  }
  if (s.walls.top_stress_Pa > 0) {
    // the shear box's top stress acts on the elements above this line, across the box
    WallSegment d;
    d.kind = WallKind::TopPlate;
    d.x0 = 0;
    d.x1 = static_cast<float>(s.length0);
    d.y0 = d.y1 = static_cast<float>(s.walls.top_y_m);
    f->walls.push_back(d);
  }
  const std::size_t n = s.particles.n;
  f->x.resize(n);
  f->y.resize(n);
  f->r.resize(n);
  f->theta.resize(n);
  f->x0.resize(n);
  f->y0.resize(n);
  f->speed.resize(n);
  f->vx.resize(n);
  f->vy.resize(n);
  f->force.resize(n);
  f->layer = s.origins.layer;
  // On the World's threads (a frame is made at every stage of a run). The force on an
  // element is summed over its pairs in pair order (its incidence range lists them so),
  // as the serial loop over the pairs did: the same bits for any thread count.
  const std::size_t np = s.contacts.pairs.size();
  thread_local std::vector<float> pair_force;  // |force| of each pair [N]
  pair_force.resize(np);
  float* pf = pair_force.data();
  const auto snp = static_cast<std::int64_t>(np), sn = static_cast<std::int64_t>(n);
  // (no incidence before the first neighbour-list build: then there are no pairs either)
  const bool have_incidence = s.contacts.pairs.inc_start.size() == n + 1 && s.contacts.pairs.inc.size() == 2 * np;
  const Foot foot = s.walls.foot();
  s.sched.run([&](int t, int nt) {
    for (std::int64_t p = snp * t / nt; p < snp * (t + 1) / nt; ++p)
      pf[p] = static_cast<float>(std::hypot(s.contacts.pairs.fx(static_cast<std::size_t>(p)),
                                            s.contacts.pairs.fy(static_cast<std::size_t>(p))));
    s.sched.barrier();  // every pair's force before any element sums them
    for (std::int64_t sk = sn * t / nt; sk < sn * (t + 1) / nt; ++sk) {
      const auto k = static_cast<std::size_t>(sk);
      f->x[k] = static_cast<float>(s.particles.x[k]);
      f->y[k] = static_cast<float>(s.particles.y[k]);
      f->r[k] = static_cast<float>(s.particles.r[k]);
      f->theta[k] = static_cast<float>(s.particles.th[k]);
      f->x0[k] = static_cast<float>(s.origins.x0[k]);
      f->y0[k] = static_cast<float>(s.origins.y0[k]);
      f->speed[k] = static_cast<float>(std::hypot(s.particles.vx[k], s.particles.vy[k]));
      f->vx[k] = static_cast<float>(s.particles.vx[k]);
      f->vy[k] = static_cast<float>(s.particles.vy[k]);
      float sum = 0.0f;
      if (have_incidence)
        for (auto e = s.contacts.pairs.inc_start[k]; e < s.contacts.pairs.inc_start[k + 1]; ++e)
          sum += pf[s.contacts.pairs.inc[static_cast<std::size_t>(e)] >> 1];
      // and each wall's contact (its spring's force): in a jammed corner the two walls'
      // forces cancel, and their sum says how hard the element is squeezed
      if (k < s.walls.mask.size() && s.walls.mask[k] != 0)
        for (std::size_t q = 0; q < s.walls.list.size(); ++q)
          if (const WallGeometry g =
                  wall_contact(s.walls.list[q], foot, s.particles.x[k], s.particles.y[k], s.particles.r[k]);
              g.touching)
            sum += static_cast<float>(
                std::hypot(s.walls.list[q].law.kn * (s.particles.r[k] - g.dist), s.walls.shear[q * n + k]));
      f->force[k] = sum;
    }
  });
  return f;
}

std::vector<World::ContactInfo> World::contacts_of(std::size_t e) const {
  const Impl& s = *impl_;
  std::vector<ContactInfo> out;
  if (e >= s.particles.n) return out;
  for (auto q = s.contacts.pairs.inc_start[e]; q < s.contacts.pairs.inc_start[e + 1]; ++q) {
    const auto p = static_cast<std::size_t>(s.contacts.pairs.inc[static_cast<std::size_t>(q)] >> 1);
    const bool is_j = s.contacts.pairs.inc[static_cast<std::size_t>(q)] & 1;
    const auto other = is_j ? s.contacts.pairs.i[p] : s.contacts.pairs.j[p];
    const double fxp = s.contacts.pairs.fx(p), fyp = s.contacts.pairs.fy(p);
    if (fxp == 0.0 && fyp == 0.0) continue;
    const auto a = static_cast<std::size_t>(s.contacts.pairs.i[p]), b = static_cast<std::size_t>(s.contacts.pairs.j[p]);
    const double ex = s.particles.x[b] - s.particles.x[a], ey = s.particles.y[b] - s.particles.y[a],
                 d = std::hypot(ex, ey);
    const double nx = ex / d, ny = ey / d;
    out.push_back({other, -(fxp * nx + fyp * ny), -fxp * ny + fyp * nx});
  }
  const Foot ft = s.walls.foot();
  for (std::size_t q = 0; q < s.walls.list.size(); ++q) {
    const WallGeometry g = wall_contact(s.walls.list[q], ft, s.particles.x[e], s.particles.y[e], s.particles.r[e]);
    if (g.touching)
      out.push_back({-1 - static_cast<std::int32_t>(q), s.walls.list[q].law.kn * (s.particles.r[e] - g.dist),
                     s.walls.shear[q * s.particles.n + e]});
  }
  return out;
}

std::vector<double> World::time_pair_kernel(int threads, int reps, bool private_copies) {
  Impl& m = *impl_;
  threads = std::max(1, threads);
  const auto P = static_cast<std::int64_t>(m.contacts.pairs.size());
  const PairKernelArgs base = m.pair_kernel_args();
  using Doubles = std::vector<double, CacheLineAllocator<double>>;
  using Ints = std::vector<std::int32_t, CacheLineAllocator<std::int32_t>>;
  // the records from the current state, and the arrays the kernel writes, as copies
  Doubles packed;
  const bool pack = pair_kernel_reads_packed();
  if (pack) {
    packed.resize(static_cast<std::size_t>(kPackedStride) * m.particles.n);
    pack_elements(base, packed.data(), 0, static_cast<std::int64_t>(m.particles.n));
  }
  Doubles shear(m.contacts.pairs.shear.begin(), m.contacts.pairs.shear.end()), fric(m.contacts.pairs.size()),
      damp(m.contacts.pairs.size());
  Doubles sfx(m.contacts.pairs.sfx.size()), sfy(m.contacts.pairs.sfx.size()), st(m.contacts.pairs.sfx.size());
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
      cr.assign(m.particles.r.begin(), m.particles.r.end());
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

}  // namespace decm
