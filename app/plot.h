#pragma once
// Small line charts for the figures (Figs 3, 8, 11): axes, ticks, labels, legend, drawn
// with the renderer's overlay primitives into the current framebuffer. Plain data plus
// one function; the caller owns the renderer and its context (one thread).
#include <string>
#include <vector>

#include "render/renderer.h"

namespace decm::app {

// One line of a chart (plain value, any thread).
struct Series {
  std::string label;
  std::vector<double> x, y;  // NaN points break the line
  bool markers = false;
};

// A text label at a point of the chart (data coordinates), written just above it.
struct Note {
  double x, y;
  std::string text;
};

// A chart to draw: titles, series and labels (plain value, any thread).
struct Chart {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  std::vector<Note> notes;
  bool log_x = false;
  bool y_from_zero = true;
};

void draw_chart(render::Renderer& r, const Chart& c, int width_px, int height_px);

// The colour of series k (Okabe-Ito, safe for colour-blind readers).
render::Rgb series_colour(std::size_t k);

}  // namespace decm::app
