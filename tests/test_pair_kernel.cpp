// The vectorised pair kernel (engine/pair_kernel.h) against the scalar contact law
// (contact_law.h, tested on its own in test_contact_law.cpp), bit for bit, on every
// instruction-set path this CPU can run; and a small wedge stepped on each path.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "engine/contact_law.h"
#include "engine/pair_kernel.h"
#include "engine/preset.h"
#include "tests/scenes.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <cpuid.h>
#include <immintrin.h>
#define DECM_TEST_XINUSE 1
#endif

using namespace decm;

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Elements on a jittered line, each paired with its next three neighbours: some pairs
// overlap, some do not; random velocities, displacements and stored shear springs make
// pairs that stick, slide, and separate fast enough for the normal dashpot to cancel
// the spring (no force at all).
struct Scene {
  std::vector<double> x, y, vx, vy, w, dx, dy, dth, r;
  std::vector<std::int32_t> i, j, si, sj;
  std::vector<double> shear, fric, damp;
  ContactLaw law{1e10, 1e10, 0.0, 0.0, 0.5, 0.0};
  double dt = 3.3677e-4;
};

Scene make_scene(int n) {
  Scene s;
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double R = 38.0;
  const double m = 2500.0 * std::numbers::pi * R * R;
  // dashpots far stronger than Table 1's (0.01 of critical), so that some approaching or
  // separating pairs carry no force at all
  s.law.cn = 60.0 * std::sqrt(s.law.kn * m);
  s.law.cs = 0.1 * std::sqrt(s.law.ks * m);
  s.law.cohesion = 1e5;
  for (int k = 0; k < n; ++k) {
    s.r.push_back(R * (1.0 + 0.1 * u(rng)));
    s.x.push_back(k * 1.9 * R + 8.0 * u(rng));
    s.y.push_back(10.0 * u(rng));
    s.vx.push_back(2.0 * u(rng));
    s.vy.push_back(2.0 * u(rng));
    s.w.push_back(0.05 * u(rng));
    s.dx.push_back(s.vx.back() * s.dt);
    s.dy.push_back(s.vy.back() * s.dt);
    s.dth.push_back(s.w.back() * s.dt);
  }
  for (int k = 0; k < n; ++k)
    for (int o = 1; o <= 3 && k + o < n; ++o) {
      const auto p = static_cast<std::int32_t>(s.i.size());
      s.i.push_back(k);
      s.j.push_back(k + o);
      s.si.push_back(2 * p);
      s.sj.push_back(2 * p + 1);
      s.shear.push_back(o == 3 ? 0.0 : 4e8 * u(rng));  // up to 4x the cap of a 1 m overlap
      s.fric.push_back(0.0);
      s.damp.push_back(0.0);
    }
  return s;
}

struct Out {
  std::vector<double> shear, fric, damp, sfx, sfy, st;
  double excess = 0;
};

// The loop as the engine ran it before the kernel, on contact_force().
Out reference(const Scene& s, std::int64_t p0, std::int64_t p1, double limit, int* touching, int* sliding,
              int* tension) {
  Out o{s.shear,
        s.fric,
        s.damp,
        std::vector<double>(2 * s.i.size(), -1.0),
        std::vector<double>(2 * s.i.size(), -1.0),
        std::vector<double>(2 * s.i.size(), -1.0),
        -std::numeric_limits<double>::infinity()};
  const double ks_inv = 1.0 / s.law.ks;
  for (std::int64_t p = p0; p < p1; ++p) {
    const auto a = static_cast<std::size_t>(s.i[p]), b = static_cast<std::size_t>(s.j[p]);
    const auto si = static_cast<std::size_t>(s.si[p]), sj = static_cast<std::size_t>(s.sj[p]);
    const double ex = s.x[b] - s.x[a], ey = s.y[b] - s.y[a];
    const double d2 = ex * ex + ey * ey, reach = s.r[a] + s.r[b];
    if (d2 >= reach * reach) {
      o.fric[p] += 0.5 * o.shear[p] * o.shear[p] * ks_inv;
      o.shear[p] = 0.0;
      o.sfx[si] = o.sfy[si] = o.st[si] = o.sfx[sj] = o.sfy[sj] = o.st[sj] = 0.0;
      continue;
    }
    ++*touching;
    const double d = std::sqrt(d2), inv_d = 1.0 / d;
    const double nx = ex * inv_d, ny = ey * inv_d, tx = -ny, ty = nx;
    const double overlap = reach - d;
    const double aa = s.r[a] - 0.5 * overlap, ab = s.r[b] - 0.5 * overlap;
    const double rvx = s.vx[a] - s.vx[b], rvy = s.vy[a] - s.vy[b];
    const double vn = rvx * nx + rvy * ny;
    const double vt = rvx * tx + rvy * ty + s.w[a] * aa + s.w[b] * ab;
    const double slip = (s.dx[a] - s.dx[b]) * tx + (s.dy[a] - s.dy[b]) * ty + s.dth[a] * aa + s.dth[b] * ab;
    const ContactForce f = contact_force(s.law, overlap, vn, vt, slip, o.shear[p], s.dt);
    if (f.sliding) ++*sliding;
    if (f.fn == 0.0) ++*tension;
    const double fxa = -f.fn * nx + f.ft * tx, fya = -f.fn * ny + f.ft * ty;
    o.sfx[si] = fxa;
    o.sfy[si] = fya;
    o.st[si] = aa * f.ft;
    o.sfx[sj] = -fxa;
    o.sfy[sj] = -fya;
    o.st[sj] = ab * f.ft;
    o.fric[p] += f.friction_J;
    o.damp[p] += f.damping_J;
    o.excess = std::max(o.excess, overlap - limit * std::min(s.r[a], s.r[b]));
  }
  return o;
}

// packed: hand the kernel the interleaved copy of the element state (as the World does
// when the path reads it), or not (the path must then read the plain arrays).
Out run_kernel(const Scene& s, std::int64_t p0, std::int64_t p1, double limit, bool packed) {
  Out o{s.shear,
        s.fric,
        s.damp,
        std::vector<double>(2 * s.i.size(), -1.0),
        std::vector<double>(2 * s.i.size(), -1.0),
        std::vector<double>(2 * s.i.size(), -1.0),
        0.0};
  PairKernelArgs a{};
  a.i = s.i.data();
  a.j = s.j.data();
  a.slot_i = s.si.data();
  a.slot_j = s.sj.data();
  a.x = s.x.data();
  a.y = s.y.data();
  a.vx = s.vx.data();
  a.vy = s.vy.data();
  a.w = s.w.data();
  a.dx = s.dx.data();
  a.dy = s.dy.data();
  a.dth = s.dth.data();
  a.r = s.r.data();
  a.shear = o.shear.data();
  a.sfx = o.sfx.data();
  a.sfy = o.sfy.data();
  a.st = o.st.data();
  a.friction_J = o.fric.data();
  a.damping_J = o.damp.data();
  a.law = s.law;
  a.ks_inv = 1.0 / s.law.ks;
  a.dt = s.dt;
  a.limit = limit;
  // 64-byte aligned, as the World's copy
  const auto n = s.x.size();
  std::vector<double> store(kPackedStride * n + 8);
  double* pk = store.data();
  while (reinterpret_cast<std::uintptr_t>(pk) % 64 != 0) ++pk;
  pack_elements(a, pk, 0, static_cast<std::int64_t>(n));
  a.packed = packed ? pk : nullptr;
  o.excess = pair_forces(a, p0, p1);
  return o;
}

// Every path this CPU can run, the portable one first.
std::vector<std::string> runnable_paths() {
  std::vector<std::string> v;
  for (const char* name : {"generic", "avx2", "avx2-gather", "avx512"})
    if (set_pair_kernel(name)) v.push_back(name);
  set_pair_kernel("");
  return v;
}

}  // namespace

TEST_CASE("the pair kernel gives the scalar contact law's bits on every path", "[pair_kernel][contact]") {
  const Scene s = make_scene(700);
  const auto P = static_cast<std::int64_t>(s.i.size());
  // a range that starts and ends inside a vector and spans several blocks
  const std::int64_t p0 = 3, p1 = P - 5;
  const double limit = 0.01;  // low, so that some pairs exceed it and the maximum means something
  int touching = 0, sliding = 0, tension = 0;
  const Out ref = reference(s, p0, p1, limit, &touching, &sliding, &tension);
  INFO(P << " pairs, " << touching << " touching, " << sliding << " sliding, " << tension << " with no force");
  // the scene has every case in numbers
  REQUIRE(touching > P / 5);
  REQUIRE(touching < P - P / 4);
  REQUIRE(sliding > 20);
  REQUIRE(tension > 20);
  REQUIRE(ref.excess > 0);

  CHECK_FALSE(set_pair_kernel("no-such-path"));
  const auto paths = runnable_paths();
  REQUIRE(paths.front() == "generic");
  for (const auto& name : paths) {
    INFO("path " << name);
    REQUIRE(set_pair_kernel(name.c_str()));
    CHECK(std::string(pair_kernel_name()) == name);
    for (const bool packed : {true, false}) {
      INFO((packed ? "with" : "without") << " the packed state");
      const Out k = run_kernel(s, p0, p1, limit, packed);
      CHECK(same_bits(k.excess, ref.excess));
      int differ = 0;
      for (std::size_t p = 0; p < s.i.size(); ++p)
        differ += !same_bits(k.shear[p], ref.shear[p]) + !same_bits(k.fric[p], ref.fric[p]) +
                  !same_bits(k.damp[p], ref.damp[p]);
      for (std::size_t e = 0; e < 2 * s.i.size(); ++e)
        // +0 and -0 in a slot sum alike; everything else must match bit for bit
        differ += !(same_bits(k.sfx[e], ref.sfx[e]) || (k.sfx[e] == 0 && ref.sfx[e] == 0)) +
                  !(same_bits(k.sfy[e], ref.sfy[e]) || (k.sfy[e] == 0 && ref.sfy[e] == 0)) +
                  !same_bits(k.st[e], ref.st[e]);
      CHECK(differ == 0);
    }
  }
  set_pair_kernel("");
  WARN("pair kernel paths compared on this CPU: " << paths.size() << " (the engine uses " << pair_kernel_name() << ")");
}

// A small wedge with a fast backstop (contacts open, close and slide within few steps),
// settled and then driven by `drive` on every path this CPU can run, with each
// integrator: every path must end in the first path's state.
template <class Drive>
void same_state_on_every_path(Drive drive) {
  for (const char* integrator : {"paper", "verlet"}) {
    INFO("integrator " << integrator);
    Config c = test::small_wedge(5, 80);
    c.motion.step_m = 0.05;
    c.time.integrator = integrator;
    const auto paths = runnable_paths();
    std::vector<std::uint64_t> hashes;
    for (const auto& name : paths) {
      REQUIRE(set_pair_kernel(name.c_str()));
      World w(c);
      while (w.phase() == Phase::Settling) w.step();
      drive(w);
      hashes.push_back(w.state_hash());
    }
    set_pair_kernel("");
    for (std::size_t q = 1; q < hashes.size(); ++q) {
      INFO(paths[q] << " against " << paths[0]);
      CHECK(hashes[q] == hashes[0]);
    }
  }
}

// The path also chooses the integration kernel (engine/integrate.h: the portable loop
// with "generic", AVX2 with the others), so this compares both kernels, with each
// integrator.
TEST_CASE("a small wedge steps to the same state on every pair-kernel path", "[pair_kernel][determinism]") {
  same_state_on_every_path([](World& w) { w.run(1500); });
}

// The element kernel writes the pair kernel's packed records as it moves the elements,
// so that a step need not copy them; a change made through engine/testing.h between two calls of
// run() must still reach the next step's pairs, as it does on the path that reads the
// plain arrays.
TEST_CASE("a state changed between runs reaches the pairs on every path", "[pair_kernel][determinism]") {
  same_state_on_every_path([](World& w) {
    w.run(200);
    // kick one element in the middle of the pack, and nudge another, between two runs
    auto& s = testing::particles(w);
    const std::size_t k = s.n / 2;
    s.vx[k] += 0.5;
    s.w[k] -= 0.2;
    s.x[k + 1] += 1e-3 * s.r[k + 1];
    w.run(1);
    w.run(300);
  });
}

#ifdef DECM_TEST_XINUSE
namespace {
// XGETBV with ECX = 1 reads XINUSE, the state components in use: its bit 2 is set while
// the upper halves of the YMM registers are not all zero. Readable where CPUID says so
// (leaf 0xD, sub-leaf 1, EAX bit 2) and the system has enabled AVX (OSXSAVE, AVX).
bool can_read_xinuse() {
  unsigned a = 0, b = 0, c = 0, d = 0;
  if (!__get_cpuid(1, &a, &b, &c, &d) || !(c & (1u << 27)) || !(c & (1u << 28))) return false;
  if (!__get_cpuid_count(0xD, 1, &a, &b, &c, &d)) return false;
  return (a & 4u) != 0;
}
bool upper_halves_in_use() {
  unsigned lo = 0, hi = 0;
  asm volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(1));
  return (lo & 4u) != 0;
}
__attribute__((target("avx"))) void clear_upper_halves() { _mm256_zeroupper(); }
}  // namespace

// SSE code run while the upper halves are in use ran several times slower on this
// project's machines (docs/PERFORMANCE.md; an AVX2 update once left them so through a
// tail call): every call into the engine hands them back cleared, on every path, with
// either integrator, through run() and step().
TEST_CASE("every kernel path hands back the vector registers' upper halves cleared", "[pair_kernel][vzeroupper]") {
  if (!can_read_xinuse()) {
    WARN("this CPU does not report XINUSE: nothing to check");
    return;
  }
  clear_upper_halves();
  REQUIRE_FALSE(upper_halves_in_use());  // the probe itself works
  for (const char* integrator : {"paper", "verlet"}) {
    Config c = test::small_wedge(5, 80);
    c.motion.step_m = 0.05;
    c.time.integrator = integrator;
    for (const auto& name : runnable_paths()) {
      INFO("path " << name << ", integrator " << integrator);
      REQUIRE(set_pair_kernel(name.c_str()));
      World w(c);
      while (w.phase() == Phase::Settling) w.settle(100);
      clear_upper_halves();
      w.run(20);
      CHECK_FALSE(upper_halves_in_use());
      clear_upper_halves();
      w.step();
      CHECK_FALSE(upper_halves_in_use());
    }
    set_pair_kernel("");
  }
}
#endif
