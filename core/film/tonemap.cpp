#include "film/tonemap.h"

#include <cmath>

namespace pv {

namespace {

// ACES fitted (Stephen Hill's fit of the RRT + sRGB ODT): sRGB -> ACES AP1-ish
// input matrix, a rational curve, and the output matrix back to sRGB.
vec3 aces_fitted(vec3 c) {
  const glm::mat3 input = glm::transpose(glm::mat3(0.59719f, 0.35458f, 0.04823f,  //
                                                   0.07600f, 0.90834f, 0.01566f,  //
                                                   0.02840f, 0.13383f, 0.83777f));
  const glm::mat3 output = glm::transpose(glm::mat3(1.60475f, -0.53108f, -0.07367f,  //
                                                    -0.10208f, 1.10813f, -0.00605f,  //
                                                    -0.00327f, -0.07276f, 1.07602f));
  c = input * c;
  const vec3 a = c * (c + 0.0245786f) - 0.000090537f;
  const vec3 b = c * (0.983729f * c + 0.4329510f) + 0.238081f;
  c = output * (a / b);
  return glm::clamp(c, vec3(0.0f), vec3(1.0f));
}

}  // namespace

vec3 apply_tonemap(const vec3& linear, const DisplaySettings& d) {
  const vec3 c = glm::max(linear, vec3(0.0f)) * std::exp2(d.exposure);
  switch (d.tonemap) {
    case Tonemap::none: return glm::clamp(c, vec3(0.0f), vec3(1.0f));
    case Tonemap::reinhard: return c / (vec3(1.0f) + c);
    case Tonemap::aces: return aces_fitted(c);
  }
  return c;
}

float linear_to_srgb(float v) {
  v = glm::clamp(v, 0.0f, 1.0f);
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

glm::u8vec3 to_display_srgb8(const vec3& linear, const DisplaySettings& d) {
  const vec3 t = apply_tonemap(is_finite(linear) ? linear : vec3(0.0f), d);
  glm::u8vec3 out;
  for (int i = 0; i < 3; ++i) out[i] = static_cast<uint8_t>(std::lround(linear_to_srgb(t[i]) * 255.0f));
  return out;
}

}  // namespace pv
