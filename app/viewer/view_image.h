// What the viewport shows, computed on the CPU: the mirror of
// shaders/display.frag used for screenshots (so a PNG is exactly what was on
// screen) and the linear image behind it (for the EXR).
#pragma once

#include "film/image_io.h"
#include "render_session.h"
#include "view_params.h"

#include <cstdint>
#include <vector>

namespace pv {

// The heatmap of the error view: five viridis stops, t in [0,1].
vec3 heatmap_color(float t);
// Per-pixel relMSE 1e-6 .. 100 (relative error 0.1% .. 1000%, 100 the
// measure's cap) on a log scale -> [0,1].
float relmse_to_unit(float relmse);

struct DisplayOptions {
  ViewMode view = ViewMode::beauty;
  DisplaySettings display;
  float split = -1.0f;  // divider x as a fraction of the width; < 0: one side only
};

struct ViewImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // sRGB 8-bit, row 0 at the top: what is displayed
  Image linear;              // the linear beauty image (split composited)
};

// The displayed pixel (x, y) of side `side` (as the shader computes it).
glm::u8vec3 display_pixel(const SideFrame& side, int x, int y, const DisplayOptions& o);

// The whole viewport at render resolution. Two sides: left of the divider
// from sides[0], right from sides[1].
ViewImage make_view_image(const SessionFrame& frame, const DisplayOptions& o);

}  // namespace pv
