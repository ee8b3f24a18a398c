// What the batch loops share (batch_loop_general.cpp, batch_loop_lambert.cpp;
// chosen by trace_tile_paths in batch_loop.cpp): each thread's batch state,
// the per-path estimates and the list of live paths, a step's intersection
// (with its counts, ray record and prefetch) and a step's shadow rays.
// Internal to core/.
#pragma once

#include "integrator/integrator.h"
#include "integrator/path_vertex.h"

#include <memory>
#include <numeric>
#include <span>
#include <vector>

namespace pv::path {

// Each thread's state of one batch loop, kept from tile to tile: its arrays
// are allocated once, and only what a path reads before writing is reset.
template <class Batch>
Batch& thread_batch() {
  static thread_local Batch b;
  return b;
}

// What every batch loop keeps: its instruments, each path's estimate, the
// live paths in live order (path[k] is live ray k's path), this step's hits
// of the live rays (the caller's arrays of the camera rays' hits, reused),
// and whether each of this step's shadow rays is blocked.
template <class Instruments>
struct BatchPaths {
  Instruments instruments{PathInstruments{}};
  std::vector<PathRadiance<Instruments>> radiance;
  std::vector<uint32_t> path;
  HitArrays hits{};
  std::unique_ptr<bool[]> blocked;
  size_t blocked_capacity = 0;

  // For n paths from the camera rays' hits: every path live, nothing added
  // yet, and the samplers' pairs left to the loop (make_pairs).
  template <class Sampler>
  void start(size_t n, const HitArrays& camera_hits, const Instruments& with, std::span<Sampler> samplers,
             std::span<PathSample> out) {
    instruments = with;
    radiance.resize(n);
    for (size_t i = 0; i < n; ++i) radiance[i] = {vec3(0.0f), instruments.tally(i)};
    path.resize(n);
    std::iota(path.begin(), path.end(), 0u);
    hits = camera_hits;
    if (blocked_capacity < n) {
      blocked = std::make_unique_for_overwrite<bool[]>(n);
      blocked_capacity = n;
    }
    for (PathSample& o : out) o = PathSample{};
    for (Sampler& s : samplers) s.leave_pairs_to_batch();
  }
  void finish(std::span<PathSample> out) const {
    for (size_t i = 0; i < out.size(); ++i) out[i].radiance = radiance[i].radiance;
  }
};

// A step's intersection: every live path's ray counted (an extension ray,
// the path alive at length `bounce`) and recorded, then all of them
// intersected in one call (the camera rays' hits are given), their hits in
// b.hits. In scenes too large for the caches, then what shading the hits
// reads is prefetched, in two passes over the hits (prefetch_triangle,
// prefetch_vertices). Rays: Ray structs or RayArrays.
template <class Instruments, class Rays>
void intersect_step(const IntegratorContext& ctx, BatchPaths<Instruments>& b, const Rays& rays, size_t live,
                    int bounce, std::span<PathSample> out, RayBatchCall call) {
  for (size_t k = 0; k < live; ++k) {
    const uint32_t i = b.path[k];
    b.radiance[i].alive(bounce);
    ++out[i].extension_rays;
    b.instruments.record(rays[k], false);
  }
  if (bounce > 0) ctx.embree.intersect_batch(rays, live, b.hits, call);
  if (ctx.scene.triangles.size() >= kPrefetchTriangles) {
    for (size_t k = 0; k < live; ++k)
      if (b.hits.hit(k)) prefetch_triangle(ctx.scene, b.hits.prim[k]);
    for (size_t k = 0; k < live; ++k)
      if (b.hits.hit(k)) prefetch_vertices(ctx.scene, b.hits.prim[k]);
  }
}

// A step's shadow rays: traced together, then each light sample added to its
// path, after that path's emission of this step, as trace_path orders them.
// The queue gives rays() (for Embree), ray(q), path_of(q), beta(q) (the
// throughput at the light sample's vertex) and contribution(q).
template <class Instruments, class ShadowQueue>
void shadow_step(const IntegratorContext& ctx, BatchPaths<Instruments>& b, const ShadowQueue& queue,
                 size_t n_shadow, int bounce, std::span<PathSample> out, RayBatchCall call) {
  ctx.embree.occluded_batch(queue.rays(), n_shadow, b.blocked.get(), call);
  for (size_t q = 0; q < n_shadow; ++q) {
    const uint32_t i = queue.path_of(q);
    ++out[i].shadow_rays;
    b.instruments.record(queue.ray(q), true);
    b.radiance[i].add_light_sample(bounce, queue.beta(q), queue.contribution(q), b.blocked[q]);
  }
}

// The loops, each for either sampler and either instrumentation policy
// (path_instruments.h). The general loop takes any vertex model
// (path_vertex.h); the Lambert loop the Lambert vertex in scenes without an
// environment light, its passes in AVX2 or AVX-512 lanes with kLanes
// (path_lanes.h).
template <class Vertex, class Instruments, class Sampler>
void general_batch_loop(const IntegratorContext& ctx, const RayArrays& camera_rays, size_t n,
                        const HitArrays& camera_hits, std::span<Sampler> samplers, std::span<PathSample> out,
                        BatchCalls calls, const Instruments& instruments);
template <bool kLanes, class Instruments, class Sampler>
void lambert_batch_loop(const IntegratorContext& ctx, const RayArrays& camera_rays, size_t n,
                        const HitArrays& camera_hits, std::span<Sampler> samplers, std::span<PathSample> out,
                        BatchCalls calls, const Instruments& instruments);

}  // namespace pv::path
