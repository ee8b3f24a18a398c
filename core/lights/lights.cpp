#include "lights/lights.h"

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
  if (weights.empty()) return set;
  set.selection = AliasTable(weights);
  set.inv_total_power = float(1.0 / set.selection.total());
  for (size_t i = 0; i < set.triangles.size(); ++i) {
    const uint32_t t = set.triangles[i];
    const uvec3 idx = scene.triangles[t];
    set.records.push_back(LightTriangle{scene.positions[idx.x], scene.positions[idx.y], scene.positions[idx.z],
                                        scene.normals[t], scene.material_of(t).ke,
                                        set.pdf_area(scene.material_of(t).ke), scene.error_bounds[t]});
  }
  return set;
}

float pdf_light(const LightSet& lights, const vec3& ref, uint32_t tri, const vec3& p_light) {
  const auto it = std::lower_bound(lights.triangles.begin(), lights.triangles.end(), tri);
  if (it == lights.triangles.end() || *it != tri) return 0.0f;
  const LightTriangle& l = lights.records[size_t(it - lights.triangles.begin())];
  const vec3 d = p_light - ref;
  const float dist2 = glm::dot(d, d);
  if (!(dist2 > 0.0f)) return 0.0f;
  const float cos_light = -glm::dot(l.n, d / std::sqrt(dist2));
  if (cos_light <= 0.0f) return 0.0f;
  return l.pdf_area * dist2 / cos_light;
}

}  // namespace pv
