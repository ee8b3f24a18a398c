// Materials are data: one plain struct with a kind tag and the parameters of
// every kind; the BSDF functions (bsdf.h) dispatch on the tag. Parameters are
// validated and derived data (the plastic's coat albedo table) filled in
// once, by finalize_material(), when the scene is made.
#pragma once

#include "math.h"

#include <array>
#include <cstdint>
#include <optional>
#include <string>

namespace pv {

enum class MaterialKind : uint8_t {
  lambert,     // diffuse reflectance kd
  conductor,   // metal: GGX (alpha) with Schlick Fresnel on ks; alpha 0 is a perfect mirror
  dielectric,  // glass: Fresnel reflection + refraction, index eta, transmittance tint; alpha 0 is smooth
  plastic,     // diffuse kd under a GGX coat with Schlick Fresnel on ks (energy-coupled, at most 1)
};
const char* to_string(MaterialKind k);

// The plastic coat's directional albedo E(cos theta_o) for one GGX alpha.
// Schlick's Fresnel is linear in the reflectance ks, so E = ks a(mu) + b(mu)
// with a and b from the microfacet terms alone: tabulated at mu = cos theta
// = (i / (kCoatTableSize - 1))^2, linear in mu between, with their
// cosine-weighted averages 2 integral a(mu) mu dmu (exact for the interpolant).
inline constexpr int kCoatTableSize = 32;
struct CoatMoments {
  std::array<float, kCoatTableSize> a{}, b{};
  float a_average = 0.0f, b_average = 0.0f;
};
// Computed once per alpha and shared (thread-safe); the reference stays valid.
const CoatMoments& coat_moments(float alpha);

// What the BSDF functions read: the kind and the parameters of every kind.
// A Material is one, plus what is not the BSDF; a textured hit evaluates a
// copy with its textures applied.
struct BsdfParams {
  MaterialKind kind = MaterialKind::lambert;
  vec3 kd{0.5f};       // lambert, plastic: diffuse reflectance in [0, 1]
  vec3 ks{0.0f};       // conductor: reflectance at normal incidence; plastic: coat reflectance at normal incidence
  vec3 tint{1.0f};     // dielectric: transmittance per refraction (MTL Tf)
  float alpha = 0.0f;  // GGX roughness (conductor, dielectric, plastic coat); below kMinRoughAlpha: smooth
  float eta = 1.5f;    // dielectric: index of refraction of the inside relative to the outside
  const CoatMoments* coat = nullptr;  // plastic with a rough coat: coat_moments(alpha), set by finalize_material
};

// An image texture applied to one parameter: an index into Scene::textures
// and the MTL -s / -o transform of the texture coordinates.
struct TextureMap {
  int32_t texture = -1;  // -1: none
  vec2 scale{1.0f}, offset{0.0f};
  bool present() const { return texture >= 0; }
  vec2 transform(const vec2& uv) const { return uv * scale + offset; }
};
struct MaterialMaps {
  TextureMap kd;     // map_Kd: the diffuse / base colour (replaces Kd)
  TextureMap ks;     // map_Ks: the specular reflectance (replaces Ks)
  TextureMap alpha;  // map_d: coverage, in its alpha channel if it has one, else its value
  bool any() const { return kd.present() || ks.present(); }
};

struct Material : BsdfParams {
  std::string name = "default";
  vec3 ke{0.0f};  // emitted radiance (one-sided, along the geometric normal); any kind may emit
  MaterialMaps maps;
  // Alpha cut-out: the fraction of rays the surface stops (MTL d on a
  // non-glass material), times maps.alpha where there is one. Below 1 a ray
  // passes the surface with probability 1 - coverage (stochastic, so partial
  // coverage is unbiased). Emitters are always opaque.
  float coverage = 1.0f;
  bool cut_out() const { return coverage < 1.0f || maps.alpha.present(); }

  bool emissive() const { return ke.x > 0.0f || ke.y > 0.0f || ke.z > 0.0f; }
};

// Material constructors for code and tests (finalize_material still applies).
Material make_lambert(const vec3& kd, const vec3& ke = vec3(0.0f));
Material make_conductor(const vec3& reflectance, float alpha);
Material make_dielectric(float eta, float alpha, const vec3& tint = vec3(1.0f));
Material make_plastic(const vec3& kd, const vec3& ks, float alpha);

// Checks a material's parameters (finite, in range) and fills in its derived
// data. Returns an error naming the bad parameter, or nothing.
std::optional<std::string> finalize_material(Material& m);

// GGX alpha from a Phong exponent (MTL Ns), the usual equivalence
// alpha = sqrt(2 / (Ns + 2)) (Walter et al. 2007, section 5.2).
float alpha_from_phong_exponent(float ns);

// The material kinds and lobes a scene uses, recorded when it is made, so the
// renderer can pick a path loop that skips what the scene does not need.
struct MaterialFeatures {
  bool only_lambert = true;  // every material is Lambertian
  bool has_delta = false;    // some lobe is a delta (mirror, smooth glass, smooth coat)
  bool has_transmission = false;
  bool textured = false;     // some material has a texture map
  bool cut_outs = false;     // some material has coverage below 1 or an alpha map (Embree filters it)
};

}  // namespace pv
