// Materials are data: one plain struct with a kind tag and the parameters of
// every kind; the BSDF functions (bsdf.h) dispatch on the tag. Parameters are
// validated and derived data (the plastic's coat albedo table) filled in
// once, by finalize_material(), when the scene is made.
#pragma once

#include "base/math.h"

#include <algorithm>
#include <array>
#include <cmath>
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

// Per-texel roughness (map_Pr) on plastic needs the coat moments at any
// alpha, and a table is far too slow to build per texel: texture roughness Pr is
// rounded to the nearest of kRoughnessLevels levels i / (kRoughnessLevels - 1)
// (alpha steps of at most 0.065), whose tables are built once (in parallel)
// when the first material that needs them is finalized, never during a
// render. Entry i is the coat of alpha (i / 31)^2, nullptr where that is smooth.
inline constexpr int kRoughnessLevels = 32;
inline int roughness_level(float roughness) {
  return int(std::lround(std::clamp(roughness, 0.0f, 1.0f) * float(kRoughnessLevels - 1)));
}
inline float roughness_of_level(int level) { return float(level) / float(kRoughnessLevels - 1); }
using CoatLevels = std::array<const CoatMoments*, kRoughnessLevels>;
const CoatLevels& coat_levels();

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

// An image texture applied to one parameter: an index into Scene::textures,
// the transform of the texture coordinates (MTL -s / -o, glTF's
// KHR_texture_transform), for normal and height maps the multiplier (MTL
// -bm, glTF's normalTexture scale), and what a texel is multiplied by
// (glTF's factors; 1 for MTL maps) and, for a one-value map, which channel
// holds the value (MTL: the first; glTF: roughness G, metallic B).
struct TextureMap {
  int32_t texture = -1;  // -1: none
  vec2 scale{1.0f}, offset{0.0f};
  float bump = 1.0f;  // -bm: scales a normal map's x and y, or a height
  vec3 factor{1.0f};  // colour maps: per channel; one-value maps: factor.x
  uint8_t channel = 0;
  bool present() const { return texture >= 0; }
  vec2 transform(const vec2& uv) const { return uv * scale + offset; }
};
struct MaterialMaps {
  TextureMap kd;     // map_Kd: the diffuse / base colour (replaces Kd)
  TextureMap ks;     // map_Ks: the specular reflectance (replaces Ks)
  TextureMap alpha;  // map_d: coverage, in its alpha channel if it has one, else its value
  // Shading normal perturbation (core/scene/bump.h), at most one of the two: a
  // tangent-space normal map (MTL norm, or map_Bump / bump with a colour
  // image; TextureEncoding::snorm8) or a height map (map_Bump / bump with a
  // grey image, linear).
  TextureMap normal, height;
  TextureMap roughness, metallic;  // map_Pr, map_Pm (linear, first channel): replace Pr, Pm
  bool bumped() const { return normal.present() || height.present(); }
  // Whether any map changes the BSDF parameters (map_d only changes coverage).
  bool any() const { return kd.present() || ks.present() || roughness.present() || metallic.present() || bumped(); }
};

// The metallic-roughness model (MTL Pr/Pm, as in glTF): metallic 1 is a
// conductor with the base colour as its reflectance, otherwise a plastic
// whose specular reflectance blends from a dielectric's 0.04 to the base
// colour and whose diffuse base fades with metallic; GGX alpha = roughness^2.
// Constants (material_from_mtl) and texels (map_Pr, map_Pm) both go through
// this. The coat is left to the caller.
struct MetallicRoughness {
  vec3 base{0.5f};
  float roughness = 0.5f, metallic = 0.0f;
};
BsdfParams bsdf_from_metallic_roughness(const MetallicRoughness& pbr);

struct Material : BsdfParams {
  std::string name = "default";
  vec3 ke{0.0f};  // emitted radiance (one-sided, along the geometric normal); any kind may emit
  MaterialMaps maps;
  // Set when the material came from Pr/Pm: textures then replace base,
  // roughness or metallic and the BSDF is rebuilt per hit.
  std::optional<MetallicRoughness> pbr;
  // With map_Pr on a material that can be plastic: coat_levels(), set by finalize_material.
  const CoatLevels* coat_levels = nullptr;
  // Alpha cut-out: the fraction of rays the surface stops (MTL d on a
  // non-glass material), times maps.alpha where there is one. Below 1 a ray
  // passes the surface with probability 1 - coverage (stochastic, so partial
  // coverage is unbiased). Emitters are always opaque.
  float coverage = 1.0f;
  // Above 0, a hard cut-out (glTF alphaMode MASK): coverage times the alpha
  // map below this stops no ray, at or above it every ray.
  float alpha_cutoff = 0.0f;
  bool cut_out() const { return coverage < 1.0f || maps.alpha.present(); }

  bool emissive() const { return ke.x > 0.0f || ke.y > 0.0f || ke.z > 0.0f; }
};

// Material constructors for code and tests (finalize_material still applies).
Material make_lambert(const vec3& kd, const vec3& ke = vec3(0.0f));
Material make_conductor(const vec3& reflectance, float alpha);
Material make_dielectric(float eta, float alpha, const vec3& tint = vec3(1.0f));
Material make_plastic(const vec3& kd, const vec3& ks, float alpha);
// A metallic-roughness material (MTL Pr / Pm, glTF's pbrMetallicRoughness):
// the BSDF of its constants, and the constants kept for its texture maps.
Material make_metallic_roughness(const MetallicRoughness& pbr);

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
  bool textured = false;     // some material has a texture map
  bool cut_outs = false;     // some material has coverage below 1 or an alpha map (Embree filters it)
  bool bumped = false;       // some material has a normal or height map
};

}  // namespace pv
