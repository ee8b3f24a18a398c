#include "integrator/integrator.h"

#include "integrator/bdpt.h"
#include "integrator/path_vertex.h"

namespace pv {

namespace {

using namespace path;

// One path at a time: intersect, then the steps of path_vertex.h, with the
// light sample's shadow ray traced at once.
template <class Vertex, class Instruments, class Sampler>
PathSample scalar_loop(const IntegratorContext& ctx, Ray ray, std::optional<RayHit> hit, Sampler& sampler,
                       const Instruments& instruments) {
  const PathLimits lim(ctx);
  PathState st;
  PathRadiance<Instruments> out{vec3(0.0f), instruments.tally(0)};
  PathSample counts;
  for (int bounce = 0;; ++bounce) {
    out.alive(bounce);
    ++counts.extension_rays;
    instruments.record(ray, false);
    if (bounce > 0) hit = ctx.embree.intersect(ray);
    if (!hit) {
      shade_escape(ctx, lim, st, ray, bounce, out);
      break;
    }
    const auto trace_shadow = [&](const auto& make_ray, const vec3& origin, const vec3& contribution) {
      const Ray shadow = make_ray(origin);
      ++counts.shadow_rays;
      instruments.record(shadow, true);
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
                      const PathInstruments& instruments) {
  // bdpt is a loop of its own, chosen per path; it starts light subpaths on
  // emitters only, so an environment light takes mis (as
  // effective_light_sampling decides for a renderer).
  if (ctx.light_sampling == LightSampling::bdpt) {
    if (!ctx.environment) return trace_bdpt(ctx, ray, hit, sampler, instruments);
    IntegratorContext mis = ctx;
    mis.light_sampling = LightSampling::mis;
    return trace_path(mis, ray, hit, sampler, instruments);
  }
  const bool lambert = path::uses_lambert_vertex(ctx.scene);
  if (instruments.any()) {
    const Instrumented on(instruments);
    return lambert ? scalar_loop<LambertVertex>(ctx, ray, hit, sampler, on)
                   : scalar_loop<GeneralVertex>(ctx, ray, hit, sampler, on);
  }
  const Uninstrumented off(instruments);
  return lambert ? scalar_loop<LambertVertex>(ctx, ray, hit, sampler, off)
                 : scalar_loop<GeneralVertex>(ctx, ray, hit, sampler, off);
}
template PathSample trace_path(const IntegratorContext&, Ray, std::optional<RayHit>, IndependentSampler&,
                               const PathInstruments&);
template PathSample trace_path(const IntegratorContext&, Ray, std::optional<RayHit>, SobolSampler&,
                               const PathInstruments&);

PathSample trace_path(const IntegratorContext& ctx, const Ray& ray, Rng& rng) {
  IndependentSampler sampler(rng);
  const PathSample out = trace_path(ctx, ray, ctx.embree.intersect(ray), sampler);
  rng = sampler.rng;
  return out;
}

}  // namespace pv
