#pragma once
// Stage files: the run's picture track. A run appends one record per stage interval to
// DIR/stages.bin; renderers, movies and figures read them back after the fact and
// compute shift and uplift between any two stages with engine/fields.h.
//
// Layout (little-endian, version 1):
//   header: "DECMSTG1", u32 version, u32 n, u32 meta_bytes, meta (JSON text: title,
//           mu_e, mu_b, length0_m, height0_m, preset), then n x f32 r, n x f32 x0,
//           n x f32 y0, n x i32 layer
//   record: u32 magic 'STGE', u32 record_bytes, i64 step, f64 time_s, f64 convergence_m,
//           f64 backstop_x_m, u32 nwalls, 8 x WallDraw, n x f32 each of x, y, theta,
//           speed, force
// Every record has the same size, so stage k is at a known offset and a record cut
// short by a crash is recognised and ignored (and truncated away on --resume).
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
  void append(const Frame& f);  // uses f.step, time, convergence, backstop, walls, x, y, theta, speed, force
  void flush();

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
  std::size_t n_ = 0;
};

// Reads a stage file. Not thread-safe; one per thread.
class StageReader {
 public:
  explicit StageReader(const std::string& path);  // throws std::runtime_error naming the file
  const StageHeader& header() const { return header_; }
  std::size_t count() const { return steps_.size(); }
  const std::vector<std::int64_t>& steps() const { return steps_; }
  const std::vector<double>& convergence() const { return convergence_; }
  // Frame of stage k with x, y, theta, speed, force, walls and the header's fields
  // (r, x0, y0, layer, title, ...). shift and uplift are left empty.
  Frame read(std::size_t k) const;
  // Index of the stage whose convergence is closest to c [m].
  std::size_t nearest(double convergence_m) const;

 private:
  std::string path_;
  StageHeader header_;
  std::uint64_t data_offset_ = 0, record_bytes_ = 0;
  std::vector<std::int64_t> steps_;
  std::vector<double> convergence_;
};

// Shift and uplift of `now` relative to `then` (same run): fills now.shift, now.uplift,
// now.interval_m. The neighbour pairs are found in `then`.
void fill_interval_fields(const Frame& then, Frame& now, double neighbour_factor = 1.5);

}  // namespace decm
