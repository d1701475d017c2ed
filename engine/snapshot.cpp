// Snapshots: the complete state of a World in a compact versioned binary file, so that a
// run resumed from one continues bit for bit as if it had never stopped. Written to a
// temporary file, flushed to disc and renamed over the old one: a crash leaves either
// the old snapshot or the new, never half of one.
//
// Layout (little-endian): "DECMSNP1", u32 version, u64 payload bytes, u64 xxh3 of the
// payload, payload. The payload is the config text, then every scalar and array of
// World::Impl in the order of serialise() below.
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

template <class IO, class S>
void serialise(IO& io, S& s) {
  io.val(s.n);
  io.vec(s.x);
  io.vec(s.y);
  io.vec(s.th);
  io.vec(s.vx);
  io.vec(s.vy);
  io.vec(s.w);
  io.vec(s.dx);
  io.vec(s.dy);
  io.vec(s.dth);
  io.vec(s.fx);
  io.vec(s.fy);
  io.vec(s.tq);
  io.vec(s.r);
  io.vec(s.inv_m);
  io.vec(s.inv_i);
  io.vec(s.mass);
  io.vec(s.x0);
  io.vec(s.y0);
  io.vec(s.layer);
  io.vec(s.initial_pairs);
  std::uint64_t nw = s.walls.size();
  io.val(nw);
  if constexpr (std::is_same_v<IO, In>) io.need_items(nw, sizeof(Wall));
  s.walls.resize(nw);
  for (std::size_t q = 0; q < nw; ++q) {
    io.val(s.walls[q]);
  }
  io.vec(s.wall_shear);
  io.vec(s.elem_work_J);
  io.vec(s.wall_friction_J);
  io.vec(s.elem_damping_J);
  io.vec(s.pairs.i);
  io.vec(s.pairs.j);
  io.vec(s.pairs.shear);
  // The force slots in the layout of format 2 (numbered along the incidence), whatever
  // the layout in memory (NeighbourList: columns): files of either stay readable, and the
  // state hash does not depend on how the slots are laid out.
  std::vector<std::int32_t> slot_i, slot_j;
  std::vector<double> sfx, sfy, st;
  if constexpr (std::is_same_v<IO, Out>) s.pairs.slots_to_csr(slot_i, slot_j, sfx, sfy, st);
  io.vec(slot_i);
  io.vec(slot_j);
  io.vec(sfx);
  io.vec(sfy);
  io.vec(st);
  io.vec(s.pairs.friction_J);
  io.vec(s.pairs.damping_J);
  io.vec(s.pairs.inc_start);
  io.vec(s.pairs.inc);
  if constexpr (std::is_same_v<IO, In>) s.pairs.slots_from_csr(slot_i, slot_j, sfx, sfy, st);
  io.vec(s.pairs.x_ref);
  io.vec(s.pairs.y_ref);
  io.val(s.pairs.skin);
  io.val(s.pairs.builds);
  io.vec(s.wall_mask);
  io.vec(s.wall_pos_ref);
  io.val(s.rng.s);
  io.val(s.phase);
  io.val(s.time);
  io.val(s.step);
  io.val(s.settle_steps);
  io.val(s.settle_free_since);
  io.val(s.friction_J);
  io.val(s.damping_J);
  io.val(s.energy0_J);
  io.val(s.last_max_force_ratio);
  io.val(s.max_disp_since_build);
  // the measure references: part of what a resumed run must reproduce (metrics.csv)
  std::uint64_t nref = s.measure.references().size();
  io.val(nref);
  if constexpr (std::is_same_v<IO, In>) io.need_items(nref, 4 * 8);  // step, convergence and two counts each
  auto& refs = s.measure.references();
  refs.resize(nref);
  for (auto& rf : refs) {
    io.val(rf.step);
    io.val(rf.convergence_m);
    io.vec(rf.x);
    io.vec(rf.y);
  }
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

World World::load(const std::string& path, const Config& c) {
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
  // the payload's size against the file's before it is allocated
  const long at = std::ftell(f);
  const bool sized = at >= 0 && std::fseek(f, 0, SEEK_END) == 0;
  const long file_bytes = sized ? std::ftell(f) : -1;
  if (file_bytes < at || std::fseek(f, at, SEEK_SET) != 0 || size > static_cast<std::uint64_t>(file_bytes - at)) {
    std::fclose(f);
    throw std::runtime_error(path + ": snapshot is damaged (size or checksum)");
  }
  std::string payload(size, '\0');
  const bool complete = std::fread(payload.data(), 1, size, f) == size;
  std::fclose(f);
  if (!complete || XXH3_64bits(payload.data(), payload.size()) != hash)
    throw std::runtime_error(path + ": snapshot is damaged (size or checksum)");
  In in{payload.data(), payload.data() + payload.size()};
  std::string cfg_text;
  in.str(cfg_text);
  if (cfg_text != fingerprint(c))
    throw std::runtime_error(path +
                             ": snapshot was made with a different configuration; resume with the same "
                             "preset and --set options (see config.toml in the run directory)");
  // Build the World from the config (walls, laws, dt ...), then put the saved state in.
  World wd(c);
  serialise(in, *wd.impl_);
  wd.impl_->refresh_wall_candidates();
  if (in.p != in.end) throw std::runtime_error(path + ": snapshot has trailing data");
  return wd;
}

std::uint64_t World::state_hash() const {
  Out o;
  serialise(o, const_cast<World::Impl&>(*impl_));
  return XXH3_64bits(o.buf.data(), o.buf.size());
}

}  // namespace decm
