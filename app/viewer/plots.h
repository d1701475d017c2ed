#pragma once
// Live line plots for the viewer's side panel, drawn with ImGui's draw list: several
// series against one x axis (convergence), min/max labels, the latest values and a hover
// read-out. Stateless; UI thread only (between ImGui::NewFrame and ImGui::Render).
#include <cstdint>
#include <vector>

namespace decm::app {

// One line of a plot. Points to data the caller keeps alive for the call.
struct PlotSeries {
  const char* label;
  const float* x;
  const float* y;
  std::size_t n;
  std::uint32_t colour;  // ImU32 (IM_COL32)
};

// Draws a plot `height` pixels high across the available width. `unit` is appended to the
// values shown; y_from_zero includes 0 in the range.
void plot_lines(const char* title, const char* unit, const std::vector<PlotSeries>& series, float height,
                bool y_from_zero = true);

}  // namespace decm::app
