#pragma once
// What sharing 4 kB pages costs two threads on this machine (decm bench --pages): two
// threads pinned to the process's first two CPUs step disjoint halves of 24 arrays the
// size of Table 1's element arrays, meeting at a spin rendezvous every step, once with the
// arrays back to back (the pages at each array's split and at each junction between two
// arrays hold both threads' data, as the World's arrays do) and once with a 4 kB hole at
// each split and a 4 kB gap after each array (no page holds both threads' data; the same
// offsets within a page, so the same cache sets). No cache line is shared in either
// layout. On this project's VMs, with the two virtual CPUs far apart, the shared pages
// cost each thread 6-9 % (docs/PERFORMANCE.md, "Pages that both threads touch").
#include <array>

namespace decm::app {

struct PageProbe {
  bool ran = false;                      // false: fewer than two CPUs, or pinning failed
  std::array<int, 2> cpus{{-1, -1}};     // the CPUs of thread 0 and thread 1
  std::array<double, 2> shared_us{};     // median time a step per thread, pages shared [us]
  std::array<double, 2> apart_us{};      // the same, no page shared [us]
  int rounds = 0;                        // rounds of each layout, alternating
  int elements = 0, steps = 0;           // the arrays' length; steps per round and layout
};

PageProbe page_sharing_probe(int rounds);

}  // namespace decm::app
