#pragma once
// Internal to decm_render: DejaVu Sans baked with stb_truetype into one atlas per pixel
// size (made on first use), and UTF-8 text layout with "_{...}" subscripts (for μ_{e}).
// CPU only; the renderer uploads the atlases. Owned by one Renderer; its thread only.
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <stb/stb_truetype.h>

namespace decm::render {

// One laid-out glyph: screen rectangle and atlas uv (plain value).
struct GlyphQuad {
  float x0, y0, x1, y1;  // px, top-left origin
  float s0, t0, s1, t1;  // atlas uv
};

class Font {
 public:
  // The font baked at one pixel size, with its GL texture once uploaded; Font owns it.
  struct Atlas {
    int size_px = 0, w = 0, h = 0;
    std::vector<unsigned char> pixels;  // w x h coverage
    std::vector<stbtt_packedchar> chars;
    unsigned texture = 0;  // GL name, set by the renderer
  };
  Font();  // loads the font file (DECM_FONT, then the Debian path); ok() false if none
  bool ok() const { return !ttf_.empty(); }
  const std::string& path() const { return path_; }
  Atlas& atlas(int size_px);
  const std::map<int, std::unique_ptr<Atlas>>& atlases() const { return atlases_; }
  // Lays s out with its baseline at y starting at x; emit gets each glyph (may be empty
  // to measure). Returns the advance width [px].
  double layout(const std::string& s, double x, double y, float size_px,
                const std::function<void(Atlas&, const GlyphQuad&)>& emit);

 private:
  std::string path_;
  std::vector<unsigned char> ttf_;
  std::map<int, std::unique_ptr<Atlas>> atlases_;
  std::vector<int> codepoints_;
  std::map<int, int> index_;  // codepoint -> index in Atlas::chars
};

}  // namespace decm::render
