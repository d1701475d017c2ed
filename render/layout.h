#pragma once
// Internal to decm_render: the pixel layout shared by fit_view and the renderer, so that
// the room fit_view leaves is the room the title and bars take. Constants only.
namespace decm::render::layout {
constexpr double kTitleBand = 34;   // px at ui_scale 1, above the model
constexpr double kBottomBand = 66;  // px, below the base: scale bar and colour bar
constexpr double kSidePad = 14;     // px, left and right
constexpr double kTitleSize = 17;   // px, title text
constexpr double kLabelSize = 13;   // px, bar labels
}  // namespace decm::render::layout
