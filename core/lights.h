// Emissive triangles as area lights, chosen in proportion to their power.
#pragma once

#include "ray.h"
#include "sampling.h"
#include "scene.h"

#include <optional>
#include <vector>

namespace pv {

struct LightSet {
  std::vector<uint32_t> triangles;    // emissive triangle ids
  DiscreteDistribution selection;     // over `triangles`, proportional to power
  bool empty() const { return triangles.empty(); }
};

// Power of a one-sided Lambertian emitter up to the constant pi: area x luminance(Ke).
float light_power_weight(const Scene& scene, uint32_t tri);

LightSet make_light_set(const Scene& scene);

struct LightSample {
  SurfacePoint point;  // on the light
  vec3 radiance;       // emitted towards the reference point
  vec3 wi;             // unit direction from the reference point to the light
  float distance;
  float pdf;           // solid-angle density of wi (selection x area x change of measure)
};

// Picks a light (u_select) and a point on it uniformly by area (u_point), and
// converts the area density to solid angle at ref:
//   pdf_w = pmf(light) / area * distance^2 / cos_light.
// Returns nothing when the point lies behind the emitter's face (one-sided).
std::optional<LightSample> sample_light(const Scene& scene, const LightSet& lights, const vec3& ref, float u_select,
                                        vec2 u_point);

// Solid-angle density with which sample_light would produce the point `p_light`
// on triangle `tri`, seen from `ref`. 0 if the triangle is not a light.
float pdf_light(const Scene& scene, const LightSet& lights, const vec3& ref, uint32_t tri, const vec3& p_light);

}  // namespace pv
