// decm bench --pages: see page_probe.h.
#include "app/page_probe.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <thread>
#include <vector>

#include <sys/mman.h>

#include "app/cpus.h"
#include "engine/parallel/spin_barrier.h"

namespace decm::app {

namespace {

constexpr int kArrays = 24;            // about the element-side arrays a step walks
constexpr std::size_t kN = 9000;       // elements, as Table 1's pack
constexpr std::size_t kHalf = kN / 2;  // thread 1's first element
constexpr std::size_t kPage = 4096;
constexpr int kSteps = 1500;           // per round and layout

// One layout: the arrays in one mapping of fresh pages (not the heap, whose state the
// bench's own runs change), array a at a * stride; thread 1 reads element k (k >= kHalf)
// at index k + hole.
struct Layout {
  void* map = MAP_FAILED;
  std::size_t bytes = 0;
  double* a[kArrays] = {};
  std::size_t hole = 0;
  Layout(std::size_t hole_doubles, std::size_t gap_bytes) : hole(hole_doubles) {
    const std::size_t stride = (kN + hole) * sizeof(double) + gap_bytes + 64;  // + 64: not page aligned
    bytes = stride * kArrays + kPage;
    map = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (map == MAP_FAILED) throw std::bad_alloc();
    const auto base = reinterpret_cast<std::uintptr_t>(map);
    for (int q = 0; q < kArrays; ++q) {
      a[q] = reinterpret_cast<double*>(base + static_cast<std::size_t>(q) * stride);
      std::fill(a[q], a[q] + kN + hole, 1.0);
    }
  }
  ~Layout() {
    if (map != MAP_FAILED) munmap(map, bytes);
  }
  Layout(const Layout&) = delete;
  Layout& operator=(const Layout&) = delete;
};

// a step of one thread's half: six neighbours' reads (within the half), then an update
// that reads one array and writes another, for 11 pairs of arrays
double half_step(const Layout& l, const std::int32_t* nb, std::size_t k0, std::size_t k1, std::size_t off) {
  double acc = 0;
  for (std::size_t k = k0; k < k1; ++k) {
    double f = 0;
    for (int q = 0; q < 6; ++q) {
      const std::size_t j = std::clamp<std::size_t>(static_cast<std::size_t>(nb[k * 6 + q]), k0, k1 - 1) + off;
      f += l.a[0][j] * 1e-9 + l.a[1][j] * 1e-9;
    }
    for (int q = 2; q < kArrays; q += 2) l.a[q][k + off] = l.a[q][k + off] * 0.999999 + l.a[q + 1][k + off] * 1e-7 + f;
    acc += l.a[2][k + off];
  }
  return acc;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

}  // namespace

PageProbe page_sharing_probe(int rounds) {
  PageProbe out;
  const std::vector<int> cpus = process_cpus();
  if (cpus.size() < 2 || rounds < 1) return out;
  out.cpus = {cpus[0], cpus[1]};
  std::vector<std::int32_t> nb(kN * 6);
  std::uint32_t r = 1;
  for (std::size_t k = 0; k < kN; ++k)
    for (int q = 0; q < 6; ++q) {
      r = r * 1664525u + 1013904223u;
      const long j = static_cast<long>(k) + static_cast<long>((r >> 24) % 200) - 100;
      nb[k * 6 + static_cast<std::size_t>(q)] = static_cast<std::int32_t>(std::clamp<long>(j, 0, kN - 1));
    }
  std::vector<double> times[2][2];  // [layout][thread]
  std::atomic<bool> pinned{true};
  double sink = 0;
  for (int round = 0; round < rounds; ++round)
    for (int shared = 1; shared >= 0; --shared) {
      const Layout l(shared ? 0 : kPage / sizeof(double), shared ? 0 : kPage);
      SpinBarrier meet;
      meet.reset(2);
      double busy[2] = {0, 0}, acc[2] = {0, 0};
      const auto body = [&](int me) {
        const PinnedTo pin(out.cpus[static_cast<std::size_t>(me)]);
        if (!pin.pinned()) pinned = false;
        const std::size_t k0 = me ? kHalf : 0, k1 = me ? kN : kHalf, off = me ? l.hole : 0;
        meet.wait();
        for (int s = 0; s < kSteps; ++s) {
          const auto t0 = std::chrono::steady_clock::now();
          acc[me] += half_step(l, nb.data(), k0, k1, off);
          busy[me] += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          meet.wait();
        }
      };
      std::thread other(body, 1);
      body(0);
      other.join();
      sink += acc[0] + acc[1];
      for (int t = 0; t < 2; ++t) times[shared][t].push_back(busy[t] / kSteps * 1e6);
    }
  if (!pinned || !(sink == sink)) return out;
  for (int t = 0; t < 2; ++t) {
    out.shared_us[static_cast<std::size_t>(t)] = median(times[1][t]);
    out.apart_us[static_cast<std::size_t>(t)] = median(times[0][t]);
  }
  out.rounds = rounds;
  out.elements = static_cast<int>(kN);
  out.steps = kSteps;
  out.ran = true;
  return out;
}

}  // namespace decm::app
