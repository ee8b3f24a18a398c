#include "sampling/sampling.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace pv {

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

vec2 invert_cosine_hemisphere(const vec3& w) { return invert_concentric_disk(vec2(w.x, w.y)); }

float sample_tent(float u, float r) {
  // Pick a side, then invert the linear ramp's CDF on that side.
  if (u < 0.5f) {
    const float v = u * 2.0f;  // [0,1)
    return -r + r * std::sqrt(v);
  }
  const float v = (u - 0.5f) * 2.0f;
  return r - r * std::sqrt(1.0f - v);
}

AliasTable::AliasTable(std::span<const float> weights) {
  const size_t n = weights.size();
  if (n == 0) throw std::invalid_argument("AliasTable: no weights");
  if (n > size_t(std::numeric_limits<int32_t>::max())) throw std::invalid_argument("AliasTable: too many weights");
  double sum = 0.0;
  for (float w : weights) {
    if (!(w >= 0.0f) || !std::isfinite(w)) throw std::invalid_argument("AliasTable: weights must be finite and non-negative");
    sum += w;
  }
  if (!(sum > 0.0)) throw std::invalid_argument("AliasTable: weights sum to zero");
  total_ = sum;
  pmf_.resize(n);
  buckets_.resize(n);
  // Each item's share in units of one bucket; fill the small ones from the large.
  std::vector<double> share(n);
  std::vector<uint32_t> small, large;
  for (size_t i = 0; i < n; ++i) {
    pmf_[i] = static_cast<float>(weights[i] / sum);
    share[i] = weights[i] / sum * double(n);
    (share[i] < 1.0 ? small : large).push_back(uint32_t(i));
  }
  while (!small.empty() && !large.empty()) {
    const uint32_t s = small.back(), l = large.back();
    small.pop_back();
    buckets_[s] = {static_cast<float>(share[s]), l};
    share[l] -= 1.0 - share[s];
    if (share[l] < 1.0) {
      large.pop_back();
      small.push_back(l);
    }
  }
  // Whatever is left has a share of 1 up to rounding. A zero-weight item must
  // still never be picked: give its bucket wholly to a positive item.
  const uint32_t positive = uint32_t(std::find_if(weights.begin(), weights.end(), [](float w) { return w > 0.0f; }) -
                                     weights.begin());
  for (const auto* rest : {&small, &large})
    for (uint32_t i : *rest) buckets_[i] = weights[i] > 0.0f ? Bucket{1.0f, i} : Bucket{0.0f, positive};
}

PiecewiseConstant1D::PiecewiseConstant1D(std::span<const float> f) : f_(f.begin(), f.end()) {
  const size_t n = f_.size();
  if (n == 0) throw std::invalid_argument("PiecewiseConstant1D: no cells");
  if (n > (size_t(1) << 24)) throw std::invalid_argument("PiecewiseConstant1D: more than 2^24 cells");
  cdf_.assign(n + 1, 0.0);
  for (size_t i = 0; i < n; ++i) {
    if (!(f_[i] >= 0.0f) || !std::isfinite(f_[i]))
      throw std::invalid_argument("PiecewiseConstant1D: weights must be finite and non-negative");
    cdf_[i + 1] = cdf_[i] + double(f_[i]) / double(n);
  }
  integral_ = cdf_[n];
  if (integral_ > 0.0) {
    for (double& c : cdf_) c /= integral_;
  } else {  // all zero: uniform, as a density must integrate to one
    for (size_t i = 0; i <= n; ++i) cdf_[i] = double(i) / double(n);
  }
  cdf_[n] = 1.0;
}

PiecewiseConstant1D::Sample PiecewiseConstant1D::sample(float u) const {
  const size_t n = f_.size();
  // The last cell whose CDF start is <= u (cells of zero width are never chosen).
  const auto it = std::upper_bound(cdf_.begin(), cdf_.end(), double(u));
  const size_t cell = std::min(size_t(std::max<std::ptrdiff_t>(it - cdf_.begin() - 1, 0)), n - 1);
  const double width = cdf_[cell + 1] - cdf_[cell];
  const double t = width > 0.0 ? (double(u) - cdf_[cell]) / width : 0.0;
  // x stays in the sampled cell after rounding, so pdf(x) gives back this
  // density: it is clamped to the cell's 24-bit fractions k / 2^24, those
  // with cell / n <= k / 2^24 < (cell + 1) / n (at least one, as n <= 2^24).
  auto first_fraction = [n](size_t c) { return float(((uint64_t(c) << 24) + n - 1) / n) * 0x1p-24f; };
  const float x = std::clamp(float((double(cell) + t) / double(n)), first_fraction(cell),
                             first_fraction(cell + 1) - 0x1p-24f);
  return {x, float(width * double(n)), cell};
}

float PiecewiseConstant1D::pdf(float x) const {
  if (!(x >= 0.0f && x < 1.0f)) return 0.0f;
  const size_t n = f_.size();
  const size_t cell = cell_of(x, n);
  return float((cdf_[cell + 1] - cdf_[cell]) * double(n));
}

PiecewiseConstant2D::PiecewiseConstant2D(std::span<const float> f, int nu, int nv) {
  if (nu <= 0 || nv <= 0 || f.size() != size_t(nu) * size_t(nv))
    throw std::invalid_argument("PiecewiseConstant2D: the grid does not match its weights");
  std::vector<float> row_integrals(static_cast<size_t>(nv));
  rows_.reserve(size_t(nv));
  for (int v = 0; v < nv; ++v) {
    rows_.emplace_back(f.subspan(size_t(v) * size_t(nu), size_t(nu)));
    row_integrals[size_t(v)] = float(rows_.back().integral());
  }
  marginal_ = PiecewiseConstant1D(row_integrals);
}

PiecewiseConstant2D::Sample PiecewiseConstant2D::sample(vec2 u) const {
  const auto v = marginal_.sample(u.y);
  const auto x = rows_[v.cell].sample(u.x);
  return {vec2(x.x, v.x), x.pdf * v.pdf};
}

float PiecewiseConstant2D::pdf(vec2 uv) const {
  if (!(uv.y >= 0.0f && uv.y < 1.0f)) return 0.0f;
  const size_t row = PiecewiseConstant1D::cell_of(uv.y, rows_.size());
  return marginal_.pdf(uv.y) * rows_[row].pdf(uv.x);
}

}  // namespace pv
