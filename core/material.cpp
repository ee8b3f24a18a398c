#include "material.h"

#include "bsdf.h"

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

float alpha_from_phong_exponent(float ns) { return std::sqrt(2.0f / (std::max(ns, 0.0f) + 2.0f)); }

namespace {

bool in_unit_range(const vec3& v) {
  return is_finite(v) && glm::all(glm::greaterThanEqual(v, vec3(0.0f))) && glm::all(glm::lessThanEqual(v, vec3(1.0f)));
}

// The coat's directional albedo E(mu) = integral of f_coat cos over the
// hemisphere, per channel. Schlick's F = f0 (1 - w) + w with w = (1 - cos)^5
// is linear in f0, so E = f0 A(mu) + B(mu) with A, B from the microfacet
// terms alone: each is integrated by visible-normal sampling on a stratified
// 96 x 96 grid (sample weight F G2 / G1, the same as sample_bsdf's), once per
// alpha (materials with the same Ns share it).
// Sampled at the table's nodes and at kCoatSubsteps - 1 points inside each
// interval between them (see fill_coat_albedo).
constexpr int kCoatSubsteps = 3;
constexpr int kCoatSamples = (kCoatTableSize - 1) * kCoatSubsteps + 1;
struct CoatMoments {
  std::array<float, kCoatSamples> a{}, b{};
};
CoatMoments integrate_coat_moments(float alpha) {
  constexpr int kGrid = 96;
  CoatMoments c;
  for (int k = 0; k < kCoatSamples; ++k) {
    const float mu = std::max(float(k) / float(kCoatSamples - 1), 1e-4f);  // mu = 0 has no visible normals
    const vec3 wo(std::sqrt(std::max(0.0f, 1.0f - mu * mu)), 0.0f, mu);
    double a = 0.0, b = 0.0;
    for (int i = 0; i < kGrid; ++i) {
      for (int j = 0; j < kGrid; ++j) {
        const vec2 u((float(i) + 0.5f) / kGrid, (float(j) + 0.5f) / kGrid);
        const vec3 wm = sample_ggx_visible_normal(wo, alpha, u);
        const vec3 wi = reflect(wo, wm);
        if (!(wi.z > 0.0f)) continue;
        const float r = ggx_g2(wo, wi, alpha) / ggx_g1(wo, alpha);
        const float w = fresnel_schlick(vec3(0.0f), glm::dot(wo, wm)).x;  // (1 - cos)^5
        a += double((1.0f - w) * r);
        b += double(w * r);
      }
    }
    c.a[size_t(k)] = float(a / double(kGrid * kGrid));
    c.b[size_t(k)] = float(b / double(kGrid * kGrid));
  }
  return c;
}
const CoatMoments& coat_moments(float alpha) {
  static std::mutex mutex;
  static std::map<float, CoatMoments> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(alpha);
  if (it == cache.end()) it = cache.emplace(alpha, integrate_coat_moments(alpha)).first;
  return it->second;  // std::map never moves its elements
}

// The base must never add energy: the table is kept above the true albedo
// by more than the grid's quadrature error (below 5e-4 against a 2000 x 2000
// grid for alpha in [0.1, 1]), at the cost of at most that much of the base.
constexpr float kCoatAlbedoMargin = 0.001f;

// The table's linear interpolant must stay above E(mu) between the nodes
// too. For small alpha E has a dip and a bump within a few alpha of grazing,
// narrower than the node spacing, which interpolating E at the nodes alone
// cuts under (plastic albedo up to 1.019 at alpha 0.001, 1.005 at alpha
// 0.02). So E is also sampled at two points inside each interval, and where
// the interpolant falls short of one, both ends of the interval are raised
// by the shortfall (raising a node only lifts its other interval too).
// Against E from a 400 x 400 grid at 201 angles, no interpolant is below E
// for alpha 0.002 to 1, and tables that had no shortfall (alpha >= 0.05) are
// unchanged; at alpha 0.001..0.0015 the grid itself scatters by 3e-3 in
// float, and up to that remains.
void fill_coat_albedo(Material& m) {
  CoatAlbedo& c = m.coat;
  const bool smooth = effectively_smooth(m.alpha);
  const CoatMoments* moments = smooth ? nullptr : &coat_moments(m.alpha);
  const auto e_at = [&](int j) {  // E at sample j of the fine grid, plus the margin
    return m.ks * moments->a[size_t(j)] + vec3(moments->b[size_t(j)] + kCoatAlbedoMargin);
  };
  for (int k = 0; k < kCoatTableSize; ++k) {
    const float mu = float(k) / float(kCoatTableSize - 1);
    // A delta coat reflects exactly F(mu) (convex in mu: interpolation stays above it).
    c.e[size_t(k)] = smooth ? fresnel_schlick(m.ks, mu) : e_at(k * kCoatSubsteps);
  }
  if (!smooth) {
    for (int k = 0; k + 1 < kCoatTableSize; ++k) {
      vec3 shortfall(0.0f);
      for (int s = 1; s < kCoatSubsteps; ++s) {
        const float t = float(s) / float(kCoatSubsteps);
        const vec3 interpolant = (1.0f - t) * c.e[size_t(k)] + t * c.e[size_t(k) + 1];
        shortfall = glm::max(shortfall, e_at(k * kCoatSubsteps + s) - interpolant);
      }
      c.e[size_t(k)] += shortfall;
      c.e[size_t(k) + 1] += shortfall;
    }
  }
  for (vec3& e : c.e) e = glm::min(vec3(1.0f), e);
  // 1 - 2 integral E(mu) mu dmu, exact for the linear interpolant of the table.
  vec3 integral(0.0f);
  for (int k = 0; k + 1 < kCoatTableSize; ++k) {
    const float x0 = float(k) / float(kCoatTableSize - 1), x1 = float(k + 1) / float(kCoatTableSize - 1);
    integral += (x1 - x0) / 6.0f * (c.e[size_t(k)] * (2.0f * x0 + x1) + c.e[size_t(k) + 1] * (x0 + 2.0f * x1));
  }
  c.one_minus_average = glm::max(vec3(0.0f), vec3(1.0f) - 2.0f * integral);
}

}  // namespace

std::optional<std::string> finalize_material(Material& m) {
  const std::string who = "material '" + m.name + "'";
  if (!is_finite(m.ke) || glm::any(glm::lessThan(m.ke, vec3(0.0f))))
    return who + ": emission (Ke) must be finite and non-negative";
  if (!in_unit_range(m.kd)) return who + ": diffuse reflectance (Kd) must be in [0, 1]";
  if (!in_unit_range(m.ks)) return who + ": specular reflectance (Ks) must be in [0, 1]";
  if (!in_unit_range(m.tint)) return who + ": transmittance (Tf) must be in [0, 1]";
  if (!(m.alpha >= 0.0f && m.alpha <= 1.0f)) return who + ": roughness alpha must be in [0, 1]";
  if (!(m.eta >= 1e-3f && m.eta <= 1e3f)) return who + ": index of refraction (Ni) must be in [0.001, 1000]";
  if (m.kind == MaterialKind::plastic) fill_coat_albedo(m);
  return std::nullopt;
}

}  // namespace pv
