// BSDF of a Material as free functions: eval / sample / pdf. Directions are
// world-space unit vectors; n is the shading normal facing the outgoing side.
// Only Lambertian reflection for now.
#pragma once

#include "sampling.h"
#include "scene.h"

#include <optional>

namespace pv {

struct BsdfSample {
  vec3 wi;
  vec3 f;     // BSDF value for (wo, wi)
  float pdf;  // solid-angle density of wi
};

// f(wo, wi): kd / pi when both directions lie on the normal's side, else 0.
inline vec3 eval_bsdf(const Material& m, const vec3& n, const vec3& wo, const vec3& wi) {
  if (glm::dot(n, wo) <= 0.0f || glm::dot(n, wi) <= 0.0f) return vec3(0.0f);
  return m.kd * kInvPi;
}

inline float pdf_bsdf(const Material& m, const vec3& n, const vec3& wo, const vec3& wi) {
  if (glm::dot(n, wo) <= 0.0f) return 0.0f;
  return pdf_cosine_hemisphere(glm::dot(n, wi));
}

// Cosine-weighted importance sampling; f * cos / pdf is exactly kd.
inline std::optional<BsdfSample> sample_bsdf(const Material& m, const vec3& n, const vec3& wo, vec2 u) {
  if (glm::dot(n, wo) <= 0.0f) return std::nullopt;
  const vec3 local = sample_cosine_hemisphere(u);
  const float pdf = pdf_cosine_hemisphere(local.z);
  if (!(pdf > 0.0f)) return std::nullopt;
  return BsdfSample{Frame::from_normal(n).to_world(local), m.kd * kInvPi, pdf};
}

}  // namespace pv
