// The one params struct the viewer edits: the UI panel, the mouse and the
// script change a copy, and the window loop compares it with what is being
// rendered and restarts the render session when it differs (yocto-gl style).
#pragma once

#include "scene/camera.h"
#include "render/settings.h"
#include "film/tonemap.h"

namespace pv {

// What the viewport shows.
enum class ViewMode { beauty, relative_error, sample_weight };
inline constexpr EnumName<ViewMode> kViewModeNames[] = {
    {ViewMode::beauty, "beauty"}, {ViewMode::relative_error, "error"}, {ViewMode::sample_weight, "weight"}};
constexpr std::span<const EnumName<ViewMode>> enum_names(ViewMode) { return kViewModeNames; }

// When accumulation stops by itself.
struct StopRule {
  enum class Kind { forever, at_spp, at_time };
  Kind kind = Kind::forever;
  int target_spp = 256;
  double target_seconds = 60.0;
};

struct ViewParams {
  RenderSettings settings;  // width/height: the full render resolution (viewport x resolution_scale)
  CameraSpec camera;
  float resolution_scale = 1.0f;  // render pixels per viewport pixel
  bool preview_while_moving = true;
  int preview_divisor = 4;        // preview renders at 1/divisor of the resolution
  bool compare = false;           // split view: two light-sampling modes side by side
  LightSampling compare_left = LightSampling::bsdf, compare_right = LightSampling::mis;
  float split = 0.5f;             // divider position, fraction of the viewport width
  DisplaySettings display;
  ViewMode view = ViewMode::beauty;
  StopRule stop;
  bool paused = false;
  bool show_panel = true;
  bool show_overlay = true;  // the stats label, the divider and messages over the image
  // The panel's energy-by-length charts are open: only then are path lengths
  // counted (counting slows the path loops).
  bool show_path_lengths = false;
};

}  // namespace pv
