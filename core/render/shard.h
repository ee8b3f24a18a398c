// A share of a render's samples: shard K of M takes the sample indices
// K, K + M, K + 2M, ... of [0, spp). Samples are seeded by (pixel, sample
// index, seed), so the M shards of one render, run anywhere, hold exactly the
// samples a single render would have taken.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace pv {

struct ShardSpec {
  uint32_t index = 0;  // K
  uint32_t count = 1;  // M: 1 is the whole render
  bool whole() const { return count == 1; }
  bool operator==(const ShardSpec&) const = default;
};

// The global sample index of a shard's pass p.
inline uint32_t shard_sample_index(const ShardSpec& s, uint32_t pass) { return s.index + s.count * pass; }

// How many of the sample indices [0, spp) belong to the shard.
inline int shard_passes(const ShardSpec& s, int spp) {
  return int(s.index) < spp ? int((uint32_t(spp) - s.index + s.count - 1) / s.count) : 0;
}

// "K/M" -> ShardSpec; an error message naming what is wrong otherwise.
struct ShardParse {
  std::optional<ShardSpec> shard;
  std::string error;
};
ShardParse parse_shard(const std::string& text);

}  // namespace pv
