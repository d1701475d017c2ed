#pragma once
// Headless picture making for `decm run --frames`, `decm render`, movies and figures:
// an off-screen OSMesa context and a renderer that draws into it.
#include <memory>
#include <string>
#include <vector>

#include "engine/frame.h"
#include "render/renderer.h"

namespace decm::render {

// Owns one OffscreenContext + Renderer of a fixed size. Use it from one thread (the one
// that made it); the context is made current at every call, so several may coexist.
class FrameWriter {
 public:
  FrameWriter(int width_px, int height_px);  // throws std::runtime_error without OSMesa
  ~FrameWriter();
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;

  // Draws f (fit to the whole model or the wedge) and returns RGBA rows top first; the
  // buffer is the writer's own, valid until the next call (copy it to keep it).
  const std::vector<unsigned char>& render(const Frame& f, const DrawOptions& o, bool wedge_only);
  const std::vector<unsigned char>& render(const Frame& f, const DrawOptions& o, const View& v);
  // Draws f and writes it as PNG; throws std::runtime_error naming the file on failure.
  void write(const Frame& f, const DrawOptions& o, bool wedge_only, const std::string& png_path);

  int width() const { return ctx_->width(); }
  int height() const { return ctx_->height(); }
  OffscreenContext& context() { return *ctx_; }
  Renderer& renderer() { return *renderer_; }

 private:
  std::unique_ptr<OffscreenContext> ctx_;
  std::unique_ptr<Renderer> renderer_;
  std::vector<unsigned char> pixels_;  // reused: a fresh 8 MB per 1080p frame costs page faults
};

}  // namespace decm::render
