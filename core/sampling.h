// Warping functions as pure sample_/pdf_ pairs. Each takes its uniform random
// numbers as arguments (never an RNG) so it can be tested with fixed inputs.
#pragma once

#include "math.h"

#include <cstddef>
#include <span>
#include <vector>

namespace pv {

// Shirley-Chiu concentric map from [0,1)^2 to the unit disk (area preserving).
vec2 sample_concentric_disk(vec2 u);
// Inverse of sample_concentric_disk for points inside the unit disk.
vec2 invert_concentric_disk(vec2 p);

// Cosine-weighted direction on the hemisphere around +z (Malley's method).
vec3 sample_cosine_hemisphere(vec2 u);
inline float pdf_cosine_hemisphere(float cos_theta) { return cos_theta > 0.0f ? cos_theta * kInvPi : 0.0f; }
vec2 invert_cosine_hemisphere(const vec3& w);

// Uniform point on a triangle as barycentrics (b1, b2); b0 = 1 - b1 - b2.
// Uses the low-distortion map of Heitz (2019), "A Low-Distortion Map Between
// Triangle and Square".
vec2 sample_uniform_triangle(vec2 u);
inline float pdf_uniform_triangle(float area) { return 1.0f / area; }

// 1D tent of half-width r centred at 0.
float sample_tent(float u, float r);
inline float pdf_tent(float x, float r) {
  const float ax = std::abs(x);
  return ax < r ? (r - ax) / (r * r) : 0.0f;
}

// A discrete distribution over n items proportional to non-negative weights,
// sampled by inverting its CDF (binary search).
class DiscreteDistribution {
 public:
  DiscreteDistribution() = default;
  explicit DiscreteDistribution(std::span<const float> weights);

  struct Sample {
    size_t index;
    float pmf;
    float u_remapped;  // the leftover uniform in [0,1), reusable for another choice
  };
  Sample sample(float u) const;
  float pmf(size_t i) const { return i < pmf_.size() ? pmf_[i] : 0.0f; }
  size_t size() const { return pmf_.size(); }
  double total() const { return total_; }

 private:
  std::vector<double> cdf_;  // cdf_[i] = sum of pmf of items < i; cdf_.back() = 1
  std::vector<float> pmf_;
  double total_ = 0.0;
};

}  // namespace pv
