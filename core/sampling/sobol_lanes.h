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
#include <memory>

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

// A batch's Sobol pairs in structure-of-arrays form, one slot per path:
// coordinate j (SobolSampler::point_index) of slot q's pair at
// coordinate(j)[q], as 32 bits. The batch loop's lane passes read their
// numbers here (path_lanes.h), each number's slots contiguous, rather than
// from inside the samplers.
class SobolPairLanes {
 public:
  static constexpr uint32_t kCoordinates = 8;  // a pair's: two groups of four dimensions
  // (Rows a 64-byte line longer than the capacity rounded up to lines, so
  // that a slot's coordinates do not share their low address bits: see
  // LaneArrays.)
  explicit SobolPairLanes(size_t capacity)
      : capacity_(capacity), stride_((capacity + 15) / 16 * 16 + 16),
        data_(std::make_unique_for_overwrite<uint32_t[]>(stride_ * kCoordinates)) {}
  size_t capacity() const { return capacity_; }
  uint32_t* coordinate(uint32_t j) { return data_.get() + j * stride_; }
  const uint32_t* coordinate(uint32_t j) const { return data_.get() + j * stride_; }
  // Dimension d's coordinate of each slot's pair (d in the pair made).
  const uint32_t* bits(SampleDimension d) const { return coordinate(SobolSampler::point_index(d)); }

 private:
  size_t capacity_, stride_;
  std::unique_ptr<uint32_t[]> data_;
};

// Makes pair `pair` of samplers[paths[q]], q < count, into slot q of
// `pairs`, the samplers left as they are: pairs.bits(d)[q] is what
// samplers[paths[q]].bits(d.group, d.dim) gives.
void make_sobol_pairs(const SobolSampler* samplers, const uint32_t* paths, size_t count, uint32_t pair,
                      SobolPairLanes& pairs, LaneIsa isa = best_lane_isa());

}  // namespace pv
