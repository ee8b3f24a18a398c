// The BSDF of a Material as free functions: eval_bsdf / pdf_bsdf /
// sample_bsdf, dispatched on Material::kind. Directions are unit vectors in
// the local frame of the surface, z along its geometric normal (the outside,
// for glass). Reflectors (Lambert, conductor, plastic) are two-sided: they
// reflect on whichever side wo lies. eval and pdf cover the non-delta lobes
// only; a delta lobe (mirror, smooth glass, smooth coat) is reached only by
// sampling, and its sample is flagged.
//
// Radiance is carried across a refraction with the factor 1 / eta'^2 (eta' =
// index ratio crossed, Veach's thesis 5.2): radiance in glass is eta^2 times
// that outside. A path that enters a closed object also leaves it, so the two
// factors cancel for closed objects in air.
#pragma once

#include "materials/material.h"
#include "materials/microfacet.h"
#include "sampling/sampling.h"

#include <algorithm>
#include <optional>

namespace pv {

struct BsdfSample {
  vec3 wi;      // local sampled direction
  vec3 weight;  // f |cos theta_i| / pdf: what the path throughput is multiplied by
  float pdf;    // solid-angle density of wi; for a delta lobe, the probability of having chosen it
  bool delta;   // wi came from a delta lobe: no light sample could have found it
};
// Samples are returned as make_optional_aggregate<BsdfSample>(members...), built in
// place: a braced BsdfSample{...} is a temporary that the optional copies in
// 16-byte blocks across members just stored one by one, and the path loop's
// reads of them then wait for those stores to drain (store forwarding
// fails). VertexSample and EnvironmentSample are returned the same way, and
// LightSample, for the same reason, is no optional at all (lights.h): the
// path loop reads these results at every bounce.

// ---- the lobes -----------------------------------------------------------------

namespace bsdf_detail {

inline bool same_side(const vec3& a, const vec3& b) { return a.z * b.z > 0.0f; }
// Reflectors are two-sided: mirror z so that wo lies above.
inline vec3 upper(const vec3& w, float side) { return vec3(w.x, w.y, side * w.z); }

// GGX reflection f for wo, wi above the surface; f0: Schlick reflectance.
// Zero where the half vector faces away from wo, as in pdf_ggx_reflection:
// for nearly mirrored grazing pairs wo + wi cancels in float and the sign of
// wo . wm is noise; f must be zero where the pdf is.
inline vec3 eval_ggx_reflection(const vec3& f0, float alpha, const vec3& wo, const vec3& wi) {
  vec3 wm = wo + wi;
  const float len2 = glm::dot(wm, wm);
  if (!(len2 > 0.0f)) return vec3(0.0f);
  wm /= std::sqrt(len2);
  const float cos_om = glm::dot(wo, wm);
  if (!(cos_om > 0.0f)) return vec3(0.0f);
  const vec3 f = fresnel_schlick(f0, cos_om);
  return f * (ggx_d(wm, alpha) * ggx_g2(wo, wi, alpha) / (4.0f * wo.z * wi.z));
}
// Density of GGX reflection sampled through visible normals.
inline float pdf_ggx_reflection(float alpha, const vec3& wo, const vec3& wi) {
  vec3 wm = wo + wi;
  const float len2 = glm::dot(wm, wm);
  if (!(len2 > 0.0f)) return 0.0f;
  wm /= std::sqrt(len2);
  const float cos_om = glm::dot(wo, wm);
  if (!(cos_om > 0.0f)) return 0.0f;
  return pdf_ggx_visible_normal(wo, wm, alpha) / (4.0f * cos_om);
}

// The plastic base must never add energy: the coat albedo is taken above
// the tabulated one by more than the table's quadrature error (below 5e-4
// against a 2000 x 2000 grid for alpha in [0.1, 1]), at the cost of at most
// that much of the base.
inline constexpr float kCoatAlbedoMargin = 0.001f;

// Plastic coat albedo E(mu) per channel: Schlick's exactly for a smooth
// coat, else E = ks a(mu) + b(mu) interpolated from the coat's moments.
inline vec3 coat_albedo(const BsdfParams& m, float mu) {
  if (!m.coat) return fresnel_schlick(m.ks, mu);
  // Nodes at mu = (i / (n - 1))^2; linear in mu between them.
  mu = std::clamp(mu, 0.0f, 1.0f);
  const int i = std::min(int(std::sqrt(mu) * float(kCoatTableSize - 1)), kCoatTableSize - 2);
  const float s0 = float(i) / float(kCoatTableSize - 1), s1 = float(i + 1) / float(kCoatTableSize - 1);
  const float t = std::clamp((mu - s0 * s0) / (s1 * s1 - s0 * s0), 0.0f, 1.0f);
  const float a = (1.0f - t) * m.coat->a[size_t(i)] + t * m.coat->a[size_t(i) + 1];
  const float b = (1.0f - t) * m.coat->b[size_t(i)] + t * m.coat->b[size_t(i) + 1];
  return glm::min(vec3(1.0f), m.ks * a + vec3(b + kCoatAlbedoMargin));
}
// 1 - E_avg, E_avg = 2 integral E(mu) mu dmu: for Schlick's F that is
// ks + (1 - ks) / 21 (2 integral (1 - mu)^5 mu dmu = 1 / 21).
inline vec3 coat_one_minus_average(const BsdfParams& m) {
  if (!m.coat) return (vec3(1.0f) - m.ks) * (20.0f / 21.0f);
  return glm::max(vec3(0.0f), vec3(1.0f - kCoatAlbedoMargin - m.coat->b_average) - m.ks * m.coat->a_average);
}
// Plastic: probability of sampling the coat, the coat's share of the albedo at wo.
inline float coat_probability(const BsdfParams& m, const vec3& e_o) {
  const float spec = luminance(e_o), diff = luminance(m.kd * (vec3(1.0f) - e_o));
  return spec + diff > 0.0f ? spec / (spec + diff) : 0.5f;
}
// Plastic diffuse base, coupled to the coat (Kelemen and Szirmay-Kalos 2001):
// kd (1 - E(mu_o)) (1 - E(mu_i)) / (pi (1 - E_avg)) reflects exactly
// kd (1 - E(mu_o)) of the light, so coat + base is at most 1 and reciprocal.
inline vec3 eval_plastic_base(const BsdfParams& m, const vec3& e_o, const vec3& e_i) {
  const vec3 one_minus_average = coat_one_minus_average(m);
  vec3 f(0.0f);
  for (int c = 0; c < 3; ++c)
    if (one_minus_average[c] > 1e-6f)  // no base left under a coat that reflects everything
      f[c] = m.kd[c] * (1.0f - e_o[c]) * (1.0f - e_i[c]) / (kPi * one_minus_average[c]);
  return f;
}

// Rough dielectric (Walter et al. 2007, as pbrt-v4's DielectricBxDF): the
// generalised half vector of (wo, wi), facing up, or nothing where no
// microfacet can connect the pair.
struct DielectricHalf {
  vec3 wm;
  float etap;  // 1 for reflection, else the index ratio crossed
  bool reflect;
};
inline std::optional<DielectricHalf> dielectric_half(float eta, const vec3& wo, const vec3& wi) {
  const float cos_o = wo.z, cos_i = wi.z;
  if (cos_o == 0.0f || cos_i == 0.0f) return std::nullopt;
  const bool reflect = cos_o * cos_i > 0.0f;
  const float etap = reflect ? 1.0f : (cos_o > 0.0f ? eta : 1.0f / eta);
  vec3 wm = wi * etap + wo;
  const float len2 = glm::dot(wm, wm);
  if (!(len2 > 0.0f)) return std::nullopt;
  wm /= std::sqrt(len2);
  if (wm.z < 0.0f) wm = -wm;
  // Microfacets seen from behind cannot connect the pair.
  if (glm::dot(wm, wi) * cos_i < 0.0f || glm::dot(wm, wo) * cos_o < 0.0f) return std::nullopt;
  return DielectricHalf{wm, etap, reflect};
}

// Smooth dielectrics are sampled as delta lobes; so is an index-matched
// interface (eta 1), where light passes straight through.
inline bool dielectric_is_delta(const BsdfParams& m) { return effectively_smooth(m.alpha) || m.eta == 1.0f; }

}  // namespace bsdf_detail

// Whether the material has any non-delta lobe: a light sample is useless
// where it has none.
inline bool has_non_delta_lobe(const BsdfParams& m) {
  switch (m.kind) {
    case MaterialKind::lambert: return true;
    case MaterialKind::conductor: return !effectively_smooth(m.alpha);
    case MaterialKind::dielectric: return !bsdf_detail::dielectric_is_delta(m);
    case MaterialKind::plastic: return true;
  }
  return true;
}

// ---- Lambert ---------------------------------------------------------------------

inline vec3 eval_lambert(const BsdfParams& m, const vec3& wo, const vec3& wi) {
  return bsdf_detail::same_side(wo, wi) ? m.kd * kInvPi : vec3(0.0f);
}
inline float pdf_lambert(const vec3& wo, const vec3& wi) {
  return bsdf_detail::same_side(wo, wi) ? std::abs(wi.z) * kInvPi : 0.0f;
}
// Cosine-weighted on wo's side; the weight f cos / pdf is exactly kd.
inline std::optional<BsdfSample> sample_lambert(const BsdfParams& m, const vec3& wo, vec2 u) {
  if (wo.z == 0.0f) return std::nullopt;
  vec3 wi = sample_cosine_hemisphere(u);
  const float pdf = pdf_cosine_hemisphere(wi.z);
  if (!(pdf > 0.0f)) return std::nullopt;
  if (wo.z < 0.0f) wi.z = -wi.z;
  return make_optional_aggregate<BsdfSample>(wi, m.kd, pdf, false);
}

// ---- every kind --------------------------------------------------------------------

// f(wo, wi) of the non-delta lobes.
inline vec3 eval_bsdf(const BsdfParams& m, const vec3& wo, const vec3& wi) {
  using namespace bsdf_detail;
  switch (m.kind) {
    case MaterialKind::lambert: return eval_lambert(m, wo, wi);
    case MaterialKind::conductor: {
      if (effectively_smooth(m.alpha) || !same_side(wo, wi)) return vec3(0.0f);
      const float side = wo.z < 0.0f ? -1.0f : 1.0f;
      return eval_ggx_reflection(m.ks, m.alpha, upper(wo, side), upper(wi, side));
    }
    case MaterialKind::plastic: {
      if (!same_side(wo, wi)) return vec3(0.0f);
      const float side = wo.z < 0.0f ? -1.0f : 1.0f;
      const vec3 o = upper(wo, side), i = upper(wi, side);
      const vec3 base = eval_plastic_base(m, coat_albedo(m, o.z), coat_albedo(m, i.z));
      if (effectively_smooth(m.alpha)) return base;
      return base + eval_ggx_reflection(m.ks, m.alpha, o, i);
    }
    case MaterialKind::dielectric: {
      if (dielectric_is_delta(m)) return vec3(0.0f);
      const auto h = dielectric_half(m.eta, wo, wi);
      if (!h) return vec3(0.0f);
      const float d = ggx_d(h->wm, m.alpha), g = ggx_g2(wo, wi, m.alpha);
      const float fr = fresnel_dielectric(glm::dot(wo, h->wm), m.eta);
      if (h->reflect) return vec3(d * g * fr / std::abs(4.0f * wo.z * wi.z));
      const float cos_im = glm::dot(wi, h->wm), cos_om = glm::dot(wo, h->wm);
      const float denom = (cos_im + cos_om / h->etap) * (cos_im + cos_om / h->etap) * wi.z * wo.z;
      const float ft = d * (1.0f - fr) * g * std::abs(cos_im * cos_om / denom) / (h->etap * h->etap);
      return std::isfinite(ft) ? m.tint * ft : vec3(0.0f);
    }
  }
  return vec3(0.0f);
}

// Solid-angle density with which sample_bsdf produces wi through a non-delta lobe.
inline float pdf_bsdf(const BsdfParams& m, const vec3& wo, const vec3& wi) {
  using namespace bsdf_detail;
  switch (m.kind) {
    case MaterialKind::lambert: return pdf_lambert(wo, wi);
    case MaterialKind::conductor: {
      if (effectively_smooth(m.alpha) || !same_side(wo, wi)) return 0.0f;
      const float side = wo.z < 0.0f ? -1.0f : 1.0f;
      return pdf_ggx_reflection(m.alpha, upper(wo, side), upper(wi, side));
    }
    case MaterialKind::plastic: {
      if (!same_side(wo, wi)) return 0.0f;
      const float side = wo.z < 0.0f ? -1.0f : 1.0f;
      const vec3 o = upper(wo, side), i = upper(wi, side);
      const float p_coat = coat_probability(m, coat_albedo(m, o.z));
      const float diffuse = (1.0f - p_coat) * i.z * kInvPi;
      if (effectively_smooth(m.alpha)) return diffuse;
      return diffuse + p_coat * pdf_ggx_reflection(m.alpha, o, i);
    }
    case MaterialKind::dielectric: {
      if (dielectric_is_delta(m)) return 0.0f;
      const auto h = dielectric_half(m.eta, wo, wi);
      if (!h) return 0.0f;
      const float cos_om = glm::dot(wo, h->wm);
      const float fr = fresnel_dielectric(cos_om, m.eta);
      const float pdf_wm = pdf_ggx_visible_normal(wo, h->wm, m.alpha);
      if (h->reflect) return pdf_wm / (4.0f * std::abs(cos_om)) * fr;
      const float cos_im = glm::dot(wi, h->wm);
      const float denom = (cos_im + cos_om / h->etap) * (cos_im + cos_om / h->etap);
      const float pdf = pdf_wm * std::abs(cos_im) / denom * (1.0f - fr);
      return std::isfinite(pdf) ? pdf : 0.0f;
    }
  }
  return 0.0f;
}

// Samples wi for wo: u_lobe chooses among lobes (plastic: coat or base;
// glass: reflection or refraction), u the direction within the lobe.
inline std::optional<BsdfSample> sample_bsdf(const BsdfParams& m, const vec3& wo, float u_lobe, vec2 u) {
  using namespace bsdf_detail;
  if (wo.z == 0.0f) return std::nullopt;
  switch (m.kind) {
    case MaterialKind::lambert: return sample_lambert(m, wo, u);

    case MaterialKind::conductor: {
      const float side = wo.z < 0.0f ? -1.0f : 1.0f;
      const vec3 o = upper(wo, side);
      if (effectively_smooth(m.alpha))  // perfect mirror
        return make_optional_aggregate<BsdfSample>(vec3(-wo.x, -wo.y, wo.z), fresnel_schlick(m.ks, o.z), 1.0f, true);
      const vec3 wm = sample_ggx_visible_normal(o, m.alpha, u);
      const vec3 i = reflect(o, wm);
      if (!(i.z > 0.0f)) return std::nullopt;
      const float pdf = pdf_ggx_visible_normal(o, wm, m.alpha) / (4.0f * glm::dot(o, wm));
      if (!(pdf > 0.0f) || !std::isfinite(pdf)) return std::nullopt;
      // f cos / pdf = F G2 / G1(wo).
      const vec3 weight = fresnel_schlick(m.ks, glm::dot(o, wm)) *
                          (ggx_g2(o, i, m.alpha) / ggx_g1(o, m.alpha));
      return make_optional_aggregate<BsdfSample>(upper(i, side), weight, pdf, false);
    }

    case MaterialKind::plastic: {
      const float side = wo.z < 0.0f ? -1.0f : 1.0f;
      const vec3 o = upper(wo, side);
      const vec3 e_o = coat_albedo(m, o.z);
      const float p_coat = coat_probability(m, e_o);
      const bool smooth = effectively_smooth(m.alpha);
      vec3 i;
      if (u_lobe < p_coat) {
        if (smooth)  // the delta coat alone
          return make_optional_aggregate<BsdfSample>(vec3(-wo.x, -wo.y, wo.z), fresnel_schlick(m.ks, o.z) / p_coat, p_coat,
                                                true);
        i = reflect(o, sample_ggx_visible_normal(o, m.alpha, u));
        // Where the coat's pdf is 0 (a grazing mirror pair whose half vector
        // is lost in float), the mixture pdf below would weigh this coat
        // sample as a base sample: an unbounded bias. Base samples cover there.
        if (!(i.z > 0.0f) || !(pdf_ggx_reflection(m.alpha, o, i) > 0.0f)) return std::nullopt;
      } else {
        i = sample_cosine_hemisphere(u);
      }
      // Weighted by the whole mixture (one-sample MIS over the lobes).
      const vec3 f = eval_bsdf(m, o, i);
      const float pdf = pdf_bsdf(m, o, i);
      if (!(pdf > 0.0f) || !std::isfinite(pdf)) return std::nullopt;
      return make_optional_aggregate<BsdfSample>(upper(i, side), f * (i.z / pdf), pdf, false);
    }

    case MaterialKind::dielectric: {
      if (dielectric_is_delta(m)) {
        // Index-matched: straight through (in float, Fresnel at eta 1 is not
        // 0 near grazing, and 1 below cos 1e-4).
        if (m.eta == 1.0f) return make_optional_aggregate<BsdfSample>(-wo, m.tint, 1.0f, true);
        // Reflect with probability F, else refract: the weight is 1 or the
        // transmitted share over its probability, tint / eta'^2.
        const float fr = fresnel_dielectric(wo.z, m.eta);
        if (u_lobe < fr) return make_optional_aggregate<BsdfSample>(vec3(-wo.x, -wo.y, wo.z), vec3(1.0f), fr, true);
        const auto t = refract(wo, vec3(0.0f, 0.0f, 1.0f), m.eta);
        if (!t || t->wt.z == 0.0f) return std::nullopt;
        return make_optional_aggregate<BsdfSample>(t->wt, m.tint / (t->etap * t->etap), 1.0f - fr, true);
      }
      // Rough: a visible microfacet normal, facing up, then reflect or
      // refract through it with probability F or 1 - F. The pdf and f are
      // those of the pair (wo, wi), as pdf_bsdf and eval_bsdf give them.
      vec3 wm = sample_ggx_visible_normal(wo, m.alpha, u);
      if (wm.z < 0.0f) wm = -wm;
      vec3 wi;
      if (u_lobe < fresnel_dielectric(glm::dot(wo, wm), m.eta)) {
        wi = reflect(wo, wm);
        if (!same_side(wo, wi)) return std::nullopt;
      } else {
        const auto t = refract(wo, wm, m.eta);
        if (!t || same_side(wo, t->wt) || t->wt.z == 0.0f) return std::nullopt;
        wi = t->wt;
      }
      const float pdf = pdf_bsdf(m, wo, wi);
      if (!(pdf > 0.0f)) return std::nullopt;
      const vec3 weight = eval_bsdf(m, wo, wi) * (std::abs(wi.z) / pdf);
      if (!is_finite(weight)) return std::nullopt;
      return make_optional_aggregate<BsdfSample>(wi, weight, pdf, false);
    }
  }
  return std::nullopt;
}

}  // namespace pv
