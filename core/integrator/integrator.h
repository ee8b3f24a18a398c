// Integrator: the unidirectional path tracer. One camera ray in, one radiance
// estimate out, with one extension ray per bounce and, with light sampling
// (nee or mis), one shadow ray per non-delta bounce.
#pragma once

#include "scene/embree_scene.h"
#include "lights/environment.h"
#include "lights/lights.h"
#include "sampling/rng.h"
#include "sampling/sampler.h"
#include "render/settings.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <span>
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
  LightSampling light_sampling;  // settings.light_sampling; bsdf when the scene has no light
  // A map or the sky (null for a constant environment), and the chance that
  // a light sample picks it rather than an emissive triangle.
  const EnvironmentLight* environment = nullptr;
  float p_environment = 0.0f;
};

struct PathSample {
  vec3 radiance{0.0f};
  uint32_t extension_rays = 0;
  uint32_t shadow_rays = 0;
};

// Where the image's energy comes from and where paths end, by path length k
// = the number of reflections (the lecture's L_k: L_0 = L_e seen directly,
// L_k = T^k L_e). Lengths 0..31 have a bin each, bin 32 takes every longer
// one. A path is alive at length k when its ray after k reflections is
// traced (or would be: with nee, the ray to the bounce cap that can add
// nothing is not, PathLimits); there it ends by escaping the scene, by
// absorption (a black surface, or no BSDF sample), at the bounce cap
// (max_bounces; an untraced last ray counts here), or by roulette (played
// after its BSDF sample), else it is alive at k + 1:
// alive[k + 1] = alive[k] - escaped[k] - absorbed[k] - capped[k] - roulette[k],
// and bin 32 counts each longer path once, in alive[32] and where it ends.
inline constexpr int kPathLengthBins = 33;
struct PathLengthStats {
  // Sum over finite samples of filter weight x luminance of the contributions
  // of each length: the film's sum(w L) split by length, so the bins add up
  // to the luminance of the film's weighted sums.
  std::array<double, kPathLengthBins> luminance{};
  std::array<uint64_t, kPathLengthBins> alive{}, escaped{}, absorbed{}, capped{}, roulette{};
  PathLengthStats& operator+=(const PathLengthStats& o);
  bool operator==(const PathLengthStats&) const = default;
};
inline int path_length_bin(int k) { return k < kPathLengthBins - 1 ? k : kPathLengthBins - 1; }

// One path's share of PathLengthStats while it is traced: its end goes
// straight to `stats`, its contributions wait in `pending` until the
// renderer knows the sample is finite and its filter weight (commit).
struct PathLengthTally {
  PathLengthStats* stats = nullptr;
  std::array<double, kPathLengthBins> pending{};
  int pending_bins = 0;  // pending[0, pending_bins) may be non-zero
  void add(int k, const vec3& contribution) {
    const int bin = path_length_bin(k);
    pending[size_t(bin)] += double(luminance(contribution));
    pending_bins = std::max(pending_bins, bin + 1);
  }
  // Out of line: it runs once per path and only with a tally, and so stays
  // out of the renderer's tile loop for the plain render.
  void commit(float weight, bool finite);
};

// What a pass measures besides its image: the rays it casts (the bench
// replays them through Embree alone) and its paths' contributions and ends
// by length (the viewer's chart). The path loops take it as a choice made
// at compile time (path_instruments.h): without either, the plain render's
// loops record and count nothing at all.
struct PathInstruments {
  RayRecord* rays = nullptr;           // if set, every ray cast is appended, in casting order
  PathLengthTally* tallies = nullptr;  // if set, one per path (trace_path: the path's)
  bool any() const { return rays != nullptr || tallies != nullptr; }
};

// The surface point hit by a ray, reconstructed from barycentrics (more
// accurate than o + t d), with its triangle's error bound.
inline SurfacePoint surface_point(const Scene& scene, const RayHit& hit) {
  const uvec3 idx = scene.triangles[hit.prim];
  const vec3 p = (1.0f - hit.u - hit.v) * scene.positions[idx.x] + hit.u * scene.positions[idx.y] +
                 hit.v * scene.positions[idx.z];
  return SurfacePoint{p, scene.normals[hit.prim], scene.error_bounds[hit.prim]};
}

// Prefetches what surface_point and material_of read for a hit on triangle
// `prim`, in two steps: first the triangle's own records (its vertex
// indices among them), then, once those have arrived, its vertices. The
// batch loop runs each step over all of a step's hits before shading any,
// so their cache misses overlap instead of stalling one path after another.
// Only for scenes too large for the caches (kPrefetchTriangles).
inline constexpr size_t kPrefetchTriangles = size_t(1) << 15;  // about 2 MB of per-triangle records
inline void prefetch_triangle(const Scene& scene, uint32_t prim) {
  __builtin_prefetch(&scene.triangles[prim]);
  __builtin_prefetch(&scene.normals[prim]);
  __builtin_prefetch(&scene.error_bounds[prim]);
  __builtin_prefetch(&scene.material_ids[prim]);
}
inline void prefetch_vertices(const Scene& scene, uint32_t prim) {
  const uvec3 idx = scene.triangles[prim];
  __builtin_prefetch(&scene.positions[idx.x]);
  __builtin_prefetch(&scene.positions[idx.y]);
  __builtin_prefetch(&scene.positions[idx.z]);
}

// The light sampling a scene allows: without emitters or an environment
// light there is nothing to sample; bdpt starts light subpaths on emissive
// triangles only, so with a map or the sky it is mis.
inline LightSampling effective_light_sampling(LightSampling requested, const LightSet& lights,
                                              const EnvironmentLight* environment = nullptr) {
  if (lights.empty() && !environment) return LightSampling::bsdf;
  if (requested == LightSampling::bdpt && environment) return LightSampling::mis;
  return requested;
}

// Light selection by power between the emissive triangles and the
// environment: a triangle's weight is area x luminance(Ke) (its power over
// pi), the environment's r^2 x the integral of its luminance over all
// directions (the power it sends through the scene's bounding disc of
// radius r, over pi; pbrt-v4 does the same).
float environment_selection_probability(const LightSet& lights, const EnvironmentLight* environment,
                                        const Bounds3& scene_bounds);

// The power heuristic with beta = 2 (Veach 1997, eq. 9.13) for a sample drawn
// from the strategy of density pdf_a, the other strategy having density
// pdf_b: pdf_a^2 / (pdf_a^2 + pdf_b^2), written without squaring large pdfs.
inline float power_heuristic(float pdf_a, float pdf_b) {
  if (!(pdf_a > 0.0f)) return 0.0f;
  const float r = pdf_b / pdf_a;
  return 1.0f / (1.0f + r * r);
}

// The interpolated shading normal at a hit, turned to the geometric normal
// ng's side; ng itself on flat triangles or where the interpolation cancels.
inline vec3 shading_normal(const Scene& scene, const RayHit& hit, const vec3& ng) {
  const uvec3 c = scene.normal_corners[hit.prim];
  if (c.x == kNoAttribute) return ng;
  const vec3 n = (1.0f - hit.u - hit.v) * scene.shading_normals[c.x] + hit.u * scene.shading_normals[c.y] +
                 hit.v * scene.shading_normals[c.z];
  const float len = glm::length(n);
  if (!(len > 0.0f) || !std::isfinite(len)) return ng;
  return glm::dot(n, ng) < 0.0f ? -n / len : n / len;
}

// Texture coordinates at a hit; (0, 0) where the triangle has none.
inline vec2 surface_uv(const Scene& scene, const RayHit& hit) { return uv_at(scene, hit.prim, hit.u, hit.v); }

// trace_path, the scalar loop (integrator.cpp): one path at a time.
// Estimates the radiance arriving along a camera ray (unit direction), given
// the ray's closest hit (found by the caller, e.g. in a packet of camera rays).
// Only paths of settings.min_bounces..max_bounces reflections contribute;
// the random numbers a path draws do not depend on min_bounces, so the
// images of single lengths add up to the full image sample by sample. With
// instruments, the path's rays are recorded and its events and
// contributions counted by length.
// The loop is specialised for all-Lambertian, flat-shaded scenes
// (path::uses_lambert_vertex), which skip the material dispatch, and for
// each sampler (sampler.h: IndependentSampler or SobolSampler), whose
// numbers each decision asks for by its dimension in sample_layout.
template <class Sampler>
PathSample trace_path(const IntegratorContext& ctx, Ray ray, std::optional<RayHit> hit, Sampler& sampler,
                      const PathInstruments& instruments = {});

// The same with independent numbers from rng (advanced as they are drawn),
// intersecting the camera ray itself.
PathSample trace_path(const IntegratorContext& ctx, const Ray& ray, Rng& rng);

// trace_tile_paths, the batch loop (batch_loop.cpp): a tile's paths at
// once, a bounce at a time. Each step shades every live path's hit, traces
// all their shadow rays in one call to Embree, adds the unblocked light
// samples, then intersects all their next rays in one call, the live paths
// kept at the front. Each path draws the same numbers and does the same
// float operations as in trace_path, so out[i] is trace_path(ctx, rays[i],
// hits[i], samplers[i], {rays, tallies + i}) bit for bit; only the order of
// the recorded rays differs. `calls` says how the rays go to Embree.
struct BatchCalls {
  RayBatchCall extension = RayBatchCall::packet8;
  RayBatchCall shadow = RayBatchCall::packet8;
};
// Packets of consecutive live rays, as wide as Embree traverses natively:
// a packet's rays share one traversal of the BVH's top nodes.
inline BatchCalls default_batch_calls(const EmbreeScene& embree) {
  const RayBatchCall packets = embree.native_packet_width() >= 16 ? RayBatchCall::packet16 : RayBatchCall::packet8;
  return {packets, packets};
}
// rays: the camera rays, count of them, in arrays; hits: rays[i]'s is
// hits[i] (HitArrays); the loop keeps each step's hits in those arrays, so
// they are overwritten. instruments.tallies: null, or one per path.
template <class Sampler>
void trace_tile_paths(const IntegratorContext& ctx, const RayArrays& rays, size_t count, const HitArrays& hits,
                      std::span<Sampler> samplers, std::span<PathSample> out, BatchCalls calls = {},
                      const PathInstruments& instruments = {});

}  // namespace pv
