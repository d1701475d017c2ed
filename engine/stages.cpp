#include "engine/stages.h"

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "engine/fields.h"

namespace decm {

namespace {
constexpr char kMagic[8] = {'D', 'E', 'C', 'M', 'S', 'T', 'G', '1'};
constexpr std::uint32_t kVersion = 1;
constexpr std::uint32_t kRecordMagic = 0x45475453u;  // "STGE"
constexpr std::size_t kMaxWalls = 8;

std::uint64_t record_bytes_for(std::size_t n) {
  return 4 + 4 + 8 + 8 + 8 + 8 + 4 + kMaxWalls * sizeof(WallDraw) + 5 * 4 * n;
}

std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o;
}

// Tiny reader for the flat JSON object we write ourselves.
std::string json_get(const std::string& j, const std::string& key) {
  const auto k = j.find("\"" + key + "\":");
  if (k == std::string::npos) return {};
  auto p = k + key.size() + 3;
  if (p < j.size() && j[p] == '"') {
    std::string o;
    for (++p; p < j.size() && j[p] != '"'; ++p) {
      if (j[p] == '\\' && p + 1 < j.size()) ++p;
      o += j[p];
    }
    return o;
  }
  const auto e = j.find_first_of(",}", p);
  return j.substr(p, e - p);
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

template <class T>
void put(std::FILE* f, const T& v) {
  std::fwrite(&v, sizeof(T), 1, f);
}
template <class T>
void put_vec(std::FILE* f, const std::vector<T>& v) {
  if (!v.empty()) std::fwrite(v.data(), sizeof(T), v.size(), f);
}
template <class T>
bool get(std::FILE* f, T& v) {
  return std::fread(&v, sizeof(T), 1, f) == 1;
}
template <class T>
bool get_vec(std::FILE* f, std::vector<T>& v, std::size_t n) {
  v.resize(n);
  return n == 0 || std::fread(v.data(), sizeof(T), n, f) == n;
}
}  // namespace

StageWriter::StageWriter(const std::string& path, const StageHeader& h, bool resume, std::int64_t keep_up_to_step)
    : path_(path), n_(h.size()) {
  if (resume) {
    // keep the complete records up to the snapshot's step, drop the rest
    std::uint64_t keep_bytes = 0;
    try {
      StageReader rd(path);
      if (rd.header().size() != n_) throw std::runtime_error("element count differs");
      std::size_t k = 0;
      while (k < rd.count() && rd.steps()[k] <= keep_up_to_step) ++k;
      const std::uint64_t rb = record_bytes_for(n_);
      std::uint64_t header_bytes = 8 + 4 + 4 + 4;
      {
        std::FILE* g = std::fopen(path.c_str(), "rb");
        char m[8];
        std::uint32_t ver = 0, nn = 0, mb = 0;
        if (std::fread(m, 1, 8, g) != 8 || !get(g, ver) || !get(g, nn) || !get(g, mb)) {
          std::fclose(g);
          throw std::runtime_error("bad header");
        }
        std::fclose(g);
        header_bytes += mb + n_ * (4 * 3 + 4);
      }
      keep_bytes = header_bytes + k * rb;
    } catch (const std::exception&) {
      keep_bytes = 0;
    }
    if (keep_bytes > 0) {
      if (truncate(path.c_str(), static_cast<off_t>(keep_bytes)) != 0)
        throw std::runtime_error(path + ": cannot truncate stage file");
      file_ = std::fopen(path.c_str(), "ab");
      if (!file_) throw std::runtime_error(path + ": cannot open for appending");
      return;
    }
  }
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw std::runtime_error(path + ": cannot create stage file");
  std::string meta = "{\"title\":\"" + json_escape(h.title) + "\",\"preset\":\"" + json_escape(h.preset) +
                     "\",\"mu_e\":" + std::to_string(h.mu_e) + ",\"mu_b\":" + std::to_string(h.mu_b) +
                     ",\"length0_m\":" + std::to_string(h.length0_m) + ",\"height0_m\":" + std::to_string(h.height0_m) +
                     "}";
  std::fwrite(kMagic, 1, 8, file_);
  put(file_, kVersion);
  put(file_, static_cast<std::uint32_t>(n_));
  put(file_, static_cast<std::uint32_t>(meta.size()));
  std::fwrite(meta.data(), 1, meta.size(), file_);
  put_vec(file_, h.r);
  put_vec(file_, h.x0);
  put_vec(file_, h.y0);
  put_vec(file_, h.layer);
  std::fflush(file_);
}

StageWriter::~StageWriter() {
  if (file_) std::fclose(file_);
}

void StageWriter::append(const Frame& f) {
  if (f.size() != n_) throw std::runtime_error(path_ + ": frame size differs from stage header");
  put(file_, kRecordMagic);
  put(file_, static_cast<std::uint32_t>(record_bytes_for(n_)));
  put(file_, f.step);
  put(file_, f.time_s);
  put(file_, f.convergence_m);
  put(file_, f.backstop_x_m);
  WallDraw walls[kMaxWalls] = {};
  const auto nw = static_cast<std::uint32_t>(std::min(f.walls.size(), kMaxWalls));
  for (std::uint32_t w = 0; w < nw; ++w) walls[w] = f.walls[w];
  put(file_, nw);
  std::fwrite(walls, sizeof(WallDraw), kMaxWalls, file_);
  auto field = [&](const std::vector<float>& v) {
    if (v.size() == n_) {
      put_vec(file_, v);
    } else {
      const std::vector<float> zero(n_, 0.0f);
      put_vec(file_, zero);
    }
  };
  field(f.x);
  field(f.y);
  field(f.theta);
  field(f.speed);
  field(f.force);
}

void StageWriter::flush() {
  if (file_) std::fflush(file_);
}

StageReader::StageReader(const std::string& path) : path_(path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw std::runtime_error(path + ": cannot open stage file");
  char m[8];
  std::uint32_t ver = 0, n = 0, mb = 0;
  if (std::fread(m, 1, 8, f) != 8 || std::memcmp(m, kMagic, 8) != 0 || !get(f, ver) || ver != kVersion || !get(f, n) ||
      !get(f, mb)) {
    std::fclose(f);
    throw std::runtime_error(path + ": not a DECM stage file (version 1)");
  }
  // The header's sizes against the file's before anything is allocated for them: a
  // damaged count would otherwise ask for up to 4 GB of metadata and 64 GB of fields.
  const long at = std::ftell(f);
  const bool sized = at >= 0 && std::fseek(f, 0, SEEK_END) == 0;
  const long file_bytes = sized ? std::ftell(f) : -1;
  if (file_bytes < 0 || std::fseek(f, at, SEEK_SET) != 0 ||
      static_cast<std::uint64_t>(at) + mb + std::uint64_t{n} * (4 * 3 + 4) > static_cast<std::uint64_t>(file_bytes)) {
    std::fclose(f);
    throw std::runtime_error(path + ": stage file header is cut short");
  }
  std::string meta(mb, '\0');
  if (std::fread(meta.data(), 1, mb, f) != mb || !get_vec(f, header_.r, n) || !get_vec(f, header_.x0, n) ||
      !get_vec(f, header_.y0, n) || !get_vec(f, header_.layer, n)) {
    std::fclose(f);
    throw std::runtime_error(path + ": stage file header is cut short");
  }
  header_.title = json_get(meta, "title");
  header_.preset = json_get(meta, "preset");
  header_.mu_e = std::atof(json_get(meta, "mu_e").c_str());
  header_.mu_b = std::atof(json_get(meta, "mu_b").c_str());
  header_.length0_m = std::atof(json_get(meta, "length0_m").c_str());
  header_.height0_m = std::atof(json_get(meta, "height0_m").c_str());
  data_offset_ = static_cast<std::uint64_t>(std::ftell(f));
  record_bytes_ = record_bytes_for(n);
  // index the complete records
  for (std::uint64_t off = data_offset_;; off += record_bytes_) {
    if (std::fseek(f, static_cast<long>(off), SEEK_SET) != 0) break;
    std::uint32_t rm = 0, rb = 0;
    std::int64_t step = 0;
    double t = 0, c = 0;
    if (!get(f, rm) || !get(f, rb) || !get(f, step) || !get(f, t) || !get(f, c)) break;
    if (rm != kRecordMagic || rb != record_bytes_) break;
    // complete only if its last byte exists
    if (std::fseek(f, static_cast<long>(off + record_bytes_ - 1), SEEK_SET) != 0) break;
    unsigned char last;
    if (std::fread(&last, 1, 1, f) != 1) break;
    steps_.push_back(step);
    convergence_.push_back(c);
  }
  std::fclose(f);
}

Frame StageReader::read(std::size_t k) const {
  if (k >= count()) throw std::runtime_error(path_ + ": no stage " + std::to_string(k));
  std::FILE* f = std::fopen(path_.c_str(), "rb");
  if (!f) throw std::runtime_error(path_ + ": cannot open stage file");
  std::fseek(f, static_cast<long>(data_offset_ + k * record_bytes_ + 8), SEEK_SET);
  Frame fr;
  const std::size_t n = header_.size();
  std::uint32_t nw = 0;
  WallDraw walls[kMaxWalls];
  bool ok = get(f, fr.step) && get(f, fr.time_s) && get(f, fr.convergence_m) && get(f, fr.backstop_x_m) && get(f, nw) &&
            std::fread(walls, sizeof(WallDraw), kMaxWalls, f) == kMaxWalls && get_vec(f, fr.x, n) &&
            get_vec(f, fr.y, n) && get_vec(f, fr.theta, n) && get_vec(f, fr.speed, n) && get_vec(f, fr.force, n);
  std::fclose(f);
  if (!ok) throw std::runtime_error(path_ + ": stage " + std::to_string(k) + " is cut short");
  fr.walls.assign(walls, walls + std::min<std::size_t>(nw, kMaxWalls));
  copy_run_fields(header_, fr);
  return fr;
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
