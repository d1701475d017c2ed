// The integrate phase (engine/integrate.h): the portable loop and the AVX2 loop give the
// same bits for every element, in every mode (the paper's scheme or velocity Verlet's
// kick, records or not, each force term on or off), wherever a range starts and ends
// (which elements fall into a vector and which into the scalar remainder); and the
// drift likewise.
#include <catch2/catch.hpp>
#include <cstring>
#include <random>
#include <vector>

#include "engine/integrate.h"

using namespace decm;

namespace {

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// Element state and slots of n elements, random; every array IntegrateArgs names.
struct State {
  static constexpr int kCols = 5;
  std::vector<double> sfx, sfy, st;
  std::vector<std::uint8_t> wall_mask;
  std::vector<double> wfx, wfy, wtq, mass, inv_m, inv_i, r, x_ref, y_ref;
  std::vector<double> x, y, th, vx, vy, w, dx, dy, dth, fx, fy, tq, records, work, ratio;
  std::int64_t n;

  explicit State(int n_elements) : n(n_elements) {
    std::mt19937_64 rng(2468);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const auto fill = [&](std::vector<double>& v, std::size_t size, double scale, double offset) {
      v.resize(size);
      for (double& d : v) d = offset + scale * u(rng);
    };
    const auto N = static_cast<std::size_t>(n);
    fill(sfx, kCols * N, 1e9, 0);
    fill(sfy, kCols * N, 1e9, 0);
    fill(st, kCols * N, 1e10, 0);
    for (std::size_t k = 0; k < kCols * N; k += 7) sfx[k] = sfy[k] = st[k] = 0.0;  // empty slots
    wall_mask.resize(N);
    for (auto& m : wall_mask) m = u(rng) > 0.3 ? 1 : 0;
    fill(wfx, N, 1e9, 0);
    fill(wfy, N, 1e9, 0);
    fill(wtq, N, 1e10, 0);
    fill(r, N, 3.8, 38.0);
    mass.resize(N), inv_m.resize(N), inv_i.resize(N);
    for (std::size_t k = 0; k < N; ++k) {
      mass[k] = 2500.0 * 3.14159 * r[k] * r[k];
      inv_m[k] = 1.0 / mass[k];
      inv_i[k] = 1.0 / (0.5 * mass[k] * r[k] * r[k]);
    }
    fill(x, N, 1000, 2000);
    fill(y, N, 300, 400);
    fill(th, N, 3, 0);
    fill(vx, N, 0.5, 0);
    fill(vy, N, 0.5, 0);
    fill(w, N, 0.01, 0);
    fill(dx, N, 1e-4, 0);
    fill(dy, N, 1e-4, 0);
    fill(dth, N, 1e-5, 0);
    x_ref = x, y_ref = y;
    for (std::size_t k = 0; k < N; ++k) x_ref[k] += 0.3 * u(rng), y_ref[k] += 0.3 * u(rng);
    fill(fx, N, 1e9, 0);
    fill(fy, N, 1e9, 0);
    fill(tq, N, 1e10, 0);
    records.assign(8 * N + 8, 0.0);  // 64-byte alignment below
    work.assign(N, 0.0);
    ratio.assign(N, -1.0);
  }

  double* rec() {
    double* p = records.data();
    while (reinterpret_cast<std::uintptr_t>(p) % 64 != 0) ++p;
    return p;
  }

  IntegrateArgs args(bool verlet, bool with_records, bool top, bool drag, bool check) {
    IntegrateArgs a{};
    a.sfx = sfx.data(), a.sfy = sfy.data(), a.st = st.data();
    a.slot_cols = kCols, a.rows = n;
    a.wall_mask = wall_mask.data();
    a.wfx = wfx.data(), a.wfy = wfy.data(), a.wtq = wtq.data();
    a.mass = mass.data(), a.inv_m = inv_m.data(), a.inv_i = inv_i.data(), a.r = r.data();
    a.x_ref = x_ref.data(), a.y_ref = y_ref.data();
    a.x = x.data(), a.y = y.data(), a.th = th.data(), a.vx = vx.data(), a.vy = vy.data(), a.w = w.data();
    a.dx = dx.data(), a.dy = dy.data(), a.dth = dth.data();
    a.fx = fx.data(), a.fy = fy.data(), a.tq = tq.data();
    a.records = with_records ? rec() : nullptr;
    a.g = 9.8, a.dt = 3.4e-4, a.v2_limit = 0.36;  // some elements run away
    a.verlet = verlet;
    a.top_stress_Pa = top ? 2e6 : 0.0, a.top_y_m = 500.0;
    a.work_J = work.data();
    a.drag_per_s = drag ? 0.7 : 0.0;
    a.force_ratio = check ? ratio.data() : nullptr;
    return a;
  }

  // the records from their 64-byte aligned start (where that falls in the vector differs)
  std::vector<std::vector<double>> outputs() {
    const double* p = rec();
    return {x, y, th, vx, vy, w, dx, dy, dth, fx, fy, tq, std::vector<double>(p, p + 8 * n), work, ratio};
  }
};

}  // namespace

TEST_CASE("the integrate paths give the same bits in every mode and split", "[integrate]") {
  if (!integrate_path_runs(IntegratePath::Avx2)) {
    WARN("no AVX2 on this CPU: the portable path alone");
    return;
  }
  const int n = 37;  // not a multiple of four
  for (int mode = 0; mode < 32; ++mode) {
    const bool verlet = mode & 1, records = mode & 2, top = mode & 4, drag = mode & 8, check = mode & 16;
    INFO("verlet " << verlet << ", records " << records << ", top " << top << ", drag " << drag << ", check " << check);
    State ref(n);
    double ref_d2 = 0.01;
    int ref_runaway = 0;
    integrate_update(IntegratePath::Portable, ref.args(verlet, records, top, drag, check), 0, n, &ref_d2, &ref_runaway);
    CHECK(ref_runaway == 1);
    for (const std::int64_t split : {0, 1, 3, 5, 18, 36}) {
      INFO("split at " << split);
      State s(n);
      const IntegrateArgs a = s.args(verlet, records, top, drag, check);
      double d2a = 0.01, d2b = 0.01;
      int runaway = 0;
      integrate_update(IntegratePath::Avx2, a, 0, split, &d2a, &runaway);
      integrate_update(IntegratePath::Avx2, a, split, n, &d2b, &runaway);
      CHECK(std::max(d2a, d2b) == ref_d2);
      CHECK(runaway == ref_runaway);
      const auto got = s.outputs(), want = ref.outputs();
      for (std::size_t q = 0; q < got.size(); ++q) {
        INFO("array " << q);
        CHECK(same_bits(got[q], want[q]));
      }
    }
  }
}

TEST_CASE("the drift paths give the same bits wherever a range splits", "[integrate]") {
  if (!integrate_path_runs(IntegratePath::Avx2)) {
    WARN("no AVX2 on this CPU: the portable path alone");
    return;
  }
  const int n = 37;
  for (const bool records : {false, true}) {
    State ref(n);
    double ref_d2 = 0.0;
    integrate_drift(IntegratePath::Portable, ref.args(true, records, false, false, false), 0, n, &ref_d2);
    CHECK(ref_d2 > 0.0);
    for (const std::int64_t split : {0, 2, 7, 20}) {
      INFO("records " << records << ", split at " << split);
      State s(n);
      const IntegrateArgs a = s.args(true, records, false, false, false);
      double d2a = 0.0, d2b = 0.0;
      integrate_drift(IntegratePath::Avx2, a, 0, split, &d2a);
      integrate_drift(IntegratePath::Avx2, a, split, n, &d2b);
      CHECK(std::max(d2a, d2b) == ref_d2);
      const auto got = s.outputs(), want = ref.outputs();
      for (std::size_t q = 0; q < got.size(); ++q) {
        INFO("array " << q);
        CHECK(same_bits(got[q], want[q]));
      }
    }
  }
}
