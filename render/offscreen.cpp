// OSMesa off-screen context and the PNG writer. Only this file includes GL/osmesa.h;
// GL calls go through OSMesaGetProcAddress like everywhere else in decm_render.
#include <GL/osmesa.h>

#include <cstring>
#include <stdexcept>
#include <string>

#include <stb/stb_image_write.h>

#include "render/renderer.h"

namespace decm::render {

namespace {
void* osmesa_proc(const char* name) { return reinterpret_cast<void*>(OSMesaGetProcAddress(name)); }
}  // namespace

OffscreenContext::OffscreenContext(int w, int h) : w_(w), h_(h) {
  if (w <= 0 || h <= 0 || w > 16384 || h > 16384)
    throw std::runtime_error("off-screen context: bad size " + std::to_string(w) + "x" + std::to_string(h));
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                         OSMESA_ACCUM_BITS, 0, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  OSMesaContext ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  if (!ctx) throw std::runtime_error("OSMesa: cannot create a GL 3.3 core context (is libosmesa6 installed?)");
  ctx_ = ctx;
  buffer_.assign(static_cast<std::size_t>(w) * h * 4, 0);
  make_current();
}

OffscreenContext::~OffscreenContext() {
  if (ctx_) OSMesaDestroyContext(static_cast<OSMesaContext>(ctx_));
}

void* (*OffscreenContext::get_proc())(const char*) { return &osmesa_proc; }

void OffscreenContext::make_current() {
  if (!OSMesaMakeCurrent(static_cast<OSMesaContext>(ctx_), buffer_.data(), GL_UNSIGNED_BYTE, w_, h_))
    throw std::runtime_error("OSMesa: cannot make the context current");
}

std::vector<unsigned char> OffscreenContext::read_rgba_top_down() const {
  std::vector<unsigned char> out;
  read_rgba_top_down(out);
  return out;
}

void OffscreenContext::read_rgba_top_down(std::vector<unsigned char>& out) const {
  using FinishFn = void (*)();
  static const auto finish = reinterpret_cast<FinishFn>(OSMesaGetProcAddress("glFinish"));
  if (finish) finish();
  // OSMesa's buffer is bottom-up (row 0 is the bottom of the picture): flip it.
  out.resize(buffer_.size());
  const std::size_t row = static_cast<std::size_t>(w_) * 4;
  for (int y = 0; y < h_; ++y)
    std::memcpy(out.data() + static_cast<std::size_t>(y) * row, buffer_.data() + static_cast<std::size_t>(h_ - 1 - y) * row, row);
}

bool write_png(const std::string& path, int w, int h, const std::vector<unsigned char>& rgba_top_down) {
  if (w <= 0 || h <= 0 || rgba_top_down.size() < static_cast<std::size_t>(w) * h * 4) return false;
  // No row filter: for these flat-coloured pictures it is both smaller and about twice as
  // fast as stb's per-row filter search (measured on a Table 1 frame: 140 kB in 120 ms
  // against 151 kB in 236 ms).
  stbi_write_force_png_filter = 0;
  stbi_write_png_compression_level = 6;
  return stbi_write_png(path.c_str(), w, h, 4, rgba_top_down.data(), w * 4) != 0;
}

}  // namespace decm::render
