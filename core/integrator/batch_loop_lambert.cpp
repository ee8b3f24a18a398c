// The Lambert batch loop, for scenes of Lambert vertices lit by emitters
// alone: each step's hits in three passes around the Lambert lanes' kernel
// (path_lanes.h), scalar or, with kLanes, in AVX2 or AVX-512 lanes, with
// the steps of batch_step.h around them. Per path the same numbers, float operations
// and order of contributions as shade_hit, so the same image bit for bit.
#include "integrator/batch_step.h"
#include "integrator/path_lanes.h"
#include "sampling/sobol_lanes.h"

#include <algorithm>
#include <optional>
#include <type_traits>

namespace pv::path {
namespace {

// The live paths' rays and state in lanes (PathLanes), the kernel's slots,
// the shadow rays' queue, and for the lane passes the slots' Sobol pairs
// and their lists.
template <class Instruments>
struct LambertBatch : BatchPaths<Instruments> {
  std::optional<PathLanes> paths;
  std::optional<ShadowLanes> shadow;
  std::optional<LambertLanes> lanes;
  std::optional<SobolPairLanes> pairs;
  std::vector<uint32_t> slot_k, slot_path, escaped, emitting;
  std::vector<ZeroLight> zero;
  size_t capacity = 0;
  void reserve(size_t n) {
    if (capacity >= n) return;
    paths.emplace(n);
    shadow.emplace(n);
    lanes.emplace(n);
    pairs.emplace(n);
    for (auto* v : {&slot_k, &slot_path, &escaped, &emitting}) v->resize(n);
    zero.resize(n);
    capacity = n;
  }
};

}  // namespace

template <bool kLanes, class Instruments, class Sampler>
void lambert_batch_loop(const IntegratorContext& ctx, const RayArrays& camera_rays, size_t n,
                        const HitArrays& camera_hits, std::span<Sampler> samplers, std::span<PathSample> out,
                        BatchCalls calls, const Instruments& instruments) {
  static_assert(!kLanes || std::is_same_v<Sampler, SobolSampler>, "the lane passes read Sobol numbers");
  using P = PathLanes;
  const PathLimits lim(ctx);
  LambertBatch<Instruments>& b = thread_batch<LambertBatch<Instruments>>();
  b.reserve(n);
  b.start(n, camera_hits, instruments, samplers, out);
  PathLanes& paths = *b.paths;
  ShadowLanes& shadow = *b.shadow;
  LambertLanes& lanes = *b.lanes;
  for (int axis = 0; axis < 3; ++axis) {
    std::copy_n(camera_rays.o[axis], n, paths[P::ox + size_t(axis)]);
    std::copy_n(camera_rays.d[axis], n, paths[P::dx + size_t(axis)]);
    std::fill_n(paths[P::bx + size_t(axis)], n, PathState{}.beta[axis]);
  }
  std::fill_n(paths[P::prev_pdf], n, PathState{}.prev_pdf);

  const bool light = lim.mode != LightSampling::bsdf;
  const LaneIsa isa = best_lane_isa();
  size_t live = n;
  for (int bounce = 0; live > 0; ++bounce) {
    intersect_step(ctx, b, paths.rays(), live, bounce, out, calls.extension);

    // Shade each hit up to its vertex; the paths that go on get slots.
    const HitLanesStep hit_step{ctx.scene, paths, b.hits, b.path.data(), live, length_counts(lim, bounce)};
    size_t shaded = 0;
    if constexpr (kLanes)
      shaded = hit_pass_lanes(ctx, lim, hit_step, bounce, b.radiance.data(), lanes, b.slot_k.data(),
                              b.slot_path.data(), b.escaped.data(), b.emitting.data(), isa);
    else
      shaded = hit_pass(ctx, lim, hit_step, bounce, b.radiance.data(), lanes, b.slot_k.data(), b.slot_path.data());
    if (bounce >= lim.max_bounces) break;  // every hit ends at the cap

    // The slots' numbers; the kernel: the vertex, the light sample, the
    // sampled direction.
    const SampleDimension vertex = sample_layout::light_point(bounce);
    if constexpr (kLanes) {
      make_sobol_pairs(samplers.data(), b.slot_path.data(), shaded, SobolSampler::pair_of(vertex), *b.pairs, isa);
      number_lanes(*b.pairs, shaded, bounce, light, lanes, isa);
    } else {
      make_pairs(samplers.data(), b.slot_path.data(), shaded, vertex, isa);
      number_pass(samplers.data(), b.slot_path.data(), shaded, bounce, light, lanes);
    }
    shade_lambert_lanes(light ? &ctx.lights : nullptr, lim.mode, emitter_choice_probability(ctx), shaded, lanes, isa);

    // Queue the shadow rays and leave.
    const bool take_light = light && length_counts(lim, bounce + 1);
    size_t n_shadow = 0, next_live = 0;
    if constexpr (kLanes) {
      const LeaveLanesStep leaving{lanes,
                                   b.slot_k.data(),
                                   shaded,
                                   b.pairs->bits(sample_layout::roulette(bounce)),
                                   take_light,
                                   roulette_plays(lim, bounce) ? lim.rr_alpha : 0.0f,
                                   traces_next_ray(lim, /*delta=*/false, bounce)};
      next_live = leave_pass_lanes(leaving, bounce, paths, b.path.data(), shadow, n_shadow, b.zero.data(),
                                   b.radiance.data(), isa);
    } else {
      next_live = leave_pass(lim, lanes, b.slot_k.data(), shaded, bounce, take_light, samplers.data(), paths,
                             b.path.data(), shadow, n_shadow, b.radiance.data());
    }

    shadow_step(ctx, b, shadow, n_shadow, bounce, out, calls.shadow);
    live = next_live;
  }
  b.finish(out);
}

#define PV_LAMBERT_BATCH_LOOP(kLanes, Instruments, Sampler)                                                   \
  template void lambert_batch_loop<kLanes, Instruments, Sampler>(const IntegratorContext&, const RayArrays&,  \
                                                                 size_t, const HitArrays&, std::span<Sampler>, \
                                                                 std::span<PathSample>, BatchCalls,            \
                                                                 const Instruments&);
PV_LAMBERT_BATCH_LOOP(false, Uninstrumented, IndependentSampler)
PV_LAMBERT_BATCH_LOOP(false, Instrumented, IndependentSampler)
PV_LAMBERT_BATCH_LOOP(false, Uninstrumented, SobolSampler)
PV_LAMBERT_BATCH_LOOP(false, Instrumented, SobolSampler)
PV_LAMBERT_BATCH_LOOP(true, Uninstrumented, SobolSampler)
PV_LAMBERT_BATCH_LOOP(true, Instrumented, SobolSampler)
#undef PV_LAMBERT_BATCH_LOOP

}  // namespace pv::path
