#include "orbit_camera.h"

#include <glm/gtc/quaternion.hpp>

#include <algorithm>
#include <cmath>

namespace pv {

namespace {
// Smallest angle kept between the view direction and the up vector.
constexpr float kPoleMarginDeg = 1.0f;
}  // namespace

CameraSpec orbit(const CameraSpec& c, float yaw_deg, float pitch_deg) {
  const vec3 up = glm::normalize(c.up);
  const vec3 offset = c.eye - c.target;
  const float dist = glm::length(offset);
  if (!(dist > 0.0f) || !std::isfinite(yaw_deg) || !std::isfinite(pitch_deg)) return c;
  vec3 dir = offset / dist;

  // Pitch first, clamped so the direction never crosses the up axis.
  const float polar_deg = glm::degrees(std::acos(std::clamp(glm::dot(dir, up), -1.0f, 1.0f)));
  const float new_polar = std::clamp(polar_deg - pitch_deg, kPoleMarginDeg, 180.0f - kPoleMarginDeg);
  const vec3 right = glm::normalize(glm::cross(up, dir));
  dir = glm::angleAxis(glm::radians(new_polar - polar_deg), right) * dir;
  dir = glm::angleAxis(glm::radians(-yaw_deg), up) * dir;

  CameraSpec out = c;
  out.eye = c.target + glm::normalize(dir) * dist;
  return out;
}

CameraSpec dolly(const CameraSpec& c, float factor, float min_distance) {
  if (!(factor > 0.0f) || !std::isfinite(factor)) return c;
  const vec3 offset = c.eye - c.target;
  const float dist = glm::length(offset);
  if (!(dist > 0.0f)) return c;
  CameraSpec out = c;
  out.eye = c.target + offset * (std::max(dist * factor, min_distance) / dist);
  return out;
}

CameraSpec pan(const CameraSpec& c, float dx, float dy) {
  if (!std::isfinite(dx) || !std::isfinite(dy)) return c;
  const vec3 forward = c.target - c.eye;
  const float dist = glm::length(forward);
  if (!(dist > 0.0f)) return c;
  const vec3 right = glm::normalize(glm::cross(forward, c.up));
  const vec3 up = glm::cross(right, forward / dist);
  // The visible height at the target's depth.
  const float height = 2.0f * dist * std::tan(glm::radians(c.fov_y_deg) * 0.5f);
  const vec3 shift = (-dx * right + dy * up) * height;
  CameraSpec out = c;
  out.eye += shift;
  out.target += shift;
  return out;
}

CameraSpec frame_scene(const CameraSpec& c, const Bounds3& bounds, float aspect) {
  if (bounds.empty()) return c;
  vec3 dir = c.eye - c.target;
  dir = glm::length(dir) > 0.0f ? glm::normalize(dir) : vec3(0.0f, 0.0f, 1.0f);
  const float radius = std::max(0.5f * glm::length(bounds.diagonal()), 1e-6f);
  const float half_y = glm::radians(c.fov_y_deg) * 0.5f;
  const float half_x = std::atan(std::tan(half_y) * std::max(aspect, 1e-3f));
  const float dist = radius / std::sin(std::min(half_x, half_y));
  CameraSpec out = c;
  out.target = bounds.center();
  out.eye = out.target + dir * dist;
  return out;
}

}  // namespace pv
