#include "sampling.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pv {

vec2 sample_concentric_disk(vec2 u) {
  const vec2 o = 2.0f * u - vec2(1.0f);
  if (o.x == 0.0f && o.y == 0.0f) return vec2(0.0f);
  float r, theta;
  if (std::abs(o.x) > std::abs(o.y)) {
    r = o.x;
    theta = (kPi / 4.0f) * (o.y / o.x);
  } else {
    r = o.y;
    theta = (kPi / 2.0f) - (kPi / 4.0f) * (o.x / o.y);
  }
  return r * vec2(std::cos(theta), std::sin(theta));
}

vec2 invert_concentric_disk(vec2 p) {
  const float r = std::sqrt(p.x * p.x + p.y * p.y);
  if (r == 0.0f) return vec2(0.5f);
  float phi = std::atan2(p.y, p.x);  // (-pi, pi]
  if (phi < -kPi / 4.0f) phi += 2.0f * kPi;  // now in [-pi/4, 7pi/4)
  float a, b;
  if (phi < kPi / 4.0f) {  // right wedge: o.x = r, theta = pi/4 * o.y/o.x
    a = r;
    b = phi * a / (kPi / 4.0f);
  } else if (phi < 3.0f * kPi / 4.0f) {  // top wedge: o.y = r
    b = r;
    a = -(phi - kPi / 2.0f) * b / (kPi / 4.0f);
  } else if (phi < 5.0f * kPi / 4.0f) {  // left wedge: o.x = -r, theta = pi + pi/4 * o.y/o.x
    a = -r;
    b = (phi - kPi) * a / (kPi / 4.0f);
  } else {  // bottom wedge: o.y = -r, theta = 3pi/2 - pi/4 * o.x/o.y
    b = -r;
    a = -(phi - 3.0f * kPi / 2.0f) * b / (kPi / 4.0f);
  }
  return 0.5f * (vec2(a, b) + vec2(1.0f));
}

vec3 sample_cosine_hemisphere(vec2 u) {
  const vec2 d = sample_concentric_disk(u);
  const float z = std::sqrt(std::max(0.0f, 1.0f - d.x * d.x - d.y * d.y));
  return {d.x, d.y, z};
}

vec2 invert_cosine_hemisphere(const vec3& w) { return invert_concentric_disk(vec2(w.x, w.y)); }

vec2 sample_uniform_triangle(vec2 u) {
  float b0, b1;
  if (u.x < u.y) {
    b0 = u.x / 2.0f;
    b1 = u.y - b0;
  } else {
    b1 = u.y / 2.0f;
    b0 = u.x - b1;
  }
  return {b1, 1.0f - b0 - b1};
}

float sample_tent(float u, float r) {
  // Pick a side, then invert the linear ramp's CDF on that side.
  if (u < 0.5f) {
    const float v = u * 2.0f;  // [0,1)
    return -r + r * std::sqrt(v);
  }
  const float v = (u - 0.5f) * 2.0f;
  return r - r * std::sqrt(1.0f - v);
}

DiscreteDistribution::DiscreteDistribution(std::span<const float> weights) {
  cdf_.resize(weights.size() + 1);
  pmf_.resize(weights.size());
  double sum = 0.0;
  cdf_[0] = 0.0;
  for (size_t i = 0; i < weights.size(); ++i) {
    if (!(weights[i] >= 0.0f) || !std::isfinite(weights[i]))
      throw std::invalid_argument("DiscreteDistribution: weights must be finite and non-negative");
    sum += weights[i];
    cdf_[i + 1] = sum;
  }
  if (!(sum > 0.0)) throw std::invalid_argument("DiscreteDistribution: weights sum to zero");
  total_ = sum;
  for (size_t i = 0; i < weights.size(); ++i) {
    cdf_[i + 1] /= sum;
    pmf_[i] = static_cast<float>(weights[i] / sum);
  }
  cdf_.back() = 1.0;
}

DiscreteDistribution::Sample DiscreteDistribution::sample(float u) const {
  // First i with cdf_[i+1] > u; zero-weight items (empty intervals) are never chosen.
  const auto it = std::upper_bound(cdf_.begin() + 1, cdf_.end(), static_cast<double>(u));
  size_t i = std::min(static_cast<size_t>(it - cdf_.begin() - 1), pmf_.size() - 1);
  while (pmf_[i] == 0.0f && i > 0) --i;  // u == 1 edge: step back to a real item
  const double width = cdf_[i + 1] - cdf_[i];
  const float rem = width > 0.0 ? static_cast<float>((u - cdf_[i]) / width) : 0.0f;
  return {i, pmf_[i], std::min(rem, 0x1.fffffep-1f)};
}

}  // namespace pv
