// Snapshots: the complete state of a World in a compact versioned binary file, so that a
// run resumed from one continues bit for bit as if it had never stopped. Written to a
// temporary file, flushed to disc and renamed over the old one: a crash leaves either
// the old snapshot or the new, never half of one.
//
// Layout (little-endian): "DECMSNP1", u32 version, u64 payload bytes, u64 xxh3 of the
// payload, payload. The payload is the config text, then every scalar and array of
// World::Impl (its parts: particles, contacts, walls ...) in the order of serialise()
// below.
#include "engine/snapshot.h"

#include <fcntl.h>
#include <unistd.h>
#include <xxhash.h>

#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "engine/preset.h"
#include "engine/world_impl.h"

namespace decm {

namespace {
constexpr char kMagic[8] = {'D', 'E', 'C', 'M', 'S', 'N', 'P', '1'};
constexpr std::uint32_t kVersion = 2;  // 2: friction per wall, measure references

// Writes or reads the same sequence of fields: one function keeps the two in step.
struct Out {
  std::string buf;
  template <class T>
  void val(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    buf.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    val(static_cast<std::uint64_t>(v.size()));
    if (!v.empty()) buf.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void str(const std::string& s) {
    val(static_cast<std::uint64_t>(s.size()));
    buf.append(s);
  }
};
struct In {
  const char* p;
  const char* end;
  void need(std::size_t k) {
    if (static_cast<std::size_t>(end - p) < k) throw std::runtime_error("snapshot is cut short");
  }
  // room for k items of `each` bytes, before anything is allocated for them (k * each
  // could wrap around)
  void need_items(std::uint64_t k, std::size_t each) {
    if (k > static_cast<std::size_t>(end - p) / each) throw std::runtime_error("snapshot is cut short");
  }
  template <class T>
  void val(T& v) {
    need(sizeof(T));
    std::memcpy(&v, p, sizeof(T));
    p += sizeof(T);
  }
  template <class T>
  void vec(std::vector<T>& v) {
    std::uint64_t k = 0;
    val(k);
    need_items(k, sizeof(T));
    v.resize(k);
    if (k) std::memcpy(v.data(), p, k * sizeof(T));
    p += k * sizeof(T);
  }
  void str(std::string& s) {
    std::uint64_t k = 0;
    val(k);
    need(k);
    s.assign(p, k);
    p += k;
  }
};

// A payload that passed its checksum but does not hold a state this config makes (written
// by another program, or damaged before it was summed): refused here rather than indexed
// out of bounds later.
[[noreturn]] void invalid(const std::string& what) {
  throw std::runtime_error("snapshot does not hold a valid state: " + what);
}

// The neighbour list as read, against what its pairs make it: pairs (i < j < n) in
// strictly increasing order with their arrays of one length, element e's incidences
// 2 * pair + (e is j) in pair order from inc_start[e], and each pair's two slots (si, sj,
// numbered along the incidence) at its incidences. Before slots_from_csr, which indexes
// by all of them. An element then has fewer slots than there are elements.
void check_pairs(const NeighbourList& l, std::size_t n, const std::vector<std::int32_t>& si,
                 const std::vector<std::int32_t>& sj, const std::vector<double>& fx, const std::vector<double>& fy,
                 const std::vector<double>& t) {
  const std::size_t np = l.i.size();
  if (l.j.size() != np || l.shear.size() != np || l.friction_J.size() != np || l.damping_J.size() != np ||
      si.size() != np || sj.size() != np)
    invalid("the neighbour pairs' arrays differ in length");
  if (l.inc_start.size() != n + 1 || l.inc.size() != 2 * np || fx.size() != 2 * np || fy.size() != 2 * np ||
      t.size() != 2 * np)
    invalid("the neighbour list's incidence does not fit its pairs");
  std::vector<std::int64_t> count(n, 0);
  for (std::size_t p = 0; p < np; ++p) {
    const std::int64_t a = l.i[p], b = l.j[p];
    if (a < 0 || a >= b || b >= static_cast<std::int64_t>(n)) invalid("a neighbour pair's elements are out of range");
    if (p > 0 && (l.i[p - 1] > a || (l.i[p - 1] == a && l.j[p - 1] >= b)))
      invalid("the neighbour pairs are not in order");
    ++count[static_cast<std::size_t>(a)];
    ++count[static_cast<std::size_t>(b)];
  }
  if (l.inc_start[0] != 0) invalid("the neighbour list's incidence does not fit its pairs");
  for (std::size_t e = 0; e < n; ++e)
    if (std::int64_t{l.inc_start[e + 1]} != std::int64_t{l.inc_start[e]} + count[e])
      invalid("the neighbour list's incidence does not fit its pairs");
  std::vector<std::int64_t> fill(l.inc_start.begin(), l.inc_start.end() - 1);
  for (std::size_t p = 0; p < np; ++p) {
    const std::int64_t at_i = fill[static_cast<std::size_t>(l.i[p])]++, at_j = fill[static_cast<std::size_t>(l.j[p])]++;
    const auto pair = static_cast<std::int64_t>(2 * p);
    if (l.inc[static_cast<std::size_t>(at_i)] != pair || l.inc[static_cast<std::size_t>(at_j)] != pair + 1)
      invalid("the neighbour list's incidence does not fit its pairs");
    if (si[p] != at_i || sj[p] != at_j) invalid("a neighbour pair's force slots are not its own");
  }
}

template <class IO, class S>
void serialise(IO& io, S& s) {
  // reading: s is the World the config builds, so its element count is the one to hold
  const std::size_t n_config = s.particles.n;
  io.val(s.particles.n);
  if constexpr (std::is_same_v<IO, In>)
    if (s.particles.n != n_config)
      invalid(std::to_string(s.particles.n) + " elements, the config makes " + std::to_string(n_config));
  io.vec(s.particles.x);
  io.vec(s.particles.y);
  io.vec(s.particles.th);
  io.vec(s.particles.vx);
  io.vec(s.particles.vy);
  io.vec(s.particles.w);
  io.vec(s.particles.dx);
  io.vec(s.particles.dy);
  io.vec(s.particles.dth);
  io.vec(s.particles.fx);
  io.vec(s.particles.fy);
  io.vec(s.particles.tq);
  io.vec(s.particles.r);
  io.vec(s.particles.inv_m);
  io.vec(s.particles.inv_i);
  io.vec(s.particles.mass);
  io.vec(s.origins.x0);
  io.vec(s.origins.y0);
  io.vec(s.origins.layer);
  io.vec(s.measures.initial_pairs);
  std::uint64_t nw = s.walls.list.size();
  io.val(nw);
  if constexpr (std::is_same_v<IO, In>) {
    if (nw != s.walls.list.size())
      invalid(std::to_string(nw) + " walls, the config makes " + std::to_string(s.walls.list.size()));
    io.need_items(nw, sizeof(Wall));
  }
  s.walls.list.resize(nw);
  for (std::size_t q = 0; q < nw; ++q) {
    io.val(s.walls.list[q]);
  }
  io.vec(s.walls.shear);
  io.vec(s.energy.work_J);
  io.vec(s.energy.wall_friction_J);
  io.vec(s.energy.damping_J);
  io.vec(s.contacts.pairs.i);
  io.vec(s.contacts.pairs.j);
  io.vec(s.contacts.pairs.shear);
  // The force slots in the layout of format 2 (numbered along the incidence), whatever
  // the layout in memory (NeighbourList: columns): files of either stay readable, and the
  // state hash does not depend on how the slots are laid out.
  std::vector<std::int32_t> slot_i, slot_j;
  std::vector<double> sfx, sfy, st;
  if constexpr (std::is_same_v<IO, Out>) s.contacts.pairs.slots_to_csr(slot_i, slot_j, sfx, sfy, st);
  io.vec(slot_i);
  io.vec(slot_j);
  io.vec(sfx);
  io.vec(sfy);
  io.vec(st);
  io.vec(s.contacts.pairs.friction_J);
  io.vec(s.contacts.pairs.damping_J);
  io.vec(s.contacts.pairs.inc_start);
  io.vec(s.contacts.pairs.inc);
  if constexpr (std::is_same_v<IO, In>) {
    check_pairs(s.contacts.pairs, s.particles.n, slot_i, slot_j, sfx, sfy, st);
    s.contacts.pairs.slots_from_csr(slot_i, slot_j, sfx, sfy, st);
  }
  io.vec(s.contacts.pairs.x_ref);
  io.vec(s.contacts.pairs.y_ref);
  io.val(s.contacts.pairs.skin);
  io.val(s.contacts.pairs.builds);
  io.vec(s.walls.mask);
  io.vec(s.walls.pos_ref);
  io.val(s.rng.s);
  io.val(s.clock.phase);
  io.val(s.clock.time);
  io.val(s.clock.step);
  io.val(s.settle.steps);
  io.val(s.settle.free_since);
  io.val(s.energy.folded_friction_J);
  io.val(s.energy.folded_damping_J);
  io.val(s.energy.energy0_J);
  io.val(s.settle.last_max_force_ratio);
  io.val(s.contacts.max_disp2_since_build);
  // the measure references: part of what a resumed run must reproduce (metrics.csv)
  std::uint64_t nref = s.measures.tracker.references().size();
  io.val(nref);
  if constexpr (std::is_same_v<IO, In>) io.need_items(nref, 4 * 8);  // step, convergence and two counts each
  auto& refs = s.measures.tracker.references();
  refs.resize(nref);
  for (auto& rf : refs) {
    io.val(rf.step);
    io.val(rf.convergence_m);
    io.vec(rf.x);
    io.vec(rf.y);
  }
}

// The rest of the state as read (s), against the World the config builds (its walls in
// `walls`): every per-element array of n, every per-wall one of the walls' count, the
// walls those the config places, indices and the phase in range.
void check_state(const World::Impl& s, const std::vector<Wall>& walls) {
  const std::size_t n = s.particles.n, nw = walls.size();
  for (const auto* v :
       {&s.particles.x,          &s.particles.y,         &s.particles.th, &s.particles.vx,    &s.particles.vy,
        &s.particles.w,          &s.particles.dx,        &s.particles.dy, &s.particles.dth,   &s.particles.fx,
        &s.particles.fy,         &s.particles.tq,        &s.particles.r,  &s.particles.inv_m, &s.particles.inv_i,
        &s.particles.mass,       &s.origins.x0,          &s.origins.y0,   &s.energy.work_J,   &s.energy.damping_J,
        &s.contacts.pairs.x_ref, &s.contacts.pairs.y_ref})
    if (v->size() != n) invalid("an element array holds " + std::to_string(v->size()) + " of " + std::to_string(n));
  if (s.origins.layer.size() != n || s.walls.mask.size() != n)
    invalid("an element array's length differs from the elements'");
  if (s.walls.shear.size() != nw * n || s.energy.wall_friction_J.size() != nw * n || s.walls.pos_ref.size() != nw)
    invalid("a wall array's length differs from the walls'");
  for (const std::uint8_t mask : s.walls.mask)
    if (nw < 8 && (mask >> nw) != 0) invalid("an element's wall candidates name a wall there is not");
  for (std::size_t q = 0; q < nw; ++q) {
    // the flag's byte as it is: a bool that holds neither 0 nor 1 may not even be read
    unsigned char vertical = 0;
    std::memcpy(&vertical, &s.walls.list[q].vertical, 1);
    if (s.walls.list[q].kind != walls[q].kind || vertical != static_cast<unsigned char>(walls[q].vertical) ||
        s.walls.list[q].side != walls[q].side)
      invalid("wall " + std::to_string(q) + " is not the one the config places");
  }
  for (const NeighbourPair& p : s.measures.initial_pairs)
    if (p.i < 0 || p.j < 0 || static_cast<std::size_t>(p.i) >= n || static_cast<std::size_t>(p.j) >= n)
      invalid("an initial neighbour pair's elements are out of range");
  for (const auto& rf : s.measures.tracker.references())
    if (rf.x.size() != n || rf.y.size() != n) invalid("a measure reference's length differs from the elements'");
  if (s.clock.phase != Phase::Settling && s.clock.phase != Phase::Compressing && s.clock.phase != Phase::Done)
    invalid("unknown phase " + std::to_string(static_cast<int>(s.clock.phase)));
}

// The configuration as it bears on the state: the TOML without its comment line (which
// names the file it came from, and a resumed run may spell that path differently).
std::string fingerprint(const Config& c) {
  const std::string t = to_toml(c);
  const auto nl = t.find('\n');
  return nl == std::string::npos ? t : t.substr(nl + 1);
}

std::string payload_of(const World::Impl& s) {
  Out o;
  o.str(fingerprint(s.cfg));
  serialise(o, const_cast<World::Impl&>(s));  // Out only reads
  return std::move(o.buf);
}
}  // namespace

void World::save(const std::string& path) const {
  const std::string payload = payload_of(*impl_);
  const std::uint64_t size = payload.size();
  const std::uint64_t hash = XXH3_64bits(payload.data(), payload.size());
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error(tmp + ": cannot write snapshot");
  bool ok = std::fwrite(kMagic, 1, 8, f) == 8 && std::fwrite(&kVersion, 4, 1, f) == 1 &&
            std::fwrite(&size, 8, 1, f) == 1 && std::fwrite(&hash, 8, 1, f) == 1 &&
            std::fwrite(payload.data(), 1, payload.size(), f) == payload.size();
  ok = std::fflush(f) == 0 && ok;
  ok = ::fsync(::fileno(f)) == 0 && ok;
  ok = std::fclose(f) == 0 && ok;
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": writing the snapshot failed");
  }
}

std::string read_snapshot_payload(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw std::runtime_error(path + ": cannot open snapshot");
  char magic[8];
  std::uint32_t version = 0;
  std::uint64_t size = 0, hash = 0;
  if (std::fread(magic, 1, 8, f) != 8 || std::memcmp(magic, kMagic, 8) != 0 || std::fread(&version, 4, 1, f) != 1 ||
      std::fread(&size, 8, 1, f) != 1 || std::fread(&hash, 8, 1, f) != 1) {
    std::fclose(f);
    throw std::runtime_error(path + ": not a DECM snapshot");
  }
  if (version != kVersion) {
    std::fclose(f);
    throw std::runtime_error(path + ": snapshot version " + std::to_string(version) + ", this program reads " +
                             std::to_string(kVersion));
  }
  // the size before the allocation: a damaged size field must not ask for the moon
  std::fseek(f, 0, SEEK_END);
  const long end = std::ftell(f);
  constexpr std::uint64_t kFraming = 8 + 4 + 8 + 8;
  if (end < 0 || static_cast<std::uint64_t>(end) != kFraming + size) {
    std::fclose(f);
    throw std::runtime_error(path + ": snapshot is damaged (" + std::to_string(end) + " bytes, its header says " +
                             std::to_string(kFraming + size) + ")");
  }
  std::fseek(f, static_cast<long>(kFraming), SEEK_SET);
  std::string payload(size, '\0');
  const bool complete = std::fread(payload.data(), 1, size, f) == size;
  std::fclose(f);
  if (!complete || XXH3_64bits(payload.data(), payload.size()) != hash)
    throw std::runtime_error(path + ": snapshot is damaged (checksum)");
  return payload;
}

World World::load(const std::string& path, const Config& c) {
  const std::string payload = read_snapshot_payload(path);
  In in{payload.data(), payload.data() + payload.size()};
  std::string cfg_text;
  in.str(cfg_text);
  if (cfg_text != fingerprint(c))
    throw std::runtime_error(path +
                             ": snapshot was made with a different configuration; resume with the same "
                             "preset and --set options (see config.toml in the run directory)");
  // Build the World from the config (walls, laws, dt ...), then put the saved state in.
  World wd(c);
  const std::vector<Wall> walls = wd.impl_->walls.list;
  try {
    serialise(in, *wd.impl_);
    check_state(*wd.impl_, walls);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  wd.impl_->walls.refresh_candidates();
  if (in.p != in.end) throw std::runtime_error(path + ": snapshot has trailing data");
  return wd;
}

std::uint64_t World::state_hash() const {
  Out o;
  serialise(o, const_cast<World::Impl&>(*impl_));
  return XXH3_64bits(o.buf.data(), o.buf.size());
}

}  // namespace decm
