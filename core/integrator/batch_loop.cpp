// trace_tile_paths: the choice of batch loop for a tile's paths
// (batch_loop_general.cpp, batch_loop_lambert.cpp).
#include "integrator/batch_step.h"
#include "integrator/path_lanes.h"

#include <algorithm>
#include <type_traits>

namespace pv {
namespace {

using namespace path;

enum class BatchLoop {
  general,        // any scene: shade_hit per path
  lambert,        // the Lambert loop's scalar passes
  lambert_lanes,  // the Lambert loop's passes in AVX2 or AVX-512 lanes
};

// The Lambert loop takes scenes whose vertices are all Lambertian
// (uses_lambert_vertex) and whose only lights are emitters (its kernel
// samples emitters, not an environment light); its lane passes run where
// the machine and the scene allow them (path_lanes_available), for the
// Sobol sampler (they read its numbers). Every other tile takes the
// general loop.
template <class Sampler>
BatchLoop choose_batch_loop(const IntegratorContext& ctx) {
  const bool lambert_lit_by_emitters = uses_lambert_vertex(ctx.scene) && !ctx.environment;
  if (!lambert_lit_by_emitters) return BatchLoop::general;
  const bool lanes = std::is_same_v<Sampler, SobolSampler> && path_lanes_available(ctx.scene);
  return lanes ? BatchLoop::lambert_lanes : BatchLoop::lambert;
}

// The general loop's paths at a time: its state per path is larger than the
// Lambert loop's, and fewer paths keep it in the caches (whole tiles ran
// slower). The Lambert loop takes the whole tile.
inline constexpr size_t kGeneralBatchPaths = 256;

}  // namespace

template <class Sampler>
void trace_tile_paths(const IntegratorContext& ctx, const RayArrays& rays, size_t n, const HitArrays& hits,
                      std::span<Sampler> samplers, std::span<PathSample> out, BatchCalls calls,
                      const PathInstruments& instruments) {
  // bdpt has no batch loop: its paths take the scalar one, path by path.
  if (ctx.light_sampling == LightSampling::bdpt) {
    for (size_t k = 0; k < n; ++k)
      out[k] = trace_path(ctx, rays[k], hits.get(k), samplers[k],
                          {instruments.rays, instruments.tallies ? instruments.tallies + k : nullptr});
    return;
  }
  const BatchLoop loop = choose_batch_loop<Sampler>(ctx);
  const bool lambert_vertex = uses_lambert_vertex(ctx.scene);
  const size_t batch = loop == BatchLoop::general ? kGeneralBatchPaths : n;
  for (size_t first = 0; first < n; first += batch) {
    const size_t m = std::min(batch, n - first);
    const RayArrays r = rays + first;
    const HitArrays h = hits + first;
    const auto s = samplers.subspan(first, m);
    const auto o = out.subspan(first, m);
    const PathInstruments part{instruments.rays, instruments.tallies ? instruments.tallies + first : nullptr};
    // The loop for this batch, with either instrumentation policy.
    const auto run = [&](const auto& policy) {
      switch (loop) {
        case BatchLoop::lambert_lanes:
          if constexpr (std::is_same_v<Sampler, SobolSampler>)
            lambert_batch_loop<true>(ctx, r, m, h, s, o, calls, policy);
          break;
        case BatchLoop::lambert:
          lambert_batch_loop<false>(ctx, r, m, h, s, o, calls, policy);
          break;
        case BatchLoop::general:
          if (lambert_vertex) general_batch_loop<LambertVertex>(ctx, r, m, h, s, o, calls, policy);
          else general_batch_loop<GeneralVertex>(ctx, r, m, h, s, o, calls, policy);
          break;
      }
    };
    if (part.any()) run(Instrumented(part));
    else run(Uninstrumented(part));
  }
}
template void trace_tile_paths(const IntegratorContext&, const RayArrays&, size_t, const HitArrays&,
                               std::span<IndependentSampler>, std::span<PathSample>, BatchCalls,
                               const PathInstruments&);
template void trace_tile_paths(const IntegratorContext&, const RayArrays&, size_t, const HitArrays&,
                               std::span<SobolSampler>, std::span<PathSample>, BatchCalls, const PathInstruments&);

}  // namespace pv
