#include "render/text.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>

namespace decm::render {

namespace {
std::vector<int> decode_utf8(const std::string& s) {
  std::vector<int> out;
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    int cp = c, extra = 0;
    if (c >= 0xF0) cp = c & 0x07, extra = 3;
    else if (c >= 0xE0) cp = c & 0x0F, extra = 2;
    else if (c >= 0xC0) cp = c & 0x1F, extra = 1;
    ++i;
    for (int k = 0; k < extra && i < s.size(); ++k, ++i) cp = (cp << 6) | (static_cast<unsigned char>(s[i]) & 0x3F);
    out.push_back(cp);
  }
  return out;
}
}  // namespace

Font::Font() {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("DECM_FONT")) candidates.emplace_back(env);
#ifdef DECM_FONT_PATH
  candidates.emplace_back(DECM_FONT_PATH);
#endif
  candidates.emplace_back("/usr/share/fonts/TTF/DejaVuSans.ttf");
  candidates.emplace_back("/usr/share/fonts/dejavu/DejaVuSans.ttf");
  for (const auto& c : candidates) {
    std::ifstream in(c, std::ios::binary);
    if (!in) continue;
    ttf_.assign(std::istreambuf_iterator<char>(in), {});
    if (!ttf_.empty()) {
      path_ = c;
      break;
    }
  }
  if (ttf_.empty()) std::fprintf(stderr, "decm: no DejaVuSans.ttf found (install fonts-dejavu-core or set DECM_FONT); drawing without text\n");
  for (int c = 32; c < 127; ++c) codepoints_.push_back(c);
  // ° ± ² µ · × μ α Δ θ − ≈ ≤ ≥ …
  for (int c : {0xB0, 0xB1, 0xB2, 0xB5, 0xB7, 0xD7, 0x3BC, 0x3B1, 0x394, 0x3B8, 0x2212, 0x2248, 0x2264, 0x2265, 0x2026})
    codepoints_.push_back(c);
  for (std::size_t k = 0; k < codepoints_.size(); ++k) index_[codepoints_[k]] = static_cast<int>(k);
}

Font::Atlas& Font::atlas(int size_px) {
  auto& slot = atlases_[size_px];
  if (slot) return *slot;
  slot = std::make_unique<Atlas>();
  Atlas& a = *slot;
  a.size_px = size_px;
  a.chars.resize(codepoints_.size());
  a.w = 1024;
  for (a.h = 128;; a.h *= 2) {
    a.pixels.assign(static_cast<std::size_t>(a.w) * a.h, 0);
    stbtt_pack_context pc;
    if (!stbtt_PackBegin(&pc, a.pixels.data(), a.w, a.h, 0, 1, nullptr)) break;
    stbtt_PackSetOversampling(&pc, 1, 1);
    stbtt_pack_range range{};
    range.font_size = static_cast<float>(size_px);
    range.array_of_unicode_codepoints = codepoints_.data();
    range.num_chars = static_cast<int>(codepoints_.size());
    range.chardata_for_range = a.chars.data();
    const int ok = stbtt_PackFontRanges(&pc, ttf_.data(), 0, &range, 1);
    stbtt_PackEnd(&pc);
    if (ok || a.h >= 8192) break;
  }
  return a;
}

double Font::layout(const std::string& s, double x, double y, float size_px,
                    const std::function<void(Atlas&, const GlyphQuad&)>& emit) {
  if (!ok()) return 0.5 * size_px * static_cast<double>(s.size());
  const auto cps = decode_utf8(s);
  const double x_start = x;
  bool sub = false;
  for (std::size_t k = 0; k < cps.size(); ++k) {
    int cp = cps[k];
    if (cp == '_' && k + 1 < cps.size() && cps[k + 1] == '{') {
      sub = true;
      ++k;
      continue;
    }
    if (cp == '}' && sub) {
      sub = false;
      continue;
    }
    const float sz = sub ? std::round(size_px * 0.72f) : std::round(size_px);
    Atlas& a = atlas(static_cast<int>(sz));
    const auto it = index_.find(cp);
    const int idx = it == index_.end() ? index_['?'] : it->second;
    float fx = static_cast<float>(x), fy = static_cast<float>(y + (sub ? 0.22 * size_px : 0.0));
    stbtt_aligned_quad q;
    stbtt_GetPackedQuad(a.chars.data(), a.w, a.h, idx, &fx, &fy, &q, 0);
    if (emit && cp != ' ') emit(a, GlyphQuad{q.x0, q.y0, q.x1, q.y1, q.s0, q.t0, q.s1, q.t1});
    x = fx;
  }
  return x - x_start;
}

}  // namespace decm::render
