#include "film/filter.h"

#include <cmath>

namespace pv {
namespace {

constexpr float kGaussianSigma = 0.5f;
constexpr float kGaussianRadius = 1.5f;

float gaussian_1d(float x) {
  const float g = std::exp(-x * x / (2.0f * kGaussianSigma * kGaussianSigma));
  const float edge = std::exp(-kGaussianRadius * kGaussianRadius / (2.0f * kGaussianSigma * kGaussianSigma));
  return std::abs(x) < kGaussianRadius ? g - edge : 0.0f;
}

}  // namespace

float filter_radius(FilterType f) {
  switch (f) {
    case FilterType::box: return 0.5f;
    case FilterType::tent: return 1.0f;
    case FilterType::gaussian: return kGaussianRadius;
  }
  return 0.5f;
}

float eval_filter(FilterType f, vec2 o) {
  switch (f) {
    case FilterType::box: return (std::abs(o.x) <= 0.5f && std::abs(o.y) <= 0.5f) ? 1.0f : 0.0f;
    case FilterType::tent: return glm::max(0.0f, 1.0f - std::abs(o.x)) * glm::max(0.0f, 1.0f - std::abs(o.y));
    case FilterType::gaussian: return gaussian_1d(o.x) * gaussian_1d(o.y);
  }
  return 0.0f;
}

float pdf_filter(FilterType f, vec2 o) {
  switch (f) {
    case FilterType::box: return (std::abs(o.x) <= 0.5f && std::abs(o.y) <= 0.5f) ? 1.0f : 0.0f;
    case FilterType::tent: return pdf_tent(o.x, 1.0f) * pdf_tent(o.y, 1.0f);
    case FilterType::gaussian: return pdf_tent(o.x, kGaussianRadius) * pdf_tent(o.y, kGaussianRadius);
  }
  return 0.0f;
}

FilterSample sample_filter(FilterType f, vec2 u) {
  switch (f) {
    case FilterType::box: return {u - vec2(0.5f), 1.0f};
    case FilterType::tent: return {vec2(sample_tent(u.x, 1.0f), sample_tent(u.y, 1.0f)), 1.0f};
    case FilterType::gaussian: {
      const vec2 o(sample_tent(u.x, kGaussianRadius), sample_tent(u.y, kGaussianRadius));
      const float p = pdf_filter(f, o);
      return {o, p > 0.0f ? eval_filter(f, o) / p : 0.0f};
    }
  }
  return {vec2(0.0f), 0.0f};
}

}  // namespace pv
