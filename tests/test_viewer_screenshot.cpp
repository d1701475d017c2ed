// Checks a screenshot of the live viewer (`decm view ... --screenshot FILE --quit`, run
// under Xvfb by ctest): the picture must show discs in the view column and the ImGui
// side panel with text and widgets. Pixel statistics, not a golden image, so that the
// renderer and the UI may change their looks.
//   usage: decm_viewer_screenshot_check FILE.png WIDTH HEIGHT
#include <stb_image.h>

#include <cstdio>
#include <cstdlib>

namespace {
// Counts in a rectangle [x0, x1) x [y0, y1) of an RGB image.
struct Counts {
  long total = 0, grey = 0, white = 0, dark = 0, bright = 0, blue = 0;
};
Counts count(const unsigned char* px, int w, int x0, int y0, int x1, int y1) {
  Counts c;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const unsigned char* p = px + 3 * (static_cast<long>(y) * w + x);
      const int r = p[0], g = p[1], b = p[2];
      const int mx = r > g ? (r > b ? r : b) : (g > b ? g : b), mn = r < g ? (r < b ? r : b) : (g < b ? g : b);
      ++c.total;
      if (mn > 240) ++c.white;
      if (mx < 45) ++c.dark;
      if (mn > 170) ++c.bright;
      if (mx - mn < 30 && mx > 60 && mx < 235) ++c.grey;  // an element in the paper's greys
      if (b > r + 30 && b > 60) ++c.blue;                  // ImGui's headers, buttons, sliders
    }
  return c;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s FILE.png WIDTH HEIGHT\n", argv[0]);
    return 2;
  }
  int w = 0, h = 0, n = 0;
  unsigned char* px = stbi_load(argv[1], &w, &h, &n, 3);
  if (!px) {
    std::fprintf(stderr, "cannot read %s\n", argv[1]);
    return 1;
  }
  int fails = 0;
  auto check = [&](bool ok, const char* what, long got, long want) {
    std::printf("%-48s %8ld (want >= %ld) %s\n", what, got, want, ok ? "ok" : "FAILED");
    fails += ok ? 0 : 1;
  };
  if (w != std::atoi(argv[2]) || h != std::atoi(argv[3])) {
    std::printf("size %dx%d, want %sx%s FAILED\n", w, h, argv[2], argv[3]);
    ++fails;
  }
  // The view column is left of the side panel (380 px at UI scale 1); its upper part holds
  // the run's view, its lower third the plots.
  const Counts view = count(px, w, 0, h / 20, w - 420, h / 2);
  const Counts panel = count(px, w, w - 360, 0, w, h);
  const Counts plots = count(px, w, 0, h * 3 / 4, w - 420, h);
  check(view.white > view.total / 4, "view: white background pixels", view.white, view.total / 4);
  check(view.grey > 2000, "view: grey disc pixels", view.grey, 2000);
  check(panel.dark > panel.total / 3, "panel: dark ImGui window pixels", panel.dark, panel.total / 3);
  check(panel.bright > 500, "panel: bright text pixels", panel.bright, 500);
  check(panel.blue > 2000, "panel: blue widget pixels", panel.blue, 2000);
  check(plots.blue > 5000, "plots: plot frame pixels", plots.blue, 5000);
  stbi_image_free(px);
  std::printf("%d passed, %d failed\n", 6 - fails, fails);
  return fails ? 1 : 0;
}
