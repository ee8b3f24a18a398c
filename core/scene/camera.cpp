#include "scene/camera.h"

#include "sampling/sampling.h"

#include <cmath>
#include <optional>
#include <sstream>
#include <string>

namespace pv {

float focus_distance_of(const CameraSpec& c) {
  return c.focus_distance ? *c.focus_distance : glm::length(c.target - c.eye);
}

std::optional<std::string> validate(const CameraSpec& c) {
  if (!is_finite(c.eye) || !is_finite(c.target) || !is_finite(c.up) || !std::isfinite(c.fov_y_deg) ||
      !std::isfinite(c.aperture) || (c.focus_distance && !std::isfinite(*c.focus_distance)))
    return "camera has a non-finite value";
  const auto refused = [](const char* rule, float v) {
    std::ostringstream m;
    m << rule << ", got " << v;
    return m.str();
  };
  if (!(c.aperture >= 0.0f)) return refused("aperture must be at least 0", c.aperture);
  if (c.focus_distance && !(*c.focus_distance > 0.0f))
    return refused("focus distance must be greater than 0", *c.focus_distance);
  if (!(c.fov_y_deg >= kMinFovDeg && c.fov_y_deg <= kMaxFovDeg)) {
    std::ostringstream m;
    m << "fov must be between " << kMinFovDeg << " and " << kMaxFovDeg << " degrees, got " << c.fov_y_deg;
    return m.str();
  }
  const vec3 d = c.target - c.eye;
  if (!(glm::length(d) > 0.0f)) return "camera eye and target coincide";
  if (!(glm::length(c.up) > 0.0f)) return "camera up vector is zero";
  // sin of the angle between up and the view direction; below this the frame is unstable
  constexpr float kMinSinUpView = 1.0f / 1024.0f;
  if (!(glm::length(glm::cross(glm::normalize(d), glm::normalize(c.up))) > kMinSinUpView))
    return "camera up vector is parallel to the viewing direction";
  return std::nullopt;
}

CameraSpec frame_bounds(const Bounds3& b, float fov_y_deg, float aspect) {
  CameraSpec c;
  c.fov_y_deg = fov_y_deg;
  const vec3 center = b.empty() ? vec3(0.0f) : b.center();
  const vec3 extent = b.empty() ? vec3(1.0f) : 0.5f * b.diagonal();
  const float tan_y = std::tan(glm::radians(fov_y_deg) * 0.5f);
  const float tan_x = tan_y * aspect;
  // Distance from the front face (z = hi.z) that fits the x and y half-extents.
  const float fit = glm::max(extent.x / tan_x, extent.y / tan_y);
  const float dist = glm::max(fit, 1.0f) + extent.z;  // a point-like box still gets a usable distance
  c.target = center;
  c.eye = center + vec3(0.0f, 0.0f, dist * 1.05f);
  c.up = vec3(0.0f, 1.0f, 0.0f);
  return c;
}

Camera::Camera(const CameraSpec& spec, int width, int height)
    : origin_(spec.eye),
      inv_width_(1.0f / float(width)),
      inv_height_(1.0f / float(height)),
      lens_radius_(spec.aperture),
      focus_distance_(focus_distance_of(spec)) {
  forward_ = glm::normalize(spec.target - spec.eye);
  right_ = glm::normalize(glm::cross(forward_, spec.up));
  up_ = glm::cross(right_, forward_);
  half_h_ = std::tan(glm::radians(spec.fov_y_deg) * 0.5f);
  half_w_ = half_h_ * float(width) / float(height);
}

// (Built with -ffp-contract=off, like the Lambert lanes, so that the AVX
// builds of directions round as the scalar one does.)
[[gnu::always_inline]] inline vec3 Camera::direction_at(float x, float y) const {
  const float sx = (2.0f * x * inv_width_ - 1.0f) * half_w_;
  const float sy = (1.0f - 2.0f * y * inv_height_) * half_h_;
  return glm::normalize(forward_ + sx * right_ + sy * up_);
}

vec3 Camera::direction(float x, float y) const { return direction_at(x, y); }

Ray Camera::ray(float x, float y, vec2 u) const {
  if (!has_lens()) return Ray{origin_, direction_at(x, y), kInf};
  // The pinhole's ray meets the plane in focus at focus_distance_ along the
  // view axis: forward_ + sx right_ + sy up_ has a unit forward part.
  const float sx = (2.0f * x * inv_width_ - 1.0f) * half_w_;
  const float sy = (1.0f - 2.0f * y * inv_height_) * half_h_;
  const vec2 lens = lens_radius_ * sample_concentric_disk(u);
  const vec3 to_focus = focus_distance_ * forward_ + (focus_distance_ * sx - lens.x) * right_ +
                        (focus_distance_ * sy - lens.y) * up_;
  return Ray{origin_ + lens.x * right_ + lens.y * up_, glm::normalize(to_focus), kInf};
}

[[gnu::always_inline]] inline void Camera::directions_lanes(const float* x, const float* y, size_t n, float* dx,
                                                            float* dy, float* dz) const {
PV_IVDEP
  for (size_t k = 0; k < n; ++k) {
    const vec3 d = direction_at(x[k], y[k]);
    dx[k] = d.x;
    dy[k] = d.y;
    dz[k] = d.z;
  }
}
[[gnu::target("arch=x86-64-v4")]] void Camera::directions_v4(const float* x, const float* y, size_t n, float* dx,
                                                             float* dy, float* dz) const {
  directions_lanes(x, y, n, dx, dy, dz);
}
[[gnu::target("arch=x86-64-v3")]] void Camera::directions_v3(const float* x, const float* y, size_t n, float* dx,
                                                             float* dy, float* dz) const {
  directions_lanes(x, y, n, dx, dy, dz);
}

void Camera::directions(const float* x, const float* y, size_t n, float* dx, float* dy, float* dz,
                        LaneIsa isa) const {
  switch (isa) {
    case LaneIsa::x86_64_v4: return directions_v4(x, y, n, dx, dy, dz);
    case LaneIsa::x86_64_v3: return directions_v3(x, y, n, dx, dy, dz);
    case LaneIsa::x86_64: return directions_lanes(x, y, n, dx, dy, dz);
  }
}

}  // namespace pv
