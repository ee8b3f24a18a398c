// The batch (wavefront) path loop: a tile's paths stepped together, one
// bounce per step, with the steps of path_vertex.h and one Embree call
// (in packets, BatchCalls) for each kind of ray of a whole step.
#include "integrator/integrator.h"
#include "integrator/lambert_lanes.h"
#include "integrator/path_lanes.h"
#include "integrator/path_vertex.h"
#include "sampling/sobol_lanes.h"

#include <algorithm>
#include <memory>
#include <numeric>

namespace pv {
namespace {

using namespace path;

// The paths' state, in structure-of-arrays form: by path (state, estimate)
// and, for the live paths, in compacted order (ray, hit, which path).
template <bool kTally>
struct PathBatch {
  std::vector<PathState> state;
  std::vector<PathRadiance<kTally>> radiance;
  std::vector<Ray> rays;
  // This step's hits, of the live rays in order: the caller's arrays of the
  // camera rays' hits, reused.
  HitArrays hits{};
  std::vector<uint32_t> path;
  // This step's light samples waiting for their shadow rays.
  std::vector<Ray> shadow_rays;
  std::vector<vec3> shadow_contribution;
  std::vector<vec3> shadow_beta;  // the throughput at the light sample's vertex
  std::vector<uint32_t> shadow_path;
  std::unique_ptr<bool[]> blocked;
  size_t blocked_capacity = 0;
  // The Lambert step's slots (lambert_lanes.h), one per shaded path.
  std::optional<LambertLanes> lanes;
  std::vector<uint32_t> slot_k;  // the path's index among the live ones
  LaneIsa isa = best_lane_isa();
};

// The step of a Lambert vertex in three passes, for scenes without an
// environment light: per path, what shade_hit does up to its vertex
// (emission, the end checks) and its numbers; then the vertex, the light and
// BSDF samples and both rays' origin of all paths in SIMD lanes; then per
// path the rest (the shadow ray or its zero, leave). Each path draws its
// numbers and adds its contributions in shade_hit's order, with the same
// functions, so the image is shade_hit's bit for bit. Returns the live
// paths after it.
template <bool kTally, class Sampler, class QueueShadow>
size_t lambert_step(const IntegratorContext& ctx, const PathLimits& lim, PathBatch<kTally>& b, size_t live, int bounce,
                    std::span<Sampler> samplers, QueueShadow&& queue_shadow) {
  using L = LambertLanes;
  L& lanes = *b.lanes;
  const bool light = lim.mode != LightSampling::bsdf;
  const bool take_light = light && length_counts(lim, bounce + 1);
  size_t n = 0;
  for (size_t k = 0; k < live; ++k) {
    const uint32_t i = b.path[k];
    if (!b.hits.hit(k)) {
      shade_escape(ctx, lim, b.state[i], b.rays[k], bounce, b.radiance[i]);
      continue;
    }
    const RayHit hit = b.hits[k];
    const SurfacePoint sp = surface_point(ctx.scene, hit);
    const Material& m = ctx.scene.material_of(hit.prim);
    const vec3 wo_world = -b.rays[k].d;
    const float cos_o = glm::dot(sp.ng, wo_world);
    if (!arrive<LambertVertex>(ctx, lim, b.state[i], hit, m, cos_o, bounce, b.radiance[i])) continue;
    b.slot_k[n] = uint32_t(k);
    lanes.set(L::px, n, sp.p);
    lanes.set(L::gx, n, sp.ng);
    lanes[L::err][n] = sp.p_error;
    lanes.set(L::wox, n, wo_world);
    lanes.set(L::kdx, n, m.kd);
    const VertexNumbers u = draw_vertex_numbers(samplers[i], light, LambertVertex::kChoosesLobe, bounce);
    lanes[L::us][n] = u.u_select;
    lanes[L::ulx][n] = u.u_point.x;
    lanes[L::uly][n] = u.u_point.y;
    lanes[L::udx][n] = u.u_direction.x;
    lanes[L::udy][n] = u.u_direction.y;
    ++n;
  }

  shade_lambert_lanes(light ? &ctx.lights : nullptr, lim.mode, emitter_choice_probability(ctx), n, lanes, b.isa);

  size_t next_live = 0;
  for (size_t q = 0; q < n; ++q) {
    const uint32_t k = b.slot_k[q], i = b.path[k];
    PathState& st = b.state[i];
    const vec3 origin = lanes.get(L::ox, q);
    if (take_light) {
      // Whether the light sample has a shadow ray is as hard to predict as
      // the roulette: the ray is written either way and kept by the count.
      const bool ok = lanes.light_ok()[q] != 0;
      const vec3 d = lanes.get(L::sx, q);
      queue_shadow(
          i, [&](const vec3& o) { return Ray{o, d, 1.0f}; }, origin, lanes.get(L::cx, q), ok);  // spawn_ray_to's
      if (!ok & zero_light_sample_matters(st.beta)) b.radiance[i].add(bounce + 1, zero_light_sample(st.beta));
    }
    const float pdf = lanes[L::pdf][q];
    if (!(pdf > 0.0f)) {
      b.radiance[i].ended(&PathLengthStats::absorbed, bounce);
      continue;
    }
    const VertexSample bs{lanes.get(L::wx, q), lanes.get(L::kdx, q), pdf, false, false};
    const bool goes_on = leave(lim, st, b.rays[next_live], bs, origin, bounce, samplers[i], b.radiance[i]);
    b.path[next_live] = i;
    next_live += goes_on;
  }
  return next_live;
}

// (noinline: kept out of trace_tile_paths, whose other loop GCC would
// otherwise inline beside it, to the cost of both.)
template <class Vertex, bool kTally, class Sampler>
[[gnu::noinline]] void batch_loop(const IntegratorContext& ctx, const RayArrays& camera_rays, size_t n,
                      const HitArrays& camera_hits, std::span<Sampler> samplers, PathLengthTally* tallies,
                      std::span<PathSample> out, BatchCalls calls) {
  const PathLimits lim(ctx);
  // Each thread's batch, kept from tile to tile: its arrays are allocated
  // once, and only what a path reads before writing is reset.
  static thread_local PathBatch<kTally> b;
  b.state.assign(n, PathState{});
  b.radiance.assign(n, PathRadiance<kTally>{});
  if constexpr (kTally)
    for (size_t i = 0; i < n; ++i) b.radiance[i].tally = tallies + i;
  b.rays.resize(n);
  for (size_t k = 0; k < n; ++k) b.rays[k] = camera_rays[k];
  b.hits = camera_hits;
  b.path.resize(n);
  std::iota(b.path.begin(), b.path.end(), 0u);
  b.shadow_rays.resize(n);
  b.shadow_contribution.resize(n);
  b.shadow_beta.resize(n);
  b.shadow_path.resize(n);
  if (b.blocked_capacity < n) {
    b.blocked = std::make_unique_for_overwrite<bool[]>(n);
    b.blocked_capacity = n;
  }
  constexpr bool kLambert = std::is_same_v<Vertex, LambertVertex>;
  const bool lambert_lanes = kLambert && !ctx.environment;
  if (lambert_lanes) {
    if (!b.lanes || b.lanes->capacity() < n) b.lanes.emplace(n);
    b.slot_k.resize(n);
  }
  for (PathSample& o : out) o = PathSample{};
  for (Sampler& s : samplers) s.leave_pairs_to_batch();

  const bool prefetch = ctx.scene.triangles.size() >= kPrefetchTriangles;
  size_t live = n;
  for (int bounce = 0; live > 0; ++bounce) {
    // Intersect every live path's ray together (the camera rays' hits are given).
    for (size_t k = 0; k < live; ++k) {
      const uint32_t i = b.path[k];
      b.radiance[i].alive(bounce);
      ++out[i].extension_rays;
      if (ctx.record) ctx.record->push_back({b.rays[k], false});
    }
    if (bounce > 0) ctx.embree.intersect_batch(b.rays.data(), live, b.hits, calls.extension);
    if (prefetch) {
      for (size_t k = 0; k < live; ++k)
        if (b.hits.hit(k)) prefetch_triangle(ctx.scene, b.hits.prim[k]);
      for (size_t k = 0; k < live; ++k)
        if (b.hits.hit(k)) prefetch_vertices(ctx.scene, b.hits.prim[k]);
    }

    // The numbers of this step's vertices, for every live path together.
    make_pairs(samplers.data(), b.path.data(), live, sample_layout::light_point(bounce), b.isa);

    // Shade every hit: emission, a light sample (its shadow ray queued), the
    // next ray; the paths that go on move to the front, in order.
    size_t n_shadow = 0, next_live = 0;
    // (keep false: written in the next one's place, as if not queued)
    const auto queue_shadow = [&](uint32_t i, const auto& make_ray, const vec3& origin, const vec3& contribution,
                                  bool keep = true) {
      ::new (&b.shadow_rays[n_shadow]) Ray(make_ray(origin));  // made in place, not copied
      b.shadow_contribution[n_shadow] = contribution;
      b.shadow_beta[n_shadow] = b.state[i].beta;
      b.shadow_path[n_shadow] = i;
      n_shadow += keep;
    };
    if (lambert_lanes) {
      if constexpr (kLambert) next_live = lambert_step(ctx, lim, b, live, bounce, samplers, queue_shadow);
    } else {
      for (size_t k = 0; k < live; ++k) {
        const uint32_t i = b.path[k];
        if (!b.hits.hit(k)) {
          shade_escape(ctx, lim, b.state[i], b.rays[k], bounce, b.radiance[i]);
          continue;
        }
        const auto on_shadow = [&](const auto& make_ray, const vec3& origin, const vec3& contribution) {
          queue_shadow(i, make_ray, origin, contribution);
        };
        if (shade_hit<Vertex>(ctx, lim, b.state[i], b.rays[k], b.hits[k], bounce, samplers[i], b.radiance[i],
                              on_shadow)) {
          b.rays[next_live] = b.rays[k];
          b.path[next_live++] = i;
        }
      }
    }

    // Trace the shadow rays together, then add the light samples, each to
    // its path after that path's emission of this step, as trace_path does.
    ctx.embree.occluded_batch(b.shadow_rays.data(), n_shadow, b.blocked.get(), calls.shadow);
    for (size_t q = 0; q < n_shadow; ++q) {
      const uint32_t i = b.shadow_path[q];
      ++out[i].shadow_rays;
      if (ctx.record) ctx.record->push_back({b.shadow_rays[q], true});
      b.radiance[i].add_light_sample(bounce, b.shadow_beta[q], b.shadow_contribution[q], b.blocked[q]);
    }
    live = next_live;
  }
  for (size_t i = 0; i < n; ++i) out[i].radiance = b.radiance[i].radiance;
}

// The Lambert step's batch loop in AVX-512 lanes (path_lanes.h), for the
// Sobol sampler without the path-length tally: the paths' rays and state in
// arrays in live order, compressed as paths end; per path the same numbers
// and float operations, and the same order of its contributions, as
// lambert_step, so the same image bit for bit.
struct LaneBatch {
  std::optional<PathLanes> paths;
  std::optional<ShadowLanes> shadow;
  std::optional<LambertLanes> lanes;
  std::vector<PathRadiance<false>> radiance;
  std::vector<uint32_t> path, slot_k, slot_path, escaped, emitting;
  std::vector<ZeroLight> zero;
  HitArrays hits{};
  std::unique_ptr<bool[]> blocked;
  size_t capacity = 0;
};

void lambert_lane_loop(const IntegratorContext& ctx, const RayArrays& camera_rays, size_t n, const HitArrays& camera_hits,
                       std::span<SobolSampler> samplers, std::span<PathSample> out, BatchCalls calls) {
  using P = PathLanes;
  const PathLimits lim(ctx);
  static thread_local LaneBatch b;  // kept from tile to tile, as PathBatch
  if (b.capacity < n) {
    b.paths.emplace(n);
    b.shadow.emplace(n);
    b.lanes.emplace(n);
    b.path.resize(n);
    b.slot_k.resize(n);
    b.slot_path.resize(n);
    b.escaped.resize(n);
    b.emitting.resize(n);
    b.zero.resize(n);
    b.blocked = std::make_unique_for_overwrite<bool[]>(n);
    b.capacity = n;
  }
  PathLanes& paths = *b.paths;
  ShadowLanes& shadow = *b.shadow;
  for (int axis = 0; axis < 3; ++axis) {
    std::copy_n(camera_rays.o[axis], n, paths[P::ox + size_t(axis)]);
    std::copy_n(camera_rays.d[axis], n, paths[P::dx + size_t(axis)]);
    std::fill_n(paths[P::bx + size_t(axis)], n, PathState{}.beta[axis]);
  }
  std::fill_n(paths[P::prev_pdf], n, PathState{}.prev_pdf);
  b.radiance.assign(n, PathRadiance<false>{});
  std::iota(b.path.begin(), b.path.begin() + ptrdiff_t(n), 0u);
  b.hits = camera_hits;
  for (PathSample& o : out) o = PathSample{};
  for (SobolSampler& s : samplers) s.leave_pairs_to_batch();

  const bool light = lim.mode != LightSampling::bsdf;
  const bool prefetch = ctx.scene.triangles.size() >= kPrefetchTriangles;
  const LaneIsa isa = best_lane_isa();
  size_t live = n;
  for (int bounce = 0; live > 0; ++bounce) {
    for (size_t k = 0; k < live; ++k) {
      ++out[b.path[k]].extension_rays;
      if (ctx.record) ctx.record->push_back({paths.rays()[k], false});
    }
    if (bounce > 0) ctx.embree.intersect_batch(paths.rays(), live, b.hits, calls.extension);
    if (prefetch) {
      for (size_t k = 0; k < live; ++k)
        if (b.hits.hit(k)) prefetch_triangle(ctx.scene, b.hits.prim[k]);
      for (size_t k = 0; k < live; ++k)
        if (b.hits.hit(k)) prefetch_vertices(ctx.scene, b.hits.prim[k]);
    }
    // The hits (those past the bounce cap only for their emission and escapes).
    const HitLanesStep step{ctx.scene, paths, b.hits, b.path.data(), live, length_counts(lim, bounce)};
    size_t n_escaped = 0, n_emitting = 0;
    const size_t shaded =
        hit_lanes(step, *b.lanes, b.slot_k.data(), b.slot_path.data(), b.escaped.data(), n_escaped, b.emitting.data(), n_emitting);
    for (size_t e = 0; e < n_escaped; ++e) {
      const uint32_t k = b.escaped[e];
      shade_escape(ctx, lim, paths.state(k, bounce), paths.rays()[k], bounce, b.radiance[b.path[k]]);
    }
    for (size_t e = 0; e < n_emitting; ++e) {
      const uint32_t k = b.emitting[e];
      const RayHit hit = b.hits[k];
      const float cos_o = glm::dot(surface_point(ctx.scene, hit).ng, -paths.get(P::dx, k));
      add_emission(ctx, lim, paths.state(k, bounce), hit, ctx.scene.material_of(hit.prim), cos_o, bounce,
                   b.radiance[b.path[k]]);
    }
    if (bounce >= lim.max_bounces) break;  // every hit ends at the cap
    make_pairs(samplers.data(), b.slot_path.data(), shaded, sample_layout::light_point(bounce), isa);
    number_lanes(samplers.data(), b.slot_path.data(), shaded, bounce, light, *b.lanes);

    shade_lambert_lanes(light ? &ctx.lights : nullptr, lim.mode, emitter_choice_probability(ctx), shaded, *b.lanes,
                        isa);
    const LeaveLanesStep leaving{*b.lanes,
                                 b.slot_k.data(),
                                 shaded,
                                 samplers.data(),
                                 bounce,
                                 light && length_counts(lim, bounce + 1),
                                 roulette_plays(lim, bounce) ? lim.rr_alpha : 0.0f,
                                 traces_next_ray(lim, /*delta=*/false, bounce)};
    size_t n_shadow = 0, n_zero = 0;
    const size_t next_live = leave_lanes(leaving, paths, b.path.data(), shadow, n_shadow, b.zero.data(), n_zero);
    for (size_t z = 0; z < n_zero; ++z) b.radiance[b.zero[z].path].add(bounce + 1, zero_light_sample(b.zero[z].beta));

    ctx.embree.occluded_batch(shadow.rays(), n_shadow, b.blocked.get(), calls.shadow);
    for (size_t q = 0; q < n_shadow; ++q) {
      const uint32_t i = shadow.path()[q];
      ++out[i].shadow_rays;
      if (ctx.record) ctx.record->push_back({shadow.rays()[q], true});
      b.radiance[i].add_light_sample(bounce, shadow.get(ShadowLanes::bx, q), shadow.get(ShadowLanes::cx, q),
                                     b.blocked[q]);
    }
    live = next_live;
  }
  for (size_t i = 0; i < n; ++i) out[i].radiance = b.radiance[i].radiance;
}

// The most paths stepped together outside the Lambert lanes: the general
// step's state per path is larger, and fewer paths keep it in the caches
// (whole tiles ran slower).
inline constexpr size_t kGeneralBatchPaths = 256;

}  // namespace

template <class Sampler>
void trace_tile_paths(const IntegratorContext& ctx, const RayArrays& rays, size_t n, const HitArrays& hits,
                      std::span<Sampler> samplers, PathLengthTally* tallies, std::span<PathSample> out,
                      BatchCalls calls) {
  const bool simple = uses_lambert_vertex(ctx.scene);
  const size_t batch = simple && !ctx.environment ? n : kGeneralBatchPaths;
  for (size_t first = 0; first < n; first += batch) {
    const size_t m = std::min(batch, n - first);
    const RayArrays r = rays + first;
    const HitArrays h = hits + first;
    const auto sa = samplers.subspan(first, m);
    const auto o = out.subspan(first, m);
    PathLengthTally* t = tallies ? tallies + first : nullptr;
    if constexpr (std::is_same_v<Sampler, SobolSampler>) {
      if (simple && !ctx.environment && !tallies && path_lanes_available(ctx.scene, m)) {
        lambert_lane_loop(ctx, r, m, h, sa, o, calls);
        continue;
      }
    }
    if (tallies) {
      if (simple) batch_loop<LambertVertex, true>(ctx, r, m, h, sa, t, o, calls);
      else batch_loop<GeneralVertex, true>(ctx, r, m, h, sa, t, o, calls);
    } else {
      if (simple) batch_loop<LambertVertex, false>(ctx, r, m, h, sa, nullptr, o, calls);
      else batch_loop<GeneralVertex, false>(ctx, r, m, h, sa, nullptr, o, calls);
    }
  }
}
template void trace_tile_paths(const IntegratorContext&, const RayArrays&, size_t, const HitArrays&,
                               std::span<IndependentSampler>, PathLengthTally*, std::span<PathSample>, BatchCalls);
template void trace_tile_paths(const IntegratorContext&, const RayArrays&, size_t, const HitArrays&,
                               std::span<SobolSampler>, PathLengthTally*, std::span<PathSample>, BatchCalls);

}  // namespace pv
