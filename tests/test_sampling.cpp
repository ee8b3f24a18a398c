// Deterministic checks of the warping helpers (the chi-square tests in
// test_chi2.cpp check their distributions).
#include "sampling/sampling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

using namespace pv;

TEST(Sampling, CosineHemisphereIsUnit) {
  for (int j = 0; j <= 64; ++j)
    for (int i = 0; i <= 64; ++i) {
      const vec2 u(std::min(i / 64.0f, 0x1.fffffep-1f), std::min(j / 64.0f, 0x1.fffffep-1f));
      const vec3 w = sample_cosine_hemisphere(u);
      EXPECT_NEAR(glm::length(w), 1.0f, 1e-6f) << u.x << " " << u.y;
      EXPECT_GE(w.z, 0.0f);
    }
}

// The polynomial sine and cosine match the double-precision library within
// 2 float ulps (relative 2^-22) over their whole domain [-pi/4, pi/4].
TEST(Sampling, CosSinQuarterWithinTwoUlps) {
  const int n = 200001;
  double worst_c = 0.0, worst_s = 0.0;
  for (int i = 0; i < n; ++i) {
    const float x = -kPi / 4.0f + (kPi / 2.0f) * float(i) / float(n - 1);
    const vec2 cs = cos_sin_quarter(x);
    const double c = std::cos(double(x)), s = std::sin(double(x));
    worst_c = std::max(worst_c, std::abs(cs.x - c) / std::abs(c));
    if (s != 0.0) worst_s = std::max(worst_s, std::abs(cs.y - s) / std::abs(s));
  }
  EXPECT_LT(worst_c, 0x1p-22);
  EXPECT_LT(worst_s, 0x1p-22);
  EXPECT_EQ(cos_sin_quarter(0.0f), vec2(1.0f, 0.0f));
}

// The concentric map sends the square's edges to the circle and its centre to 0.
TEST(Sampling, ConcentricDiskEdgesAndCentre) {
  EXPECT_EQ(sample_concentric_disk({0.5f, 0.5f}), vec2(0.0f));
  for (int i = 0; i <= 1000; ++i) {
    const float t = float(i) / 1000.0f;
    for (const vec2 u : {vec2(0.0f, t), vec2(t, 0.0f)}) EXPECT_NEAR(glm::length(sample_concentric_disk(u)), 1.0f, 1e-6f);
  }
  // Axis points land on the axes.
  const vec2 right = sample_concentric_disk({0.75f, 0.5f});
  EXPECT_NEAR(right.x, 0.5f, 1e-7f);
  EXPECT_NEAR(right.y, 0.0f, 1e-7f);
  const vec2 up = sample_concentric_disk({0.5f, 0.75f});
  EXPECT_NEAR(up.x, 0.0f, 1e-7f);
  EXPECT_NEAR(up.y, 0.5f, 1e-7f);
}

TEST(AliasTable, PmfIsNormalisedWeight) {
  const std::vector<float> w = {2.0f, 0.0f, 6.0f, 1.0f, 0.0f, 1.0f};
  const AliasTable t(w);
  ASSERT_EQ(t.size(), w.size());
  EXPECT_DOUBLE_EQ(t.total(), 10.0);
  for (size_t i = 0; i < w.size(); ++i) EXPECT_FLOAT_EQ(t.pmf(i), w[i] / 10.0f);
  EXPECT_EQ(t.pmf(w.size()), 0.0f);
}

// A stratified sweep of u hits each item with its probability to within one
// stratum per bucket, never hits a zero-weight item, and reports the pmf of
// what it picked; the ends of [0, 1) are safe.
TEST(AliasTable, StratifiedFrequenciesAndZeroWeights) {
  const std::vector<float> w = {0.0f, 1e-3f, 3.0f, 0.0f, 7.5f, 0.5f, 12.0f, 0.0f};
  const AliasTable t(w);
  const int n = 1 << 20;
  std::vector<int> counts(w.size(), 0);
  for (int i = 0; i < n; ++i) {
    const float u = (float(i) + 0.5f) / float(n);
    const auto s = t.sample(u);
    ASSERT_LT(s.index, w.size());
    ASSERT_EQ(t.sample_index(u), s.index) << u;  // the light sample's shortcut picks the same item
    EXPECT_EQ(s.pmf, t.pmf(s.index));
    EXPECT_GE(s.u_remapped, 0.0f);
    EXPECT_LT(s.u_remapped, 1.0f);
    ++counts[s.index];
  }
  for (size_t i = 0; i < w.size(); ++i) {
    if (w[i] == 0.0f) {
      EXPECT_EQ(counts[i], 0) << i;
    }
    EXPECT_NEAR(double(counts[i]) / n, t.pmf(i), double(w.size() + 1) / n) << i;
  }
  for (float u : {0.0f, 0x1.fffffep-1f, 0.125f, 0.5f}) {
    EXPECT_GT(w[t.sample(u).index], 0.0f) << u;
    EXPECT_EQ(t.sample_index(u), t.sample(u).index) << u;
  }
}

TEST(AliasTable, SinglePositiveWeightIsAlwaysChosen) {
  const AliasTable t(std::vector<float>{0.0f, 0.0f, 4.0f, 0.0f});
  for (int i = 0; i < 1000; ++i) {
    const auto s = t.sample(std::min(float(i) / 999.0f, 0x1.fffffep-1f));
    EXPECT_EQ(s.index, 2u);
    EXPECT_EQ(s.pmf, 1.0f);
  }
}

TEST(AliasTable, RejectsBadWeights) {
  EXPECT_THROW(AliasTable(std::vector<float>{}), std::invalid_argument);
  EXPECT_THROW(AliasTable(std::vector<float>{0.0f, 0.0f}), std::invalid_argument);
  EXPECT_THROW(AliasTable(std::vector<float>{1.0f, -1.0f}), std::invalid_argument);
  EXPECT_THROW(AliasTable(std::vector<float>{1.0f, NAN}), std::invalid_argument);
  EXPECT_THROW(AliasTable(std::vector<float>{1.0f, INFINITY}), std::invalid_argument);
}
