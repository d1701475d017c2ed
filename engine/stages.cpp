#include "engine/stages.h"

#include <unistd.h>
#include <xxhash.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "engine/fields.h"

namespace decm {

namespace {
constexpr char kMagic[8] = {'D', 'E', 'C', 'M', 'S', 'T', 'G', '1'};
// 2: a checksum after the header and after every record; 3: the walls as far as they
// reach, the backstop's foot, and each element's velocity
constexpr std::uint32_t kVersion = 3;
constexpr std::uint32_t kRecordMagic = 0x45475453u;  // "STGE"
constexpr std::size_t kMaxWalls = 8;
constexpr std::uint64_t kFixedHeaderBytes = 8 + 4 + 4 + 4;  // magic, version, n, meta bytes

// per element: x, y, theta, speed, force; from format 3 also vx, vy
std::uint64_t element_fields(std::uint32_t version) { return version >= 3 ? 7 : 5; }

std::uint64_t record_bytes_for(std::size_t n, std::uint32_t version) {
  return 4 + 4 + 8 + 8 + 8 + 8 + 4 + kMaxWalls * sizeof(WallSegment) + (version >= 3 ? 8 : 0) +
         element_fields(version) * 4 * std::uint64_t(n) + (version >= 2 ? 8 : 0);
}

// What a stage header and a frame share: the run's name, frictions and sizes, and the
// per-element fields that do not change from stage to stage.
template <class From, class To>
void copy_run_fields(const From& a, To& b) {
  b.title = a.title;
  b.mu_e = a.mu_e;
  b.mu_b = a.mu_b;
  b.length0_m = a.length0_m;
  b.height0_m = a.height0_m;
  b.r = a.r;
  b.x0 = a.x0;
  b.y0 = a.y0;
  b.layer = a.layer;
}

// Records and the header are built in memory, then written with their checksum.
template <class T>
void put(std::string& b, const T& v) {
  b.append(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
void put_vec(std::string& b, const std::vector<T>& v) {
  if (!v.empty()) b.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}
// Reads from a buffer the caller has checked is long enough.
struct Cursor {
  const char* p;
  template <class T>
  void get(T& v) {
    std::memcpy(&v, p, sizeof(T));
    p += sizeof(T);
  }
  template <class T>
  void get_vec(std::vector<T>& v, std::size_t n) {
    v.resize(n);
    if (n) std::memcpy(v.data(), p, n * sizeof(T));
    p += n * sizeof(T);
  }
};

std::uint64_t checksum(const std::string& b, std::size_t bytes) { return XXH3_64bits(b.data(), bytes); }

void write_all(std::FILE* f, const std::string& b, const std::string& path) {
  if (std::fwrite(b.data(), 1, b.size(), f) != b.size()) throw std::runtime_error(path + ": cannot write stage file");
}

std::string header_bytes(const StageHeader& h) {
  const std::string meta = nlohmann::json{{"title", h.title}, {"preset", h.preset},       {"mu_e", h.mu_e},
                                          {"mu_b", h.mu_b},   {"length0_m", h.length0_m}, {"height0_m", h.height0_m}}
                               .dump();
  std::string b(kMagic, 8);
  put(b, kVersion);
  put(b, static_cast<std::uint32_t>(h.size()));
  put(b, static_cast<std::uint32_t>(meta.size()));
  b += meta;
  put_vec(b, h.r);
  put_vec(b, h.x0);
  put_vec(b, h.y0);
  put_vec(b, h.layer);
  put(b, checksum(b, b.size()));
  return b;
}

std::string record_bytes(const Frame& f, std::size_t n) {
  std::string b;
  b.reserve(record_bytes_for(n, kVersion));
  put(b, kRecordMagic);
  put(b, static_cast<std::uint32_t>(record_bytes_for(n, kVersion)));
  put(b, f.step);
  put(b, f.time_s);
  put(b, f.convergence_m);
  put(b, f.backstop_x_m);
  WallSegment walls[kMaxWalls] = {};
  const auto nw = static_cast<std::uint32_t>(std::min(f.walls.size(), kMaxWalls));
  for (std::uint32_t w = 0; w < nw; ++w) walls[w] = f.walls[w];
  put(b, nw);
  b.append(reinterpret_cast<const char*>(walls), sizeof walls);
  put(b, static_cast<float>(f.foot_radius_m));
  put(b, static_cast<float>(f.foot_x_m));
  for (const auto* v : {&f.x, &f.y, &f.theta, &f.speed, &f.force, &f.vx, &f.vy}) {
    if (v->size() == n)
      put_vec(b, *v);
    else
      b.append(n * sizeof(float), '\0');
  }
  put(b, checksum(b, b.size()));
  return b;
}
}  // namespace

StageWriter::StageWriter(const std::string& path, const StageHeader& h, bool resume, std::int64_t keep_up_to_step)
    : path_(path), n_(h.size()) {
  if (resume) {
    // keep the complete records up to the snapshot's step, drop the rest; a file that
    // cannot be read is an error (the caller decides), never silently started again
    const StageReader rd(path);
    if (rd.header().size() != n_)
      throw std::runtime_error(path + ": holds " + std::to_string(rd.header().size()) + " elements, the run " +
                               std::to_string(n_));
    std::size_t k = 0;
    while (k < rd.count() && rd.steps()[k] <= keep_up_to_step) ++k;
    if (rd.version() < kVersion) {
      // an older format: the kept records are written again in this one, so that every
      // record of the file has a checksum
      const std::string tmp = path + ".tmp";
      std::FILE* g = std::fopen(tmp.c_str(), "wb");
      if (!g) throw std::runtime_error(tmp + ": cannot create stage file");
      StageHeader kept = rd.header();
      write_all(g, header_bytes(kept), tmp);
      for (std::size_t q = 0; q < k; ++q) write_all(g, record_bytes(rd.read(q), n_), tmp);
      if (std::fclose(g) != 0 || std::rename(tmp.c_str(), path.c_str()) != 0)
        throw std::runtime_error(path + ": cannot rewrite the stage file in format " + std::to_string(kVersion));
    } else if (truncate(path.c_str(), static_cast<off_t>(rd.record_offset(k))) != 0) {
      throw std::runtime_error(path + ": cannot truncate stage file");
    }
    file_ = std::fopen(path.c_str(), "ab");
    if (!file_) throw std::runtime_error(path + ": cannot open for appending");
    return;
  }
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw std::runtime_error(path + ": cannot create stage file");
  write_all(file_, header_bytes(h), path);
  std::fflush(file_);
}

StageWriter::~StageWriter() {
  if (file_) std::fclose(file_);
}

void StageWriter::append(const Frame& f) {
  if (f.size() != n_) throw std::runtime_error(path_ + ": frame size differs from stage header");
  write_all(file_, record_bytes(f, n_), path_);
}

void StageWriter::flush() {
  if (file_) std::fflush(file_);
}

StageReader::StageReader(const std::string& path) : path_(path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw std::runtime_error(path + ": cannot open stage file");
  struct Closer {
    std::FILE* f;
    ~Closer() { std::fclose(f); }
  } closer{f};
  std::fseek(f, 0, SEEK_END);
  const long end = std::ftell(f);
  const std::uint64_t file_bytes = end > 0 ? static_cast<std::uint64_t>(end) : 0;
  std::fseek(f, 0, SEEK_SET);
  std::string head(kFixedHeaderBytes, '\0');
  if (std::fread(head.data(), 1, head.size(), f) != head.size() || std::memcmp(head.data(), kMagic, 8) != 0)
    throw std::runtime_error(path + ": not a DECM stage file");
  std::uint32_t n = 0, mb = 0;
  Cursor c{head.data() + 8};
  c.get(version_);
  c.get(n);
  c.get(mb);
  if (version_ < 1 || version_ > kVersion)
    throw std::runtime_error(path + ": stage file format " + std::to_string(version_) + ", this program reads 1 to " +
                             std::to_string(kVersion));
  const std::uint64_t rest = std::uint64_t(mb) + 16 * std::uint64_t(n) + (version_ >= 2 ? 8 : 0);
  if (kFixedHeaderBytes + rest > file_bytes) throw std::runtime_error(path + ": the stage file's header is cut short");
  head.resize(kFixedHeaderBytes + rest);
  if (std::fread(head.data() + kFixedHeaderBytes, 1, rest, f) != rest)
    throw std::runtime_error(path + ": the stage file's header is cut short");
  if (version_ >= 2) {
    std::uint64_t want = 0;
    std::memcpy(&want, head.data() + head.size() - 8, 8);
    if (checksum(head, head.size() - 8) != want)
      throw std::runtime_error(path + ": the stage file's header is damaged (checksum)");
  }
  const std::string meta(head.data() + kFixedHeaderBytes, mb);
  c.p = head.data() + kFixedHeaderBytes + mb;
  c.get_vec(header_.r, n);
  c.get_vec(header_.x0, n);
  c.get_vec(header_.y0, n);
  c.get_vec(header_.layer, n);
  try {
    const nlohmann::json j = nlohmann::json::parse(meta);
    header_.title = j.value("title", std::string());
    header_.preset = j.value("preset", std::string());
    header_.mu_e = j.value("mu_e", 0.0);
    header_.mu_b = j.value("mu_b", 0.0);
    header_.length0_m = j.value("length0_m", 0.0);
    header_.height0_m = j.value("height0_m", 0.0);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": the stage file's header is damaged (its metadata is not JSON: " + e.what() +
                             ")");
  }
  data_offset_ = head.size();
  record_bytes_ = record_bytes_for(n, version_);
  // every record is checked now, so that a damaged one is reported by its number before
  // anything is drawn from the file, and the index (steps, convergence) can be trusted
  const std::uint64_t records = (file_bytes - data_offset_) / record_bytes_;
  tail_bytes_ = (file_bytes - data_offset_) % record_bytes_;
  std::string rec;
  for (std::uint64_t k = 0; k < records; ++k) {
    const Frame fr = read_record(f, k, rec, true);
    steps_.push_back(fr.step);
    convergence_.push_back(fr.convergence_m);
  }
}

std::uint64_t StageReader::record_offset(std::size_t k) const { return data_offset_ + k * record_bytes_; }

// Record k from f: checked (magic, size and, from format 2, its checksum); with
// index_only only step, time and convergence are filled.
Frame StageReader::read_record(std::FILE* f, std::uint64_t k, std::string& rec, bool index_only) const {
  rec.resize(record_bytes_);
  const auto fail = [&](const std::string& what) {
    throw std::runtime_error(path_ + ": record " + std::to_string(k) + " (stage " + std::to_string(k) + ") " + what);
  };
  if (std::fseek(f, static_cast<long>(record_offset(k)), SEEK_SET) != 0 ||
      std::fread(rec.data(), 1, rec.size(), f) != rec.size())
    fail("is cut short");
  Cursor c{rec.data()};
  std::uint32_t rm = 0, rb = 0;
  c.get(rm);
  c.get(rb);
  if (rm != kRecordMagic || rb != record_bytes_) fail("is damaged (no record starts there)");
  if (version_ >= 2) {
    std::uint64_t want = 0;
    std::memcpy(&want, rec.data() + rec.size() - 8, 8);
    if (checksum(rec, rec.size() - 8) != want) fail("is damaged (checksum)");
  }
  Frame fr;
  c.get(fr.step);
  c.get(fr.time_s);
  c.get(fr.convergence_m);
  c.get(fr.backstop_x_m);
  if (index_only) return fr;
  const std::size_t n = header_.size();
  std::uint32_t nw = 0;
  WallSegment walls[kMaxWalls];
  c.get(nw);
  std::memcpy(walls, c.p, sizeof walls);
  c.p += sizeof walls;
  if (version_ >= 3) {
    float foot_r = 0, foot_x = 0;
    c.get(foot_r);
    c.get(foot_x);
    fr.foot_radius_m = foot_r;
    fr.foot_x_m = foot_x;
  }
  c.get_vec(fr.x, n);
  c.get_vec(fr.y, n);
  c.get_vec(fr.theta, n);
  c.get_vec(fr.speed, n);
  c.get_vec(fr.force, n);
  if (version_ >= 3) {
    c.get_vec(fr.vx, n);
    c.get_vec(fr.vy, n);
  }
  fr.walls.assign(walls, walls + std::min<std::size_t>(nw, kMaxWalls));
  copy_run_fields(header_, fr);
  return fr;
}

Frame StageReader::read(std::size_t k) const {
  if (k >= count()) throw std::runtime_error(path_ + ": no stage " + std::to_string(k));
  std::FILE* f = std::fopen(path_.c_str(), "rb");
  if (!f) throw std::runtime_error(path_ + ": cannot open stage file");
  struct Closer {
    std::FILE* f;
    ~Closer() { std::fclose(f); }
  } closer{f};
  std::string rec;
  return read_record(f, k, rec, false);
}

std::size_t StageReader::nearest(double c) const {
  std::size_t best = 0;
  for (std::size_t k = 1; k < count(); ++k)
    if (std::abs(convergence_[k] - c) < std::abs(convergence_[best] - c)) best = k;
  return best;
}

StageHeader StageHeader::of(const Frame& f, const std::string& preset) {
  StageHeader h;
  copy_run_fields(f, h);
  h.preset = preset;
  return h;
}

void fill_interval_fields(const Frame& then, Frame& now, double neighbour_factor) {
  const auto pairs = find_neighbours(then.x, then.y, then.r, neighbour_factor);
  now.shift = neighbour_shift(pairs, now.x, now.y, now.size());
  now.uplift = uplift(then.y, now.y);
  now.interval_m = now.convergence_m - then.convergence_m;
}

}  // namespace decm
