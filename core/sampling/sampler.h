// Where a path's random numbers come from. Each decision of the path loop
// asks for its numbers by name (and bounce); the two samplers answer:
//   IndependentSampler: PCG32 numbers in the order they are asked for (the
//     names are ignored);
//   SobolSampler: an Owen-scrambled Sobol sequence over the sample index, one
//     4D point per dimension group, so each decision always reads the same
//     dimension of the sequence whatever other decisions its path took.
// Both are seeded by (pixel, sample index, seed), never by thread.
#pragma once

#include "base/lane_isa.h"
#include "base/math.h"
#include "sampling/rng.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <immintrin.h>

namespace pv {

// The dimension layout of a path: every decision's group and dimension
// within its group, in one place. A group is one 4D point of the Sobol
// sequence; 2D quantities take dimensions (0, 1) of their group, which are
// the best stratified pair.
//   group 0:          film filter (0, 1), lens point (2, 3; read only by a
//                     camera with an aperture, Camera::ray)
//   group 1 + 2b:     bounce b's light point (0, 1), light choice 2, BSDF lobe 3
//   group 2 + 2b:     bounce b's BSDF direction (0, 1), roulette 2 (3 spare)
struct SampleDimension {
  uint32_t group;
  uint32_t dim;  // 0..3; a 2D quantity takes dim and dim + 1
};
namespace sample_layout {
inline constexpr uint32_t kGroupsPerBounce = 2;
inline constexpr SampleDimension filter() { return {0, 0}; }
inline constexpr SampleDimension lens() { return {0, 2}; }
inline constexpr SampleDimension light_point(int bounce) { return {1 + kGroupsPerBounce * uint32_t(bounce), 0}; }
inline constexpr SampleDimension light_choice(int bounce) { return {1 + kGroupsPerBounce * uint32_t(bounce), 2}; }
inline constexpr SampleDimension bsdf_lobe(int bounce) { return {1 + kGroupsPerBounce * uint32_t(bounce), 3}; }
inline constexpr SampleDimension bsdf_direction(int bounce) { return {2 + kGroupsPerBounce * uint32_t(bounce), 0}; }
inline constexpr SampleDimension roulette(int bounce) { return {2 + kGroupsPerBounce * uint32_t(bounce), 2}; }
// The light subpath of bidirectional path tracing (core/integrator/bdpt.cpp)
// takes the same layout in groups of its own, far above any camera path's
// (kHardBounceCap bounces take fewer than 2^18 groups): its start is the
// light choice and point (bounce 0's light point and choice) and the
// emitted direction (bounce 0's BSDF direction); the vertex reached after
// b reflections of light takes bounce b + 1's lobe, direction and roulette.
// The base is even, so that a bounce's two groups stay one Sobol pair.
inline constexpr uint32_t kLightSubpathGroups = 1u << 20;
inline constexpr SampleDimension light_subpath(SampleDimension camera_path) {
  return {kLightSubpathGroups + camera_path.group, camera_path.dim};
}
}  // namespace sample_layout

// 32 bits to a float in [0, 1): the top 24 bits, as Rng::next_float does.
inline float u32_to_unit_float(uint32_t bits) { return static_cast<float>(bits >> 8) * 0x1p-24f; }

// ---- Owen-scrambled Sobol (Burley 2020, "Practical Hash-based Owen Scrambling", JCGT 9(4)) ----

// The bit operations below work on one uint32_t or on 32-bit lanes (GCC/Clang
// vector extension; the sampler makes two groups' four dimensions at once).
// Integer operations only, so each lane gives exactly the scalar bits,
// whatever instructions the target has.
using U32x8 = uint32_t __attribute__((vector_size(32)));
using U32x4 = uint32_t __attribute__((vector_size(16)));
// (In place, by reference: a 32-byte vector passed by value between
// functions built for different targets would change the ABI.)
template <class V>
[[gnu::always_inline]] constexpr void reverse_bits_lanes(V& x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
  x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
  x = (x >> 16) | (x << 16);
}
template <class V>
[[gnu::always_inline]] inline void laine_karras_permutation_lanes(V& x, const V& seed) {
  x ^= x * 0x3d20adeau;
  x += seed;
  x *= (seed >> 16) | 1u;
  x ^= x * 0x05526c56u;
  x ^= x * 0x53a22864u;
}

// The same in two instructions where the machine has GFNI (Zen 4, Ice
// Lake and later): the bits of each byte reversed by an affine map over
// GF(2) (its matrix the anti-diagonal), then the bytes of each 32-bit lane.
// Only for callers built for x86-64-v4 and GFNI, into which it is inlined
// (gnu::flatten; it cannot be inlined into the default-target functions
// between them).
[[gnu::target("arch=x86-64-v4,gfni")]] inline void reverse_bits_gfni(U32x8& x) {
  using U8x32 = uint8_t __attribute__((vector_size(32)));
  const __m256i r = _mm256_gf2p8affine_epi64_epi8(__m256i(x), _mm256_set1_epi64x(0x8040201008040201LL), 0);
  const U8x32 b = U8x32(r);
  x = U32x8(__builtin_shufflevector(b, b, 3, 2, 1, 0, 7, 6, 5, 4, 11, 10, 9, 8, 15, 14, 13, 12, 19, 18, 17, 16, 23, 22,
                                    21, 20, 27, 26, 25, 24, 31, 30, 29, 28));
}

constexpr uint32_t reverse_bits(uint32_t x) {
  reverse_bits_lanes(x);
  return x;
}

// A hash in which each bit depends only on the bits below it (Laine and
// Karras 2011), with Vegdahl's (2021) constants, which scramble better than
// the paper's: on bit-reversed input it is a nested uniform (Owen) scramble.
inline uint32_t laine_karras_permutation(uint32_t x, uint32_t seed) {
  laine_karras_permutation_lanes(x, seed);
  return x;
}

// Owen scrambling of x's bits from the top: each output bit depends on the
// bits above it only. Applied to a Sobol coordinate it randomises the point
// set and keeps it a (t, m, s)-net; applied to an index it permutes the
// indices so that every aligned block of 2^k indices maps onto a set with all
// 2^k different low k bits, which keeps every power-of-two prefix a net.
inline uint32_t nested_uniform_scramble(uint32_t x, uint32_t seed) {
  return reverse_bits(laine_karras_permutation(reverse_bits(x), seed));
}

// (seed becomes the combined hash.)
template <class V>
[[gnu::always_inline]] inline void hash_combine_lanes(V& seed, const V& v) {
  seed ^= v + 0x9e3779b9u + (seed << 6) + (seed >> 2);
}
inline uint32_t hash_combine(uint32_t seed, uint32_t v) {
  hash_combine_lanes(seed, v);
  return seed;
}

// The generator matrices of the first 4 Sobol dimensions, as 32 direction
// numbers each (Joe and Kuo 2008, new-joe-kuo-6.21201: dimension 1 is the
// van der Corput sequence; then (s, a, m) = (1, 0, {1}), (2, 1, {1, 3}),
// (3, 1, {1, 3, 1})).
inline constexpr int kSobolDimensions = 4;
struct SobolPolynomial {
  int s;
  uint32_t a;
  std::array<uint32_t, 3> m;
};
constexpr std::array<uint32_t, 32> sobol_directions(SobolPolynomial p) {
  std::array<uint32_t, 32> v{};
  if (p.s == 0) {  // van der Corput
    for (int i = 0; i < 32; ++i) v[size_t(i)] = 1u << (31 - i);
    return v;
  }
  for (int i = 0; i < 32; ++i) {
    if (i < p.s) {
      v[size_t(i)] = p.m[size_t(i)] << (31 - i);
      continue;
    }
    uint32_t x = v[size_t(i - p.s)] ^ (v[size_t(i - p.s)] >> p.s);
    for (int k = 1; k < p.s; ++k)
      if ((p.a >> (p.s - 1 - k)) & 1u) x ^= v[size_t(i - k)];
    v[size_t(i)] = x;
  }
  return v;
}
inline constexpr std::array<std::array<uint32_t, 32>, kSobolDimensions> kSobolMatrices = {
    sobol_directions({0, 0, {}}), sobol_directions({1, 0, {1}}), sobol_directions({2, 1, {1, 3}}),
    sobol_directions({3, 1, {1, 3, 1}})};

// Coordinate `dim` of Sobol point `index`, as 32 bits of a fraction.
inline uint32_t sobol(uint32_t index, int dim) {
  uint32_t x = 0;
  for (int bit = 0; index != 0; index >>= 1, ++bit)
    if (index & 1u) x ^= kSobolMatrices[size_t(dim)][size_t(bit)];
  return x;
}

// The fast form of the 4D point for the sampler, which works with reversed
// bits: given r = reverse_bits(index), the 4 coordinates bit-reversed,
// reverse_bits(sobol(index, d)). Byte tables of the matrices (16 KB) make it
// four lookups; a loop over the index's bits would cost a mispredicted branch
// for half of them, as a shuffled index's bits are random.
using Sobol4 = std::array<uint32_t, kSobolDimensions>;
struct SobolByteTables {
  // table[p][v][d]: XOR of the reversed direction numbers of dim d for the
  // bits set in v, byte p of the reversed index (its bit 7 - b is index bit 8 (3 - p) + b).
  std::array<std::array<Sobol4, 256>, 4> table{};
};
inline constexpr SobolByteTables kSobolByteTables = [] {
  SobolByteTables t;
  for (size_t p = 0; p < 4; ++p)
    for (uint32_t v = 0; v < 256; ++v)
      for (uint32_t b = 0; b < 8; ++b)
        if ((v >> (7 - b)) & 1u)
          for (size_t d = 0; d < size_t(kSobolDimensions); ++d)
            t.table[p][v][d] ^= reverse_bits(kSobolMatrices[d][8 * (3 - p) + b]);
  return t;
}();
inline Sobol4 sobol_4d_reversed(uint32_t reversed_index) {
  const auto& t = kSobolByteTables.table;
  const Sobol4 &a = t[0][reversed_index & 255u], &b = t[1][(reversed_index >> 8) & 255u],
               &c = t[2][(reversed_index >> 16) & 255u], &e = t[3][reversed_index >> 24];
  Sobol4 x;
  for (size_t d = 0; d < size_t(kSobolDimensions); ++d) x[d] = a[d] ^ b[d] ^ c[d] ^ e[d];
  return x;
}

// The sampler that draws independent PCG32 numbers in the order asked: the
// dimensions are ignored, so the order of a path's requests is part of its
// numbers (the path loops ask in one order).
class IndependentSampler {
 public:
  IndependentSampler() = default;
  IndependentSampler(uint64_t pixel_index, uint32_t sample_index, uint64_t seed) : rng(pixel_index, sample_index, seed) {}
  explicit IndependentSampler(const Rng& r) : rng(r) {}
  float get_1d(SampleDimension /*d*/) { return rng.next_float(); }
  vec2 get_2d(SampleDimension /*d*/) { return rng.next_2d(); }
  void prepare(SampleDimension /*d*/) {}  // nothing to make ahead
  void leave_pairs_to_batch() {}            // (SobolSampler's)

  Rng rng;
};

// The sampler's value, by its definition: coordinate `dim` of group
// `group` for pixel seed `pixel_seed` and half-buffer index `index`
// (sample index / 2), as 32
// bits: the index shuffled by the group's seed, its Sobol point, that
// coordinate scrambled with the dimension's own seed. SobolSampler computes
// the same bits eight at a time (tests check them equal).
inline constexpr uint32_t kSobolDimensionSalt[kSobolDimensions] = {
    uint32_t(0x910a2dec89025cc1ULL), uint32_t(0xbeeb8da1658eec67ULL), uint32_t(0xf893a2eefb32555eULL),
    uint32_t(0x71c18690ee42c90bULL)};  // arbitrary distinct constants: each dimension's scramble its own
// The seed of a pixel's sequence: one per half-buffer (see SobolSampler).
inline uint64_t sobol_pixel_seed(uint64_t pixel_index, uint32_t sample_index, uint64_t seed) {
  return mix_bits(pixel_index ^ mix_bits(seed + 0x2545f4914f6cdd1dULL * (1u + (sample_index & 1u))));
}
inline uint32_t sobol_group_seed(uint64_t pixel_seed, uint32_t group) { return uint32_t(mix_bits(pixel_seed + group)); }
inline uint32_t owen_sobol_bits(uint64_t pixel_seed, uint32_t index, uint32_t group, uint32_t dim) {
  const uint32_t group_seed = sobol_group_seed(pixel_seed, group);
  const uint32_t shuffled = nested_uniform_scramble(index, group_seed);
  return nested_uniform_scramble(sobol(shuffled, int(dim)), hash_combine(group_seed, kSobolDimensionSalt[dim]));
}

// The Owen-scrambled, shuffled Sobol sampler (Burley 2020, section 4): per
// group g, the pixel's seed for g shuffles the sample index (so pixels and
// groups see differently ordered, decorrelated sequences) and each of the
// group's 4 dimensions is scrambled with its own seed. Values are a
// randomised QMC point: each is uniform in [0, 1), and the first 2^k even
// (or odd) samples of a pixel are a net in every group.
class SobolSampler {
 public:
  SobolSampler() = default;
  // The film's two half-buffers (even and odd sample indices) get two
  // independently scrambled sequences, each over its own index i / 2: the
  // halves' means are then independent, so the reference-free error estimate
  // (A - B)^2 / 4 (core/film/error_estimate.h) stays unbiased. One sequence over
  // all indices would pair sample 2m with 2m + 1 (opposite halves of every
  // coordinate), and the estimate would overstate the error several times.
  SobolSampler(uint64_t pixel_index, uint32_t sample_index, uint64_t seed)
      : pixel_seed_(sobol_pixel_seed(pixel_index, sample_index, seed)), reversed_index_(reverse_bits(sample_index >> 1)) {}

  float get_1d(SampleDimension d) { return u32_to_unit_float(bits(d.group, d.dim)); }
  vec2 get_2d(SampleDimension d) {
    return {u32_to_unit_float(bits(d.group, d.dim)), u32_to_unit_float(bits(d.group, d.dim + 1))};
  }

  // Coordinate `dim` of group `group` as 32 bits: owen_sobol_bits(). A path
  // asks for its groups in order (the filter, then per bounce its light and
  // its BSDF), so groups are made in pairs, one bounce's two groups (1 + 2b,
  // 2 + 2b) in pair b + 1 (the filter, group 0, in pair 0), the pair's eight
  // coordinates at once in SIMD lanes, AVX2 where the machine has it (a
  // clone chosen at load time; integer operations, so the same bits either
  // way): a pair costs little more than one dimension made alone.
  uint32_t bits(uint32_t group, uint32_t dim) {
    const uint32_t pair = pair_of({group, dim});
    if (pair != pair_) make_pair(pair);
    return point_[point_index({group, dim})];
  }
  // Where d's coordinate sits among its pair's eight (pair_points).
  static constexpr uint32_t point_index(SampleDimension d) { return (((d.group + 1u) & 1u) << 2) | d.dim; }
  // The pair that holds d's group.
  static constexpr uint32_t pair_of(SampleDimension d) { return (d.group + 1u) >> 1; }
  // Makes d's pair now, ahead of its use: a pair is a chain of dependent
  // multiplies, which stalls the path that waits for it but overlaps other
  // work when made early. The scalar loop prepares the next bounce's pair
  // as it spawns the ray, so the chain runs beside the Embree call that
  // follows (made after the call, it would have nothing to hide behind).
  //
  // The batch loop instead makes each step's pair for all its live paths at
  // once (make_sobol_pairs), the paths in lanes, and turns the hint off.
  void prepare(SampleDimension d) {
    if (ahead_ && pair_of(d) != pair_) make_pair(pair_of(d));
  }
  void leave_pairs_to_batch() { ahead_ = false; }

  // For make_sobol_pairs, which makes the groups' seeds and shuffled
  // indices for many paths at once: what they are made of, and the rest of
  // the pair from them. Per group: nested_uniform_scramble(sobol(shuffled)),
  // shuffled = nested_uniform_scramble(index) with the reversals that
  // cancel left out: here its reversed form, laine_karras_permutation(
  // reversed_index(), seed).
  uint64_t pixel_seed() const { return pixel_seed_; }
  uint32_t reversed_index() const { return reversed_index_; }
  // (kGfni: reversed by reverse_bits_gfni, for callers built for it.)
  template <bool kGfni = false>
  void make_pair_from(uint32_t pair, const uint32_t shuffled[2], const uint32_t seeds[2]) {
    pair_ = pair;
    U32x8 x;
    pair_points<kGfni>(shuffled, seeds, x);
    std::memcpy(point_.data(), &x, sizeof x);
  }
  // The pair's eight coordinates, in point_index order (group 2p - 1's
  // four, then 2p's), from its groups' shuffled indices and seeds: what
  // make_pair_from holds, and what make_sobol_pairs writes into lanes.
  template <bool kGfni = false>
  [[gnu::always_inline]] static void pair_points(const uint32_t shuffled[2], const uint32_t seeds[2], U32x8& x) {
    // The two groups' points are joined in registers: stored as two halves
    // and read back as one 32-byte vector, they would stall (a load cannot
    // take its bytes from two stores).
    U32x4 half[2];
    for (size_t g = 0; g < 2; ++g) {
      const Sobol4 p = sobol_4d_reversed(shuffled[g]);
      std::memcpy(&half[g], p.data(), sizeof p);
    }
    // Each dimension's scramble seed: its group's seed combined with its salt.
    U32x8 seed = {seeds[0], seeds[0], seeds[0], seeds[0], seeds[1], seeds[1], seeds[1], seeds[1]};
    constexpr U32x8 salt = {kSobolDimensionSalt[0], kSobolDimensionSalt[1], kSobolDimensionSalt[2],
                            kSobolDimensionSalt[3], kSobolDimensionSalt[0], kSobolDimensionSalt[1],
                            kSobolDimensionSalt[2], kSobolDimensionSalt[3]};
    hash_combine_lanes(seed, salt);
    x = __builtin_shufflevector(half[0], half[1], 0, 1, 2, 3, 4, 5, 6, 7);
    laine_karras_permutation_lanes(x, seed);
    if constexpr (kGfni) reverse_bits_gfni(x);
    else reverse_bits_lanes(x);
  }

 private:
  [[PV_CLONES_AVX2]] void make_pair(uint32_t pair) {
    // Groups 2 pair - 1 and 2 pair (for pair 0, "group -1" is made and never read).
    const uint32_t seeds[2] = {sobol_group_seed(pixel_seed_, 2 * pair - 1), sobol_group_seed(pixel_seed_, 2 * pair)};
    const uint32_t shuffled[2] = {laine_karras_permutation(reversed_index_, seeds[0]),
                                  laine_karras_permutation(reversed_index_, seeds[1])};
    make_pair_from(pair, shuffled, seeds);
  }

  uint64_t pixel_seed_ = 0;
  uint32_t reversed_index_ = 0;       // reverse_bits(the half-buffer's sample index)
  uint32_t pair_ = ~0u;               // the pair of groups whose points are below
  std::array<uint32_t, 8> point_{};  // their coordinates, scrambled: group 2p - 1's four, then 2p's
  bool ahead_ = true;                 // prepare() makes pairs (the per-path loops)
};

}  // namespace pv
