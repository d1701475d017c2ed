#pragma once
// The OpenGL 3.3 core renderer: draws one decm::Frame (discs, base, walls, backstop,
// shortening line, scale bar, title, colour bar) into whatever framebuffer is bound in
// the current context — a GLFW window (the viewer) or an OSMesa buffer (headless).
// GL entry points are loaded through the context's GetProcAddress, never by linking
// libGL, so the same library serves both (see STYLE.md, "Known pitfalls").
// glad's function pointers are process-wide: each Renderer loads them from its context,
// so one process should draw through one kind of context (a GLFW window or OSMesa), not
// both. With Mesa, every OSMesa context resolves to the same entry points.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/frame.h"

namespace decm::render {

// What the discs are coloured by. CLI names: height shift uplift velocity force.
enum class ColourMode { Height, Shift, Uplift, Velocity, Force };
// The paper's greys, or a perceptually uniform map (viridis).
// Greys: the paper's. Viridis: sequential, colour-blind safe. Diverging: uplift blue
// (down) through white (zero, distinct from the pack's grey) to red (up); the other
// fields take its white-to-red half, the height bands the greys.
enum class Colormap { Greys, Viridis, Diverging };

bool parse_mode(const std::string& s, ColourMode& out);       // false if unknown
bool parse_colormap(const std::string& s, Colormap& out);     // false if unknown
const char* mode_name(ColourMode m);                          // "height", ...
const char* colormap_name(Colormap c);                        // "greys", "viridis", "diverging"

// A view of the world: the world point at the centre of the viewport and the scale.
// Plain value; any thread.
struct View {
  double cx_m = 0, cy_m = 0;  // world centre [m]
  double m_per_px = 10;       // metres per pixel
};

// The whole model (left wall to the start position of the backstop, base to above the
// highest element), or with wedge_only a zoom on the wedge next to the backstop. Leaves
// room at the top for the title and at the bottom for the scale and colour bars.
View fit_view(const Frame& f, int width_px, int height_px, bool wedge_only, float ui_scale = 1);

// The world rectangle a view must show [m]; for a sequence (a movie, stacked panels)
// take the union of the frames' boxes and fit once, so that the picture does not jump.
struct WorldBox {
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;  // [m]
  void unite(const WorldBox& b);
};
WorldBox frame_box(const Frame& f, bool wedge_only);
// Where the wedge is, as frame_box finds it [m]: its toe (from the backstop leftwards
// over the columns that stand above the initial surface, gaps shorter than 3 pack
// heights allowed: pop-ups ahead of the wedge count), the backstop, the highest surface,
// the initial height and the elements' mean radius.
struct WedgeExtent {
  double toe_x = 0, backstop_x = 0, top = 0, h0 = 0, r_mean = 1;
};
WedgeExtent wedge_extent(const Frame& f);
// Fits box into a viewport, keeping room for the title (top) and the bars (bottom); the
// box sits on the bottom of the free area so the base lines up across panels.
View view_for_box(const WorldBox& b, int width_px, int height_px, float ui_scale = 1);

// How a frame is drawn. Plain value; any thread.
struct DrawOptions {
  ColourMode mode = ColourMode::Height;
  Colormap cmap = Colormap::Greys;
  int height_bands = 15;               // layer bands by initial height (at most one per layer, 0 = one per
                                       // layer); 2 = Fig. 15 halves
  double shift_saturation_m = 500;     // shift shading saturates here [m] (Fig. 5)
  double uplift_saturation_m = 500;    // |uplift| shading saturates here [m]
  double velocity_max = 0;             // [m/s], 0 = auto (99th percentile in the frame)
  double force_max = 0;                // [N], 0 = auto (99th percentile in the frame)
  bool title = true, scale_bar = true, colour_bar = true, shortening_line = true;
  float ui_scale = 1;                  // text and bar size multiplier (HiDPI)
  int highlight = -1;                  // element drawn with a red ring, -1 none
  std::string title_override;          // if not empty, replaces the generated title line
};

// Colour of element i in mode o (RGB in 0..1), as the shader will draw it; exposed for
// tests and for the viewer's inspector. Uses the same normalisation as draw().
struct Rgb {
  float r, g, b;
};
// The normalisation of a frame's field in mode o: the value drawn darkest/brightest.
struct ColourScale {
  bool has_field = false;  // false: the field is empty in this frame (drawn mid grey)
  double max = 1;          // saturation of shift/uplift, velocity or force maximum
  int nlayers = 1;         // layers in the pack (height mode)
};
ColourScale colour_scale(const Frame& f, const DrawOptions& o);
Rgb element_colour(const Frame& f, std::size_t i, const DrawOptions& o, const ColourScale& s);
int effective_bands(const DrawOptions& o, const ColourScale& s);  // height bands drawn
Rgb element_colour(const Frame& f, std::size_t i, const DrawOptions& o);  // computes the scale
// Colour of t in 0..1 on a map (greys: t = 0 light, 1 black).
Rgb colormap_at(Colormap c, double t);
// Colour of initial-height band b of `bands` (bands = 2: Fig. 15's dark grey and black).
Rgb height_band_colour(Colormap c, int band, int bands);
constexpr float kNegativeShiftGrey = 0.92f;  // shift < 0 in greys: "light grey" (Fig. 5)

// The renderer. Owns GL objects (buffers, shaders, the font atlas) of the context that
// was current when it was made; use it only on the thread where that context is current,
// and destroy it while that context is still current.
class Renderer {
 public:
  // get_proc: glfwGetProcAddress or OSMesaGetProcAddress (cast). Throws std::runtime_error
  // if GL 3.3 core cannot be loaded or a shader does not compile.
  explicit Renderer(void* (*get_proc)(const char*));
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Draws f into the currently bound framebuffer (viewport 0,0,width,height); clears it.
  void draw(const Frame& f, const View& v, const DrawOptions& o, int width_px, int height_px);
  // Draws f into the panel (x_px, y_px, w_px, h_px) (top-left origin) of a framebuffer of
  // fb_w x fb_h, leaving the rest alone; v is a view of a w_px x h_px viewport.
  void draw_panel(const Frame& f, const View& v, const DrawOptions& o, int x_px, int y_px, int w_px,
                  int h_px, int fb_w, int fb_h, bool clear_panel = true);
  void clear(int width_px, int height_px, float r = 1, float g = 1, float b = 1);

  // The element under pixel (px, py), top-left origin, or -1. CPU only, no GL.
  int pick(const Frame& f, const View& v, double px, double py, int width_px, int height_px) const;

  // Text and lines in pixel coordinates (top-left origin) for overlays drawn after draw()
  // into the same framebuffer (used by the figures). RGBA in 0..1.
  void begin_overlay(int width_px, int height_px);
  void text(double x_px, double y_px, const std::string& s, float size_px, float r, float g, float b,
            float a = 1, int align = -1);  // align: -1 left, 0 centre, 1 right; y = baseline
  double text_width(const std::string& s, float size_px) const;
  void line(double x0, double y0, double x1, double y1, float width_px, float r, float g, float b, float a = 1);
  void rect(double x0, double y0, double x1, double y1, float r, float g, float b, float a = 1);
  void end_overlay();  // flushes the queued overlay geometry

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// An off-screen OSMesa GL 3.3 core context of w x h pixels, made current on
// construction. One per thread; not copyable.
class OffscreenContext {
 public:
  OffscreenContext(int w, int h);  // throws std::runtime_error if OSMesa cannot make one
  ~OffscreenContext();
  OffscreenContext(const OffscreenContext&) = delete;
  OffscreenContext& operator=(const OffscreenContext&) = delete;
  void* (*get_proc())(const char*);                   // OSMesaGetProcAddress, cast
  void make_current();
  std::vector<unsigned char> read_rgba_top_down() const;  // glFinish, then rows flipped
  void read_rgba_top_down(std::vector<unsigned char>& out) const;  // the same into out (reused)
  int width() const { return w_; }
  int height() const { return h_; }

 private:
  int w_, h_;
  void* ctx_ = nullptr;                   // OSMesaContext
  std::vector<unsigned char> buffer_;     // RGBA, bottom-up (OSMesa's order)
};

// Writes an RGBA image (rows top first) as PNG. False on failure.
bool write_png(const std::string& path, int w, int h, const std::vector<unsigned char>& rgba_top_down);

}  // namespace decm::render
