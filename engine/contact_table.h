#pragma once
// ContactTable: the element pairs that may touch (the neighbour list, each pair with its
// shear history and energy tallies), the law they follow, and the pair kernel's packed
// copy of the element state. Owned by World::Impl; inside a step each thread writes only
// its own pairs' slots and its own elements' records.
#include <cstddef>
#include <cstdint>
#include <new>
#include <vector>

#include "engine/config.h"
#include "engine/contact_law.h"
#include "engine/neighbour_list.h"

namespace decm {

struct Particles;
struct EnergyLedger;
class Scheduler;

// The standard allocator aligned to a 64-byte cache line, for an array read a line at a
// time (the pair kernel's packed element records).
template <class T>
struct CacheLineAllocator {
  using value_type = T;
  CacheLineAllocator() = default;
  template <class U>
  CacheLineAllocator(const CacheLineAllocator<U>&) {}
  T* allocate(std::size_t k) { return static_cast<T*>(::operator new (k * sizeof(T), std::align_val_t{64})); }
  void deallocate(T* p, std::size_t) { ::operator delete (p, std::align_val_t{64}); }
  template <class U>
  bool operator==(const CacheLineAllocator<U>&) const {
    return true;
  }
};

// The contact law of a material against another (elements, or an element and a wall):
// dashpots a fraction of the critical value 2 sqrt(k m) of an element of radius R; for a
// pair of equal elements and for a wall it is the same dashpot (as in the paper).
ContactLaw law_for(const Config& c, double mu, double cohesion_N);

struct ContactTable {
  NeighbourList pairs;  // hot: walked by every step's pair phase
  ContactLaw law{};     // between two elements
  double skin = 0;      // the list's reach beyond contact [m]
  // the largest squared displacement of any element since the last build [m^2]
  double max_disp2_since_build = 0;
  // the element state the pair kernel reads, interleaved (PairKernelArgs::packed), when
  // the kernel path reads it: written by the element kernel as it moves the elements (the
  // paper's update, Verlet's drift), or else copied from the arrays at the start of the
  // force evaluation. Never saved.
  std::vector<double, CacheLineAllocator<double>> packed;
  // packed holds the arrays' values: set by the phases that wrote every record, cleared
  // by any other and on entering step() or run() (between calls the elements may have
  // been changed from outside, engine/testing.h)
  bool packed_fresh = false;

  // An element has moved more than half the skin since the last build.
  bool moved_half_skin() const { return max_disp2_since_build > 0.25 * skin * skin; }
  // Rebuilds the list from the elements' positions (the tallies of vanished pairs into
  // the ledger), on the scheduler's team.
  void rebuild(const Particles& p, EnergyLedger& e, Scheduler& sched);
  std::size_t bytes() const;
};

}  // namespace decm
