// Emissive triangles as area lights, chosen in proportion to their power.
#pragma once

#include "base/ray.h"
#include "sampling/sampling.h"
#include "scene/scene.h"

#include <optional>
#include <vector>

namespace pv {

// What sampling one emitter needs, gathered at load time so that a light
// sample reads one record instead of the index, vertex, normal, area and
// material arrays.
struct LightTriangle {
  vec3 p0, p1, p2;
  vec3 n;           // unit geometric normal; the emitting side
  vec3 radiance;    // Ke
  float pdf_area;   // selection pmf / area: the density of a point, per unit area
  float p_error;    // Scene::error_bounds of the triangle
};

struct LightSet {
  std::vector<uint32_t> triangles;     // emissive triangle ids, ascending
  std::vector<LightTriangle> records;  // parallel to `triangles`
  AliasTable selection;                // over `triangles`, proportional to power
  float inv_total_power = 0.0f;        // 1 / sum of light_power_weight
  bool empty() const { return triangles.empty(); }

  // Area density of a light point on an emitter of radiance ke: choosing a
  // triangle in proportion to area x luminance(ke), then a point uniformly by
  // area, gives luminance(ke) / total, whichever the triangle.
  float pdf_area(const vec3& ke) const { return luminance(ke) * inv_total_power; }
};

// Power of a one-sided Lambertian emitter up to the constant pi: area x luminance(Ke).
float light_power_weight(const Scene& scene, uint32_t tri);

LightSet make_light_set(const Scene& scene);

struct LightSample {
  SurfacePoint point;  // on the light
  vec3 radiance;       // emitted towards the reference point
  vec3 wi;             // unit direction from the reference point to the light
  float distance;
  float pdf = 0.0f;    // solid-angle density of wi (selection x area x change of measure)
  explicit operator bool() const { return pdf > 0.0f; }  // false: no sample
};

// A point on light record l uniformly by area (u_point), and its area density
// converted to solid angle at ref: pdf_w = pmf(light) / area * distance^2 /
// cos_light. A point behind the emitter's face (one-sided), or at ref, has
// pdf 0. Straight-line code, no early return: the batch loop's lane kernel
// (core/integrator/lambert_lanes.cpp) vectorises this same function across paths, so
// both loops compute the same bits. (Small, so that GCC keeps it in
// registers there, which it does not do for a whole LightSample.)
struct LightPoint {
  vec3 p;
  vec3 wi;  // unit direction from ref to p
  float dist;
  float pdf;
};
// A point on light record l uniformly by area: the start of a light sample
// and of a light subpath alike.
[[gnu::always_inline]] inline vec3 point_on_light(const LightTriangle& l, vec2 u_point) {
  const vec2 b = sample_uniform_triangle(u_point);
  return (1.0f - b.x - b.y) * l.p0 + b.x * l.p1 + b.y * l.p2;
}
[[gnu::always_inline]] inline LightPoint sample_light_point(const LightTriangle& l, const vec3& ref, vec2 u_point) {
  const vec3 p = point_on_light(l, u_point);
  const vec3 to_light = p - ref;
  const float dist2 = glm::dot(to_light, to_light);
  LightPoint q{p, vec3(0.0f), std::sqrt(dist2), 0.0f};
  q.wi = to_light / q.dist;  // computed into q: a local copied in kept q in memory
  const float cos_light = -glm::dot(l.n, q.wi);
  // Area density becomes solid-angle density by the Jacobian r^2 / cos_light.
  const float pdf = l.pdf_area * dist2 / cos_light;
  const bool ok = dist2 > 0.0f && cos_light > 0.0f && pdf > 0.0f && std::isfinite(pdf);
  q.pdf = ok ? pdf : 0.0f;
  return q;
}

// The light record u_select picks, in proportion to power; with a single
// emitter there is nothing to choose.
[[gnu::always_inline]] inline size_t choose_light(const LightSet& lights, float u_select) {
  return lights.records.size() > 1 ? lights.selection.sample_index(u_select) : 0;
}

// Picks a light (u_select) and a point on it (u_point), sample_light_point.
// Always inlined: it runs once per bounce with NEE, and the record makes it
// short (as a call it would build its result in memory). Not a
// std::optional: the path loop's copy of one goes through memory and
// stalls its reads (see BsdfSample).
[[gnu::always_inline]] inline LightSample sample_light(const LightSet& lights, const vec3& ref, float u_select,
                                                       vec2 u_point) {
  const LightTriangle& l = lights.records[choose_light(lights, u_select)];
  const LightPoint q = sample_light_point(l, ref, u_point);
  return LightSample{SurfacePoint{q.p, l.n, l.p_error}, l.radiance, q.wi, q.dist, q.pdf};
}

// Solid-angle density with which sample_light would produce the point `p_light`
// on triangle `tri`, seen from `ref`. 0 if the triangle is not a light.
// The path loops use pdf_light_hit; this one (Chi2.LightSamplingSolidAnglePdf)
// is for strategies that reach a light point by other means (bidirectional
// paths, MIS across them).
float pdf_light(const LightSet& lights, const vec3& ref, uint32_t tri, const vec3& p_light);

// The same for a point that a ray from the reference point hit at distance t
// on the front of an emitter of radiance ke, cos_light the cosine there
// (what MIS needs at an emitter hit, without looking the triangle up).
inline float pdf_light_hit(const LightSet& lights, const vec3& ke, float t, float cos_light) {
  return cos_light > 0.0f ? lights.pdf_area(ke) * (t * t) / cos_light : 0.0f;
}

}  // namespace pv
