// Integrator: the unidirectional path tracer. One camera ray in, one radiance
// estimate out, with one extension ray per bounce and, with next-event
// estimation, one shadow ray per bounce.
#pragma once

#include "embree_scene.h"
#include "lights.h"
#include "rng.h"
#include "settings.h"

#include <cstdint>
#include <vector>

namespace pv {

// One ray as the integrator cast it, for replaying through Embree alone (the
// bench's measure of the tracing limit).
struct RecordedRay {
  Ray ray;
  bool shadow;  // occlusion query (true) or closest hit (false)
};
using RayRecord = std::vector<RecordedRay>;

// Everything a path needs, by reference; built once per pass.
struct IntegratorContext {
  const Scene& scene;
  const EmbreeScene& embree;
  const LightSet& lights;
  const RenderSettings& settings;
  bool nee;  // settings.nee and the scene has emitters
  RayRecord* record = nullptr;  // if set, every ray cast is appended, in order
};

struct PathSample {
  vec3 radiance{0.0f};
  uint32_t extension_rays = 0;
  uint32_t shadow_rays = 0;
};

// The surface point hit by a ray, reconstructed from barycentrics (more
// accurate than o + t d), with its triangle's error bound.
inline SurfacePoint surface_point(const Scene& scene, const RayHit& hit) {
  const uvec3 idx = scene.triangles[hit.prim];
  const vec3 p = (1.0f - hit.u - hit.v) * scene.positions[idx.x] + hit.u * scene.positions[idx.y] +
                 hit.v * scene.positions[idx.z];
  return SurfacePoint{p, scene.normals[hit.prim], scene.error_bounds[hit.prim]};
}

// Estimates the radiance arriving along a camera ray (unit direction), given
// the ray's closest hit (found by the caller, e.g. in a packet of camera rays).
PathSample trace_path(const IntegratorContext& ctx, Ray ray, std::optional<RayHit> hit, Rng& rng);

// The same, intersecting the camera ray itself.
inline PathSample trace_path(const IntegratorContext& ctx, const Ray& ray, Rng& rng) {
  return trace_path(ctx, ray, ctx.embree.intersect(ray), rng);
}

}  // namespace pv
