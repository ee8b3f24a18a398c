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
// accurate than o + t d), with its error bound.
SurfacePoint surface_point(const Scene& scene, const RayHit& hit);

// Estimates the radiance arriving along a camera ray (unit direction).
PathSample trace_path(const IntegratorContext& ctx, Ray ray, Rng& rng);

}  // namespace pv
