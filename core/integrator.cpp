#include "integrator.h"

#include "bsdf.h"

namespace pv {

namespace {

// What the path loop asks of a surface point, in world space: the BSDF
// towards a light sample, and a sampled continuation. Two versions: any
// material (the local frame of the geometric normal, the material dispatch of
// bsdf.h) and, for all-Lambertian scenes, a two-sided Lambert lobe about the
// geometric normal turned towards wo, which needs no frame for the light
// sample and no dispatch.
struct VertexEval {
  vec3 f_cos{0.0f};  // f(wo, wi) |cos theta_i|
  float pdf = 0.0f;  // pdf_bsdf(wo, wi), for MIS
};
struct VertexSample {
  vec3 wi;      // world direction
  vec3 weight;  // f |cos| / pdf
  float pdf;
  bool delta;
  bool crosses;  // wi leaves on the other side of the surface than wo (refraction)
};

struct LambertVertex {
  const Material& m;
  vec3 n;  // the geometric normal on wo's side
  LambertVertex(const Material& mat, const SurfacePoint& sp, const vec3& /*wo*/, float cos_o)
      : m(mat), n(cos_o > 0.0f ? sp.ng : -sp.ng) {}
  static bool black(const Material& mat) { return mat.kd == vec3(0.0f); }
  bool has_non_delta_lobe() const { return true; }
  bool crosses(const vec3& /*wi*/) const { return false; }  // where eval is not 0
  VertexEval eval(const vec3& wi) const {
    const float c = glm::dot(n, wi);
    if (c <= 0.0f) return {};
    return {m.kd * (kInvPi * c), c * kInvPi};
  }
  // Cosine-weighted about n: the weight f cos / pdf is exactly kd.
  std::optional<VertexSample> sample(Rng& rng) const {
    const vec3 local = sample_cosine_hemisphere(rng.next_2d());
    const float pdf = pdf_cosine_hemisphere(local.z);
    if (!(pdf > 0.0f)) return std::nullopt;
    return VertexSample{Frame::from_normal(n).to_world(local), m.kd, pdf, false, false};
  }
};

struct GeneralVertex {
  const Material& m;
  Frame frame;
  vec3 wo;  // local
  GeneralVertex(const Material& mat, const SurfacePoint& sp, const vec3& wo_world, float /*cos_o*/)
      : m(mat), frame(Frame::from_normal(sp.ng)), wo(frame.to_local(wo_world)) {}
  static bool black(const Material& mat) { return mat.kind == MaterialKind::lambert && mat.kd == vec3(0.0f); }
  bool has_non_delta_lobe() const { return pv::has_non_delta_lobe(m); }
  bool crosses(const vec3& wi_world) const { return glm::dot(frame.n, wi_world) * wo.z < 0.0f; }
  VertexEval eval(const vec3& wi_world) const {
    const vec3 wi = frame.to_local(wi_world);
    const vec3 f = eval_bsdf(m, wo, wi);
    if (f == vec3(0.0f)) return {};
    return {f * std::abs(wi.z), pdf_bsdf(m, wo, wi)};
  }
  std::optional<VertexSample> sample(Rng& rng) const {
    const float u_lobe = rng.next_float();
    const auto bs = sample_bsdf(m, wo, u_lobe, rng.next_2d());
    if (!bs) return std::nullopt;
    return VertexSample{frame.to_world(bs->wi), bs->weight, bs->pdf, bs->delta, wo.z * bs->wi.z < 0.0f};
  }
};

struct DirectLight {
  vec3 contribution{0.0f};  // f * Le * cos / pdf * MIS weight, not yet times beta
  bool traced = false;      // whether a shadow ray was cast
};

// Next-event estimation: one light point, one shadow ray. The light sample's
// pdf is already in solid angle (the G term's r^2 / cos_light lives there), so
// the estimate is f * Le * |cos_surface| / pdf_w. With MIS it is weighted
// against the chance that BSDF sampling finds the same direction. The shadow
// ray leaves from origin_wo when the light lies on wo's side, else (glass)
// from the other side.
template <class Vertex>
DirectLight sample_direct(const IntegratorContext& ctx, const SurfacePoint& sp, const Vertex& v,
                          const vec3& origin_wo, Rng& rng) {
  const float u_select = rng.next_float();
  const vec2 u_point = rng.next_2d();
  const auto ls = sample_light(ctx.lights, sp.p, u_select, u_point);
  if (!ls) return {};  // behind the emitter's face
  const VertexEval e = v.eval(ls->wi);
  if (e.f_cos == vec3(0.0f)) return {};  // no lobe reaches the light
  const float mis = ctx.light_sampling == LightSampling::mis ? power_heuristic(ls->pdf, e.pdf) : 1.0f;
  const vec3 origin = v.crosses(ls->wi) ? offset_ray_origin(sp, ls->wi) : origin_wo;
  const Ray shadow = spawn_ray_to(origin, ls->point);
  if (ctx.record) ctx.record->push_back({shadow, true});
  if (ctx.embree.occluded(shadow)) return {vec3(0.0f), true};
  return {e.f_cos * ls->radiance * (mis / ls->pdf), true};
}

template <class Vertex>
PathSample trace_path_impl(const IntegratorContext& ctx, Ray ray, std::optional<RayHit> hit, Rng& rng) {
  const RenderSettings& s = ctx.settings;
  const LightSampling mode = ctx.light_sampling;
  const int max_bounces = s.unlimited_bounces() ? kHardBounceCap : s.max_bounces;
  PathSample out;
  vec3 beta(1.0f);          // path throughput: product of f cos / pdf, and roulette weights
  float prev_pdf = 0.0f;    // solid-angle pdf of the BSDF sample that made `ray`
  bool prev_delta = true;   // `ray` came from the camera or a delta lobe

  for (int bounce = 0;; ++bounce) {
    // Intersect; an escaped ray sees the environment (not light-sampled, so
    // always added, whatever the light sampling).
    ++out.extension_rays;
    if (ctx.record) ctx.record->push_back({ray, false});
    if (bounce > 0) hit = ctx.embree.intersect(ray);
    if (!hit) {
      out.radiance += beta * s.environment;
      break;
    }
    const SurfacePoint sp = surface_point(ctx.scene, *hit);
    const Material& m = ctx.scene.material_of(hit->prim);
    const vec3 wo_world = -ray.d;
    const float cos_o = glm::dot(sp.ng, wo_world);

    // Add emission (one-sided). Light sampling at the previous vertex could
    // have found this point unless that vertex was a delta bounce: then nee
    // skips it (the light sample counted it), mis weights it against the
    // light sample's density of the same point.
    if (cos_o > 0.0f && m.emissive()) {
      if (prev_delta || mode == LightSampling::bsdf)
        out.radiance += beta * m.ke;
      else if (mode == LightSampling::mis)
        out.radiance += beta * m.ke * power_heuristic(prev_pdf, pdf_light_hit(ctx.lights, m.ke, hit->t, cos_o));
    }
    if (bounce >= max_bounces) break;
    if (Vertex::black(m)) break;  // nothing more can arrive

    // Reflection leaves on wo's side: the shadow ray and the next ray share
    // one offset origin there.
    const Vertex v(m, sp, wo_world, cos_o);
    const vec3 origin_wo = offset_ray_origin(sp, wo_world);

    // Sample a light, unless every lobe here is a delta.
    if (mode != LightSampling::bsdf && v.has_non_delta_lobe()) {
      const DirectLight d = sample_direct(ctx, sp, v, origin_wo, rng);
      out.shadow_rays += d.traced;
      out.radiance += beta * d.contribution;
    }

    // Sample the BSDF and update the throughput.
    const auto bs = v.sample(rng);
    if (!bs) break;
    beta *= bs->weight;
    prev_pdf = bs->pdf;
    prev_delta = bs->delta;

    // Russian roulette after the first rr_start bounces: stop with probability
    // alpha, and divide survivors by 1 - alpha so the estimate stays unbiased.
    if (s.rr_alpha > 0.0f && bounce >= s.rr_start) {
      if (rng.next_float() < s.rr_alpha) break;
      beta /= 1.0f - s.rr_alpha;
    }

    ray = Ray{bs->crosses ? offset_ray_origin(sp, bs->wi) : origin_wo, bs->wi, kInf};
  }
  return out;
}

}  // namespace

PathSample trace_path(const IntegratorContext& ctx, Ray ray, std::optional<RayHit> hit, Rng& rng) {
  return ctx.scene.features.only_lambert ? trace_path_impl<LambertVertex>(ctx, ray, hit, rng)
                                         : trace_path_impl<GeneralVertex>(ctx, ray, hit, rng);
}

}  // namespace pv
