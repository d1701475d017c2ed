#pragma once
// decm bench --probe: what this machine does to threads, apart from the engine. How far
// apart two cores are (the time a cache line takes between them), what 4 kB pages that
// two threads both write cost them, and whether copies of the pack in one process, a
// thread and a CPU each, run as fast together as alone. Each probe starts and pins its
// own threads and joins them before it returns; call from the bench's thread.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/config.h"

namespace decm::app {

// The time a cache line takes from one core to another [ns], one way, between the first
// two CPUs this process may use (NaN with fewer).
double core_to_core_ns();

// "  cores 49 ns apart", or "  cores 49-227 ns apart" when the host moved them during the
// timing; empty when before_ns is NaN (one thread, or no probe)
std::string cores_apart(double before_ns, double after_ns);

// One copy of the pack in time_copies: its CPU, its rate alone and with all copies at once.
struct CopyRates {
  int cpu = -1;
  double alone = 0, together = 0;  // element-steps per second
};
std::vector<CopyRates> time_copies(const Config& c, const std::string& snap, int copies, std::int64_t steps,
                                   std::int64_t warm);
// The copies' lines, as text or JSON (one line per copy).
void print_copies(const std::vector<CopyRates>& copies, const std::string& preset, std::size_t elements,
                  std::int64_t steps, bool json);

// What sharing 4 kB pages costs two threads on this machine (decm bench --probe): two
// threads pinned to the process's first two CPUs step disjoint halves of 24 arrays the
// size of Table 1's element arrays, meeting at a spin rendezvous every step, once with the
// arrays back to back (the pages at each array's split and at each junction between two
// arrays hold both threads' data, as the World's arrays do) and once with a 4 kB hole at
// each split and a 4 kB gap after each array (no page holds both threads' data; the same
// offsets within a page, so the same cache sets). No cache line is shared in either
// layout. On this project's VMs, with the two virtual CPUs far apart, the shared pages
// cost each thread 6-9 % (docs/PERFORMANCE.md, "Pages that both threads touch").
struct PageProbe {
  bool ran = false;                   // false: fewer than two CPUs, or pinning failed
  std::array<int, 2> cpus{{-1, -1}};  // the CPUs of thread 0 and thread 1
  std::array<double, 2> shared_us{};  // median time a step per thread, pages shared [us]
  std::array<double, 2> apart_us{};   // the same, no page shared [us]
  int rounds = 0;                     // rounds of each layout, alternating
  int elements = 0, steps = 0;        // the arrays' length; steps per round and layout
};

PageProbe page_sharing_probe(int rounds);

// The page probe's line, as text or JSON, with the cores' distance before and after it.
void print_page_probe(int rounds, bool json);

}  // namespace decm::app
