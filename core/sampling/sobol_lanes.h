// The batch loop's Sobol pairs in SIMD lanes across paths (internal to
// core/): each step needs the same pair of dimension groups for every live
// path, so the pair is made for all of them together, the lanes holding
// paths rather than one path's eight coordinates (SobolSampler::make_pair).
// Integer operations only: every lane gets make_pair's bits.
#pragma once

#include "base/lane_isa.h"
#include "sampling/sampler.h"

#include <cstddef>
#include <cstdint>

namespace pv {

// Makes pair `pair` (SobolSampler::pair_of) for samplers[paths[k]], k < count.
void make_sobol_pairs(SobolSampler* samplers, const uint32_t* paths, size_t count, uint32_t pair,
                      LaneIsa isa = best_lane_isa());

// The batch loop's call for either sampler: the independent one has no
// pairs to make.
inline void make_pairs(IndependentSampler* /*samplers*/, const uint32_t* /*paths*/, size_t /*count*/,
                       SampleDimension /*d*/, LaneIsa /*isa*/) {}
inline void make_pairs(SobolSampler* samplers, const uint32_t* paths, size_t count, SampleDimension d, LaneIsa isa) {
  make_sobol_pairs(samplers, paths, count, SobolSampler::pair_of(d), isa);
}

}  // namespace pv
