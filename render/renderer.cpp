// The GL side of the renderer: three small programs (instanced discs, antialiased solid
// geometry in pixel space, text from the font atlases) and the frame layout (walls,
// shortening line, title, scale bar, colour bar).
#include <glad/gl.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "render/layout.h"
#include "render/renderer.h"
#include "render/shaders.h"
#include "render/text.h"
#include "render/walls.h"

namespace decm::render {

namespace {

// The shaders live in assets/shaders/ and are compiled into the program at build time
// (render/CMakeLists.txt writes them into render/shaders.h).
const char* const kDiscVs = shader_disc_vert;
const char* const kDiscFs = shader_disc_frag;
const char* const kSolidVs = shader_solid_vert;
const char* const kSolidFs = shader_solid_frag;
const char* const kTextVs = shader_text_vert;
const char* const kTextFs = shader_text_frag;

GLuint compile(GLenum type, const char* src) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    glDeleteShader(s);
    throw std::runtime_error(std::string("renderer: shader does not compile: ") + log);
  }
  return s;
}

GLuint link(const char* vs, const char* fs) {
  const GLuint v = compile(GL_VERTEX_SHADER, vs), f = compile(GL_FRAGMENT_SHADER, fs);
  const GLuint p = glCreateProgram();
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    glDeleteProgram(p);
    throw std::runtime_error(std::string("renderer: program does not link: ") + log);
  }
  return p;
}

// Per-disc instance data as uploaded (16 bytes); built by draw() on the GL thread.
struct DiscInstance {
  float x, y, r;
  unsigned char rgba[4];
};
// A vertex of the antialiased solid geometry (lines, rects) in pixels; the GL thread.
struct SolidVertex {
  float x, y;
  float r, g, b, a;
  float d, hw;
};
// A vertex of a glyph quad in pixels with its atlas uv; the GL thread.
struct TextVertex {
  float x, y, s, t;
  float r, g, b, a;
};

// Uploads bytes into the bound GL_ARRAY_BUFFER, reallocating only when it must grow:
// re-specifying the store every frame costs llvmpipe a fresh allocation and page faults
// (a third of the frame time at 100,000 discs, measured with perf).
void upload(std::size_t& capacity, const void* data, std::size_t bytes) {
  if (bytes > capacity) {
    capacity = std::max<std::size_t>(bytes, capacity + capacity / 2);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(capacity), nullptr, GL_DYNAMIC_DRAW);
  }
  if (bytes) glBufferSubData(GL_ARRAY_BUFFER, 0, GLsizeiptr(bytes), data);
}

unsigned char to_u8(float v) { return static_cast<unsigned char>(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f)); }

// "12.8", "0.5", "1,824" style numbers for labels.
std::string fmt(double v, int decimals) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  std::string s = b;
  if (s == "-0" || s == "-0.0") s = s.substr(1);
  if (!s.empty() && s[0] == '-') s = "\u2212" + s.substr(1);
  return s;
}

std::string fmt_mu(double mu) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", mu);
  return b;
}

// A value with an SI-ish unit that stays short: 3.2e8 N -> "320 MN".
std::string fmt_si(double v, const char* unit) {
  const char* prefix[] = {"", "k", "M", "G", "T"};
  int k = 0;
  while (std::fabs(v) >= 1000 && k < 4) v /= 1000, ++k;
  char b[64];
  std::snprintf(b, sizeof b, std::fabs(v) < 10 ? "%.2g %s%s" : "%.0f %s%s", v, prefix[k], unit);
  return b;
}

}  // namespace

// The renderer's GL objects and per-frame scratch; owned by Renderer, its GL thread only.
struct Renderer::Impl {
  GLuint disc_prog = 0, solid_prog = 0, text_prog = 0;
  GLuint disc_vao = 0, corner_vbo = 0, instance_vbo = 0;
  GLuint solid_vao = 0, solid_vbo = 0;
  GLuint text_vao = 0, text_vbo = 0;
  std::size_t instance_cap = 0, solid_cap = 0, text_cap = 0;  // bytes allocated in each buffer
  Font font;
  std::vector<DiscInstance> instances;
  std::vector<SolidVertex> solid;
  std::map<unsigned, std::vector<TextVertex>> text;  // per atlas texture
  int fb_w = 1, fb_h = 1;

  GLint loc(GLuint p, const char* n) const { return glGetUniformLocation(p, n); }

  unsigned texture_for(Font::Atlas& a) {
    if (a.texture) return a.texture;
    GLuint t = 0;
    glGenTextures(1, &t);
    glBindTexture(GL_TEXTURE_2D, t);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, a.w, a.h, 0, GL_RED, GL_UNSIGNED_BYTE, a.pixels.data());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    a.texture = t;
    return t;
  }

  void quad(float x0, float y0, float x1, float y1, float x2, float y2, float x3, float y3, float r, float g,
            float b, float a, float d_lo, float d_hi, float hw) {
    // corners 0,1 on the d_lo side, 2,3 on the d_hi side: (0,1,2) (0,2,3)
    const SolidVertex v0{x0, y0, r, g, b, a, d_lo, hw}, v1{x1, y1, r, g, b, a, d_lo, hw};
    const SolidVertex v2{x2, y2, r, g, b, a, d_hi, hw}, v3{x3, y3, r, g, b, a, d_hi, hw};
    solid.insert(solid.end(), {v0, v1, v2, v0, v2, v3});
  }

  void flush() {
    glViewport(0, 0, fb_w, fb_h);
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    if (!solid.empty()) {
      glUseProgram(solid_prog);
      glUniform2f(loc(solid_prog, "u_fb"), float(fb_w), float(fb_h));
      glBindVertexArray(solid_vao);
      glBindBuffer(GL_ARRAY_BUFFER, solid_vbo);
      upload(solid_cap, solid.data(), solid.size() * sizeof(SolidVertex));
      glDrawArrays(GL_TRIANGLES, 0, GLsizei(solid.size()));
      solid.clear();
    }
    if (!text.empty()) {
      glUseProgram(text_prog);
      glUniform2f(loc(text_prog, "u_fb"), float(fb_w), float(fb_h));
      glUniform1i(loc(text_prog, "u_atlas"), 0);
      glActiveTexture(GL_TEXTURE0);
      glBindVertexArray(text_vao);
      glBindBuffer(GL_ARRAY_BUFFER, text_vbo);
      for (auto& [tex, verts] : text) {
        if (verts.empty()) continue;
        glBindTexture(GL_TEXTURE_2D, tex);
        upload(text_cap, verts.data(), verts.size() * sizeof(TextVertex));
        glDrawArrays(GL_TRIANGLES, 0, GLsizei(verts.size()));
      }
      text.clear();
    }
    glBindVertexArray(0);
    glUseProgram(0);
  }
};

Renderer::Renderer(void* (*get_proc)(const char*)) : impl_(std::make_unique<Impl>()) {
  if (!get_proc) throw std::runtime_error("renderer: no GetProcAddress given");
  const int version = gladLoadGL(reinterpret_cast<GLADloadfunc>(get_proc));
  if (!version || GLAD_VERSION_MAJOR(version) * 10 + GLAD_VERSION_MINOR(version) < 33)
    throw std::runtime_error("renderer: OpenGL 3.3 core is not available in this context");
  auto& m = *impl_;
  m.disc_prog = link(kDiscVs, kDiscFs);
  m.solid_prog = link(kSolidVs, kSolidFs);
  m.text_prog = link(kTextVs, kTextFs);

  glGenVertexArrays(1, &m.disc_vao);
  glBindVertexArray(m.disc_vao);
  const float corners[] = {-1, -1, 1, -1, -1, 1, 1, 1};  // one triangle strip per disc
  glGenBuffers(1, &m.corner_vbo);
  glBindBuffer(GL_ARRAY_BUFFER, m.corner_vbo);
  glBufferData(GL_ARRAY_BUFFER, sizeof corners, corners, GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
  glGenBuffers(1, &m.instance_vbo);
  glBindBuffer(GL_ARRAY_BUFFER, m.instance_vbo);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(DiscInstance), nullptr);
  glVertexAttribDivisor(1, 1);
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(DiscInstance),
                        reinterpret_cast<void*>(offsetof(DiscInstance, rgba)));
  glVertexAttribDivisor(2, 1);

  glGenVertexArrays(1, &m.solid_vao);
  glBindVertexArray(m.solid_vao);
  glGenBuffers(1, &m.solid_vbo);
  glBindBuffer(GL_ARRAY_BUFFER, m.solid_vbo);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(SolidVertex), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(SolidVertex), reinterpret_cast<void*>(offsetof(SolidVertex, r)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, sizeof(SolidVertex), reinterpret_cast<void*>(offsetof(SolidVertex, d)));

  glGenVertexArrays(1, &m.text_vao);
  glBindVertexArray(m.text_vao);
  glGenBuffers(1, &m.text_vbo);
  glBindBuffer(GL_ARRAY_BUFFER, m.text_vbo);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(TextVertex), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, sizeof(TextVertex), reinterpret_cast<void*>(offsetof(TextVertex, s)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, sizeof(TextVertex), reinterpret_cast<void*>(offsetof(TextVertex, r)));
  glBindVertexArray(0);
}

Renderer::~Renderer() {
  auto& m = *impl_;
  for (const auto& [size, a] : m.font.atlases())
    if (a->texture) glDeleteTextures(1, &a->texture);
  const GLuint bufs[] = {m.corner_vbo, m.instance_vbo, m.solid_vbo, m.text_vbo};
  glDeleteBuffers(4, bufs);
  const GLuint vaos[] = {m.disc_vao, m.solid_vao, m.text_vao};
  glDeleteVertexArrays(3, vaos);
  glDeleteProgram(m.disc_prog);
  glDeleteProgram(m.solid_prog);
  glDeleteProgram(m.text_prog);
}

void Renderer::clear(int width_px, int height_px, float r, float g, float b) {
  glDisable(GL_SCISSOR_TEST);
  glViewport(0, 0, width_px, height_px);
  glClearColor(r, g, b, 1);
  glClear(GL_COLOR_BUFFER_BIT);
}

void Renderer::begin_overlay(int width_px, int height_px) {
  impl_->fb_w = std::max(1, width_px);
  impl_->fb_h = std::max(1, height_px);
  impl_->solid.clear();
  impl_->text.clear();
}

void Renderer::end_overlay() { impl_->flush(); }

void Renderer::rect(double x0, double y0, double x1, double y1, float r, float g, float b, float a) {
  const auto X0 = float(x0), Y0 = float(y0), X1 = float(x1), Y1 = float(y1);
  impl_->quad(X0, Y0, X1, Y0, X1, Y1, X0, Y1, r, g, b, a, 0, 0, 1e6f);
}

void Renderer::line(double x0, double y0, double x1, double y1, float width_px, float r, float g, float b, float a) {
  const double dx = x1 - x0, dy = y1 - y0, len = std::hypot(dx, dy);
  if (len <= 0) return;
  const double hw = 0.5 * width_px, ext = hw + 1.0;  // one pixel of antialiasing each side
  const double nx = -dy / len * ext, ny = dx / len * ext;
  // extend the ends by half a width so that polylines join without notches
  const double tx = dx / len * hw, ty = dy / len * hw;
  const auto p = [](double v) { return float(v); };
  impl_->quad(p(x0 - tx - nx), p(y0 - ty - ny), p(x1 + tx - nx), p(y1 + ty - ny), p(x1 + tx + nx), p(y1 + ty + ny),
              p(x0 - tx + nx), p(y0 - ty + ny), r, g, b, a, float(-ext), float(ext), float(hw));
}

double Renderer::text_width(const std::string& s, float size_px) const {
  return impl_->font.layout(s, 0, 0, size_px, nullptr);
}

void Renderer::text(double x_px, double y_px, const std::string& s, float size_px, float r, float g, float b, float a,
                    int align) {
  auto& m = *impl_;
  if (!m.font.ok()) return;
  double x = x_px;
  if (align >= 0) {
    const double w = m.font.layout(s, 0, 0, size_px, nullptr);
    x -= align == 0 ? 0.5 * w : w;
  }
  m.font.layout(s, x, y_px, size_px, [&](Font::Atlas& at, const GlyphQuad& q) {
    auto& v = m.text[m.texture_for(at)];
    const TextVertex v0{q.x0, q.y0, q.s0, q.t0, r, g, b, a}, v1{q.x1, q.y0, q.s1, q.t0, r, g, b, a};
    const TextVertex v2{q.x1, q.y1, q.s1, q.t1, r, g, b, a}, v3{q.x0, q.y1, q.s0, q.t1, r, g, b, a};
    v.insert(v.end(), {v0, v1, v2, v0, v2, v3});
  });
}

void Renderer::draw(const Frame& f, const View& v, const DrawOptions& o, int width_px, int height_px) {
  draw_panel(f, v, o, 0, 0, width_px, height_px, width_px, height_px, true);
}

void Renderer::draw_panel(const Frame& f, const View& v, const DrawOptions& o, int px, int py, int pw, int ph,
                          int fb_w, int fb_h, bool clear_panel) {
  auto& m = *impl_;
  const float ui = o.ui_scale > 0 ? o.ui_scale : 1.0f;
  const double ppm = 1.0 / v.m_per_px;
  // world -> framebuffer pixels, top-left origin
  const auto X = [&](double x) { return px + 0.5 * pw + (x - v.cx_m) * ppm; };
  const auto Y = [&](double y) { return py + 0.5 * ph - (y - v.cy_m) * ppm; };

  glViewport(0, 0, fb_w, fb_h);
  glEnable(GL_SCISSOR_TEST);
  glScissor(px, fb_h - (py + ph), pw, ph);
  if (clear_panel) {
    glClearColor(1, 1, 1, 1);
    glClear(GL_COLOR_BUFFER_BIT);
  }
  glDisable(GL_DEPTH_TEST);
  glEnable(GL_BLEND);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);

  // discs: one instanced call
  const std::size_t n = f.size();
  const ColourScale scale = colour_scale(f, o);
  m.instances.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Rgb c = element_colour(f, i, o, scale);
    m.instances[i] = {f.x[i], f.y[i], f.r[i], {to_u8(c.r), to_u8(c.g), to_u8(c.b), 255}};
  }
  auto set_disc_uniforms = [&](float r_scale, int ring) {
    glUseProgram(m.disc_prog);
    glUniform2f(m.loc(m.disc_prog, "u_centre_m"), float(v.cx_m), float(v.cy_m));
    glUniform1f(m.loc(m.disc_prog, "u_px_per_m"), float(ppm));
    glUniform2f(m.loc(m.disc_prog, "u_panel_centre"), float(px + 0.5 * pw), float(fb_h - (py + 0.5 * ph)));
    glUniform2f(m.loc(m.disc_prog, "u_fb"), float(fb_w), float(fb_h));
    glUniform1f(m.loc(m.disc_prog, "u_min_r_px"), 0.75f);
    glUniform1f(m.loc(m.disc_prog, "u_r_scale"), r_scale);
    glUniform1i(m.loc(m.disc_prog, "u_ring"), ring);
  };
  if (n) {
    set_disc_uniforms(1, 0);
    glBindVertexArray(m.disc_vao);
    glBindBuffer(GL_ARRAY_BUFFER, m.instance_vbo);
    upload(m.instance_cap, m.instances.data(), n * sizeof(DiscInstance));
    glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, GLsizei(n));
    if (o.highlight >= 0 && std::size_t(o.highlight) < n) {
      const auto h = std::size_t(o.highlight);
      const DiscInstance ring{f.x[h], f.y[h], f.r[h], {230, 20, 20, 255}};
      upload(m.instance_cap, &ring, sizeof ring);  // the discs are drawn already
      set_disc_uniforms(1.25f, 1);
      glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, 1);
    }
  }

  begin_overlay(fb_w, fb_h);
  // walls: the frame's, or the usual three if the frame has none
  std::vector<WallSegment> walls = drawn_walls(f);
  if (walls.empty()) {
    double top = f.height0_m;
    for (std::size_t i = 0; i < n; ++i) top = std::max(top, double(f.y[i] + f.r[i]));
    const double l = f.length0_m > 0 ? f.length0_m : f.backstop_x_m;
    walls.push_back({WallKind::Base, 0, 0, float(std::max(l, f.backstop_x_m)), 0});
    walls.push_back({WallKind::Left, 0, 0, 0, float(f.height0_m)});
    if (f.backstop_x_m > 0) walls.push_back({WallKind::Backstop, float(f.backstop_x_m), 0, float(f.backstop_x_m), float(top)});
  }
  // the backstop is drawn at least as tall as the wedge against it
  // (the surface of the pack, not elements thrown up above it)
  const double top_m = frame_box(f, false).y1;
  for (auto& w : walls)
    if (w.kind == WallKind::Backstop) {
      if (w.y1 >= w.y0) w.y1 = std::max(w.y1, float(top_m));
      else w.y0 = std::max(w.y0, float(top_m));
    }
  double backstop_top = 0, backstop_x = f.backstop_x_m;
  for (const auto& w : walls) {
    float width = 2.0f * ui;
    float c = 0.1f;
    if (w.kind == WallKind::Backstop) {
      width = 4.0f * ui;
      c = 0.0f;
      backstop_top = std::max<double>(w.y0, w.y1);
      backstop_x = 0.5 * (w.x0 + w.x1);
    }
    // walls stop at the top of the model area, below the title
    const double y_top = v.cy_m + (0.5 * ph - (o.title ? layout::kTitleBand * ui : 0.0)) * v.m_per_px;
    line(X(w.x0), Y(std::min<double>(w.y0, y_top)), X(w.x1), Y(std::min<double>(w.y1, y_top)), width, c, c, c);
  }
  bool shear_box = false;
  for (const auto& w : walls) shear_box |= w.kind == WallKind::UpperWall || w.kind == WallKind::TopPlate;
  // shortening line (Figs 4, 12, 13): from the backstop to where it started
  if (o.shortening_line && f.convergence_m > 0 && !shear_box) {
    const double yl = 0.5 * (f.height0_m > 0 ? f.height0_m : backstop_top);
    const double x0 = X(backstop_x), x1 = X(backstop_x + f.convergence_m);
    line(x0, Y(yl), x1, Y(yl), 2.5f * ui, 0.1f, 0.1f, 0.1f);
    line(x1, Y(yl) - 5 * ui, x1, Y(yl) + 5 * ui, 2.0f * ui, 0.1f, 0.1f, 0.1f);
  }

  const float lab = float(layout::kLabelSize) * ui;
  const double pad = layout::kSidePad * ui;
  const double bar_y = py + ph - layout::kBottomBand * ui + 22 * ui;  // top of the bars
  if (o.title) {
    std::string t = o.title_override;
    if (t.empty()) {
      t = f.title.empty() ? std::string("decm") : f.title;
      t += "    \u03bc_{e} = " + fmt_mu(f.mu_e) + "    \u03bc_{b} = " + fmt_mu(f.mu_b);
      t += f.settling ? std::string("    settling") : "    convergence " + fmt(f.convergence_m / 1000, 1) + " km";
      if ((o.mode == ColourMode::Shift || o.mode == ColourMode::Uplift) && f.interval_m > 0)
        t += "    (over the last " + (f.interval_m >= 1000 ? fmt(f.interval_m / 1000, 2) + " km)" : fmt(f.interval_m, 0) + " m)");
    }
    text(px + pad, py + 24 * ui, t, float(layout::kTitleSize) * ui, 0.05f, 0.05f, 0.05f);
  }
  if (o.scale_bar) {
    // 1 km unless that would be tiny or huge at this zoom
    static const double kLengths[] = {100, 200, 500, 1000, 2000, 5000, 10000, 20000, 50000};
    double len = 1000;
    if (len * ppm < 40 * ui)
      for (double l : kLengths) { len = l; if (l * ppm >= 40 * ui) break; }
    if (len * ppm > 0.3 * pw)
      for (auto it = std::rbegin(kLengths); it != std::rend(kLengths); ++it) { len = *it; if (len * ppm <= 0.3 * pw) break; }
    const double x0 = px + pad, x1 = x0 + len * ppm, yb = bar_y + 6 * ui;
    rect(x0, yb, x1, yb + 5 * ui, 0.05f, 0.05f, 0.05f);
    line(x0, yb - 4 * ui, x0, yb + 5 * ui, 1.5f * ui, 0.05f, 0.05f, 0.05f);
    line(x1, yb - 4 * ui, x1, yb + 5 * ui, 1.5f * ui, 0.05f, 0.05f, 0.05f);
    text(0.5 * (x0 + x1), yb + 5 * ui + lab + 3 * ui, len >= 1000 ? fmt(len / 1000, 0) + " km" : fmt(len, 0) + " m", lab,
         0.05f, 0.05f, 0.05f, 1, 0);
  }
  if (o.colour_bar) {
    const double bw = std::min(360.0 * ui, 0.4 * pw), bh = 12 * ui;
    const double x1 = px + pw - pad - 40 * ui, x0 = x1 - bw, y0 = bar_y, y1 = y0 + bh;
    const float dark = 0.05f;
    std::string caption;
    std::vector<std::pair<double, std::string>> ticks;  // position 0..1, label
    if (!scale.has_field) {
      caption = std::string(mode_name(o.mode)) + ": not computed for this frame";
      rect(x0, y0, x1, y1, 0.6f, 0.6f, 0.6f);
    } else if (o.mode == ColourMode::Height) {
      const int bands = effective_bands(o, scale);
      for (int b = 0; b < bands; ++b) {
        const Rgb c = height_band_colour(o.cmap, b, bands);
        rect(x0 + bw * b / bands, y0, x0 + bw * (b + 1) / bands, y1, c.r, c.g, c.b);
      }
      caption = "initial height (" + std::to_string(bands) + (bands == 2 ? " halves)" : " bands)");
      ticks = {{0, "base"}, {1, "top"}};
    } else {
      const int strips = 96;
      const bool diverging = o.mode == ColourMode::Uplift;
      for (int k = 0; k < strips; ++k) {
        const double t = (k + 0.5) / strips;
        Rgb c{};
        if (diverging) {
          Frame probe;
          probe.x = {0};
          probe.uplift = {float((2 * t - 1) * scale.max)};
          c = element_colour(probe, 0, o, scale);
        } else {
          c = colormap_at(o.cmap, t);
        }
        rect(x0 + bw * k / strips, y0, x0 + bw * (k + 1) / strips + 0.5, y1, c.r, c.g, c.b);
      }
      const double mx = scale.max;
      switch (o.mode) {
        case ColourMode::Shift: {
          caption = "neighbour shift [m]";
          for (int k = 0; k <= 5; ++k) ticks.push_back({k / 5.0, fmt(mx * k / 5, 0)});
          ticks.back().second = "\u2265" + ticks.back().second;
          if (o.cmap == Colormap::Greys) {  // swatch for negative shift
            const float c = kNegativeShiftGrey;
            rect(x0 - 34 * ui, y0, x0 - 20 * ui, y1, c, c, c);
            line(x0 - 34 * ui, y0, x0 - 20 * ui, y0, 1, 0.5f, 0.5f, 0.5f);
            line(x0 - 34 * ui, y1, x0 - 20 * ui, y1, 1, 0.5f, 0.5f, 0.5f);
            ticks.push_back({-27 * ui / bw, "<0"});
          }
          break;
        }
        case ColourMode::Uplift:
          caption = o.cmap == Colormap::Greys       ? "uplift [m] (dark up, light down)"
                    : o.cmap == Colormap::Diverging ? "uplift [m] (red up, blue down)"
                                                    : "uplift [m]";
          ticks = {{0, "\u2264" + fmt(-mx, 0)}, {0.25, fmt(-mx / 2, 0)}, {0.5, "0"}, {0.75, fmt(mx / 2, 0)}, {1, "\u2265" + fmt(mx, 0)}};
          break;
        case ColourMode::Velocity:
          caption = "speed";
          ticks = {{0, "0"}, {0.5, fmt_si(mx / 2, "m/s")}, {1, "\u2265" + fmt_si(mx, "m/s")}};
          break;
        case ColourMode::Force:
          caption = "contact force on element";
          ticks = {{0, "0"}, {0.5, fmt_si(mx / 2, "N")}, {1, "\u2265" + fmt_si(mx, "N")}};
          break;
        case ColourMode::Height: break;
      }
    }
    // frame and ticks
    line(x0, y0, x1, y0, 1, 0.3f, 0.3f, 0.3f);
    line(x0, y1, x1, y1, 1, 0.3f, 0.3f, 0.3f);
    line(x0, y0, x0, y1, 1, 0.3f, 0.3f, 0.3f);
    line(x1, y0, x1, y1, 1, 0.3f, 0.3f, 0.3f);
    for (const auto& [t, s] : ticks) {
      const double x = x0 + t * bw;
      if (t >= 0) line(x, y1, x, y1 + 4 * ui, 1, dark, dark, dark);
      text(x, y1 + 5 * ui + lab, s, lab, dark, dark, dark, 1, 0);
    }
    text(x0, y0 - 5 * ui, caption, lab, dark, dark, dark, 1, -1);
  }
  end_overlay();
  glDisable(GL_SCISSOR_TEST);
}

int Renderer::pick(const Frame& f, const View& v, double px, double py, int width_px, int height_px) const {
  const double x = v.cx_m + (px - 0.5 * width_px) * v.m_per_px;
  const double y = v.cy_m - (py - 0.5 * height_px) * v.m_per_px;
  int best = -1;
  double best_d2 = 0;
  const double min_r = 0.75 * v.m_per_px;  // discs are drawn at least this big
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double dx = f.x[i] - x, dy = f.y[i] - y, d2 = dx * dx + dy * dy;
    const double r = std::max(double(f.r[i]), min_r);
    if (d2 <= r * r && (best < 0 || d2 < best_d2)) {
      best = int(i);
      best_d2 = d2;
    }
  }
  return best;
}

}  // namespace decm::render
