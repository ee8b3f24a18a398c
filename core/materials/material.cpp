#include "materials/material.h"

#include "base/parallel.h"
#include "materials/bsdf.h"


#include <cmath>
#include <map>
#include <mutex>

namespace pv {

const char* to_string(MaterialKind k) {
  switch (k) {
    case MaterialKind::lambert: return "lambert";
    case MaterialKind::conductor: return "conductor";
    case MaterialKind::dielectric: return "dielectric";
    case MaterialKind::plastic: return "plastic";
  }
  return "?";
}

Material make_lambert(const vec3& kd, const vec3& ke) {
  Material m;
  m.kind = MaterialKind::lambert;
  m.kd = kd;
  m.ke = ke;
  return m;
}

Material make_conductor(const vec3& reflectance, float alpha) {
  Material m;
  m.kind = MaterialKind::conductor;
  m.kd = vec3(0.0f);
  m.ks = reflectance;
  m.alpha = alpha;
  return m;
}

Material make_dielectric(float eta, float alpha, const vec3& tint) {
  Material m;
  m.kind = MaterialKind::dielectric;
  m.kd = vec3(0.0f);
  m.eta = eta;
  m.alpha = alpha;
  m.tint = tint;
  return m;
}

Material make_plastic(const vec3& kd, const vec3& ks, float alpha) {
  Material m;
  m.kind = MaterialKind::plastic;
  m.kd = kd;
  m.ks = ks;
  m.alpha = alpha;
  return m;
}

BsdfParams bsdf_from_metallic_roughness(const MetallicRoughness& pbr) {
  const float alpha = pbr.roughness * pbr.roughness;
  if (pbr.metallic >= 1.0f) return make_conductor(pbr.base, alpha);
  return make_plastic(pbr.base * (1.0f - pbr.metallic), glm::mix(vec3(0.04f), pbr.base, pbr.metallic), alpha);
}

Material make_metallic_roughness(const MetallicRoughness& pbr) {
  Material m;
  static_cast<BsdfParams&>(m) = bsdf_from_metallic_roughness(pbr);
  m.pbr = pbr;
  return m;
}

float alpha_from_phong_exponent(float ns) { return std::sqrt(2.0f / (std::max(ns, 0.0f) + 2.0f)); }

namespace {

bool in_unit_range(const vec3& v) {
  return is_finite(v) && glm::all(glm::greaterThanEqual(v, vec3(0.0f))) && glm::all(glm::lessThanEqual(v, vec3(1.0f)));
}

// The coat's directional albedo E(mu) = integral of f_coat cos over the
// hemisphere, as E = ks a(mu) + b(mu) (CoatMoments): each integrated by
// visible-normal sampling on a stratified 96 x 96 grid (sample weight
// F G2 / G1, the same as sample_bsdf's), at the table's nodes (mu = x^2 for
// x uniform in [0, 1], dense near grazing where E changes fastest) and at
// kCoatSubsteps - 1 points inside each interval between them.
//
// The table's linear interpolant must stay above E(mu) between the nodes
// too. For small alpha E has a dip and a bump within a few alpha of
// grazing, narrower than the node spacing, which interpolating E at the
// nodes cuts under (plastic albedo up to 1.019 at alpha 0.001, 1.005 at
// alpha 0.02). So a and b are each lifted until their interpolant is above
// their samples inside every interval (a, b and ks >= 0: ks a + b then is too).
constexpr int kCoatSubsteps = 3;
constexpr int kCoatSamples = (kCoatTableSize - 1) * kCoatSubsteps + 1;
CoatMoments integrate_coat_moments(float alpha) {
  constexpr int kGrid = 96;
  std::array<float, kCoatSamples> a{}, b{};
  for (int k = 0; k < kCoatSamples; ++k) {
    const float x = float(k) / float(kCoatSamples - 1);
    const float mu = std::max(x * x, 1e-6f);  // nodes at mu = x^2, dense near grazing; mu = 0 has no visible normals
    const vec3 wo(std::sqrt(std::max(0.0f, 1.0f - mu * mu)), 0.0f, mu);
    double sa = 0.0, sb = 0.0;
    for (int i = 0; i < kGrid; ++i) {
      for (int j = 0; j < kGrid; ++j) {
        const vec2 u((float(i) + 0.5f) / kGrid, (float(j) + 0.5f) / kGrid);
        const vec3 wm = sample_ggx_visible_normal(wo, alpha, u);
        const vec3 wi = reflect(wo, wm);
        if (!(wi.z > 0.0f)) continue;
        const float r = ggx_g2(wo, wi, alpha) / ggx_g1(wo, alpha);
        const float w = fresnel_schlick(vec3(0.0f), glm::dot(wo, wm)).x;  // (1 - cos)^5
        sa += double((1.0f - w) * r);
        sb += double(w * r);
      }
    }
    a[size_t(k)] = float(sa / double(kGrid * kGrid));
    b[size_t(k)] = float(sb / double(kGrid * kGrid));
  }
  // Each node starts at its own value; where the interpolant of an interval
  // falls below a sample inside it, both ends of that interval are raised by
  // the shortfall (a raised node serves both of its intervals).
  CoatMoments c;
  auto lift = [&](const std::array<float, kCoatSamples>& f, std::array<float, kCoatTableSize>& node) {
    std::array<float, kCoatTableSize - 1> shortfall{};
    for (int k = 0; k + 1 < kCoatTableSize; ++k) {
      const float f0 = f[size_t(k * kCoatSubsteps)], f1 = f[size_t((k + 1) * kCoatSubsteps)];
      const float s0 = float(k) / float(kCoatTableSize - 1), s1 = float(k + 1) / float(kCoatTableSize - 1);
      for (int j = 1; j < kCoatSubsteps; ++j) {
        const float x = float(k * kCoatSubsteps + j) / float(kCoatSamples - 1);
        const float t = (x * x - s0 * s0) / (s1 * s1 - s0 * s0);  // linear in mu
        shortfall[size_t(k)] = std::max(shortfall[size_t(k)], f[size_t(k * kCoatSubsteps + j)] - ((1.0f - t) * f0 + t * f1));
      }
    }
    for (int k = 0; k < kCoatTableSize; ++k)
      node[size_t(k)] = f[size_t(k * kCoatSubsteps)] + std::max(k > 0 ? shortfall[size_t(k - 1)] : 0.0f,
                                                                 k + 1 < kCoatTableSize ? shortfall[size_t(k)] : 0.0f);
  };
  lift(a, c.a);
  lift(b, c.b);
  for (int k = 0; k < kCoatTableSize; ++k) {
    // ks a + b + margin must not pass 1 for any ks in [0, 1] (no clamp, so
    // the averages stay exact). Lowering a to 1 - margin - b keeps the table
    // above the true E for every ks: true a + b <= 1 (a conductor's albedo).
    c.b[size_t(k)] = std::min(c.b[size_t(k)], 1.0f - bsdf_detail::kCoatAlbedoMargin);
    c.a[size_t(k)] = std::min(c.a[size_t(k)], 1.0f - bsdf_detail::kCoatAlbedoMargin - c.b[size_t(k)]);
  }
  // 2 integral f(mu) mu dmu, exact for the interpolant (linear in mu between nodes at mu = x^2).
  for (int k = 0; k + 1 < kCoatTableSize; ++k) {
    const float s0 = float(k) / float(kCoatTableSize - 1), s1 = float(k + 1) / float(kCoatTableSize - 1);
    const float x0 = s0 * s0, x1 = s1 * s1;
    const float w0 = (x1 - x0) / 3.0f * (2.0f * x0 + x1), w1 = (x1 - x0) / 3.0f * (x0 + 2.0f * x1);
    c.a_average += w0 * c.a[size_t(k)] + w1 * c.a[size_t(k) + 1];
    c.b_average += w0 * c.b[size_t(k)] + w1 * c.b[size_t(k) + 1];
  }
  return c;
}

}  // namespace

namespace {

// The moments of each alpha built so far, shared by all materials.
std::mutex coat_mutex;
std::map<float, CoatMoments> coat_cache;  // std::map never moves its elements

}  // namespace

const CoatMoments& coat_moments(float alpha) {
  const std::lock_guard<std::mutex> lock(coat_mutex);
  auto it = coat_cache.find(alpha);
  if (it == coat_cache.end()) it = coat_cache.emplace(alpha, integrate_coat_moments(alpha)).first;
  return it->second;
}

const CoatLevels& coat_levels() {
  // Integrated side by side, outside the cache's lock, then cached.
  static const CoatLevels levels = [] {
    std::array<std::optional<CoatMoments>, kRoughnessLevels> built;
    parallel_for_index(0, kRoughnessLevels, [&](int i) {
      const float r = roughness_of_level(i);
      if (!effectively_smooth(r * r)) built[size_t(i)] = integrate_coat_moments(r * r);
    });
    CoatLevels out{};
    const std::lock_guard<std::mutex> lock(coat_mutex);
    for (int i = 0; i < kRoughnessLevels; ++i) {
      const float r = roughness_of_level(i);
      if (built[size_t(i)]) out[size_t(i)] = &coat_cache.try_emplace(r * r, *built[size_t(i)]).first->second;
    }
    return out;
  }();
  return levels;
}

std::optional<std::string> finalize_material(Material& m) {
  const std::string who = "material '" + m.name + "'";
  if (!is_finite(m.ke) || glm::any(glm::lessThan(m.ke, vec3(0.0f))))
    return who + ": emission (Ke) must be finite and non-negative";
  if (!in_unit_range(m.kd)) return who + ": diffuse reflectance (Kd) must be in [0, 1]";
  if (!in_unit_range(m.ks)) return who + ": specular reflectance (Ks) must be in [0, 1]";
  if (!in_unit_range(m.tint)) return who + ": transmittance (Tf) must be in [0, 1]";
  if (!(m.alpha >= 0.0f && m.alpha <= 1.0f)) return who + ": roughness alpha must be in [0, 1]";
  if (!(m.eta >= 1e-3f && m.eta <= 1e3f)) return who + ": index of refraction (Ni) must be in [0.001, 1000]";
  if (!(m.coverage >= 0.0f && m.coverage <= 1.0f)) return who + ": coverage (d) must be in [0, 1]";
  if (!(m.alpha_cutoff >= 0.0f && m.alpha_cutoff <= 1.0f)) return who + ": alpha cutoff must be in [0, 1]";
  if (m.emissive()) {  // light samples land anywhere on an emitter: it must be opaque
    m.coverage = 1.0f;
    m.maps.alpha = TextureMap{};
  }
  if (m.pbr && !(in_unit_range(m.pbr->base) && m.pbr->roughness >= 0.0f && m.pbr->roughness <= 1.0f &&
                 m.pbr->metallic >= 0.0f && m.pbr->metallic <= 1.0f))
    return who + ": metallic-roughness base colour, Pr and Pm must be in [0, 1]";
  if (!m.pbr) m.maps.roughness = m.maps.metallic = TextureMap{};  // they map Pr and Pm only
  // A metallic map can make any texel plastic; a roughness map needs the coat at every level.
  const bool may_be_plastic = m.kind == MaterialKind::plastic || m.maps.metallic.present();
  const bool coat_at_alpha = may_be_plastic && !effectively_smooth(m.alpha);
  m.coat = coat_at_alpha ? &coat_moments(m.alpha) : nullptr;
  m.coat_levels = may_be_plastic && m.maps.roughness.present() ? &coat_levels() : nullptr;
  return std::nullopt;
}

}  // namespace pv
