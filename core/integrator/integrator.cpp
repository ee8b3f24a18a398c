#include "integrator/integrator.h"

#include "integrator/path_vertex.h"

namespace pv {

namespace {

using namespace path;

// One path at a time: intersect, then the steps of path_vertex.h, with the
// light sample's shadow ray traced at once.
template <class Vertex, bool kTally, class Sampler>
PathSample scalar_loop(const IntegratorContext& ctx, Ray ray, std::optional<RayHit> hit, Sampler& sampler,
                           PathLengthTally* tally) {
  const PathLimits lim(ctx);
  PathState st;
  PathRadiance<kTally> out{vec3(0.0f), tally};
  PathSample counts;
  for (int bounce = 0;; ++bounce) {
    out.alive(bounce);
    ++counts.extension_rays;
    if (ctx.record) ctx.record->push_back({ray, false});
    if (bounce > 0) hit = ctx.embree.intersect(ray);
    if (!hit) {
      shade_escape(ctx, lim, st, ray, bounce, out);
      break;
    }
    const auto trace_shadow = [&](const auto& make_ray, const vec3& origin, const vec3& contribution) {
      const Ray shadow = make_ray(origin);
      ++counts.shadow_rays;
      if (ctx.record) ctx.record->push_back({shadow, true});
      out.add_light_sample(bounce, st.beta, contribution, ctx.embree.occluded(shadow));
    };
    if (!shade_hit<Vertex>(ctx, lim, st, ray, *hit, bounce, sampler, out, trace_shadow)) break;
  }
  counts.radiance = out.radiance;
  return counts;
}

}  // namespace

float environment_selection_probability(const LightSet& lights, const EnvironmentLight* environment,
                                        const Bounds3& scene_bounds) {
  if (!environment) return 0.0f;
  if (lights.empty()) return 1.0f;
  const vec3 half = 0.5f * scene_bounds.diagonal();
  const double r2 = double(glm::dot(half, half));
  const double env = r2 * environment->luminance_integral();
  const double area = lights.selection.total();
  return env > 0.0 ? float(env / (env + area)) : 0.0f;
}

PathLengthStats& PathLengthStats::operator+=(const PathLengthStats& o) {
  for (size_t i = 0; i < size_t(kPathLengthBins); ++i) {
    luminance[i] += o.luminance[i];
    alive[i] += o.alive[i];
    escaped[i] += o.escaped[i];
    absorbed[i] += o.absorbed[i];
    capped[i] += o.capped[i];
    roulette[i] += o.roulette[i];
  }
  return *this;
}

void PathLengthTally::commit(float weight, bool finite) {
  for (int i = 0; i < pending_bins; ++i) {
    if (finite) stats->luminance[size_t(i)] += double(weight) * pending[size_t(i)];
    pending[size_t(i)] = 0.0;
  }
  pending_bins = 0;
}

template <class Sampler>
PathSample trace_path(const IntegratorContext& ctx, Ray ray, std::optional<RayHit> hit, Sampler& sampler,
                      PathLengthTally* tally) {
  const bool lambert = path::uses_lambert_vertex(ctx.scene);
  if (tally)
    return lambert ? scalar_loop<LambertVertex, true>(ctx, ray, hit, sampler, tally)
                   : scalar_loop<GeneralVertex, true>(ctx, ray, hit, sampler, tally);
  return lambert ? scalar_loop<LambertVertex, false>(ctx, ray, hit, sampler, nullptr)
                 : scalar_loop<GeneralVertex, false>(ctx, ray, hit, sampler, nullptr);
}
template PathSample trace_path(const IntegratorContext&, Ray, std::optional<RayHit>, IndependentSampler&,
                               PathLengthTally*);
template PathSample trace_path(const IntegratorContext&, Ray, std::optional<RayHit>, SobolSampler&,
                               PathLengthTally*);

PathSample trace_path(const IntegratorContext& ctx, const Ray& ray, Rng& rng) {
  IndependentSampler sampler(rng);
  const PathSample out = trace_path(ctx, ray, ctx.embree.intersect(ray), sampler);
  rng = sampler.rng;
  return out;
}

}  // namespace pv
