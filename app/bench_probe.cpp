// decm bench --probe: see bench_probe.h.
#include "app/bench_probe.h"

#include <omp.h>
#include <sys/mman.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <stdexcept>
#include <thread>
#include <vector>

#include "app/cpus.h"
#include "engine/parallel/spin_barrier.h"
#include "engine/world.h"

namespace decm::app {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
std::string json_number(double v) { return std::isfinite(v) ? std::to_string(v) : "null"; }
}  // namespace

// A flag passed back and forth between threads pinned to the first two CPUs this process
// may use. The two threads' rate depends on it: on this project's VMs it moved between
// about 45 and 240 ns from one minute to the next, as the host placed the virtual CPUs, and
// two threads did 7-15 % less work at 240 ns (docs/PERFORMANCE.md). One process's threads
// share lines at every barrier and across their halves of the pack; LAMMPS's ranks do not.
double core_to_core_ns() {
  const std::vector<int> cpus = process_cpus();
  if (cpus.size() < 2) return std::nan("");
  constexpr int kTrips = 20000;
  alignas(64) std::atomic<int> flag{0};
  std::atomic<bool> ok{true};
  std::thread other([&] {
    const PinnedTo pin(cpus[1]);
    ok = pin.pinned();
    for (int i = 0; i < kTrips; ++i) {
      while (flag.load(std::memory_order_acquire) != 2 * i + 1) {
      }
      flag.store(2 * i + 2, std::memory_order_release);
    }
  });
  double one_way = std::nan("");
  {
    // the calling thread pinned for the measurement only
    const PinnedTo pin(cpus[0]);
    const auto t0 = Clock::now();
    for (int i = 0; i < kTrips; ++i) {
      flag.store(2 * i + 1, std::memory_order_release);
      while (flag.load(std::memory_order_acquire) != 2 * i + 2) {
      }
    }
    const double s = since(t0);
    other.join();
    if (pin.pinned() && ok) one_way = s / kTrips / 2 * 1e9;
  }
  return one_way;
}

// "  cores 49 ns apart", or "  cores 49-227 ns apart" when the host moved them during the
// timing; empty for one thread
std::string cores_apart(double before_ns, double after_ns) {
  if (!std::isfinite(before_ns)) return "";
  const long a = std::lround(before_ns), b = std::isfinite(after_ns) ? std::lround(after_ns) : a;
  char text[64];
  if (std::max(a, b) > 2 * std::min(a, b))
    std::snprintf(text, sizeof text, "  cores %ld-%ld ns apart", a, b);
  else
    std::snprintf(text, sizeof text, "  cores %ld ns apart", a);
  return text;
}

// Copies of the settled pack (from `snap`), each a one-thread World on its own thread
// pinned to its own CPU, all in this process: `steps` steps of each copy alone in turn,
// then of all at once. Two threads of one process that share nothing should each run as
// fast as alone; this measures whether they do (docs/PERFORMANCE.md, "One process or two":
// on this project's VMs it depended on which thread had allocated a World's memory).
std::vector<CopyRates> time_copies(const Config& c, const std::string& snap, int copies, std::int64_t steps,
                                   std::int64_t warm) {
  const std::vector<int> cpus = process_cpus();
  std::vector<CopyRates> out(static_cast<std::size_t>(copies));
  // the phase each copy is asked for and the last it finished (1: loaded and warmed; -1 in
  // order: stop, in done: failed)
  std::vector<std::atomic<int>> order(out.size()), done(out.size());
  for (auto& o : order) o = 1;
  std::vector<double> rate(out.size(), 0.0);
  std::atomic<bool> failed{false};
  std::vector<std::thread> team;
  for (int k = 0; k < copies; ++k) {
    const auto u = static_cast<std::size_t>(k);
    out[u].cpu = cpus.empty() ? -1 : cpus[u % cpus.size()];
    team.emplace_back([&, u] {
      const PinnedTo pin(out[u].cpu);
      omp_set_num_threads(1);
      try {
        World w = World::load(snap, c);  // loaded, warmed and timed on its own CPU
        w.run(warm);
        done[u] = 1;
        for (int last = 1;;) {
          int p;
          while ((p = order[u].load()) == last) std::this_thread::sleep_for(std::chrono::microseconds(100));
          if (p < 0) return;
          last = p;
          const auto t0 = Clock::now();
          const std::int64_t ran = w.run(steps);
          rate[u] = double(ran) * double(w.size()) / since(t0);
          done[u] = p;
        }
      } catch (...) {
        failed = true;
        done[u] = -1;
      }
    });
  }
  const auto wait_done = [&](std::size_t u, int phase) {
    while (done[u].load() != phase && done[u].load() >= 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  };
  for (std::size_t u = 0; u < out.size(); ++u) wait_done(u, 1);
  int phase = 1;
  for (std::size_t u = 0; u < out.size() && !failed; ++u) {  // each alone
    order[u] = ++phase;
    wait_done(u, phase);
    out[u].alone = rate[u];
  }
  ++phase;  // all at once
  for (std::size_t u = 0; u < out.size() && !failed; ++u) order[u] = phase;
  for (std::size_t u = 0; u < out.size() && !failed; ++u) wait_done(u, phase);
  for (std::size_t u = 0; u < out.size(); ++u) {
    out[u].together = rate[u];
    order[u] = -1;
  }
  for (auto& t : team) t.join();
  if (failed) throw std::runtime_error("a copy of the pack failed to load or run");
  return out;
}

void print_copies(const std::vector<CopyRates>& copies, const std::string& preset, std::size_t elements,
                  std::int64_t steps, bool json) {
  double alone = 0, together = 0;
  for (const CopyRates& k : copies) {
    alone += k.alone, together += k.together;
    if (json)
      std::printf(
          "{\"bench\":\"copies\",\"preset\":\"%s\",\"elements\":%zu,\"threads\":1,\"steps\":%lld,"
          "\"copies\":%zu,\"cpu\":%d,\"element_steps_per_s\":%.1f,\"alone_element_steps_per_s\":%.1f}\n",
          preset.c_str(), elements, static_cast<long long>(steps), copies.size(), k.cpu, k.together, k.alone);
  }
  if (!json) {
    std::printf("%zu copies in one process, one thread each (alone, then all at once):", copies.size());
    for (const CopyRates& k : copies) std::printf("  CPU %d %.2f -> %.2f M", k.cpu, k.alone / 1e6, k.together / 1e6);
    std::printf(";  sum %.2f -> %.2f M (x%.2f)\n", alone / 1e6, together / 1e6, together / alone);
  }
}

namespace {

constexpr int kArrays = 24;            // about the element-side arrays a step walks
constexpr std::size_t kN = 9000;       // elements, as Table 1's pack
constexpr std::size_t kHalf = kN / 2;  // thread 1's first element
constexpr std::size_t kPage = 4096;
constexpr int kSteps = 1500;  // per round and layout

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

void print_page_probe(int rounds, bool json) {
  const double before_ns = core_to_core_ns();  // the cores' distance before and after the probe
  const PageProbe pg = page_sharing_probe(rounds);
  const double after_ns = core_to_core_ns();
  if (!pg.ran) {
    if (!json) std::printf("pages: not measured (needs two CPUs this process may pin threads to)\n");
  } else if (json) {
    // the keys of every bench line: the probe's arrays, its two threads, the steps of a
    // round, and the element-steps per second of the slower thread with shared pages
    std::printf(
        "{\"bench\":\"pages\",\"elements\":%d,\"threads\":2,\"steps\":%d,\"element_steps_per_s\":%.1f,"
        "\"own_pages_element_steps_per_s\":%.1f,\"rounds\":%d,\"cpus\":[%d,%d],\"shared_pages_us\":[%.2f,%.2f],"
        "\"own_pages_us\":[%.2f,%.2f],\"core_to_core_ns\":%s,\"core_to_core_ns_after\":%s}\n",
        pg.elements, pg.steps, pg.elements / (1e-6 * std::max(pg.shared_us[0], pg.shared_us[1])),
        pg.elements / (1e-6 * std::max(pg.apart_us[0], pg.apart_us[1])), pg.rounds, pg.cpus[0], pg.cpus[1],
        pg.shared_us[0], pg.shared_us[1], pg.apart_us[0], pg.apart_us[1], json_number(before_ns).c_str(),
        json_number(after_ns).c_str());
  } else {
    std::printf(
        "pages (%d rounds): two threads on CPUs %d and %d, a step of each thread's half %.1f and %.1f us with "
        "4 kB pages that both touch, %.1f and %.1f us with pages of their own (x%.3f, x%.3f)%s\n",
        pg.rounds, pg.cpus[0], pg.cpus[1], pg.shared_us[0], pg.shared_us[1], pg.apart_us[0], pg.apart_us[1],
        pg.shared_us[0] / pg.apart_us[0], pg.shared_us[1] / pg.apart_us[1], cores_apart(before_ns, after_ns).c_str());
  }
}

}  // namespace decm::app
