// The steps of one path, shared by the scalar path loop (integrator.cpp,
// one path at a time) and the batch loops (batch_loop.cpp, a tile's paths
// stepped together): the vertex models, the light sample, and what a path
// does at an escaped ray and at a hit, made of the rules of path_rules.h. Both loops call these same functions
// in the same order per path, so they draw the same numbers and do the same
// float operations: their images are bit-identical. Internal to core/.
// The always_inline marks keep each loop one function: split into calls,
// the steps cost the scalar loop more instructions per path.
#pragma once

#include "materials/bsdf.h"
#include "scene/bump.h"
#include "integrator/integrator.h"
#include "integrator/path_instruments.h"
#include "integrator/path_rules.h"

#include <optional>

namespace pv::path {

// What the path loop asks of a surface point, in world space: the BSDF
// towards a light sample, and a sampled continuation. Two versions: any
// material (the local frame of the shading normal, the material dispatch of
// bsdf.h) and, for all-Lambertian flat-shaded scenes, a two-sided Lambert
// lobe about the geometric normal turned towards wo, which needs no frame for
// the light sample and no dispatch.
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
};  // returned built in place, by std::make_optional (see BsdfSample)

struct LambertVertex {
  vec3 kd;
  vec3 n;  // the geometric normal on wo's side
  LambertVertex(const Scene& /*scene*/, const RayHit& /*hit*/, const Material& mat, const SurfacePoint& sp,
                const vec3& /*wo*/, float cos_o)
      : kd(mat.kd), n(facing(sp.ng, cos_o)) {}
  LambertVertex(const vec3& albedo, const vec3& normal) : kd(albedo), n(normal) {}
  // ng turned to wo's side, cos_o = ng . wo.
  [[gnu::always_inline]] static vec3 facing(const vec3& ng, float cos_o) { return cos_o > 0.0f ? ng : -ng; }
  static bool black(const Material& mat) { return mat.kd == vec3(0.0f); }
  bool has_non_delta_lobe() const { return true; }
  bool crosses(const vec3& /*wi*/) const { return false; }  // where eval is not 0
  [[gnu::always_inline]] VertexEval eval(const vec3& wi) const {
    const float c = glm::dot(n, wi);
    if (c <= 0.0f) return {};
    return {kd * (kInvPi * c), c * kInvPi};
  }
  static constexpr bool kChoosesLobe = false;  // sample() ignores u_lobe
  // Cosine-weighted about n, and its pdf (0: no direction). Straight-line
  // code: the batch loop's lane kernel vectorises it across paths.
  [[gnu::always_inline]] vec3 sample_direction(vec2 u, float& pdf) const {
    const vec3 local = sample_cosine_hemisphere(u);
    pdf = pdf_cosine_hemisphere(local.z);
    return Frame::from_normal(n).to_world(local);
  }
  // The weight f cos / pdf is exactly kd.
  std::optional<VertexSample> sample(float /*u_lobe*/, vec2 u) const {
    float pdf;
    const vec3 wi = sample_direction(u, pdf);
    if (!(pdf > 0.0f)) return std::nullopt;
    return make_optional_aggregate<VertexSample>(wi, kd, pdf, false, false);
  }
};

// Shading normals (vn): the BSDF is evaluated in the frame of the
// interpolated normal ns, with the shading cosine |wi . ns| (camera paths
// carry radiance, so the BSDF needs no adjoint correction; Veach 1997, 5.3).
// The geometric normal ng decides sides. Where the shading frame and ng
// disagree about a direction's side (the shading lobe reaches below the
// geometric surface, or a refraction stays above it), the direction is
// mirrored in the geometric tangent plane: that part of the lobe is folded
// back to the side ng allows. Nothing leaks through the surface, nothing is
// lost (the folded BSDF integrates to the shading BSDF's albedo, so a
// smooth sphere in the white furnace stays rho L), and eval/pdf include the
// folded part, so light sampling and MIS see the same BSDF that sampling
// draws from. Where wo itself lies below the shading hemisphere (silhouettes
// of low-poly meshes) the vertex uses ng, so no facet renders black.
struct GeneralVertex {
  BsdfParams m;  // the material's, with its textures applied at this point
  vec3 ng;      // geometric normal (world)
  float cos_o;  // wo . ng
  Frame frame;  // z = the shading normal
  vec3 wo;      // local
  bool folded;  // the shading normal differs from ng: fold as above
  GeneralVertex(const Scene& scene, const RayHit& hit, const Material& mat, const SurfacePoint& sp,
                const vec3& wo_world, float cos_geometric)
      : m(textured(scene, hit, mat)), ng(sp.ng), cos_o(cos_geometric),
        frame(Frame::from_normal(shaded(scene, hit, mat, sp, wo_world))), wo(frame.to_local(wo_world)),
        folded(frame.n != sp.ng) {}
  // Texture maps replace the constant they map (bilinear lookups at the
  // hit's uv). A metallic-roughness material is rebuilt from its base
  // colour, Pr and Pm as material_from_mtl builds it from constants; texture
  // roughness on plastic is rounded to a level of coat_levels().
  static BsdfParams textured(const Scene& scene, const RayHit& hit, const Material& mat) {
    BsdfParams p = mat;
    if (!mat.maps.any()) return p;
    const vec2 uv = surface_uv(scene, hit);
    auto lookup = [&](const TextureMap& map) {
      return vec3(eval_texture(scene.textures[size_t(map.texture)], map.transform(uv)));
    };
    // A colour map's texel times its factor; a one-value map's channel times its factor.
    auto unit = [&](const TextureMap& map) { return glm::clamp(lookup(map) * map.factor, vec3(0.0f), vec3(1.0f)); };
    auto value = [&](const TextureMap& map) {
      return std::clamp(lookup(map)[map.channel] * map.factor.x, 0.0f, 1.0f);
    };
    if (mat.pbr && (mat.maps.kd.present() || mat.maps.roughness.present() || mat.maps.metallic.present())) {
      MetallicRoughness texel = *mat.pbr;
      if (mat.maps.kd.present()) texel.base = unit(mat.maps.kd);
      if (mat.maps.metallic.present()) texel.metallic = value(mat.maps.metallic);
      int level = -1;
      if (mat.maps.roughness.present()) {
        texel.roughness = value(mat.maps.roughness);
        if (texel.metallic < 1.0f) {  // plastic: the coat exists at the levels only
          level = roughness_level(texel.roughness);
          texel.roughness = roughness_of_level(level);
        }
      }
      p = bsdf_from_metallic_roughness(texel);
      if (p.kind == MaterialKind::plastic) p.coat = level >= 0 ? (*mat.coat_levels)[size_t(level)] : mat.coat;
    } else if (mat.maps.kd.present()) {
      // A metal's base colour is its reflectance (PBR Pm = 1).
      (mat.kind == MaterialKind::conductor ? p.ks : p.kd) = unit(mat.maps.kd);
    }
    if (mat.maps.ks.present()) p.ks = unit(mat.maps.ks);
    return p;
  }
  // The shading normal: the interpolated one, perturbed by a normal or
  // height map; where wo lies below its hemisphere, the unperturbed one,
  // then ng (no black facets).
  static vec3 shaded(const Scene& scene, const RayHit& hit, const Material& mat, const SurfacePoint& sp,
                     const vec3& wo_world) {
    if (!scene.has_shading_normals() && !mat.maps.bumped()) return sp.ng;
    const vec3 ns = scene.has_shading_normals() ? shading_normal(scene, hit, sp.ng) : sp.ng;
    auto faces_wo = [&](const vec3& n) { return glm::dot(n, wo_world) * glm::dot(sp.ng, wo_world) > 0.0f; };
    if (mat.maps.bumped()) {
      const vec3 nb = bumped_normal(scene, hit.prim, hit.u, hit.v, mat, sp.ng, ns);
      if (faces_wo(nb)) return nb;
    }
    return faces_wo(ns) ? ns : sp.ng;
  }
  static bool black(const Material& mat) {
    return mat.kind == MaterialKind::lambert && mat.kd == vec3(0.0f) && !mat.maps.kd.present();
  }
  bool has_non_delta_lobe() const { return pv::has_non_delta_lobe(m); }
  bool crosses(const vec3& wi_world) const { return glm::dot(ng, wi_world) * cos_o < 0.0f; }
  vec3 mirrored(const vec3& w) const { return w - 2.0f * glm::dot(w, ng) * ng; }
  // Whether the shading frame puts w on the side ng puts it on.
  bool agrees(const vec3& w_world, const vec3& w_local) const { return (wo.z * w_local.z < 0.0f) == crosses(w_world); }

  [[gnu::always_inline]] VertexEval eval(const vec3& wi_world) const {
    VertexEval e;
    const vec3 wi = frame.to_local(wi_world);
    if (agrees(wi_world, wi)) {
      const vec3 f = eval_bsdf(m, wo, wi);
      if (f != vec3(0.0f)) e = {f * std::abs(wi.z), pdf_bsdf(m, wo, wi)};
    }
    if (folded) {  // the part of the lobe folded onto wi from its mirror image
      const vec3 wr_world = mirrored(wi_world), wr = frame.to_local(wr_world);
      if (!agrees(wr_world, wr)) {
        const vec3 f = eval_bsdf(m, wo, wr);
        if (f != vec3(0.0f)) {
          e.f_cos += f * std::abs(wr.z);
          e.pdf += pdf_bsdf(m, wo, wr);
        }
      }
    }
    return e;
  }
  static constexpr bool kChoosesLobe = true;
  std::optional<VertexSample> sample(float u_lobe, vec2 u) const {
    const auto bs = sample_bsdf(m, wo, u_lobe, u);
    if (!bs) return std::nullopt;
    vec3 wi = frame.to_world(bs->wi);
    const bool crosses_shading = wo.z * bs->wi.z < 0.0f;
    if (!folded) {
      if (crosses_shading != crosses(wi)) return std::nullopt;  // rounding at grazing angles
      return make_optional_aggregate<VertexSample>(wi, bs->weight, bs->pdf, bs->delta, crosses_shading);
    }
    if (crosses_shading != crosses(wi)) wi = mirrored(wi);
    if (bs->delta) return make_optional_aggregate<VertexSample>(wi, bs->weight, bs->pdf, true, crosses_shading);
    // The density of the folded direction has both branches: weight by the whole.
    const VertexEval e = eval(wi);
    if (!(e.pdf > 0.0f)) return std::nullopt;
    return make_optional_aggregate<VertexSample>(wi, e.f_cos / e.pdf, e.pdf, false, crosses_shading);
  }
};

// A light sample's contribution per unit throughput, f |cos| Le / pdf, with
// MIS weighted against the BSDF's density of the same direction.
[[gnu::always_inline]] inline vec3 light_contribution(LightSampling mode, const VertexEval& e, const vec3& radiance,
                                                      float pdf) {
  const float mis = mode == LightSampling::mis ? power_heuristic(pdf, e.pdf) : 1.0f;
  return e.f_cos * radiance * (mis / pdf);
}

// One light sample's share: the BSDF towards it, its MIS weight, the shadow
// ray. The shadow ray is made only for samples a lobe reaches, from the
// side of the surface wi leaves on: on_shadow(shadow_from, origin,
// contribution) makes it as shadow_from(origin), where it is kept, and the
// path adds beta * contribution (f * Le * cos / pdf * MIS weight) when the
// ray is unblocked (add_light_sample). The loop makes the ray where it keeps
// it: a ray made here and copied there would go through memory in pieces
// that the copy's loads straddle (failed store forwarding).
// Returns whether the ray was made.
template <class Vertex, class ShadowRay, class OnShadow>
[[gnu::always_inline]] inline bool shade_light_sample(const IntegratorContext& ctx, const SurfacePoint& sp,
                                                      const Vertex& v, const vec3& origin_wo, const vec3& wi,
                                                      const vec3& radiance, float pdf, ShadowRay&& shadow_from,
                                                      OnShadow&& on_shadow) {
  const VertexEval e = v.eval(wi);
  if (e.f_cos == vec3(0.0f)) return false;  // no lobe reaches the light
  on_shadow(shadow_from, v.crosses(wi) ? offset_ray_origin(sp, wi) : origin_wo,
            light_contribution(ctx.light_sampling, e, radiance, pdf));
  return true;
}

// Next-event estimation: one light point, one shadow ray. The light sample's
// pdf is already in solid angle (the G term's r^2 / cos_light lives there), so
// the estimate is f * Le * |cos_surface| / pdf_w. With MIS it is weighted
// against the chance that BSDF sampling finds the same direction. The shadow
// ray leaves from origin_wo when the light lies on wo's side, else (glass)
// from the other side. The shadow ray, if any, goes to on_shadow (the
// scalar loop traces it at once, inside this call; the batch loop queues it).
template <class Vertex, class OnShadow>
bool sample_direct(const IntegratorContext& ctx, const SurfacePoint& sp, const Vertex& v, const vec3& origin_wo,
                   float u_select, vec2 u_point, OnShadow&& on_shadow) {
  const LightSource source = choose_light_source(ctx, u_select);
  if (source.environment) {
    const auto es = ctx.environment->sample(source.u, u_point);
    if (!es) return false;
    return shade_light_sample(
        ctx, sp, v, origin_wo, es->wi, es->radiance, environment_light_pdf(ctx, es->pdf),
        [&](const vec3& origin) { return Ray{origin, es->wi, kInf}; }, on_shadow);
  }
  if (ctx.lights.empty()) return false;  // an environment and no emitter
  const LightSample ls = sample_light(ctx.lights, sp.p, source.u, u_point);
  if (!ls) return false;  // behind the emitter's face
  return shade_light_sample(
      ctx, sp, v, origin_wo, ls.wi, ls.radiance, emitter_light_pdf(ctx, ls.pdf),
      [&](const vec3& origin) { return spawn_ray_to(origin, ls.point); }, on_shadow);
}

// A ray that escaped after `bounce` reflections sees the environment. A
// constant one is not light-sampled, so it is always added; a map or the
// sky is a light like the emitters (found_emission).
template <class Instruments>
[[gnu::always_inline]] inline void shade_escape(const IntegratorContext& ctx, const PathLimits& lim,
                                                const PathState& st, const Ray& ray, int bounce,
                                                PathRadiance<Instruments>& out) {
  out.ended(&PathLengthStats::escaped, bounce);
  if (!length_counts(lim, bounce)) return;
  if (!ctx.environment) {
    out.add(bounce, st.beta * ctx.settings.environment);
    return;
  }
  if (const auto c = found_emission(
          lim.mode, st, [&] { return ctx.environment->eval(ray.d); },
          [&] { return environment_light_pdf(ctx, ctx.environment->pdf(ray.d)); }))
    out.add(bounce, *c);
}

// The path arrives at a hit after `bounce` reflections, the surface seen
// from wo at cosine cos_o (to ng): add its emission (emits_towards,
// found_emission), then return whether the path goes on to sample this
// vertex (not at the bounce cap, not on a black surface).
// (Its emission alone: the batch loop's hit lanes list the hits that need it.)
template <class Instruments>
[[gnu::always_inline]] inline void add_emission(const IntegratorContext& ctx, const PathLimits& lim,
                                                const PathState& st, const RayHit& hit, const Material& m,
                                                float cos_o, int bounce, PathRadiance<Instruments>& out) {
  if (emits_towards(m, cos_o) && length_counts(lim, bounce))
    if (const auto c = found_emission(
            lim.mode, st, [&] { return m.ke; },
            [&] { return emitter_light_pdf(ctx, pdf_light_hit(ctx.lights, m.ke, hit.t, cos_o)); }))
      out.add(bounce, *c);
}
template <class Vertex, class Instruments>
[[gnu::always_inline]] inline bool arrive(const IntegratorContext& ctx, const PathLimits& lim, const PathState& st,
                                          const RayHit& hit, const Material& m, float cos_o, int bounce,
                                          PathRadiance<Instruments>& out) {
  add_emission(ctx, lim, st, hit, m, cos_o, bounce, out);
  if (bounce >= lim.max_bounces) {
    out.ended(&PathLengthStats::capped, bounce);
    return false;
  }
  if (Vertex::black(m)) {  // nothing more can arrive
    out.ended(&PathLengthStats::absorbed, bounce);
    return false;
  }
  return true;
}

// The path leaves its vertex by the BSDF sample bs: update the throughput,
// play Russian roulette (roulette_plays), and make `ray` its next ray, from
// `origin` (offset to the side bs.wi leaves on), if it is traced
// (traces_next_ray). Returns whether it goes on. The roulette's outcome is
// a coin toss no branch predictor can learn, so nothing branches on it
// here: the throughput and (unless the path ends at the untraced last ray)
// `ray` are written whatever the result (a stopped path's are not read
// again), and the batch loop keeps the path by adding the result to its
// count. The scalar loop's Sobol sampler then makes a stopped path's next
// numbers ahead in vain, which costs less than the branch would.
template <class Instruments, class Sampler>
[[gnu::always_inline]] inline bool leave(const PathLimits& lim, PathState& st, Ray& ray, const VertexSample& bs,
                                         const vec3& origin, int bounce, Sampler& sampler,
                                         PathRadiance<Instruments>& out) {
  st.beta *= bs.weight;
  st.prev_pdf = bs.pdf;
  st.prev_delta = bs.delta;
  bool goes_on = true;
  if (roulette_plays(lim, bounce)) {
    goes_on = roulette_survives(sampler.get_1d(sample_layout::roulette(bounce)), lim.rr_alpha);
    if constexpr (Instruments::kCounts)
      if (!goes_on) out.ended(&PathLengthStats::roulette, bounce);
    st.beta = roulette_beta(st.beta, lim.rr_alpha);
  }
  // A ray not traced ends the path at the cap, counted alive and capped at
  // that length as if it had hit a surface (it may have escaped).
  if (!traces_next_ray(lim, bs.delta, bounce)) {
    if constexpr (Instruments::kCounts)
      if (goes_on) {
        out.alive(bounce + 1);
        out.ended(&PathLengthStats::capped, bounce + 1);
      }
    return false;
  }
  ray = Ray{origin, bs.wi, kInf};
  sampler.prepare(sample_layout::light_point(bounce + 1));  // the next vertex's numbers, ahead
  return goes_on;
}

// The path at the hit of `ray` after `bounce` reflections: arrive (emission),
// sample a light (its shadow ray goes to on_shadow, as in
// shade_light_sample, called while st.beta is the throughput at this
// vertex, which traces it now or later and calls add_light_sample), sample
// the BSDF, leave. Returns whether the path goes on, `ray` then being its
// next ray. Inlined into each loop, so that the scalar loop runs as one
// function.
template <class Vertex, class Instruments, class Sampler, class OnShadow>
[[gnu::always_inline]] inline bool shade_hit(const IntegratorContext& ctx, const PathLimits& lim, PathState& st,
                                             Ray& ray, const RayHit& hit, int bounce, Sampler& sampler,
                                             PathRadiance<Instruments>& out, OnShadow&& on_shadow) {
  const SurfacePoint sp = surface_point(ctx.scene, hit);
  const Material& m = ctx.scene.material_of(hit.prim);
  const vec3 wo_world = -ray.d;
  const float cos_o = glm::dot(sp.ng, wo_world);
  if (!arrive<Vertex>(ctx, lim, st, hit, m, cos_o, bounce, out)) return false;

  // Reflection leaves on wo's side: the shadow ray and the next ray share
  // one offset origin there.
  const Vertex v(ctx.scene, hit, m, sp, wo_world, cos_o);
  const vec3 origin_wo = offset_ray_origin(sp, wo_world);

  // The vertex's numbers; then sample a light, unless every lobe here is a
  // delta: a path of length bounce + 1. A sample with no shadow ray adds
  // the zero a blocked one adds.
  const bool light = lim.mode != LightSampling::bsdf && v.has_non_delta_lobe();
  const VertexNumbers u = draw_vertex_numbers(sampler, light, Vertex::kChoosesLobe, bounce);
  if (light && length_counts(lim, bounce + 1) &&
      !sample_direct(ctx, sp, v, origin_wo, u.u_select, u.u_point, on_shadow))
    out.add(bounce + 1, zero_light_sample(st.beta));

  // Sample the BSDF and leave.
  const auto bs = v.sample(u.u_lobe, u.u_direction);
  if (!bs) {
    out.ended(&PathLengthStats::absorbed, bounce);
    return false;
  }
  return leave(lim, st, ray, *bs, bs->crosses ? offset_ray_origin(sp, bs->wi) : origin_wo, bounce, sampler, out);
}

// Which vertex model a scene takes: all-Lambertian, flat-shaded, untextured
// scenes skip the material dispatch.
inline bool uses_lambert_vertex(const Scene& scene) {
  return scene.features.only_lambert && !scene.features.textured && !scene.has_shading_normals();
}

}  // namespace pv::path
