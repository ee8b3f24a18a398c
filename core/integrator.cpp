#include "integrator.h"

#include "bsdf.h"

namespace pv {

namespace {

struct DirectLight {
  vec3 contribution{0.0f};  // f * Le * cos / pdf, not yet times beta
  bool traced = false;      // whether a shadow ray was cast
};

// Next-event estimation: one light point, one shadow ray. The light sample's
// pdf is already in solid angle (the G term's r^2 / cos_light lives there), so
// the estimate is f * Le * cos_surface / pdf_w.
DirectLight sample_direct(const IntegratorContext& ctx, const SurfacePoint& sp, const vec3& origin, const vec3& n,
                          const vec3& wo, const Material& m, Rng& rng) {
  const float u_select = rng.next_float();
  const vec2 u_point = rng.next_2d();
  const auto ls = sample_light(ctx.lights, sp.p, u_select, u_point);
  if (!ls) return {};  // behind the emitter's face
  const float cos_surface = glm::dot(n, ls->wi);
  if (cos_surface <= 0.0f) return {};  // below the shading point's hemisphere
  const vec3 f = eval_bsdf(m, n, wo, ls->wi);
  const Ray shadow = spawn_ray_to(origin, ls->point);
  if (ctx.record) ctx.record->push_back({shadow, true});
  if (ctx.embree.occluded(shadow)) return {vec3(0.0f), true};
  return {f * ls->radiance * (cos_surface / ls->pdf), true};
}

}  // namespace

PathSample trace_path(const IntegratorContext& ctx, Ray ray, std::optional<RayHit> hit, Rng& rng) {
  const RenderSettings& s = ctx.settings;
  const int max_bounces = s.unlimited_bounces() ? kHardBounceCap : s.max_bounces;
  PathSample out;
  vec3 beta(1.0f);  // path throughput: product of f cos / pdf, and roulette weights

  for (int bounce = 0;; ++bounce) {
    // Intersect; an escaped ray sees the environment (not light-sampled, so
    // always added, whatever the NEE setting).
    ++out.extension_rays;
    if (ctx.record) ctx.record->push_back({ray, false});
    if (bounce > 0) hit = ctx.embree.intersect(ray);
    if (!hit) {
      out.radiance += beta * s.environment;
      break;
    }
    const SurfacePoint sp = surface_point(ctx.scene, *hit);
    const Material& m = ctx.scene.material_of(hit->prim);
    const vec3 wo = -ray.d;
    const bool front = glm::dot(sp.ng, wo) > 0.0f;

    // Add emission (one-sided). With NEE, light reached by a BSDF-sampled ray
    // was already counted by the previous vertex's light sample: skip it.
    if (front && m.emissive() && (bounce == 0 || !ctx.nee)) out.radiance += beta * m.ke;
    if (bounce >= max_bounces) break;
    if (m.kd == vec3(0.0f)) break;  // black surface: nothing more can arrive

    // Two-sided Lambertian: shade with the geometric normal facing wo. Both
    // the shadow ray and the next ray leave on n's side: one offset origin.
    const vec3 n = front ? sp.ng : -sp.ng;
    const vec3 origin = offset_ray_origin(sp, n);

    // Sample a light.
    if (ctx.nee) {
      const DirectLight d = sample_direct(ctx, sp, origin, n, wo, m, rng);
      out.shadow_rays += d.traced;
      out.radiance += beta * d.contribution;
    }

    // Sample the BSDF and update the throughput.
    const auto bs = sample_bsdf(m, n, wo, rng.next_2d());
    if (!bs) break;
    beta *= bs->f * (glm::dot(n, bs->wi) / bs->pdf);

    // Russian roulette after the first rr_start bounces: stop with probability
    // alpha, and divide survivors by 1 - alpha so the estimate stays unbiased.
    if (s.rr_alpha > 0.0f && bounce >= s.rr_start) {
      if (rng.next_float() < s.rr_alpha) break;
      beta /= 1.0f - s.rr_alpha;
    }

    ray = Ray{origin, bs->wi, kInf};
  }
  return out;
}

}  // namespace pv
