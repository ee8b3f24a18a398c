// Small math vocabulary shared by the core: GLM vectors plus a few helpers.
#pragma once

#include <glm/glm.hpp>

#include <cmath>
#include <limits>
#include <optional>
#include <utility>

namespace pv {

using glm::vec2;
using glm::vec3;
using glm::vec4;
using glm::uvec3;
using glm::dvec3;

// std::make_optional<T>(members...) of an aggregate T, built in place where
// the compiler has C++20's parenthesised aggregate initialisation (GCC),
// else from T{members...} (clang before 16).
template <class T, class... Args>
[[gnu::always_inline]] constexpr std::optional<T> make_optional_aggregate(Args&&... members) {
#if defined(__cpp_aggregate_paren_init)
  return std::make_optional<T>(std::forward<Args>(members)...);
#else
  return std::optional<T>(T{std::forward<Args>(members)...});
#endif
}

inline constexpr float kPi = 3.14159265358979323846f;
inline constexpr float kInvPi = 0.31830988618379067154f;
inline constexpr float kInf = std::numeric_limits<float>::infinity();

// Rec. 709 luminance of linear RGB.
inline float luminance(const vec3& c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; }

inline bool is_finite(const vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

inline float max_component(const vec3& v) { return glm::max(v.x, glm::max(v.y, v.z)); }

// Axis-aligned bounding box; empty until something is added.
struct Bounds3 {
  vec3 lo{kInf};
  vec3 hi{-kInf};

  void extend(const vec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  bool empty() const { return lo.x > hi.x; }
  vec3 center() const { return 0.5f * (lo + hi); }
  vec3 diagonal() const { return hi - lo; }
};

// Orthonormal basis around a unit normal (Duff et al. 2017, "Building an
// Orthonormal Basis, Revisited").
struct Frame {
  vec3 t, b, n;

  static Frame from_normal(const vec3& n) {
    const float sign = std::copysign(1.0f, n.z);
    const float a = -1.0f / (sign + n.z);
    const float bb = n.x * n.y * a;
    return {vec3(1.0f + sign * n.x * n.x * a, sign * bb, -sign * n.x), vec3(bb, sign + n.y * n.y * a, -n.y), n};
  }
  vec3 to_world(const vec3& v) const { return v.x * t + v.y * b + v.z * n; }
  vec3 to_local(const vec3& v) const { return {glm::dot(v, t), glm::dot(v, b), glm::dot(v, n)}; }
};

}  // namespace pv
