#include "app/viewer/plots.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace decm::app {

namespace {
// Short numbers for axis labels: 1.2e+06 -> "1.2M".
void format_value(char* buf, std::size_t size, double v) {
  const double a = std::fabs(v);
  if (a >= 1e15) std::snprintf(buf, size, "%.2e", v);
  else if (a >= 1e12) std::snprintf(buf, size, "%.3gT", v / 1e12);
  else if (a >= 1e9) std::snprintf(buf, size, "%.3gG", v / 1e9);
  else if (a >= 1e6) std::snprintf(buf, size, "%.3gM", v / 1e6);
  else if (a >= 1e4) std::snprintf(buf, size, "%.3gk", v / 1e3);
  else std::snprintf(buf, size, "%.4g", v);
}
}  // namespace

void plot_lines(const char* title, const char* unit, const std::vector<PlotSeries>& series, float height,
                bool y_from_zero) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const float w = std::max(ImGui::GetContentRegionAvail().x, 50.0f);
  const ImVec2 p1(p0.x + w, p0.y + height);
  ImGui::InvisibleButton(title, ImVec2(w, height));
  const bool hovered = ImGui::IsItemHovered();
  const ImGuiStyle& style = ImGui::GetStyle();
  dl->AddRectFilled(p0, p1, ImGui::GetColorU32(ImGuiCol_FrameBg), style.FrameRounding);

  double x0 = 1e300, x1 = -1e300, y0 = y_from_zero ? 0 : 1e300, y1 = y_from_zero ? 0 : -1e300;
  std::size_t points = 0;
  for (const auto& s : series)
    for (std::size_t i = 0; i < s.n; ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, static_cast<double>(s.x[i]));
      x1 = std::max(x1, static_cast<double>(s.x[i]));
      y0 = std::min(y0, static_cast<double>(s.y[i]));
      y1 = std::max(y1, static_cast<double>(s.y[i]));
      ++points;
    }
  const float fs = ImGui::GetFontSize();
  const float pad = 3;
  dl->AddText(ImVec2(p0.x + pad, p0.y + pad), ImGui::GetColorU32(ImGuiCol_Text), title);
  if (points < 2 || x1 <= x0) {
    dl->AddText(ImVec2(p0.x + pad, p0.y + pad + fs), ImGui::GetColorU32(ImGuiCol_TextDisabled), "waiting for data");
    return;
  }
  if (y1 <= y0) y1 = y0 + 1;
  const double ymargin = 0.05 * (y1 - y0);
  y1 += ymargin;
  if (!y_from_zero || y0 < 0) y0 -= ymargin;
  // plot area below the title line
  const float top = p0.y + fs + 2 * pad, bottom = p1.y - pad, left = p0.x + pad, right = p1.x - pad;
  auto sx = [&](double x) { return static_cast<float>(left + (x - x0) / (x1 - x0) * (right - left)); };
  auto sy = [&](double y) { return static_cast<float>(bottom - (y - y0) / (y1 - y0) * (bottom - top)); };
  if (y0 < 0 && y1 > 0)
    dl->AddLine(ImVec2(left, sy(0)), ImVec2(right, sy(0)), ImGui::GetColorU32(ImGuiCol_TextDisabled));
  dl->PushClipRect(ImVec2(left, top - 1), ImVec2(right + 1, bottom + 1), true);
  std::vector<ImVec2> pts;
  for (const auto& s : series) {
    pts.clear();
    // at most ~2 points per pixel column
    const std::size_t stride = std::max<std::size_t>(1, s.n / static_cast<std::size_t>(2 * (right - left) + 1));
    for (std::size_t i = 0; i < s.n; i += stride)
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) pts.emplace_back(sx(s.x[i]), sy(s.y[i]));
    if (s.n > 0 && std::isfinite(s.y[s.n - 1])) pts.emplace_back(sx(s.x[s.n - 1]), sy(s.y[s.n - 1]));
    if (pts.size() >= 2) dl->AddPolyline(pts.data(), static_cast<int>(pts.size()), s.colour, 0, 1.5f);
  }
  dl->PopClipRect();

  char lo[32], hi[32], buf[160];
  format_value(hi, sizeof hi, y1 - ymargin);
  format_value(lo, sizeof lo, y0 < 0 ? y0 + ymargin : y0);
  const ImU32 dim = ImGui::GetColorU32(ImGuiCol_TextDisabled);
  dl->AddText(ImVec2(right - ImGui::CalcTextSize(hi).x, p0.y + pad), dim, hi);
  dl->AddText(ImVec2(right - ImGui::CalcTextSize(lo).x, bottom - fs), dim, lo);
  std::snprintf(buf, sizeof buf, "%.3g - %.3g km", x0, x1);
  dl->AddText(ImVec2(left, bottom - fs), dim, buf);

  // latest values, one per series, in the series colour
  float tx = p0.x + pad + ImGui::CalcTextSize(title).x + 2 * fs;
  for (const auto& s : series) {
    if (s.n == 0) continue;
    char v[32];
    format_value(v, sizeof v, s.y[s.n - 1]);
    std::snprintf(buf, sizeof buf, "%s%s%s", s.label, *s.label ? " " : "", v);
    if (tx + ImGui::CalcTextSize(buf).x > right - ImGui::CalcTextSize(hi).x - fs) break;
    dl->AddText(ImVec2(tx, p0.y + pad), s.colour, buf);
    tx += ImGui::CalcTextSize(buf).x + fs;
  }

  if (hovered) {
    const double mx = x0 + (ImGui::GetIO().MousePos.x - left) / (right - left) * (x1 - x0);
    dl->AddLine(ImVec2(sx(mx), top), ImVec2(sx(mx), bottom), dim);
    ImGui::BeginTooltip();
    ImGui::Text("convergence %.2f km", mx);
    for (const auto& s : series) {
      if (s.n == 0) continue;
      const float* it = std::lower_bound(s.x, s.x + s.n, static_cast<float>(mx));
      const std::size_t i = std::min<std::size_t>(static_cast<std::size_t>(it - s.x), s.n - 1);
      char v[32];
      format_value(v, sizeof v, s.y[i]);
      ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(s.colour), "%s %s %s", *s.label ? s.label : title, v, unit);
    }
    ImGui::EndTooltip();
  }
}

}  // namespace decm::app
