// Microfacet and Fresnel maths in one place: the isotropic GGX (Trowbridge-
// Reitz) distribution with the height-correlated Smith shadowing term, its
// visible-normal sampling (Heitz 2018, "Sampling the GGX Distribution of
// Visible Normals"), and the Fresnel reflectances. All directions are in the
// local shading frame (z = the normal); none of it depends on a material.
#pragma once

#include "base/math.h"
#include "sampling/sampling.h"

#include <algorithm>
#include <cmath>
#include <optional>

namespace pv {

// Below this GGX alpha a lobe is treated as perfectly smooth (a delta lobe):
// the distribution is then too peaked for float evaluation to be meaningful
// (pbrt-v4's EffectivelySmooth uses the same bound).
inline constexpr float kMinRoughAlpha = 1e-3f;
inline bool effectively_smooth(float alpha) { return alpha < kMinRoughAlpha; }

inline float cos2_theta(const vec3& w) { return w.z * w.z; }
// From x and y, not 1 - z^2: near the normal 1 - z^2 cancels in float (z has
// 6e-8 steps near 1), which would make D, and so eval and pdf, scatter in
// the narrowest lobes (alpha near 0.001). w is a unit vector.
inline float sin2_theta(const vec3& w) { return w.x * w.x + w.y * w.y; }
inline float tan2_theta(const vec3& w) { return sin2_theta(w) / cos2_theta(w); }

// GGX normal distribution D(wm), normalised so that integral D(wm) cos(theta_m) dwm = 1.
inline float ggx_d(const vec3& wm, float alpha) {
  const float c2 = cos2_theta(wm);
  if (!(c2 > 0.0f)) return 0.0f;
  const float t2 = sin2_theta(wm) / c2;
  if (!std::isfinite(t2)) return 0.0f;
  const float a2 = alpha * alpha;
  const float e = 1.0f + t2 / a2;
  return 1.0f / (kPi * a2 * c2 * c2 * e * e);
}

// Smith's Lambda for GGX: G1(w) = 1 / (1 + Lambda(w)).
inline float ggx_lambda(const vec3& w, float alpha) {
  const float c2 = cos2_theta(w);
  if (!(c2 > 0.0f)) return kInf;
  const float t2 = sin2_theta(w) / c2;
  if (!std::isfinite(t2)) return kInf;
  return 0.5f * (std::sqrt(1.0f + alpha * alpha * t2) - 1.0f);
}
inline float ggx_g1(const vec3& w, float alpha) { return 1.0f / (1.0f + ggx_lambda(w, alpha)); }
// Height-correlated masking-shadowing of the pair (wo, wi).
inline float ggx_g2(const vec3& wo, const vec3& wi, float alpha) {
  return 1.0f / (1.0f + ggx_lambda(wo, alpha) + ggx_lambda(wi, alpha));
}

// Density of visible normals seen from w (w on either side; the normals are
// those facing w's side): D_w(wm) = G1(w) / |cos w| * D(wm) * max(0, w . wm).
// wm and -wm are the same microfacet (glass passes normals facing up for a w
// below): wm is turned to w's side first; a facet facing away is not visible.
inline float pdf_ggx_visible_normal(const vec3& w, const vec3& wm, float alpha) {
  const float cos_w = std::abs(w.z);
  if (!(cos_w > 0.0f)) return 0.0f;
  const float cos_wm = wm.z * w.z < 0.0f ? -glm::dot(w, wm) : glm::dot(w, wm);
  if (!(cos_wm > 0.0f)) return 0.0f;
  return ggx_g1(w, alpha) / cos_w * ggx_d(wm, alpha) * cos_wm;
}

// A visible normal for direction w (Heitz 2018): stretch w to the unit-alpha
// configuration, sample the projected hemisphere there (a uniform disk whose
// lower half is squashed by the projection), unstretch. The returned normal
// faces w's side of the surface (z has the sign of w.z).
inline vec3 sample_ggx_visible_normal(const vec3& w, float alpha, vec2 u) {
  const float side = w.z < 0.0f ? -1.0f : 1.0f;
  const vec3 wh = glm::normalize(vec3(alpha * w.x, alpha * w.y, side * w.z));
  // Orthonormal basis (t1, t2, wh); t1 is horizontal.
  const float len2 = wh.x * wh.x + wh.y * wh.y;
  const vec3 t1 = len2 > 0.0f ? vec3(-wh.y, wh.x, 0.0f) / std::sqrt(len2) : vec3(1.0f, 0.0f, 0.0f);
  const vec3 t2 = glm::cross(wh, t1);
  // Uniform disk point, warped so the part hidden behind the horizon shrinks.
  vec2 p = sample_concentric_disk(u);
  const float h = std::sqrt(std::max(0.0f, 1.0f - p.x * p.x));
  const float s = 0.5f * (1.0f + wh.z);
  p.y = (1.0f - s) * h + s * p.y;
  const float pz = std::sqrt(std::max(0.0f, 1.0f - p.x * p.x - p.y * p.y));
  const vec3 nh = p.x * t1 + p.y * t2 + pz * wh;
  const vec3 wm = glm::normalize(vec3(alpha * nh.x, alpha * nh.y, std::max(1e-9f, nh.z)));
  return vec3(wm.x, wm.y, side * wm.z);
}

// Schlick's approximation of the Fresnel reflectance with reflectance f0 at
// normal incidence; cos_theta is the cosine between the direction and the
// (micro)normal.
inline vec3 fresnel_schlick(const vec3& f0, float cos_theta) {
  const float m = std::clamp(1.0f - std::abs(cos_theta), 0.0f, 1.0f);
  const float m2 = m * m;
  return f0 + (vec3(1.0f) - f0) * (m2 * m2 * m);
}

// Unpolarised Fresnel reflectance of a dielectric interface; eta is the
// relative index (inside over outside) and cos_i > 0 means the direction is
// outside. Total internal reflection returns 1.
inline float fresnel_dielectric(float cos_i, float eta) {
  cos_i = std::clamp(cos_i, -1.0f, 1.0f);
  if (cos_i < 0.0f) {
    eta = 1.0f / eta;
    cos_i = -cos_i;
  }
  const float sin2_t = (1.0f - cos_i * cos_i) / (eta * eta);
  if (sin2_t >= 1.0f) return 1.0f;
  const float cos_t = std::sqrt(std::max(0.0f, 1.0f - sin2_t));
  const float r_par = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  const float r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  return 0.5f * (r_par * r_par + r_perp * r_perp);
}

// Mirror reflection of w about the unit normal n.
inline vec3 reflect(const vec3& w, const vec3& n) { return 2.0f * glm::dot(w, n) * n - w; }

// Refraction of w through the interface with unit normal n (either side) and
// relative index eta (the side n points to is outside). Returns the
// transmitted direction and the index ratio it crossed (eta_t / eta_i), or
// nothing on total internal reflection.
struct Refraction {
  vec3 wt;
  float etap;
};
inline std::optional<Refraction> refract(const vec3& w, vec3 n, float eta) {
  float cos_i = glm::dot(n, w);
  if (cos_i < 0.0f) {
    eta = 1.0f / eta;
    cos_i = -cos_i;
    n = -n;
  }
  const float sin2_t = std::max(0.0f, 1.0f - cos_i * cos_i) / (eta * eta);
  if (sin2_t >= 1.0f) return std::nullopt;
  const float cos_t = std::sqrt(1.0f - sin2_t);
  return Refraction{-w / eta + (cos_i / eta - cos_t) * n, eta};
}

}  // namespace pv
