#include "sampling/sobol_lanes.h"

#include <algorithm>

namespace pv {
namespace {

// One chunk of paths at a time: the groups' seeds (a 64-bit hash) and
// shuffled indices in loops over the chunk that GCC vectorises, the lanes
// holding paths; then per path the rest of make_pair (byte-table lookups of
// whole 4D points, the eight dimensions' scramble in 8 lanes), the paths'
// chains overlapping one another. (The table lookups stay per path: a whole
// 4D point is one lookup, where lanes across paths would look up each
// coordinate alone.)
constexpr size_t kChunk = 64;

template <bool kGfni>
[[gnu::always_inline]] inline void sobol_pairs(SobolSampler* samplers, const uint32_t* paths, size_t count,
                                               uint32_t pair) {
  alignas(64) uint64_t pixel_seed[kChunk];
  alignas(64) uint32_t reversed_index[kChunk], seed[2][kChunk], shuffled[2][kChunk];
  // Groups 2 pair - 1 and 2 pair, as sobol_group_seed adds them (for pair 0,
  // "group -1" is 2^32 - 1, made and never read).
  const uint32_t groups[2] = {2 * pair - 1, 2 * pair};
  for (size_t first = 0; first < count; first += kChunk) {
    const size_t m = std::min(kChunk, count - first);
    for (size_t k = 0; k < m; ++k) {
      const SobolSampler& s = samplers[paths[first + k]];
      pixel_seed[k] = s.pixel_seed();
      reversed_index[k] = s.reversed_index();
    }
    for (size_t g = 0; g < 2; ++g) {
#pragma GCC ivdep
      for (size_t k = 0; k < m; ++k) seed[g][k] = sobol_group_seed(pixel_seed[k], groups[g]);
#pragma GCC ivdep
      for (size_t k = 0; k < m; ++k) shuffled[g][k] = laine_karras_permutation(reversed_index[k], seed[g][k]);
    }
    for (size_t k = 0; k < m; ++k) {
      const uint32_t sh[2] = {shuffled[0][k], shuffled[1][k]}, sd[2] = {seed[0][k], seed[1][k]};
      samplers[paths[first + k]].make_pair_from<kGfni>(pair, sh, sd);
    }
  }
}

// (flatten: reverse_bits_gfni inlined through make_pair_from, which is
// built for the default target and cannot take it itself.)
[[gnu::target("arch=x86-64-v4,gfni"), gnu::flatten]] void sobol_pairs_v4_gfni(SobolSampler* s, const uint32_t* p,
                                                                              size_t n, uint32_t pair) {
  sobol_pairs<true>(s, p, n, pair);
}
[[gnu::target("arch=x86-64-v4")]] void sobol_pairs_v4(SobolSampler* s, const uint32_t* p, size_t n, uint32_t pair) {
  sobol_pairs<false>(s, p, n, pair);
}
[[gnu::target("arch=x86-64-v3")]] void sobol_pairs_v3(SobolSampler* s, const uint32_t* p, size_t n, uint32_t pair) {
  sobol_pairs<false>(s, p, n, pair);
}
void sobol_pairs_v1(SobolSampler* s, const uint32_t* p, size_t n, uint32_t pair) { sobol_pairs<false>(s, p, n, pair); }

}  // namespace

void make_sobol_pairs(SobolSampler* samplers, const uint32_t* paths, size_t count, uint32_t pair, LaneIsa isa) {
  switch (isa) {
    case LaneIsa::x86_64_v4:
      // (GFNI is no part of x86-64-v4, though every AVX-512 machine since
      // Ice Lake and Zen 4 has it.)
      static const bool gfni = __builtin_cpu_supports("gfni");
      if (gfni) return sobol_pairs_v4_gfni(samplers, paths, count, pair);
      return sobol_pairs_v4(samplers, paths, count, pair);
    case LaneIsa::x86_64_v3: return sobol_pairs_v3(samplers, paths, count, pair);
    case LaneIsa::x86_64: return sobol_pairs_v1(samplers, paths, count, pair);
  }
}

}  // namespace pv
