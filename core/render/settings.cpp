#include "render/settings.h"

#include "render/setting_table.h"

namespace pv {

std::optional<std::string> validate(const RenderSettings& s) {
  for (const SettingRow& row : setting_rows())
    if (auto error = check_setting(row, s)) return error;
  if (!s.unlimited_bounces() && s.min_bounces > s.max_bounces)
    return "min-bounces (" + std::to_string(s.min_bounces) + ") must be at most max-bounces (" +
           std::to_string(s.max_bounces) + ")";
  if (s.unlimited_bounces() && s.rr_alpha < kMinUnlimitedRR)
    return "unlimited bounces (max-bounces -1) need Russian roulette: rr must be >= 0.01";
  if (!is_finite(s.environment) || s.environment.x < 0.0f || s.environment.y < 0.0f || s.environment.z < 0.0f)
    return "env radiance must be finite and non-negative";
  if (s.env_kind == EnvironmentKind::map && s.env_map.empty()) return "env: no map file given";
  return std::nullopt;
}

}  // namespace pv
