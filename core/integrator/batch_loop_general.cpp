// The general batch loop: any vertex model (path_vertex.h), each step's
// hits shaded one path at a time by shade_hit, as trace_path shades them,
// with the steps of batch_step.h around them.
#include "integrator/batch_step.h"
#include "sampling/sobol_lanes.h"

namespace pv::path {
namespace {

// A step's light samples waiting for their shadow rays, one per queued
// sample (the rays keep their own tmax: to an emitter's point or, to the
// environment, unbounded).
struct ShadowQueue {
  std::vector<Ray> rays_;
  std::vector<vec3> contribution_, beta_;
  std::vector<uint32_t> path_;
  void resize(size_t n) {
    rays_.resize(n);
    contribution_.resize(n);
    beta_.resize(n);
    path_.resize(n);
  }
  const Ray* rays() const { return rays_.data(); }
  const Ray& ray(size_t q) const { return rays_[q]; }
  uint32_t path_of(size_t q) const { return path_[q]; }
  const vec3& beta(size_t q) const { return beta_[q]; }
  const vec3& contribution(size_t q) const { return contribution_[q]; }
};

// The paths' state by path, and for the live paths, in live order, their rays.
template <class Instruments>
struct GeneralBatch : BatchPaths<Instruments> {
  std::vector<PathState> state;
  std::vector<Ray> rays;
  ShadowQueue shadow;
};

}  // namespace

template <class Vertex, class Instruments, class Sampler>
void general_batch_loop(const IntegratorContext& ctx, const RayArrays& camera_rays, size_t n,
                        const HitArrays& camera_hits, std::span<Sampler> samplers, std::span<PathSample> out,
                        BatchCalls calls, const Instruments& instruments) {
  const PathLimits lim(ctx);
  GeneralBatch<Instruments>& b = thread_batch<GeneralBatch<Instruments>>();
  b.start(n, camera_hits, instruments, samplers, out);
  b.state.assign(n, PathState{});
  b.rays.resize(n);
  for (size_t k = 0; k < n; ++k) b.rays[k] = camera_rays[k];
  b.shadow.resize(n);
  const LaneIsa isa = best_lane_isa();

  size_t live = n;
  for (int bounce = 0; live > 0; ++bounce) {
    intersect_step(ctx, b, b.rays.data(), live, bounce, out, calls.extension);

    // The numbers of this step's vertices, for every live path together.
    make_pairs(samplers.data(), b.path.data(), live, sample_layout::light_point(bounce), isa);

    // Shade every hit: emission, a light sample (its shadow ray queued), the
    // next ray; the paths that go on move to the front, in order.
    size_t n_shadow = 0, next_live = 0;
    for (size_t k = 0; k < live; ++k) {
      const uint32_t i = b.path[k];
      if (!b.hits.hit(k)) {
        shade_escape(ctx, lim, b.state[i], b.rays[k], bounce, b.radiance[i]);
        continue;
      }
      const auto queue_shadow = [&](const auto& make_ray, const vec3& origin, const vec3& contribution) {
        ::new (&b.shadow.rays_[n_shadow]) Ray(make_ray(origin));  // made in place, not copied
        b.shadow.contribution_[n_shadow] = contribution;
        b.shadow.beta_[n_shadow] = b.state[i].beta;
        b.shadow.path_[n_shadow] = i;
        ++n_shadow;
      };
      if (shade_hit<Vertex>(ctx, lim, b.state[i], b.rays[k], b.hits[k], bounce, samplers[i], b.radiance[i],
                            queue_shadow)) {
        b.rays[next_live] = b.rays[k];
        b.path[next_live++] = i;
      }
    }

    shadow_step(ctx, b, b.shadow, n_shadow, bounce, out, calls.shadow);
    live = next_live;
  }
  b.finish(out);
}

#define PV_GENERAL_BATCH_LOOP(Vertex, Instruments, Sampler)                                                   \
  template void general_batch_loop<Vertex, Instruments, Sampler>(const IntegratorContext&, const RayArrays&,  \
                                                                 size_t, const HitArrays&, std::span<Sampler>, \
                                                                 std::span<PathSample>, BatchCalls,            \
                                                                 const Instruments&);
PV_GENERAL_BATCH_LOOP(LambertVertex, Uninstrumented, IndependentSampler)
PV_GENERAL_BATCH_LOOP(LambertVertex, Instrumented, IndependentSampler)
PV_GENERAL_BATCH_LOOP(GeneralVertex, Uninstrumented, IndependentSampler)
PV_GENERAL_BATCH_LOOP(GeneralVertex, Instrumented, IndependentSampler)
PV_GENERAL_BATCH_LOOP(LambertVertex, Uninstrumented, SobolSampler)
PV_GENERAL_BATCH_LOOP(LambertVertex, Instrumented, SobolSampler)
PV_GENERAL_BATCH_LOOP(GeneralVertex, Uninstrumented, SobolSampler)
PV_GENERAL_BATCH_LOOP(GeneralVertex, Instrumented, SobolSampler)
#undef PV_GENERAL_BATCH_LOOP

}  // namespace pv::path
