// Display transform, shared by the CPU (PNG output, screenshots) and mirrored
// line for line in shaders/display.frag: exposure, a tonemap curve, sRGB.
#pragma once

#include "base/enum_names.h"
#include "base/math.h"

#include <optional>
#include <string>

namespace pv {

enum class Tonemap { none, reinhard, aces };
inline constexpr EnumName<Tonemap> kTonemapNames[] = {
    {Tonemap::none, "none"}, {Tonemap::reinhard, "reinhard"}, {Tonemap::aces, "aces"}};
constexpr std::span<const EnumName<Tonemap>> enum_names(Tonemap) { return kTonemapNames; }

struct DisplaySettings {
  float exposure = 0.0f;  // stops: linear values are scaled by 2^exposure
  Tonemap tonemap = Tonemap::none;
};

// Linear radiance -> display-referred linear [0,1].
vec3 apply_tonemap(const vec3& linear, const DisplaySettings& d);
// The sRGB transfer function (IEC 61966-2-1) of a value in [0,1].
float linear_to_srgb(float v);
// Linear radiance -> 8-bit sRGB, exactly as the viewer shows it.
glm::u8vec3 to_display_srgb8(const vec3& linear, const DisplaySettings& d);

}  // namespace pv
