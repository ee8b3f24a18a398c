// The display: the accumulation buffer as float textures, drawn by the
// embedded shaders (weight divide, exposure, tonemap, sRGB; heatmaps; split).
// Needs a current OpenGL 3.3 core context for its whole life.
#pragma once

#include "render_session.h"
#include "view_image.h"

#include <string>

namespace pv {

struct ViewportRect {
  int x = 0, y = 0;  // bottom-left corner in framebuffer pixels (GL convention)
  int width = 1, height = 1;
};

class Display {
 public:
  // Throws std::runtime_error with the GL compile/link log on failure.
  Display();
  ~Display();
  Display(const Display&) = delete;
  Display& operator=(const Display&) = delete;

  // Uploads a snapshot (call only when it is new).
  void upload(const SessionFrame& frame);
  void draw(const ViewportRect& viewport, const DisplayOptions& options) const;
  bool has_image() const { return sides_ > 0; }

 private:
  struct SideTextures {
    unsigned sums = 0, error = 0;
    int width = 0, height = 0;
    float max_weight = 0.0f;
  };
  unsigned program_ = 0;
  unsigned vao_ = 0;
  SideTextures side_[2];
  int sides_ = 0;
};

// Reads the framebuffer (whole window) as top-down RGB8.
std::vector<uint8_t> read_framebuffer(int width, int height);

}  // namespace pv
