// Rays and the one place that offsets them off surfaces.
#pragma once

#include "base/math.h"

#include <bit>
#include <cstdint>
#include <limits>

namespace pv {

struct Ray {
  vec3 o;
  vec3 d;
  float tmax = kInf;
};

// A point on a surface with a conservative bound on the floating-point error of
// its position (pbrt-v4 style), and the unit geometric normal.
struct SurfacePoint {
  vec3 p;
  vec3 ng;
  float p_error;  // bound on the absolute error of every coordinate of p
};

// Embree intersects against the plane of its own float normal e1 x e2, which
// is tilted from the true plane by the rounding of that cross product: large
// for needle triangles in general orientation, zero for axis-aligned ones.
// The hit distance then errs by up to the tilt times the triangle's extent, so
// that term joins the error bound (x16: Embree rounds its own edges and
// products), else rays spawned from needles re-hit them
// (Stability.SpawnedRaysNeverRehitTheirTriangle).
inline float plane_tilt_error(const vec3& p0, const vec3& p1, const vec3& p2) {
  const vec3 e1 = p1 - p0, e2 = p2 - p0;
  const dvec3 n_exact = glm::cross(dvec3(p1) - dvec3(p0), dvec3(p2) - dvec3(p0));
  const dvec3 n_float = dvec3(glm::cross(e1, e2));
  const double len_exact = glm::length(n_exact), len_float = glm::length(n_float);
  const double tilt = len_exact > 0.0 && len_float > 0.0 ? glm::length(n_float / len_float - n_exact / len_exact) : 1.0;
  const float extent = glm::max(glm::length(e1), glm::max(glm::length(e2), glm::length(p2 - p1)));
  return 16.0f * float(tilt) * extent;
}

// Error bound of any point interpolated on a triangle, b0 p0 + b1 p1 + b2 p2
// with barycentrics summing to 1: at most 2^-17 (64 float ulps) of the largest
// vertex coordinate, plus the tilt term above. pbrt's per-point bound is
// gamma(7) |b_i p_i| (about 2^-21 relative); we take 2^-17, since Embree's hit
// distance is not computed with pbrt's conservative rounding, and bound
// sum |b_i p_i| by max |p_i| so the whole bound is one number per triangle,
// computed once at load time (Scene::error_bounds). It scales with the
// coordinates, so the scene's scale and position do not matter.
inline float triangle_error_bound(const vec3& p0, const vec3& p1, const vec3& p2) {
  constexpr float kErrorScale = 0x1p-17f;
  const vec3 largest = glm::max(glm::abs(p0), glm::max(glm::abs(p1), glm::abs(p2)));
  return kErrorScale * max_component(largest) + plane_tilt_error(p0, p1, p2);
}

// The next float after the finite v in the direction of sign(dir), v itself
// if dir is 0: std::nextafter(v, dir * inf) without its library call, which
// the path loop would make six times a bounce (pbrt-v4's NextFloatUp/Down in
// one). One step of the bit pattern: +1 moves away from 0 when v and dir share
// a sign, -1 towards it; 0 steps to the smallest denormal of dir's sign.
inline float next_float_along(float v, float dir) {
  if (dir == 0.0f) return v;
  if (v == 0.0f) return dir > 0.0f ? std::numeric_limits<float>::denorm_min() : -std::numeric_limits<float>::denorm_min();
  const uint32_t bits = std::bit_cast<uint32_t>(v);
  const bool away = (bits >> 31) == (std::bit_cast<uint32_t>(dir) >> 31);
  return std::bit_cast<float>(away ? bits + 1u : bits - 1u);
}

// Moves p off its surface along the normal, to the side of w, then rounds away
// from p so the offset survives the addition. The distance is the error bound
// of every coordinate, not pbrt's projection onto the normal: Embree's error in
// the next ray's hit distance grows with all of the origin's coordinates, so a
// plane such as y = 0 (exact along its normal) still needs an offset.
[[gnu::always_inline]] inline vec3 offset_ray_origin(const SurfacePoint& s, const vec3& w) {
  const vec3 offset = (glm::dot(w, s.ng) < 0.0f ? -s.p_error : s.p_error) * s.ng;
  vec3 po = s.p + offset;
  for (int i = 0; i < 3; ++i) po[i] = next_float_along(po[i], offset[i]);
  return po;
}

// A ray leaving surface point s in unit direction dir.
inline Ray spawn_ray(const SurfacePoint& s, const vec3& dir) { return Ray{offset_ray_origin(s, dir), dir, kInf}; }

// A shadow segment from an origin already offset off its surface (by
// offset_ray_origin) to surface point `to`, whose end is offset too; tmax = 1
// along the unnormalised direction, so neither endpoint's own triangle can
// occlude it.
[[gnu::always_inline]] inline vec3 shadow_ray_direction(const vec3& origin, const SurfacePoint& to) {
  return offset_ray_origin(to, origin - to.p) - origin;
}
inline Ray spawn_ray_to(const vec3& origin, const SurfacePoint& to) {
  return Ray{origin, shadow_ray_direction(origin, to), 1.0f};
}
inline Ray spawn_ray_to(const SurfacePoint& from, const SurfacePoint& to) {
  return spawn_ray_to(offset_ray_origin(from, to.p - from.p), to);
}

}  // namespace pv
