// The samplers' numbers: the independent sampler reproduces Rng's stream; the
// Owen-scrambled Sobol sampler gives values in [0, 1), uniform per dimension
// and per 2D pair (chi-square over pixels, where each pixel's scramble is an
// independent draw), power-of-two prefixes that are nets (one point in each
// elementary interval), decorrelated groups, and different scrambles per pixel.
#include "accuracy_util.h"
#include "scene/camera.h"
#include "sampling/sampler.h"
#include "sampling/sobol_lanes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>
#include <vector>

namespace pv::test {
namespace {

// Chi-square tests in this file (for the Sidak-corrected level).
constexpr int kChi2Tests = 4 * 4 + 4 * 2 + 3;

TEST(Sampler, SobolMatricesAreJoeKuo) {
  // The first points of the 4D Sobol sequence as Joe and Kuo's program lists
  // them (in Gray-code order: point i is sobol(i ^ (i >> 1))).
  const double expected[8][4] = {{0, 0, 0, 0},
                                 {0.5, 0.5, 0.5, 0.5},
                                 {0.75, 0.25, 0.25, 0.25},
                                 {0.25, 0.75, 0.75, 0.75},
                                 {0.375, 0.375, 0.625, 0.875},
                                 {0.875, 0.875, 0.125, 0.375},
                                 {0.625, 0.125, 0.875, 0.625},
                                 {0.125, 0.625, 0.375, 0.125}};
  for (uint32_t i = 0; i < 8; ++i)
    for (int d = 0; d < kSobolDimensions; ++d)
      EXPECT_EQ(double(sobol(i ^ (i >> 1), d)) * 0x1p-32, expected[i][d]) << "point " << i << " dim " << d;
}

TEST(Sampler, ByteTablesGiveTheSobolPoint) {
  for (uint32_t i = 0; i < 200000; ++i) {
    const uint32_t index = i * 2654435761u;  // every bit position in use
    const Sobol4 p = sobol_4d_reversed(reverse_bits(index));
    for (int d = 0; d < kSobolDimensions; ++d) ASSERT_EQ(p[size_t(d)], reverse_bits(sobol(index, d))) << index << " " << d;
  }
}

// The batch loop's pairs, made in lanes across paths for each instruction
// set this machine runs (with GFNI's bit reversal where it has it), are
// the scalar definition's bits, whether made into the samplers or into
// lanes by slot (SobolPairLanes, which the lane passes read): for a subset
// of the paths in any order, for every pair from the filter's on, and
// whatever pair each sampler held before.
TEST(Sampler, SobolPairsInLanesGiveTheScalarDefinitionsBits) {
  constexpr size_t kPaths = 300;  // several chunks of the kernel, the last one partial
  std::vector<uint32_t> paths;
  for (uint32_t i = 0; i < kPaths; ++i)
    if (i % 3 != 1) paths.push_back((i * 7919u) % kPaths);  // a subset, shuffled
  int checked = 0;
  for (LaneIsa isa : runnable_lane_isas())
    for (uint64_t seed : {0ull, 5ull})
      for (uint32_t pair : {0u, 1u, 2u, 7u, 31u}) {
        SCOPED_TRACE(testing::Message() << "isa " << int(isa) << " seed " << seed << " pair " << pair);
        std::vector<SobolSampler> samplers;
        for (uint32_t i = 0; i < kPaths; ++i) {
          samplers.emplace_back(uint64_t(i) * 977u, i * 37u + uint32_t(seed), seed);
          samplers.back().leave_pairs_to_batch();
          if (i % 2) samplers.back().bits(2 * (pair + 1), 0);  // another pair held before
        }
        SobolPairLanes lanes(paths.size());
        make_sobol_pairs(samplers.data(), paths.data(), paths.size(), pair, lanes, isa);
        make_sobol_pairs(samplers.data(), paths.data(), paths.size(), pair, isa);
        for (size_t q = 0; q < paths.size(); ++q) {
          const uint32_t i = paths[q];
          const uint32_t sample = i * 37u + uint32_t(seed);
          const uint64_t pixel_seed = sobol_pixel_seed(uint64_t(i) * 977u, sample, seed);
          SobolSampler& s = samplers[i];
          for (uint32_t group = (pair == 0 ? 0 : 2 * pair - 1); group <= 2 * pair; ++group)
            for (uint32_t dim = 0; dim < 4; ++dim) {
              const uint32_t want = owen_sobol_bits(pixel_seed, sample >> 1, group, dim);
              ASSERT_EQ(lanes.bits({group, dim})[q], want) << "path " << i << " group " << group << " dim " << dim;
              ASSERT_EQ(s.bits(group, dim), want) << "path " << i << " group " << group << " dim " << dim;
              ++checked;
            }
        }
      }
  const int groups = 1 + 2 * 4;  // pair 0 has one group that is read
  EXPECT_EQ(checked, int(runnable_lane_isas().size()) * 2 * groups * 4 * int(paths.size()));
}

// The sampler makes two groups' coordinates together in SIMD lanes: they
// are the bits of the scalar definition, for any order of requests.
TEST(Sampler, SobolSamplerGivesTheScalarDefinitionsBits) {
  int checked = 0;
  for (uint64_t pixel : {0ull, 1ull, 77ull, 65535ull, 0xfedcba987654ull})
    for (uint64_t seed : {0ull, 3ull, 1ull << 40})
      for (uint32_t sample = 0; sample < 300; sample += 7) {
        const uint64_t pixel_seed = sobol_pixel_seed(pixel, sample, seed);
        SobolSampler s(pixel, sample, seed);
        if (sample % 2) s.leave_pairs_to_batch();  // pairs made as asked for, without the hint
        s.prepare(sample_layout::light_point(int(sample % 5)));
        // Groups out of order and back again, dimensions in any order.
        for (uint32_t group : {0u, 1u, 2u, 9u, 2u, 40u, 0u})
          for (uint32_t dim : {3u, 0u, 2u, 1u, 0u}) {
            ASSERT_EQ(s.bits(group, dim), owen_sobol_bits(pixel_seed, sample >> 1, group, dim))
                << "pixel " << pixel << " seed " << seed << " sample " << sample << " group " << group << " dim " << dim;
            ++checked;
          }
      }
  EXPECT_EQ(checked, 5 * 3 * 43 * 7 * 5);
  // The vector forms are the scalar ones lane by lane.
  for (uint32_t i = 0; i < 10000; ++i) {
    const uint32_t x = i * 2654435761u, seed = i * 0x9e3779b9u + 1u;
    const U32x8 v = {x, ~x, x ^ 0x5555u, x + 1u, x * 3u, x >> 3, 0u, ~0u},
                seeds = {seed, seed + 1u, ~seed, seed * 3u, 0u, 1u, seed ^ x, ~0u};
    U32x8 r = v, p = v;
    reverse_bits_lanes(r);
    laine_karras_permutation_lanes(p, seeds);
    for (size_t k = 0; k < 8; ++k) {
      ASSERT_EQ(r[k], reverse_bits(uint32_t(v[k])));
      ASSERT_EQ(p[k], laine_karras_permutation(uint32_t(v[k]), uint32_t(seeds[k])));
    }
  }
}

TEST(Sampler, NestedUniformScrambleIsABijectionThatKeepsPrefixes) {
  // Each output's top k bits depend on the input's top k bits only: the
  // 2^8 values with the same top 8 bits map onto 2^8 values sharing theirs.
  for (uint32_t seed : {1u, 0xdeadbeefu, 12345u}) {
    std::set<uint32_t> images;
    for (uint32_t hi = 0; hi < 256; ++hi) {
      const uint32_t top = nested_uniform_scramble(hi << 24, seed) >> 24;
      for (uint32_t lo : {0u, 1u, 0xffffu, 0xffffffu}) EXPECT_EQ(nested_uniform_scramble((hi << 24) | lo, seed) >> 24, top);
      images.insert(top);
    }
    EXPECT_EQ(images.size(), 256u) << "not a bijection of the top 8 bits, seed " << seed;
  }
}

TEST(Sampler, IndependentSamplerIsTheRngStream) {
  Rng rng(17, 3, 5);
  IndependentSampler s(17, 3, 5);
  for (int i = 0; i < 100; ++i) {
    const float a = rng.next_float();
    const vec2 b = rng.next_2d();
    EXPECT_EQ(s.get_1d(sample_layout::roulette(i)), a);
    EXPECT_EQ(s.get_2d(sample_layout::light_point(i)), b);
  }
}

std::vector<SampleDimension> groups_to_test() {
  return {sample_layout::filter(), sample_layout::light_point(0), sample_layout::bsdf_direction(0),
          sample_layout::bsdf_direction(5)};
}

// Over many pixels at one sample index, each value is an independent draw
// of a uniform variable (the pixel's scramble): chi-square per dimension.
TEST(Sampler, SobolValuesAreUniformPerDimension) {
  constexpr int kPixels = 40000, kBins = 64;
  for (const SampleDimension g : groups_to_test()) {
    for (uint32_t dim = 0; dim < 4; ++dim) {
      for (uint32_t index : {0u, 37u}) {
        if (index == 37u && dim > 0) continue;  // two indices for dim 0, one for the others: 4 x 4 + ... tests
        std::vector<double> observed(kBins, 0.0), expected(kBins, double(kPixels) / kBins);
        for (int p = 0; p < kPixels; ++p) {
          SobolSampler s(uint64_t(p), index, 99);
          const float u = s.get_1d({g.group, dim});
          ASSERT_GE(u, 0.0f);
          ASSERT_LT(u, 1.0f);
          observed[size_t(u * kBins)] += 1.0;
        }
        const Chi2Result r = chi2_test(observed, expected);
        EXPECT_GT(r.p_value, sidak(kChi2FamilyAlpha, kChi2Tests))
            << "group " << g.group << " dim " << dim << " index " << index << " chi2 " << r.statistic;
      }
    }
  }
}

TEST(Sampler, SobolPairsAreUniform) {
  constexpr int kPixels = 40000, kBins = 16;
  for (const SampleDimension g : groups_to_test()) {
    for (uint32_t first : {0u, 2u}) {  // (0, 1), the 2D quantities, and (2, 3)
      std::vector<double> observed(kBins * kBins, 0.0), expected(kBins * kBins, double(kPixels) / (kBins * kBins));
      for (int p = 0; p < kPixels; ++p) {
        SobolSampler s(uint64_t(p), 5, 3);
        const vec2 u = s.get_2d({g.group, first});
        observed[size_t(u.y * kBins) * kBins + size_t(u.x * kBins)] += 1.0;
      }
      const Chi2Result r = chi2_test(observed, expected);
      EXPECT_GT(r.p_value, sidak(kChi2FamilyAlpha, kChi2Tests)) << "group " << g.group << " dims " << first << ","
                                                                 << first + 1 << " chi2 " << r.statistic;
    }
  }
}

// Within one pixel, along the sample index: the first 2^k even (and odd)
// samples of dims (0, 1) of every group put exactly one point in each elementary interval
// [a / 2^j, (a + 1) / 2^j) x [b / 2^(k-j), (b + 1) / 2^(k-j)), for every j.
TEST(Sampler, SobolPowerOfTwoPrefixesAreNets) {
  for (const uint64_t pixel : {0ull, 1ull, 4097ull, 123456789ull}) {
    for (const uint64_t seed : {0ull, 7ull}) {
      for (const SampleDimension g : groups_to_test()) {
        for (uint32_t half : {0u, 1u}) {
        std::vector<vec2> points;
        for (uint32_t i = 0; i < 1024; ++i) {
          SobolSampler s(pixel, 2 * i + half, seed);
          points.push_back(s.get_2d(g));
        }
        for (int k = 2; k <= 10; ++k) {
          const size_t n = size_t(1) << k;
          for (int j = 0; j <= k; ++j) {
            std::vector<int> count(n, 0);
            for (size_t i = 0; i < n; ++i) {
              const size_t a = size_t(points[i].x * float(1 << j)), b = size_t(points[i].y * float(1 << (k - j)));
              ++count[(a << (k - j)) | b];
            }
            for (size_t c = 0; c < n; ++c)
              ASSERT_EQ(count[c], 1) << "pixel " << pixel << " seed " << seed << " group " << g.group << " 2^" << k
                                     << " points, intervals 2^-" << j << " x 2^-" << k - j << ", interval " << c;
          }
        }
        }
      }
    }
  }
}

// Pairs of different groups' values within one pixel are independent:
// chi-square on (group a dim 0, group b dim 0) over the sample index and
// over pixels.
TEST(Sampler, SobolGroupsAreDecorrelated) {
  constexpr int kBins = 16;
  const std::pair<SampleDimension, SampleDimension> pairs[] = {
      {sample_layout::filter(), sample_layout::light_point(0)},
      {sample_layout::light_point(0), sample_layout::bsdf_direction(0)},
      {sample_layout::bsdf_direction(0), sample_layout::bsdf_direction(1)}};
  for (const auto& [a, b] : pairs) {
    std::vector<double> observed(kBins * kBins, 0.0);
    int n = 0;
    for (uint64_t pixel = 0; pixel < 16; ++pixel)
      for (uint32_t i = 0; i < 4096; ++i, ++n) {
        SobolSampler s(pixel, i, 11);
        const float ua = s.get_1d(a), ub = s.get_1d(b);
        observed[size_t(ua * kBins) * kBins + size_t(ub * kBins)] += 1.0;
      }
    const std::vector<double> expected(kBins * kBins, double(n) / (kBins * kBins));
    const Chi2Result r = chi2_test(observed, expected);
    EXPECT_GT(r.p_value, sidak(kChi2FamilyAlpha, kChi2Tests)) << "groups " << a.group << ", " << b.group << " chi2 "
                                                               << r.statistic;
  }
}

TEST(Sampler, SobolScramblesDifferPerPixelAndSeed) {
  std::set<uint32_t> seen;
  for (uint64_t pixel = 0; pixel < 64; ++pixel)
    for (uint64_t seed = 0; seed < 4; ++seed) {
      SobolSampler s(pixel, 0, seed);
      seen.insert(s.bits(0, 0));
    }
  EXPECT_EQ(seen.size(), 64u * 4u);
  // Same inputs, same values; any order of requests.
  SobolSampler a(5, 9, 1), b(5, 9, 1);
  const float late = a.get_1d(sample_layout::roulette(3));
  EXPECT_EQ(b.get_1d(sample_layout::filter()), a.get_1d(sample_layout::filter()));
  EXPECT_EQ(b.get_1d(sample_layout::roulette(3)), late);
}

}  // namespace
}  // namespace pv::test
