#pragma once
// The live viewer: a GLFW window with Dear ImGui, one or two runs side by side (one
// above the other: wedges are long and low), each stepped by its own EngineThread and
// drawn with the shared renderer into its own framebuffer object. UI thread only.
#include <cstdint>
#include <string>
#include <vector>

#include "engine/config.h"
#include "render/renderer.h"

namespace decm::app {

// What `decm view` was asked for. Plain value, made by cmd_view.
struct ViewerOptions {
  std::vector<Config> configs;         // one or two runs
  std::vector<std::string> overrides;  // --set, re-applied when another preset is opened
  int threads = 0;                     // OpenMP threads per run, 0 = share the machine
  std::int64_t run_steps = -1;         // pause after N compression steps (-1: run on)
  std::string screenshot;              // PNG of the whole window when run_steps are done
  bool quit = false;                   // exit after the screenshot / run_steps
  int width = 1280, height = 800;      // window size [screen px]
  float ui_scale = 1;                  // text and widget size multiplier
  bool vsync = true;
  double max_fps = 60;                 // UI frame cap when vsync does not pace it (0: none)
  bool start_paused = false;
  render::ColourMode mode = render::ColourMode::Height;  // keys 1-5 change it
  render::Colormap cmap = render::Colormap::Greys;
  bool wedge_only = false;             // fit to the wedge rather than the whole model
  std::string final_snapshot;          // World::save() at exit ("" none); run 2 gets "-2"
  std::string movie;                   // record the window from the start ("" none)
  double quit_after_s = 0;             // close after this much wall time (0: never) [s]
};

// Opens the window and runs until it is closed (or --quit). Returns the exit code.
int run_viewer(const ViewerOptions& o);

}  // namespace decm::app
