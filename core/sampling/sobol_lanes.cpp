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

// Where a chunk's pairs go: into the samplers (make_pair_from), or into
// lanes (pair_points), slot by slot.
struct IntoSamplers {
  SobolSampler* samplers;
  const uint32_t* paths;
  uint32_t pair;
  template <bool kGfni>
  [[gnu::always_inline]] void store(size_t q, const uint32_t shuffled[2], const uint32_t seeds[2]) const {
    samplers[paths[q]].make_pair_from<kGfni>(pair, shuffled, seeds);
  }
};
struct IntoLanes {
  SobolPairLanes& pairs;
  template <bool kGfni>
  [[gnu::always_inline]] void store(size_t q, const uint32_t shuffled[2], const uint32_t seeds[2]) const {
    U32x8 x;
    SobolSampler::pair_points<kGfni>(shuffled, seeds, x);
    for (uint32_t j = 0; j < SobolPairLanes::kCoordinates; ++j) pairs.coordinate(j)[q] = x[j];
  }
};

template <bool kGfni, class Into>
[[gnu::always_inline]] inline void sobol_pairs(const SobolSampler* samplers, const uint32_t* paths, size_t count,
                                               uint32_t pair, const Into& into) {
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
PV_IVDEP
      for (size_t k = 0; k < m; ++k) seed[g][k] = sobol_group_seed(pixel_seed[k], groups[g]);
PV_IVDEP
      for (size_t k = 0; k < m; ++k) shuffled[g][k] = laine_karras_permutation(reversed_index[k], seed[g][k]);
    }
    for (size_t k = 0; k < m; ++k) {
      const uint32_t sh[2] = {shuffled[0][k], shuffled[1][k]}, sd[2] = {seed[0][k], seed[1][k]};
      into.template store<kGfni>(first + k, sh, sd);
    }
  }
}

// Each kind of store built for each instruction set. (flatten: for GFNI,
// reverse_bits_gfni inlined through make_pair_from and pair_points, which
// are built for the default target and cannot take it themselves.)
#define PV_SOBOL_PAIRS(Into, Samplers)                                                                           \
  [[gnu::target("arch=x86-64-v4,gfni"), gnu::flatten]] void pairs_v4_gfni(Samplers s, const uint32_t* p,       \
                                                                          size_t n, uint32_t pair, const Into& i) { \
    sobol_pairs<true>(s, p, n, pair, i);                                                                           \
  }                                                                                                                \
  [[gnu::target("arch=x86-64-v4")]] void pairs_v4(Samplers s, const uint32_t* p, size_t n, uint32_t pair,        \
                                                  const Into& i) {                                                 \
    sobol_pairs<false>(s, p, n, pair, i);                                                                          \
  }                                                                                                                \
  [[gnu::target("arch=x86-64-v3")]] void pairs_v3(Samplers s, const uint32_t* p, size_t n, uint32_t pair,        \
                                                  const Into& i) {                                                 \
    sobol_pairs<false>(s, p, n, pair, i);                                                                          \
  }                                                                                                                \
  void pairs_v1(Samplers s, const uint32_t* p, size_t n, uint32_t pair, const Into& i) {                           \
    sobol_pairs<false>(s, p, n, pair, i);                                                                          \
  }
PV_SOBOL_PAIRS(IntoSamplers, SobolSampler*)
PV_SOBOL_PAIRS(IntoLanes, const SobolSampler*)
#undef PV_SOBOL_PAIRS

template <class Samplers, class Into>
void sobol_pairs_for(LaneIsa isa, Samplers samplers, const uint32_t* paths, size_t count, uint32_t pair,
                     const Into& into) {
  switch (isa) {
    case LaneIsa::x86_64_v4:
      // (GFNI is no part of x86-64-v4, though every AVX-512 machine since
      // Ice Lake and Zen 4 has it.)
      static const bool gfni = __builtin_cpu_supports("gfni");
      if (gfni) return pairs_v4_gfni(samplers, paths, count, pair, into);
      return pairs_v4(samplers, paths, count, pair, into);
    case LaneIsa::x86_64_v3: return pairs_v3(samplers, paths, count, pair, into);
    case LaneIsa::x86_64: return pairs_v1(samplers, paths, count, pair, into);
  }
}

}  // namespace

void make_sobol_pairs(SobolSampler* samplers, const uint32_t* paths, size_t count, uint32_t pair, LaneIsa isa) {
  sobol_pairs_for(isa, samplers, paths, count, pair, IntoSamplers{samplers, paths, pair});
}

void make_sobol_pairs(const SobolSampler* samplers, const uint32_t* paths, size_t count, uint32_t pair,
                      SobolPairLanes& pairs, LaneIsa isa) {
  sobol_pairs_for(isa, samplers, paths, count, pair, IntoLanes{pairs});
}

}  // namespace pv
