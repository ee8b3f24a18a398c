// Random numbers seeded by (pixel, sample index, seed), never by thread, so an
// image is bit-identical for any thread count and tiling.
#pragma once

#include "base/math.h"

#include <cstdint>

namespace pv {

// 64-bit finaliser of MurmurHash3 / SplitMix64: a good bijective mixer.
inline uint64_t mix_bits(uint64_t v) {
  v ^= v >> 31;
  v *= 0x7fb5d329728ea185ULL;
  v ^= v >> 27;
  v *= 0x81dadef4bc2dd44dULL;
  v ^= v >> 33;
  return v;
}

// PCG32 (O'Neill 2014): small state, fast, statistically strong.
class Rng {
 public:
  Rng() = default;  // a placeholder, to be assigned a seeded stream
  // One independent stream per (pixel, sample, seed).
  Rng(uint64_t pixel_index, uint64_t sample_index, uint64_t seed) {
    const uint64_t stream = mix_bits(pixel_index ^ mix_bits(seed + 0x9e3779b97f4a7c15ULL));
    const uint64_t start = mix_bits(sample_index ^ mix_bits(stream + seed));
    inc_ = (stream << 1u) | 1u;
    state_ = 0;
    next_u32();
    state_ += start;
    next_u32();
  }

  uint32_t next_u32() {
    const uint64_t old = state_;
    state_ = old * 6364136223846793005ULL + inc_;
    const uint32_t xorshifted = static_cast<uint32_t>(((old >> 18u) ^ old) >> 27u);
    const uint32_t rot = static_cast<uint32_t>(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((~rot + 1u) & 31u));
  }

  // Uniform in [0, 1): 24 random bits, so 1 - u never rounds to 0.
  float next_float() { return static_cast<float>(next_u32() >> 8) * 0x1p-24f; }
  vec2 next_2d() {
    const float a = next_float();
    return {a, next_float()};
  }

 private:
  uint64_t state_ = 0;
  uint64_t inc_ = 1;
};

}  // namespace pv
