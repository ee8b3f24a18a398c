// Warping functions as pure sample_/pdf_ pairs. Each takes its uniform random
// numbers as arguments (never an RNG) so it can be tested with fixed inputs.
#pragma once

#include "base/math.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace pv {

// (cos x, sin x) for |x| <= pi/4 by minimax polynomials (the Cephes
// coefficients), accurate to about 1 float ulp there.
inline vec2 cos_sin_quarter(float x) {
  const float x2 = x * x;
  const float s = x + x * x2 * (-1.6666654611e-1f + x2 * (8.3321608736e-3f + x2 * -1.9515295891e-4f));
  const float c = 1.0f - 0.5f * x2 +
                  x2 * x2 * (4.166664568298827e-2f + x2 * (-1.388731625493765e-3f + x2 * 2.443315711809948e-5f));
  return {c, s};
}

// Shirley-Chiu concentric map from [0,1)^2 to the unit disk (area preserving).
// The angle always lies within pi/4 of an axis, so a short polynomial gives its
// sine and cosine to about 1 float ulp (no libm call in the path loop).
inline vec2 sample_concentric_disk(vec2 u) {
  const vec2 o = 2.0f * u - vec2(1.0f);
  if (o.x == 0.0f && o.y == 0.0f) return vec2(0.0f);
  const bool x_major = std::abs(o.x) > std::abs(o.y);
  const float r = x_major ? o.x : o.y;
  const float phi = (kPi / 4.0f) * (x_major ? o.y / o.x : o.x / o.y);  // in [-pi/4, pi/4]
  const vec2 cs = cos_sin_quarter(phi);
  // x-major: theta = phi; y-major: theta = pi/2 - phi, so cos and sin swap.
  return r * (x_major ? cs : vec2(cs.y, cs.x));
}
// Its density per unit area: uniform over the unit disk.
inline float pdf_concentric_disk(vec2 p) { return glm::dot(p, p) <= 1.0f ? kInvPi : 0.0f; }
// Inverse of sample_concentric_disk for points inside the unit disk.
vec2 invert_concentric_disk(vec2 p);

// Cosine-weighted direction on the hemisphere around +z (Malley's method).
inline vec3 sample_cosine_hemisphere(vec2 u) {
  const vec2 d = sample_concentric_disk(u);
  return {d.x, d.y, std::sqrt(std::max(0.0f, 1.0f - d.x * d.x - d.y * d.y))};
}
inline float pdf_cosine_hemisphere(float cos_theta) { return cos_theta > 0.0f ? cos_theta * kInvPi : 0.0f; }
vec2 invert_cosine_hemisphere(const vec3& w);

// Uniform point on a triangle as barycentrics (b1, b2); b0 = 1 - b1 - b2.
// Uses the low-distortion map of Heitz (2019), "A Low-Distortion Map Between
// Triangle and Square".
inline vec2 sample_uniform_triangle(vec2 u) {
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
inline float pdf_uniform_triangle(float area) { return 1.0f / area; }

// 1D tent of half-width r centred at 0.
float sample_tent(float u, float r);
inline float pdf_tent(float x, float r) {
  const float ax = std::abs(x);
  return ax < r ? (r - ax) / (r * r) : 0.0f;
}

// A discrete distribution over n items proportional to non-negative weights,
// sampled in constant time with Walker's alias method (Vose's construction):
// u picks a bucket, and the bucket's threshold picks its own item or its alias.
// Items of zero weight are never chosen.
class AliasTable {
 public:
  AliasTable() = default;
  explicit AliasTable(std::span<const float> weights);

  struct Sample {
    size_t index;
    float pmf;
    float u_remapped;  // the leftover uniform in [0,1), reusable for another choice
  };
  Sample sample(float u) const {
    const auto [i, up] = bucket_of(u);
    const Bucket& b = buckets_[size_t(i)];
    if (up < b.threshold) return {size_t(i), pmf_[size_t(i)], std::min(up / b.threshold, 0x1.fffffep-1f)};
    return {b.alias, pmf_[b.alias], std::min((up - b.threshold) / (1.0f - b.threshold), 0x1.fffffep-1f)};
  }
  // sample(u).index alone, inlined: the light sample needs no pmf or
  // leftover, and their division lay on its critical path.
  [[gnu::always_inline]] size_t sample_index(float u) const {
    const auto [i, up] = bucket_of(u);
    const Bucket* b = buckets_.data();
    return up < b[i].threshold ? size_t(i) : size_t(b[i].alias);
  }
  float pmf(size_t i) const { return i < pmf_.size() ? pmf_[i] : 0.0f; }
  size_t size() const { return pmf_.size(); }
  double total() const { return total_; }

 private:
  struct Bucket {
    float threshold;  // probability of keeping the bucket's own item
    uint32_t alias;   // the item chosen otherwise
  };
  // The bucket u falls in, and u's position within it in [0, 1). An int
  // index (tables hold fewer than 2^31 items): the batch loop's lane kernel
  // vectorises sample_index, and GCC gathers by int indices only.
  struct BucketPosition {
    int bucket;
    float u;
  };
  [[gnu::always_inline]] BucketPosition bucket_of(float u) const {
    const float scaled = u * float(buckets_.size());
    const int i = std::min(int(scaled), int(buckets_.size()) - 1);
    return {i, std::min(scaled - float(i), 0x1.fffffep-1f)};
  }
  std::vector<Bucket> buckets_;
  std::vector<float> pmf_;
  double total_ = 0.0;
};

// A piecewise-constant density on [0, 1) with n equal cells of non-negative
// weights f[i]: p(x) = f[i] / mean(f) in cell i. Sampled by inverting its CDF
// (binary search, then linear within the cell), so neighbouring u stay
// neighbouring x: stratified or low-discrepancy inputs keep their structure.
class PiecewiseConstant1D {
 public:
  PiecewiseConstant1D() = default;
  explicit PiecewiseConstant1D(std::span<const float> f);

  struct Sample {
    float x;    // in [0, 1)
    float pdf;  // density of x
    size_t cell;
  };
  Sample sample(float u) const;
  float pdf(float x) const;
  size_t size() const { return f_.size(); }
  double integral() const { return integral_; }  // mean(f): the integral of f over [0, 1)
  // The cell holding x: floor(x n), exactly (the product is exact in double).
  static size_t cell_of(float x, size_t n) { return std::min(size_t(double(x) * double(n)), n - 1); }

 private:
  std::vector<float> f_;
  std::vector<double> cdf_;  // n + 1 entries, cdf_[0] = 0, cdf_[n] = 1
  double integral_ = 0.0;
};

// A piecewise-constant density on [0, 1)^2 over an nu x nv grid of weights
// (row-major, v rows of u cells): the marginal over v picks a row, the row's
// conditional picks u (pbrt-v4's PiecewiseConstant2D).
class PiecewiseConstant2D {
 public:
  PiecewiseConstant2D() = default;
  PiecewiseConstant2D(std::span<const float> f, int nu, int nv);

  struct Sample {
    vec2 uv;
    float pdf;  // density with respect to area in [0, 1)^2
  };
  Sample sample(vec2 u) const;
  float pdf(vec2 uv) const;
  double integral() const { return marginal_.integral(); }
  bool empty() const { return rows_.empty(); }

 private:
  std::vector<PiecewiseConstant1D> rows_;  // conditional densities p(u | v)
  PiecewiseConstant1D marginal_;           // p(v)
};

}  // namespace pv
