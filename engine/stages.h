#pragma once
// Stage files: the run's picture track. A run appends one record per stage interval to
// DIR/stages.bin; renderers, movies and figures read them back after the fact and
// compute shift and uplift between any two stages with engine/fields.h.
//
// Layout (little-endian, version 3):
//   header: "DECMSTG1", u32 version, u32 n, u32 meta_bytes, meta (JSON text: title,
//           mu_e, mu_b, length0_m, height0_m, preset), then n x f32 r, n x f32 x0,
//           n x f32 y0, n x i32 layer, u64 xxh3 of the header's bytes before it
//   record: u32 magic 'STGE', u32 record_bytes, i64 step, f64 time_s, f64 convergence_m,
//           f64 backstop_x_m, u32 nwalls, 8 x WallSegment (engine/frame.h: i32 kind,
//           f32 x0, y0, x1, y1, an end at infinity where the wall has none), f32
//           foot_radius_m, f32 foot_x_m, n x f32 each of x, y, theta, speed, force, vx,
//           vy, u64 xxh3 of the record's bytes before it
// Version 2 has no foot and no vx, vy, and its walls are as drawn (cut at the picture's
// top and the pack's length, the foot as five Fixed segments); version 1 is version 2
// without the two checksums. Both are still read (version 1 unchecked), and a run
// resumed on such a file writes the records it keeps again in version 3 (with zero
// velocities: the old records have speeds only).
// Every record has the same size, so stage k is at a known offset. The reader checks
// every record when it opens the file and names the first damaged one; a last record cut
// short by a crash is left out and counted in tail_bytes() (and truncated away on
// --resume), so the reader's user can say so.
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "engine/frame.h"

namespace decm {

struct StageHeader {
  std::string title, preset;
  double mu_e = 0, mu_b = 0, length0_m = 0, height0_m = 0;
  std::vector<float> r, x0, y0;
  std::vector<std::int32_t> layer;
  std::size_t size() const { return r.size(); }
  // The header of a run whose frames look like f (title, frictions, sizes, the static
  // per-element fields); `preset` names the file it came from.
  static StageHeader of(const Frame& f, const std::string& preset = "");
};

// Appends stage records. Owned by the thread that runs the engine.
class StageWriter {
 public:
  // Creates a new file (truncating) or, with resume, keeps the records with step <=
  // keep_up_to_step and appends after them.
  StageWriter(const std::string& path, const StageHeader& h, bool resume, std::int64_t keep_up_to_step);
  ~StageWriter();
  StageWriter(const StageWriter&) = delete;
  StageWriter& operator=(const StageWriter&) = delete;
  // Uses f.step, time, convergence, backstop, walls, foot, x, y, theta, speed, force, vx, vy.
  void append(const Frame& f);
  void flush();

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
  std::size_t n_ = 0;
};

// Reads a stage file. Not thread-safe; one per thread.
class StageReader {
 public:
  // Throws std::runtime_error naming the file (and the record, for a damaged one).
  explicit StageReader(const std::string& path);
  const StageHeader& header() const { return header_; }
  std::size_t count() const { return steps_.size(); }
  const std::vector<std::int64_t>& steps() const { return steps_; }
  const std::vector<double>& convergence() const { return convergence_; }
  // Frame of stage k with x, y, theta, speed, force, vx, vy, walls, foot and the
  // header's fields (r, x0, y0, layer, title, ...). shift and uplift are left empty.
  Frame read(std::size_t k) const;
  // Index of the stage whose convergence is closest to c [m].
  std::size_t nearest(double convergence_m) const;
  std::uint32_t version() const { return version_; }
  // Bytes after the last complete record: a record cut short (0 for a whole file).
  std::uint64_t tail_bytes() const { return tail_bytes_; }
  // Where record k starts in the file (k = count(): where the next one goes).
  std::uint64_t record_offset(std::size_t k) const;

 private:
  Frame read_record(std::FILE* f, std::uint64_t k, std::string& buffer, bool index_only) const;
  std::string path_;
  StageHeader header_;
  std::uint32_t version_ = 0;
  std::uint64_t data_offset_ = 0, record_bytes_ = 0, tail_bytes_ = 0;
  std::vector<std::int64_t> steps_;
  std::vector<double> convergence_;
};

// Shift and uplift of `now` relative to `then` (same run): fills now.shift, now.uplift,
// now.interval_m. The neighbour pairs are found in `then`.
void fill_interval_fields(const Frame& then, Frame& now, double neighbour_factor = 1.5);

}  // namespace decm
