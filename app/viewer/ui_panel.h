// The ImGui side panel: edits a copy of ViewParams (the window applies the
// difference) and shows the session's live stats, the convergence plot and
// the log. Returns the one-shot actions the user asked for.
#pragma once

#include "bundled_scenes.h"
#include "render/setting_table.h"
#include "render_session.h"
#include "view_params.h"

#include <string>
#include <vector>

namespace pv {

struct LogLine {
  std::string text;
  bool error = false;
};

struct PanelInfo {
  const SessionFrame* frame = nullptr;  // what is displayed (may be null)
  SessionState state = SessionState::idle;
  std::string scene;
  bool loading = false;                 // a scene is being loaded
  float ui_fps = 0.0f;
  int viewport_width = 0, viewport_height = 0;
  const std::vector<LogLine>* log = nullptr;
  const std::vector<BundledScene>* bundled = nullptr;  // the Scenes list
};

struct PanelActions {
  bool screenshot = false;
  bool copy_command = false;
  bool frame_scene = false;
  bool reset_camera = false;
  bool restart = false;
  bool quit = false;      // Ctrl+Q (keys only)
  std::string open_path;  // non-empty: open this scene
};

// What the panel keeps between frames besides ViewParams.
struct PanelState {
  std::string open_path;  // the "open scene" text field
  std::string env_path;   // the "environment map" text field
};

inline constexpr float kPanelWidth = 340.0f;
// The split view's side colours (ImGui packed ABGR) in the overlay, the stats
// and the plot.
inline constexpr unsigned kCompareLeftColor = 0xff5a8cffu;   // IM_COL32(255, 140, 90, 255)
inline constexpr unsigned kCompareRightColor = 0xffffc86eu;  // IM_COL32(110, 200, 255, 255)

// Draws the panel docked at the right edge of a width x height window.
// Setting edits that validate() rejects are not applied; the reason is shown.
PanelActions draw_ui_panel(ViewParams& params, PanelState& state, const PanelInfo& info, float window_width,
                           float window_height);

// Where the panel's widget for a numeric setting row goes: its slider spans
// [slider_min, slider_max] (the row's slider, the usual values), and a value
// typed with Ctrl+click may go past that but is clamped to [min, max], the
// least and greatest values the row accepts.
struct PanelRange {
  double slider_min, slider_max;
  double min, max;
};
PanelRange panel_range(const SettingSpec& row);

// A side's light sampling for labels: "mis", or "mis (no lights: bsdf)" when
// the scene has no emitter to sample and the renderer fell back.
std::string light_sampling_label(const SideFrame& s);
// One line per mode for tooltips.
const char* light_sampling_help(LightSampling l);

// "1.23 s", "4 min 05 s", ...
std::string format_seconds(double s);
// "12.3 M", "456 k"
std::string format_count(double n);

}  // namespace pv
