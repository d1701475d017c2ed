// The viewer's side panel (controls, inspector, parameters, recording, classroom), the
// live plots under the views and the help overlay. UI thread only.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "app/viewer/plots.h"
#include "app/viewer/viewer_internal.h"
#include "engine/preset.h"

namespace decm::app::viewer {

Edits edits_from(const Config& c, double speed_m_s) {
  Edits e;
  e.mu_e = static_cast<float>(c.material.mu);
  e.mu_b = static_cast<float>(c.base.mu);
  e.speed_m_s = static_cast<float>(speed_m_s > 0 ? speed_m_s : c.motion.speed_m_s);
  e.dt_over_period = static_cast<float>(c.time.dt_over_period);
  e.integrator = c.time.integrator == "verlet" ? 1 : 0;
  return e;
}

// The Config a restart with these edits builds. The widgets hold floats: a field whose
// float is unchanged keeps the Config's own double (0.01 as a float is 0.00999999978,
// which would change dt and the step count).
Config apply_edits(Config c, const Edits& e) {
  auto edited = [](double original, float edit) { return static_cast<float>(original) != edit; };
  const double old_mu_b = c.base.mu;
  if (edited(c.material.mu, e.mu_e)) c.material.mu = e.mu_e;
  if (edited(c.base.mu, e.mu_b)) {
    c.base.mu = e.mu_b;
    // mu_b is the default of every wall: walls that followed it follow the edit
    if (c.left.mu == old_mu_b) c.left.mu = e.mu_b;
    if (c.backstop.mu == old_mu_b) c.backstop.mu = e.mu_b;
  }
  if (e.speed_edited && e.speed_m_s > 0) {
    c.motion.speed_m_s = e.speed_m_s;
    c.motion.step_m = 0;
    c.motion.strain_per_step = 0;
  }
  if (edited(c.time.dt_over_period, e.dt_over_period)) c.time.dt_over_period = e.dt_over_period;
  c.time.integrator = e.integrator == 1 ? "verlet" : "paper";
  return c;
}

bool edits_differ(const Edits& a, const Edits& b) {
  return a.preset >= 0 || a.mu_e != b.mu_e || a.mu_b != b.mu_b || (a.speed_edited && a.speed_m_s != b.speed_m_s) ||
         a.dt_over_period != b.dt_over_period || a.integrator != b.integrator;
}

void Viewer::side_panel(float width) {
  const ImGuiViewport* vp = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(ImVec2(vp->WorkPos.x + vp->WorkSize.x - width, vp->WorkPos.y));
  ImGui::SetNextWindowSize(ImVec2(width, vp->WorkSize.y));
  ImGui::Begin("DECM", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                                    ImGuiWindowFlags_NoSavedSettings);
  run_controls();
  if (ImGui::CollapsingHeader("Inspector", ImGuiTreeNodeFlags_DefaultOpen)) inspector();
  if (ImGui::CollapsingHeader("Parameters (restart)", ImGuiTreeNodeFlags_DefaultOpen)) {
    if (runs_.size() > 1) {
      for (int k = 0; k < static_cast<int>(runs_.size()); ++k) {
        if (k) ImGui::SameLine();
        ImGui::RadioButton(kRunName[k], &edit_run_, k);
      }
    }
    parameters(runs_[static_cast<std::size_t>(edit_run_)], edit_run_);
  }
  if (ImGui::CollapsingHeader("Record", ImGuiTreeNodeFlags_DefaultOpen)) {
    ImGui::InputText("PNG", shot_path_, sizeof shot_path_);
    if (ImGui::Button("Screenshot")) {
      take_screenshot(shot_path_);
    }
    ImGui::InputText("MP4", movie_path_, sizeof movie_path_);
    if (!movie_.recording()) {
      if (ImGui::Button("Start movie")) {
        int fbw = 0, fbh = 0;
        glfwGetFramebufferSize(window_, &fbw, &fbh);
        movie_.start(movie_path_, fbw, fbh, 30);
        record_message_ = movie_.message();
      }
    } else {
      if (ImGui::Button("Stop movie")) {
        movie_.stop();
        record_message_ = movie_.message();
      }
      ImGui::SameLine();
      ImGui::Text("%ld frames", movie_.frames());
    }
    if (!record_message_.empty()) ImGui::TextWrapped("%s", record_message_.c_str());
  }
  if (ImGui::CollapsingHeader("Classroom", ImGuiTreeNodeFlags_DefaultOpen)) {
    if (!ImGui::IsAnyItemActive()) scale_edit_ = ui_scale_;
    ImGui::SliderFloat("UI scale", &scale_edit_, 0.75f, 3.0f, "%.2f");
    if (ImGui::IsItemDeactivatedAfterEdit()) pending_scale_ = scale_edit_;
    ImGui::SameLine();
    if (ImGui::SmallButton("large")) pending_scale_ = 2.0f;
  }
  ImGui::End();
}

namespace {
// Puts the next button on this line if it fits there, else on the next: a row of
// buttons wraps at any UI scale instead of running off the panel's edge.
void same_line_if_fits(const char* next_label) {
  const ImGuiStyle& st = ImGui::GetStyle();
  const float w = ImGui::CalcTextSize(next_label).x + 2 * st.FramePadding.x;
  const float right = ImGui::GetWindowPos().x + ImGui::GetWindowContentRegionMax().x;
  if (ImGui::GetItemRectMax().x + st.ItemSpacing.x + w <= right) ImGui::SameLine();
}
}  // namespace

void Viewer::run_controls() {
  // status: paused/running, UI frame rate
  if (ImGui::Button(paused_ ? "Run  (space)" : "Pause (space)")) {
    paused_ = !paused_;
    for (auto& r : runs_) r.engine->set_paused(paused_);
  }
  same_line_if_fits("Step (n)");
  if (ImGui::Button("Step (n)")) {
    paused_ = true;
    for (auto& r : runs_) {
      if (!r.engine->paused()) r.engine->set_paused(true);
      else r.engine->single_step(1);
    }
  }
  same_line_if_fits("Reset (r)");
  if (ImGui::Button("Reset (r)"))
    for (auto& r : runs_) r.engine->reset();
  same_line_if_fits("Fit (f)");
  if (ImGui::Button("Fit (f)"))
    for (auto& r : runs_) r.auto_fit = true;
  same_line_if_fits("Help (h)");
  if (ImGui::Button("Help (h)")) help_ = !help_;

  if (ImGui::Checkbox("full speed", &full_speed_) ||
      (!full_speed_ && ImGui::IsItemDeactivatedAfterEdit()))
    for (auto& r : runs_) r.engine->set_max_steps_per_s(full_speed_ ? 0 : max_steps_per_s_);
  if (!full_speed_) {
    ImGui::SameLine();
    ImGui::SetNextItemWidth(-FLT_MIN);
    if (ImGui::SliderFloat("##speed", &max_steps_per_s_, 10, 100000, "%.0f steps/s", ImGuiSliderFlags_Logarithmic))
      for (auto& r : runs_) r.engine->set_max_steps_per_s(max_steps_per_s_);
  }

  // colouring
  static const char* mode_names[] = {"1 height", "2 shift", "3 uplift", "4 velocity", "5 force"};
  int mode = static_cast<int>(draw_.mode);
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * 0.45f);
  if (ImGui::Combo("##mode", &mode, mode_names, 5)) draw_.mode = static_cast<render::ColourMode>(mode);
  ImGui::SameLine();
  int cmap = static_cast<int>(draw_.cmap);
  static const char* cmap_names[] = {"greys", "viridis", "diverging"};
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * 0.5f);
  if (ImGui::Combo("##cmap", &cmap, cmap_names, 3)) draw_.cmap = static_cast<render::Colormap>(cmap);
  ImGui::SameLine();
  bool wedge = !runs_.empty() && runs_[0].wedge_only;
  if (ImGui::Checkbox("wedge", &wedge))
    for (auto& r : runs_) {
      r.wedge_only = wedge;
      r.auto_fit = true;
    }
  ImGui::SetNextItemWidth(ImGui::GetContentRegionAvail().x * 0.6f);
  if (ImGui::SliderFloat("interval", &interval_m_, 45, 5000, "%.0f m", ImGuiSliderFlags_Logarithmic))
    for (auto& r : runs_) r.engine->set_interval(interval_m_);
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("convergence over which shift and uplift are taken (paper: 1824 m)");
  ImGui::SameLine();
  ImGui::TextDisabled("UI %.0f fps", fps_);
}

void Viewer::parameters(RunView& r, int k) {
  const Snapshot* s = r.snap.get();
  if (!s || !s->config) return;
  Edits now = edits_from(*s->config, s->status.speed_m_s);
  if (!r.edits.speed_edited && r.edits.preset < 0) r.edits.speed_m_s = now.speed_m_s;
  const std::string current = s->config->name;
  const char* shown = r.edits.preset >= 0 && r.edits.preset < static_cast<int>(presets_.size())
                          ? presets_[static_cast<std::size_t>(r.edits.preset)].c_str()
                          : current.c_str();
  ImGui::PushID(k);
  if (ImGui::BeginCombo("preset", shown)) {
    for (int i = 0; i < static_cast<int>(presets_.size()); ++i)
      if (ImGui::Selectable(presets_[static_cast<std::size_t>(i)].c_str(), presets_[static_cast<std::size_t>(i)] == shown)) {
        r.edits.preset = i;
        // a new preset brings its own parameters
        try {
          const Config c = load_preset(resolve_preset(presets_[static_cast<std::size_t>(i)]), opt_.overrides);
          Edits e = edits_from(c, 0);
          e.preset = i;
          r.edits = e;
          r.load_error.clear();
        } catch (const std::exception& e) {
          r.load_error = e.what();
        }
      }
    ImGui::EndCombo();
  }
  ImGui::SliderFloat("mu_e", &r.edits.mu_e, 0.0f, 10.0f, "%.2f", ImGuiSliderFlags_Logarithmic);
  ImGui::SliderFloat("mu_b", &r.edits.mu_b, 0.0f, 100.0f, "%.2f", ImGuiSliderFlags_Logarithmic);
  if (ImGui::InputFloat("backstop m/s", &r.edits.speed_m_s, 0, 0, "%.4g")) r.edits.speed_edited = true;
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("0: the preset's own (step_m or strain_per_step)");
  ImGui::InputFloat("dt / period", &r.edits.dt_over_period, 0, 0, "%.4g");
  static const char* integrators[] = {"paper (A8-A13)", "velocity Verlet"};
  ImGui::Combo("integrator", &r.edits.integrator, integrators, 2);
  if (s->status.dt_s > 0)
    ImGui::TextDisabled("dt now %.3g s; backstop now %.4g m/s", s->status.dt_s, s->status.speed_m_s);
  const bool changed = edits_differ(r.edits, now);
  if (changed) ImGui::TextColored(ImVec4(1, 0.8f, 0.4f, 1), "edits take effect on restart");
  if (ImGui::Button("Restart with these")) {
    try {
      Config base = *s->config;
      if (r.edits.preset >= 0)
        base = load_preset(resolve_preset(presets_[static_cast<std::size_t>(r.edits.preset)]), opt_.overrides);
      r.engine->restart(apply_edits(base, r.edits));
      r.edits.preset = -1;
      r.load_error.clear();
    } catch (const std::exception& e) {
      r.load_error = e.what();
    }
  }
  ImGui::SameLine();
  if (ImGui::Button("Undo edits")) r.edits = now;
  ImGui::SameLine();
  if (ImGui::Button("Save state")) r.engine->save((s->config->name.empty() ? "decm" : s->config->name) + "-view.state");
  if (!r.load_error.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", r.load_error.c_str());
  ImGui::PopID();
}

void Viewer::plots(float width, float height) {
  // a grid of three columns and two rows
  const float h = std::floor(height / 2 - ImGui::GetStyle().CellPadding.y * 2 - 1);
  if (!ImGui::BeginTable("plots", 3, ImGuiTableFlags_SizingStretchSame, ImVec2(width, height))) return;
  struct Col {
    const char* title;
    const char* unit;
    const std::vector<float> PlotHistory::*a;
    const std::vector<float> PlotHistory::*b;  // second series of the same run (or null)
    const char* la;
    const char* lb;
  };
  const Col cols[] = {
      {"max height", "m", &PlotHistory::max_height_m, nullptr, "", ""},
      {"ANS", "m", &PlotHistory::ans_m, nullptr, "", ""},
      {"kinetic energy", "J/m", &PlotHistory::kinetic_J, nullptr, "", ""},
      {"backstop force", "MN/m", &PlotHistory::backstop_MN, nullptr, "", ""},
      {"base force", "MN/m", &PlotHistory::base_MN, nullptr, "", ""},
  };
  for (const auto& c : cols) {
    std::vector<PlotSeries> ser;
    for (std::size_t k = 0; k < runs_.size(); ++k) {
      if (!runs_[k].snap) continue;
      const PlotHistory& ph = *runs_[k].snap->history;
      const std::string tag = runs_.size() > 1 ? std::string(kRunName[k]) : std::string();
      ser.push_back({runs_.size() > 1 && !c.b ? kRunName[k] : c.la, ph.convergence_km.data(), (ph.*c.a).data(),
                     ph.size(), kRunColour[k]});
      if (c.b) {
        const ImU32 dim = (kRunColour[k] & 0x00FFFFFF) | 0x90000000;
        ser.push_back({c.lb, ph.convergence_km.data(), (ph.*c.b).data(), ph.size(), dim});
      }
    }
    ImGui::TableNextColumn();
    plot_lines(c.title, c.unit, ser, h);
  }
  // energy budget of the run being inspected
  const RunView& r = runs_[static_cast<std::size_t>(edit_run_)];
  if (r.snap && r.snap->history->size() > 0) {
    const PlotHistory& ph = *r.snap->history;
    // potential energy as its change since compression started: the budget's term
    std::vector<float> dpe(ph.potential_J);
    for (auto& v : dpe) v -= ph.potential_J.front();
    const std::vector<PlotSeries> ser = {
        {"work", ph.convergence_km.data(), ph.work_J.data(), ph.size(), IM_COL32(255, 255, 255, 255)},
        {"friction", ph.convergence_km.data(), ph.friction_J.data(), ph.size(), IM_COL32(255, 140, 60, 255)},
        {"dPE", ph.convergence_km.data(), dpe.data(), dpe.size(), IM_COL32(100, 200, 255, 255)},
        {"elastic", ph.convergence_km.data(), ph.elastic_J.data(), ph.size(), IM_COL32(120, 230, 120, 255)},
        {"damping", ph.convergence_km.data(), ph.damping_J.data(), ph.size(), IM_COL32(220, 120, 220, 255)},
        {"residual", ph.convergence_km.data(), ph.residual_J.data(), ph.size(), IM_COL32(255, 80, 80, 255)},
    };
    std::string title = runs_.size() > 1 ? std::string("energy ") + kRunName[edit_run_] : std::string("energy");
    ImGui::TableNextColumn();
    plot_lines(title.c_str(), "J/m", ser, h, true);
  }
  ImGui::EndTable();
}

void Viewer::inspector() {
  if (runs_.size() > 1) {
    for (int k = 0; k < static_cast<int>(runs_.size()); ++k) {
      if (k) ImGui::SameLine();
      ImGui::PushID(100 + k);
      ImGui::RadioButton(kRunName[k], &edit_run_, k);
      ImGui::PopID();
    }
  }
  const RunView& r = runs_[static_cast<std::size_t>(edit_run_)];
  const Snapshot* s = r.snap.get();
  if (!s || !s->frame || r.selected < 0 || static_cast<std::size_t>(r.selected) >= s->frame->size()) {
    ImGui::TextDisabled("click an element to inspect it");
    return;
  }
  const Frame& f = *s->frame;
  const auto i = static_cast<std::size_t>(r.selected);
  ImGui::Text("element %d   x %.3f km   y %.1f m", r.selected, f.x[i] / 1000.0, static_cast<double>(f.y[i]));
  if (i < f.y0.size())
    ImGui::Text("initial height %.1f m (layer %d), radius %.1f m", static_cast<double>(f.y0[i]),
                i < f.layer.size() ? f.layer[i] : -1, static_cast<double>(f.r[i]));
  if (i < f.speed.size() && i < f.force.size())
    ImGui::Text("speed %.3g m/s, sum |F| %.3g N", static_cast<double>(f.speed[i]), static_cast<double>(f.force[i]));
  if (s->inspection.id != r.selected) {
    ImGui::TextDisabled("contacts: waiting for the engine");
    return;
  }
  const char* walls[] = {"base", "left wall", "backstop", "upper wall", "top plate", "wall"};
  if (ImGui::BeginTable("contacts", 3, ImGuiTableFlags_RowBg | ImGuiTableFlags_SizingStretchProp)) {
    ImGui::TableSetupColumn("contact");
    ImGui::TableSetupColumn("Fn [N]");
    ImGui::TableSetupColumn("Fs [N]");
    ImGui::TableHeadersRow();
    for (const auto& c : s->inspection.contacts) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      if (c.other >= 0) ImGui::Text("element %d", c.other);
      else ImGui::Text("%s", walls[std::min(5, -1 - c.other)]);
      ImGui::TableNextColumn();
      ImGui::Text("%.3g", c.fn_N);
      ImGui::TableNextColumn();
      ImGui::Text("%.3g", c.fs_N);
    }
    ImGui::EndTable();
  }
  if (s->inspection.contacts.empty()) ImGui::TextDisabled("no contacts");
}

void Viewer::help_overlay() {
  const ImGuiViewport* vp = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(ImVec2(vp->WorkPos.x + vp->WorkSize.x * 0.5f - panel_w_ * 0.5f, vp->WorkPos.y + vp->WorkSize.y * 0.5f),
                          ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowBgAlpha(0.92f);
  ImGui::Begin("Keys", &help_, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoCollapse);
  ImGui::PushFont(caption_font_);
  const char* rows[][2] = {{"space", "pause / run"},       {"n", "single step (pauses first)"},
                           {"r", "reset (rebuild and settle)"}, {"f", "fit the view"},
                           {"1", "colour by initial height"}, {"2", "colour by recent neighbour shift"},
                           {"3", "colour by uplift"},       {"4", "colour by velocity"},
                           {"5", "colour by force"},        {"h", "this help"},
                           {"drag / wheel", "pan / zoom"}, {"right click", "fit again"},
                           {"click", "inspect an element"}};
  if (ImGui::BeginTable("keys", 2)) {
    for (const auto& row : rows) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextColored(ImVec4(1, 0.8f, 0.4f, 1), "%s", row[0]);
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(row[1]);
    }
    ImGui::EndTable();
  }
  ImGui::PopFont();
  ImGui::End();
}

}  // namespace decm::app::viewer
