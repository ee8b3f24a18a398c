#include "lights.h"

#include <algorithm>

namespace pv {

float light_power_weight(const Scene& scene, uint32_t tri) {
  return scene.areas[tri] * luminance(scene.material_of(tri).ke);
}

LightSet make_light_set(const Scene& scene) {
  LightSet set;
  std::vector<float> weights;
  for (uint32_t t = 0; t < scene.triangles.size(); ++t) {
    if (!scene.material_of(t).emissive()) continue;
    const float w = light_power_weight(scene, t);
    if (!(w > 0.0f)) continue;
    set.triangles.push_back(t);
    weights.push_back(w);
  }
  if (!weights.empty()) set.selection = DiscreteDistribution(weights);
  return set;
}

std::optional<LightSample> sample_light(const Scene& scene, const LightSet& lights, const vec3& ref, float u_select,
                                        vec2 u_point) {
  // Choose the light; with a single emitter there is nothing to choose.
  size_t index = 0;
  float pmf = 1.0f;
  if (lights.triangles.size() > 1) {
    const auto pick = lights.selection.sample(u_select);
    index = pick.index;
    pmf = pick.pmf;
  }
  const uint32_t tri = lights.triangles[index];

  // Uniform point on the triangle.
  const uvec3 idx = scene.triangles[tri];
  const vec3 p0 = scene.positions[idx.x], p1 = scene.positions[idx.y], p2 = scene.positions[idx.z];
  const vec2 b = sample_uniform_triangle(u_point);
  const float b0 = 1.0f - b.x - b.y;
  const vec3 p = b0 * p0 + b.x * p1 + b.y * p2;
  const vec3 n = scene.normals[tri];

  // One-sided emitter: only its front face (along n) emits.
  const vec3 to_light = p - ref;
  const float dist2 = glm::dot(to_light, to_light);
  if (!(dist2 > 0.0f)) return std::nullopt;
  const float dist = std::sqrt(dist2);
  const vec3 wi = to_light / dist;
  const float cos_light = -glm::dot(n, wi);
  if (cos_light <= 0.0f) return std::nullopt;

  // Area density 1/A becomes solid-angle density by the Jacobian r^2 / cos_light.
  const float pdf = pmf * pdf_uniform_triangle(scene.areas[tri]) * dist2 / cos_light;
  if (!(pdf > 0.0f) || !std::isfinite(pdf)) return std::nullopt;
  return LightSample{SurfacePoint{p, barycentric_error(p0, p1, p2, b0, b.x, b.y, scene.tilt_errors[tri]), n},
                     scene.material_of(tri).ke, wi, dist, pdf};
}

float pdf_light(const Scene& scene, const LightSet& lights, const vec3& ref, uint32_t tri, const vec3& p_light) {
  const auto it = std::lower_bound(lights.triangles.begin(), lights.triangles.end(), tri);
  if (it == lights.triangles.end() || *it != tri) return 0.0f;
  const float pmf = lights.triangles.size() > 1 ? lights.selection.pmf(size_t(it - lights.triangles.begin())) : 1.0f;
  const vec3 d = p_light - ref;
  const float dist2 = glm::dot(d, d);
  if (!(dist2 > 0.0f)) return 0.0f;
  const float cos_light = -glm::dot(scene.normals[tri], d / std::sqrt(dist2));
  if (cos_light <= 0.0f) return 0.0f;
  return pmf * pdf_uniform_triangle(scene.areas[tri]) * dist2 / cos_light;
}

}  // namespace pv
