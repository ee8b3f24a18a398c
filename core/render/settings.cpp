#include "render/settings.h"

#include <cmath>

namespace pv {

std::optional<std::string> validate(const RenderSettings& s) {
  constexpr int kMaxSide = 16384;
  if (s.width < 1 || s.width > kMaxSide || s.height < 1 || s.height > kMaxSide)
    return "resolution must be between 1x1 and 16384x16384, got " + std::to_string(s.width) + "x" +
           std::to_string(s.height);
  if (s.spp < 1) return "spp must be at least 1, got " + std::to_string(s.spp);
  if (!(s.rr_alpha >= 0.0f && s.rr_alpha < 1.0f))
    return "rr (termination probability) must be in [0, 1), got " + std::to_string(s.rr_alpha);
  if (s.rr_start < 0) return "rr-start must be >= 0, got " + std::to_string(s.rr_start);
  if (s.max_bounces < -1 || s.max_bounces > kMaxBounceSetting)
    return "max-bounces must be -1 (unlimited) or 0.." + std::to_string(kMaxBounceSetting) + ", got " +
           std::to_string(s.max_bounces);
  if (s.min_bounces < 0 || s.min_bounces > kMaxBounceSetting)
    return "min-bounces must be between 0 and " + std::to_string(kMaxBounceSetting) + ", got " +
           std::to_string(s.min_bounces);
  if (!s.unlimited_bounces() && s.min_bounces > s.max_bounces)
    return "min-bounces (" + std::to_string(s.min_bounces) + ") must be at most max-bounces (" +
           std::to_string(s.max_bounces) + ")";
  if (s.unlimited_bounces() && s.rr_alpha < kMinUnlimitedRR)
    return "unlimited bounces (max-bounces -1) need Russian roulette: rr must be >= 0.01";
  if (s.threads < 0) return "threads must be >= 0 (0 = all), got " + std::to_string(s.threads);
  if (!is_finite(s.environment) || s.environment.x < 0.0f || s.environment.y < 0.0f || s.environment.z < 0.0f)
    return "env radiance must be finite and non-negative";
  if (s.env_kind == EnvironmentKind::map && s.env_map.empty()) return "env: no map file given";
  if (!std::isfinite(s.env_rotate)) return "env-rotate must be a finite angle in degrees";
  if (!(s.env_scale >= 0.0f && s.env_scale <= 1e30f))
    return "env-scale must be at least 0 (and finite), got " + std::to_string(s.env_scale);
  if (!(s.sun_elevation >= 0.0f && s.sun_elevation <= 90.0f))
    return "sun-elevation must be between 0 and 90 degrees, got " + std::to_string(s.sun_elevation);
  if (!std::isfinite(s.sun_azimuth)) return "sun-azimuth must be a finite angle in degrees";
  if (!(s.turbidity >= 2.0f && s.turbidity <= 10.0f))
    return "turbidity must be between 2 and 10, got " + std::to_string(s.turbidity);
  return std::nullopt;
}

}  // namespace pv
