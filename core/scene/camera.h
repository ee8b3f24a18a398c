// The camera: a spec (what users and files say) and the derived frame that
// turns film positions and lens samples into rays. A pinhole, or with an
// aperture a thin lens (depth of field).
#pragma once

#include "base/lane_isa.h"

#include "base/math.h"
#include "base/ray.h"

#include <optional>
#include <string>

namespace pv {

struct CameraSpec {
  vec3 eye{0.0f, 0.0f, 1.0f};
  vec3 target{0.0f};
  vec3 up{0.0f, 1.0f, 0.0f};
  float fov_y_deg = 40.0f;  // vertical field of view
  // The thin lens: its radius in scene units (0: a pinhole, everything
  // sharp) and the distance along the view axis to the plane in focus
  // (unset: the target's, so the point looked at is sharp).
  float aperture = 0.0f;
  std::optional<float> focus_distance = std::nullopt;

  bool operator==(const CameraSpec&) const = default;
};

// The plane in focus: focus_distance, or without one the target's distance.
float focus_distance_of(const CameraSpec& c);

// The vertical field of view a camera may have, in degrees (the fov
// setting's range, core/render/setting_table.cpp).
inline constexpr double kMinFovDeg = 0.001;
inline constexpr double kMaxFovDeg = 179.0;

// An error when the spec is degenerate (eye == target, up parallel to the
// view direction, fov outside [kMinFovDeg, kMaxFovDeg], a negative aperture,
// a focus distance not above 0, non-finite numbers); else nothing.
std::optional<std::string> validate(const CameraSpec& c);

// Frames a bounding box: looks along -z at its centre from far enough that the
// whole box fits in both the vertical and horizontal field of view.
CameraSpec frame_bounds(const Bounds3& b, float fov_y_deg, float aspect);

class Camera {
 public:
  Camera(const CameraSpec& spec, int width, int height);

  // Unit direction through film point (x, y) in pixels, (0,0) the top-left
  // corner of the image, y growing downwards, from origin(): the pinhole's.
  vec3 direction(float x, float y) const;
  // The camera ray through film point (x, y) and the lens point of u in
  // [0, 1)^2 (sample_concentric_disk): with no aperture the pinhole's ray
  // {origin(), direction(x, y)}, bit for bit, whatever u; else from that
  // point of the lens towards where the pinhole's ray meets the plane in
  // focus (pbrt-v4's PerspectiveCamera::GenerateRay). The one lens rule:
  // both path loops' camera rays come from here.
  Ray ray(float x, float y, vec2 u) const;
  bool has_lens() const { return lens_radius_ > 0.0f; }
  // direction(x[k], y[k]) for k < n, bit for bit, in SIMD lanes (the
  // batch loop's camera rays): into dx, dy, dz.
  void directions(const float* x, const float* y, size_t n, float* dx, float* dy, float* dz, LaneIsa isa) const;
  const vec3& origin() const { return origin_; }
  const vec3& forward() const { return forward_; }  // the view axis, a unit vector

 private:
  vec3 direction_at(float x, float y) const;  // direction's body, inlined into each build of directions
  void directions_v4(const float* x, const float* y, size_t n, float* dx, float* dy, float* dz) const;
  void directions_v3(const float* x, const float* y, size_t n, float* dx, float* dy, float* dz) const;
  void directions_lanes(const float* x, const float* y, size_t n, float* dx, float* dy, float* dz) const;
  vec3 origin_, right_, up_, forward_;
  float inv_width_, inv_height_;
  float half_w_, half_h_;  // tan of half the field of view, per axis
  float lens_radius_, focus_distance_;
};

}  // namespace pv
