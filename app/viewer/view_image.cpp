#include "view_image.h"

#include <algorithm>
#include <cmath>

namespace pv {

vec3 heatmap_color(float t) {
  static const vec3 stops[5] = {{0.267f, 0.005f, 0.329f},
                                {0.231f, 0.322f, 0.545f},
                                {0.129f, 0.569f, 0.549f},
                                {0.369f, 0.788f, 0.384f},
                                {0.992f, 0.906f, 0.145f}};
  const float s = std::clamp(t, 0.0f, 1.0f) * 4.0f;
  const int i = std::min(int(s), 3);
  return glm::mix(stops[i], stops[i + 1], s - float(i));
}

float relmse_to_unit(float e) { return e > 0.0f ? std::clamp((std::log10(e) + 6.0f) / 8.0f, 0.0f, 1.0f) : 0.0f; }

namespace {

glm::u8vec3 quantize(const vec3& c) {
  glm::u8vec3 out;
  for (int i = 0; i < 3; ++i) out[i] = uint8_t(std::lround(std::clamp(c[i], 0.0f, 1.0f) * 255.0f));
  return out;
}

vec3 mean_of(const vec4& s) { return s.w > 0.0f ? vec3(s) / s.w : vec3(0.0f); }

}  // namespace

glm::u8vec3 display_pixel(const SideFrame& side, int x, int y, const DisplayOptions& o) {
  const size_t i = size_t(y) * size_t(side.width) + size_t(x);
  const vec4& s = side.sums[i];
  switch (o.view) {
    case ViewMode::relative_error:
      // Black where the error is undefined (a half-buffer has no sample yet).
      return side.pixel_relmse[i] < 0.0f ? glm::u8vec3(0) : quantize(heatmap_color(relmse_to_unit(side.pixel_relmse[i])));
    case ViewMode::sample_weight:
      return quantize(vec3(side.max_weight > 0.0f ? std::clamp(s.w / side.max_weight, 0.0f, 1.0f) : 0.0f));
    case ViewMode::beauty: break;
  }
  return to_display_srgb8(mean_of(s), o.display);
}

ViewImage make_view_image(const SessionFrame& frame, const DisplayOptions& o) {
  ViewImage img;
  if (frame.sides.empty()) return img;
  const SideFrame& first = frame.sides[0];
  img.width = first.width;
  img.height = first.height;
  img.rgb.resize(size_t(img.width) * size_t(img.height) * 3);
  img.linear = Image{img.width, img.height, std::vector<vec3>(size_t(img.width) * size_t(img.height))};
  const bool split = o.split >= 0.0f && frame.sides.size() > 1;
  for (int y = 0; y < img.height; ++y) {
    for (int x = 0; x < img.width; ++x) {
      // The shader's test, at the pixel centre.
      const float u = (float(x) + 0.5f) / float(img.width);
      const SideFrame& side = split && u >= o.split ? frame.sides[1] : first;
      const size_t i = size_t(y) * size_t(img.width) + size_t(x);
      const glm::u8vec3 c = display_pixel(side, x, y, o);
      img.rgb[3 * i] = c.x;
      img.rgb[3 * i + 1] = c.y;
      img.rgb[3 * i + 2] = c.z;
      img.linear.pixels[i] = mean_of(side.sums[i]);
    }
  }
  return img;
}

}  // namespace pv
