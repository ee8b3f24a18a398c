#include "integrator/bdpt.h"

#include "integrator/path_vertex.h"

#include <cmath>

namespace pv {

namespace {

using namespace path;

// One surface vertex of a subpath. `bsdf` is built for wo = w_prev, the
// direction towards the vertex before it on its own subpath: for a camera
// vertex that is the radiance BSDF the path tracer uses; for a light vertex
// it gives the density with which the light subpath left it (its eval's
// pdf), while its radiance value, seen from the camera side, needs a
// vertex built for that side (at_vertex).
struct SubpathVertex {
  SurfacePoint sp;
  RayHit hit;
  const Material* mat;
  GeneralVertex bsdf;
  vec3 w_prev;       // unit, towards the previous vertex
  float dist_prev;   // distance to it
  vec3 beta;         // camera: the path tracer's throughput on arrival; light: pbrt's (Le cos / pdf ...)
  float pdf_fwd;     // area density of reaching this vertex along its own subpath
  float pdf_rev = 0.0f;  // area density of reaching it from the next vertex (the other direction)
  bool delta = false;    // left by a delta lobe
  bool connectable;      // has a non-delta lobe and is not black: strategies may join here
  float u_select = 0.0f;  // camera vertices: the numbers of the s = 1 light sample
  vec2 u_point{0.0f};
  SubpathVertex(const IntegratorContext& ctx, const RayHit& h, const SurfacePoint& p, const Material& m,
                const vec3& wo, float t, const vec3& b, float pdf)
      : sp(p), hit(h), mat(&m), bsdf(ctx.scene, h, m, p, wo, glm::dot(p.ng, wo)), w_prev(wo), dist_prev(t),
        beta(b), pdf_fwd(pdf), connectable(!GeneralVertex::black(m) && bsdf.has_non_delta_lobe()) {}
  // The BSDF at this vertex seen from direction wo (world).
  GeneralVertex at_vertex(const IntegratorContext& ctx, const vec3& wo) const {
    return GeneralVertex(ctx.scene, hit, *mat, sp, wo, glm::dot(sp.ng, wo));
  }
};

// The light subpath's start: a point on an emitter, chosen as a light sample
// chooses it (by power, then uniformly by area).
struct LightStart {
  SurfacePoint sp;
  vec3 le;
  float pdf_area = 0.0f;  // of the point: choice x 1 / area
  float pdf_rev = 0.0f;   // area density of a camera subpath reaching it from y_1
};

// A solid-angle density at `from` towards a point at distance dist whose
// geometric normal makes cosine cos_to with the direction: per unit area there.
inline float to_area(float pdf_w, float cos_to, float dist) { return pdf_w * std::abs(cos_to) / (dist * dist); }

// Emission is Lambertian (cosine-weighted on the emitting side).
inline float emission_pdf(float cos_e) { return cos_e > 0.0f ? cos_e * kInvPi : 0.0f; }

// The full path of strategy (s, t) as bdpt_mis_weight reads it, from the
// subpaths' stored densities, with the four that the join itself decides
// (those of the vertices at and next to the join) given.
struct StrategyPath {
  int n, s;
  const LightStart* y0;
  const SubpathVertex* ys;  // ys[k] = y_{k+1}
  const SubpathVertex* zs;  // zs[j] = z_{j+1}
  float light0 = 0.0f;      // density of x_0 as a light point (s >= 1)
  float light_s = 0.0f, light_s1 = 0.0f;     // from_light of x_s, x_{s+1}
  float camera_s1 = 0.0f, camera_s2 = 0.0f;  // from_camera of x_{s-1}, x_{s-2}
  int size() const { return n; }
  const SubpathVertex& y(int i) const { return ys[i - 1]; }  // x_i = y_i, 0 < i < s
  const SubpathVertex& z(int i) const { return zs[n - 2 - i]; }  // x_i = z_{n-1-i}, i >= s
  float light(int i) const {
    if (i == s) return light_s;
    if (i == s + 1) return light_s1;
    if (i < s) return i == 0 ? light0 : y(i).pdf_fwd;
    return z(i).pdf_rev;
  }
  float camera(int i) const {
    if (i == s - 1) return camera_s1;
    if (i == s - 2) return camera_s2;
    if (i < s) return i == 0 ? y0->pdf_rev : y(i).pdf_rev;
    return z(i).pdf_fwd;
  }
  bool is_delta(int i) const { return i < s ? (i > 0 && y(i).delta) : z(i).delta; }
};

BdptPathDensities densities_of(const StrategyPath& v) {
  BdptPathDensities d;
  for (int i = 0; i < v.size(); ++i) {
    const bool read = i <= v.size() - 3;  // the camera's first two vertices are not read
    d.from_light.push_back(read ? v.light(i) : 0.0f);
    d.from_camera.push_back(read ? v.camera(i) : 0.0f);
    d.delta.push_back(read ? char(v.is_delta(i)) : char(0));
  }
  return d;
}

float strategy_weight(const StrategyPath& p, const BdptHooks* hooks) {
  const float w = bdpt_mis_weight(p, p.s);
  if (!hooks) return w;
  if (hooks->on_strategy) hooks->on_strategy(densities_of(p), p.s);
  return p.s == hooks->scaled_strategy ? w * hooks->weight_scale : w;
}

// The subpaths' storage, kept per thread so that a sample allocates nothing.
struct Subpaths {
  std::vector<SubpathVertex> camera, light;
};
Subpaths& scratch() {
  thread_local Subpaths s;
  return s;
}

template <class Instruments, class Sampler>
PathSample bdpt_sample(const IntegratorContext& ctx, Ray ray, std::optional<RayHit> hit, Sampler& sampler,
                       const Instruments& instruments, const BdptHooks* hooks) {
  const PathLimits lim(ctx);
  PathRadiance<Instruments> out{vec3(0.0f), instruments.tally(0)};
  PathSample counts;
  Subpaths& paths = scratch();
  std::vector<SubpathVertex>& cam = paths.camera;
  std::vector<SubpathVertex>& lit = paths.light;
  cam.clear();
  lit.clear();
  const auto counts_at = [&](int k) { return length_counts(lim, k) && k <= lim.max_bounces; };
  const auto shadow = [&](const Ray& r) {
    ++counts.shadow_rays;
    instruments.record(r, true);
    return !ctx.embree.occluded(r);
  };

  // ---- the camera subpath: the path tracer's walk, its vertices kept ----
  // It starts with the camera's ray (Camera::ray: from a point on the lens
  // when the camera has an aperture).
  PathState st;
  for (int bounce = 0;; ++bounce) {
    out.alive(bounce);
    ++counts.extension_rays;
    instruments.record(ray, false);
    if (bounce > 0) hit = ctx.embree.intersect(ray);
    if (!hit) {
      // A constant environment is no light: only this strategy finds it.
      shade_escape(ctx, lim, st, ray, bounce, out);
      break;
    }
    const SurfacePoint sp = surface_point(ctx.scene, *hit);
    const Material& m = ctx.scene.material_of(hit->prim);
    const vec3 wo = -ray.d;
    const float cos_o = glm::dot(sp.ng, wo);
    const float pdf_fwd = bounce == 0 || st.prev_delta ? 0.0f : to_area(st.prev_pdf, cos_o, hit->t);
    cam.emplace_back(ctx, *hit, sp, m, wo, hit->t, st.beta, pdf_fwd);
    SubpathVertex& z = cam.back();

    // s = 0: the camera subpath found an emitter, z = x_0 of a path of
    // bounce + 2 vertices.
    if (emits_towards(m, cos_o) && length_counts(lim, bounce)) {
      float weight = 1.0f;
      if (bounce > 0) {
        StrategyPath p{bounce + 2, 0, nullptr, nullptr, cam.data()};
        p.light_s = emitter_light_pdf(ctx, ctx.lights.pdf_area(m.ke));
        p.light_s1 = to_area(emission_pdf(cos_o), glm::dot(cam[size_t(bounce) - 1].sp.ng, ray.d), hit->t);
        weight = strategy_weight(p, hooks);
      }
      out.add(bounce, st.beta * m.ke * weight);
    }
    if (bounce >= lim.max_bounces) {
      out.ended(&PathLengthStats::capped, bounce);
      break;
    }
    if (GeneralVertex::black(m)) {
      out.ended(&PathLengthStats::absorbed, bounce);
      break;
    }
    const VertexNumbers u = draw_vertex_numbers(sampler, z.bsdf.has_non_delta_lobe(), true, bounce);
    z.u_select = u.u_select;
    z.u_point = u.u_point;
    const auto bs = z.bsdf.sample(u.u_lobe, u.u_direction);
    if (!bs) {
      out.ended(&PathLengthStats::absorbed, bounce);
      break;
    }
    z.delta = bs->delta;
    if (bounce > 0) {
      SubpathVertex& prev = cam[size_t(bounce) - 1];
      prev.pdf_rev = bs->delta ? 0.0f
                               : to_area(z.at_vertex(ctx, bs->wi).eval(wo).pdf, glm::dot(prev.sp.ng, wo), hit->t);
    }
    if (!leave(lim, st, ray, *bs, offset_ray_origin(sp, bs->wi), bounce, sampler, out)) break;
  }
  if (cam.empty() || ctx.lights.empty()) {
    counts.radiance = out.radiance;
    return counts;
  }

  // ---- s = 1: a light sample at every camera vertex, as NEE takes it ----
  for (size_t j = 0; j < cam.size(); ++j) {
    const SubpathVertex& z = cam[j];
    const int t = int(j) + 2, k = t - 1;  // k = s + t - 2 reflections
    if (!counts_at(k)) continue;
    if (!z.connectable) continue;
    const LightSample ls = sample_light(ctx.lights, z.sp.p, z.u_select, z.u_point);
    if (!ls) continue;
    const VertexEval e = z.bsdf.eval(ls.wi);
    if (e.f_cos == vec3(0.0f)) continue;
    const float pdf_w = emitter_light_pdf(ctx, ls.pdf);
    const float cos_l = glm::dot(ls.point.ng, -ls.wi);
    StrategyPath p{t + 1, 1, nullptr, nullptr, cam.data()};
    p.light0 = pdf_w * cos_l / (ls.distance * ls.distance);
    p.camera_s1 = to_area(e.pdf, cos_l, ls.distance);
    p.light_s = to_area(emission_pdf(cos_l), glm::dot(z.sp.ng, ls.wi), ls.distance);
    if (j > 0)
      p.light_s1 =
          to_area(z.at_vertex(ctx, ls.wi).eval(z.w_prev).pdf, glm::dot(cam[j - 1].sp.ng, z.w_prev), z.dist_prev);
    const vec3 c = z.beta * e.f_cos * ls.radiance * (strategy_weight(p, hooks) / pdf_w);
    if (c == vec3(0.0f)) continue;
    if (shadow(spawn_ray_to(offset_ray_origin(z.sp, ls.wi), ls.point))) out.add(k, c);
  }

  // ---- the light subpath: y_0 on an emitter, then a random walk ----
  // Strategies s >= 2 read y_0 .. y_{s-1} with s <= max_bounces (t >= 2).
  const int light_vertices = std::min(lim.max_bounces, kHardBounceCap);
  if (light_vertices < 2) {
    counts.radiance = out.radiance;
    return counts;
  }
  LightStart y0;
  {
    const float u_select = sampler.get_1d(sample_layout::light_subpath(sample_layout::light_choice(0)));
    const vec2 u_point = sampler.get_2d(sample_layout::light_subpath(sample_layout::light_point(0)));
    const vec2 u_dir = sampler.get_2d(sample_layout::light_subpath(sample_layout::bsdf_direction(0)));
    const LightTriangle& l = ctx.lights.records[choose_light(ctx.lights, u_select)];
    y0 = LightStart{SurfacePoint{point_on_light(l, u_point), l.n, l.p_error}, l.radiance,
                    emitter_light_pdf(ctx, l.pdf_area)};
    const vec3 local = sample_cosine_hemisphere(u_dir);
    const float pdf_dir = emission_pdf(local.z);
    if (pdf_dir > 0.0f && y0.pdf_area > 0.0f) {
      ray = spawn_ray(y0.sp, Frame::from_normal(l.n).to_world(local));
      vec3 beta = y0.le * (local.z / (y0.pdf_area * pdf_dir));
      float prev_pdf = pdf_dir;
      bool prev_delta = false;
      // y_j, reached after j - 1 reflections of light, takes bounce j's numbers.
      for (int j = 1; j < light_vertices; ++j) {
        ++counts.extension_rays;
        instruments.record(ray, false);
        const auto h = ctx.embree.intersect(ray);
        if (!h) break;
        const SurfacePoint sp = surface_point(ctx.scene, *h);
        const Material& m = ctx.scene.material_of(h->prim);
        const vec3 w_prev = -ray.d;
        const float cos_in = glm::dot(sp.ng, w_prev);
        if (GeneralVertex::black(m) || cos_in == 0.0f) break;
        lit.emplace_back(ctx, *h, sp, m, w_prev, h->t, beta, prev_delta ? 0.0f : to_area(prev_pdf, cos_in, h->t));
        SubpathVertex& y = lit.back();
        if (j + 1 >= light_vertices) break;
        const float u_lobe = sampler.get_1d(sample_layout::light_subpath(sample_layout::bsdf_lobe(j)));
        const vec2 u = sampler.get_2d(sample_layout::light_subpath(sample_layout::bsdf_direction(j)));
        const auto bs = y.bsdf.sample(u_lobe, u);
        if (!bs) break;
        const vec3 w_next = bs->wi;
        const float cos_next = glm::dot(sp.ng, w_next);
        // The step's factor, in the camera side's terms: the radiance BSDF
        // from w_next with its shading cosine towards w_prev, over the
        // density of w_next, times |cos_g(w_next)| / |cos_g(w_prev)|: with
        // the geometric cosines of the two edges this is Veach's adjoint
        // BSDF with the shading-normal correction (pbrt-v3's
        // CorrectShadingNormal), so light and camera vertices weigh a path
        // alike.
        vec3 factor;
        float pdf_rev_prev = 0.0f;
        if (bs->delta) {
          // Light is not compressed by a refraction as radiance is: a delta
          // refraction carries its tint alone (the sample's weight carries
          // radiance's 1 / eta'^2); reflections are symmetric.
          const vec3 w = bs->crosses && y.bsdf.m.kind == MaterialKind::dielectric ? y.bsdf.m.tint : bs->weight;
          const float ns_prev = std::abs(glm::dot(y.bsdf.frame.n, w_prev)),
                      ns_next = std::abs(glm::dot(y.bsdf.frame.n, w_next));
          if (!(ns_next > 0.0f)) break;
          factor = w * (ns_prev * std::abs(cos_next) / (ns_next * std::abs(cos_in)));
        } else {
          const VertexEval back = y.at_vertex(ctx, w_next).eval(w_prev);
          factor = back.f_cos * (std::abs(cos_next) / (std::abs(cos_in) * bs->pdf));
          const vec3 prev_ng = j == 1 ? y0.sp.ng : lit[size_t(j) - 2].sp.ng;
          pdf_rev_prev = to_area(back.pdf, glm::dot(prev_ng, w_prev), h->t);
        }
        (j == 1 ? y0.pdf_rev : lit[size_t(j) - 2].pdf_rev) = pdf_rev_prev;
        y.delta = bs->delta;
        beta *= factor;
        prev_pdf = bs->pdf;
        prev_delta = bs->delta;
        if (!is_finite(beta) || beta == vec3(0.0f)) break;
        if (roulette_plays(lim, j - 1)) {
          const bool goes_on = roulette_survives(
              sampler.get_1d(sample_layout::light_subpath(sample_layout::roulette(j))), lim.rr_alpha);
          if (!goes_on) break;
          beta = roulette_beta(beta, lim.rr_alpha);
        }
        ray = Ray{offset_ray_origin(sp, w_next), w_next, kInf};
      }
    }
  }

  // ---- s >= 2: light vertex y_{s-1} joined to camera vertex z_{t-1} ----
  for (size_t j = 0; j < cam.size(); ++j) {
    const SubpathVertex& z = cam[j];
    if (!z.connectable) continue;
    const int t = int(j) + 2;
    for (size_t i = 0; i < lit.size(); ++i) {
      const int s = int(i) + 2, k = s + t - 2;
      if (k > lim.max_bounces) break;
      if (!length_counts(lim, k)) continue;
      const SubpathVertex& y = lit[i];
      if (!y.connectable) continue;
      const vec3 d = y.sp.p - z.sp.p;
      const float dist2 = glm::dot(d, d);
      if (!(dist2 > 0.0f)) continue;
      const float dist = std::sqrt(dist2);
      const vec3 w = d / dist;  // from z to y
      const VertexEval ez = z.bsdf.eval(w);
      if (ez.f_cos == vec3(0.0f)) continue;
      const VertexEval ey = y.at_vertex(ctx, -w).eval(y.w_prev);
      if (ey.f_cos == vec3(0.0f)) continue;
      const float cos_y = glm::dot(y.sp.ng, w), cos_z = glm::dot(z.sp.ng, w);
      StrategyPath p{s + t, s, &y0, lit.data(), cam.data()};
      p.light0 = y0.pdf_area;
      p.camera_s1 = to_area(ez.pdf, cos_y, dist);
      const vec3 prev_ng = i == 0 ? y0.sp.ng : lit[i - 1].sp.ng;
      p.camera_s2 = to_area(ey.pdf, glm::dot(prev_ng, y.w_prev), y.dist_prev);
      p.light_s = to_area(y.bsdf.eval(-w).pdf, cos_z, dist);
      if (j > 0)
        p.light_s1 = to_area(z.at_vertex(ctx, w).eval(z.w_prev).pdf, glm::dot(cam[j - 1].sp.ng, z.w_prev), z.dist_prev);
      // y's radiance term over its light-side geometric cosine (pbrt's beta
      // convention), the geometric cosine of the join at y over dist^2, z's term.
      const vec3 c = y.beta * ey.f_cos * z.beta * ez.f_cos *
                     (std::abs(cos_y) / (std::abs(glm::dot(y.sp.ng, y.w_prev)) * dist2) * strategy_weight(p, hooks));
      if (c == vec3(0.0f)) continue;
      if (shadow(spawn_ray_to(z.sp, y.sp))) out.add(k, c);
    }
  }
  counts.radiance = out.radiance;
  return counts;
}

}  // namespace

template <class Sampler>
PathSample trace_bdpt(const IntegratorContext& ctx, const Ray& ray, std::optional<RayHit> hit, Sampler& sampler,
                      const PathInstruments& instruments, const BdptHooks* hooks) {
  if (instruments.any()) return bdpt_sample(ctx, ray, hit, sampler, Instrumented(instruments), hooks);
  return bdpt_sample(ctx, ray, hit, sampler, Uninstrumented(instruments), hooks);
}
template PathSample trace_bdpt(const IntegratorContext&, const Ray&, std::optional<RayHit>, IndependentSampler&,
                               const PathInstruments&, const BdptHooks*);
template PathSample trace_bdpt(const IntegratorContext&, const Ray&, std::optional<RayHit>, SobolSampler&,
                               const PathInstruments&, const BdptHooks*);

}  // namespace pv
