// Compiled with -ffp-contract=off (core/CMakeLists.txt): GCC's intrinsics
// are vector expressions it would otherwise fuse into multiply-adds, which
// the scalar pass, built for baseline x86-64, rounds twice.
#include "integrator/path_lanes.h"

#include "base/lane_isa.h"

#include <immintrin.h>

#include <array>
#include <bit>
#include <limits>
#include <utility>

namespace pv::path {

namespace {

// Each level's helpers and, included after them, the passes' bodies
// (path_lanes_body.inc), under a pragma that builds every function between
// push and pop for that level: an always_inline helper built for AVX-512
// cannot be inlined into a body built for baseline x86-64, so the bodies
// are compiled where the target is already in force, not as a template
// inlined into a target function.
#if defined(__clang__)
#define PV_LANES_TARGET_V4 \
  _Pragma("clang attribute push (__attribute__((target(\"arch=x86-64-v4\"))), apply_to = function)")
#define PV_LANES_TARGET_V3 \
  _Pragma("clang attribute push (__attribute__((target(\"arch=x86-64-v3\"))), apply_to = function)")
#define PV_LANES_TARGET_END _Pragma("clang attribute pop")
#else
#define PV_LANES_TARGET_V4 _Pragma("GCC push_options") _Pragma("GCC target(\"arch=x86-64-v4\")")
#define PV_LANES_TARGET_V3 _Pragma("GCC push_options") _Pragma("GCC target(\"arch=x86-64-v3\")")
#define PV_LANES_TARGET_END _Pragma("GCC pop_options")
#endif

// AVX-512: 16 lanes, masks in mask registers, compress.
PV_LANES_TARGET_V4
namespace v4 {

using F = __m512;
using I = __m512i;
using M = __mmask16;  // lane j's bit j
constexpr int kWidth = 16;

// The first min(count, 16) lanes.
[[gnu::always_inline]] inline M first_lanes(size_t count) { return count >= 16 ? M(0xffff) : M((1u << count) - 1u); }

// Loads and stores under a mask (loads: 0 in the lanes outside it); stores
// of all lanes to 64-byte aligned arrays.
[[gnu::always_inline]] inline F load(M m, const float* p) { return _mm512_maskz_loadu_ps(m, p); }
[[gnu::always_inline]] inline I load(M m, const uint32_t* p) { return _mm512_maskz_loadu_epi32(m, p); }
[[gnu::always_inline]] inline I load(M m, const int32_t* p) { return _mm512_maskz_loadu_epi32(m, p); }
[[gnu::always_inline]] inline void store(M m, float* p, F v) { _mm512_mask_storeu_ps(p, m, v); }
[[gnu::always_inline]] inline void store_all(float* p, F v) { _mm512_store_ps(p, v); }
[[gnu::always_inline]] inline void store_all(uint32_t* p, I v) { _mm512_store_epi32(p, v); }

// Gathers under a mask (0 in the lanes outside it) by element index.
[[gnu::always_inline]] inline I gather_words(M m, I index, const uint32_t* base) {
  return _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), m, index, base, 4);
}
[[gnu::always_inline]] inline F gather_floats(M m, I index, const float* base) {
  return _mm512_mask_i32gather_ps(_mm512_setzero_ps(), m, index, base, 4);
}

// The lanes of v selected by `which` (count of them), moved to the front and
// stored at dst (compressed in a register, then a masked store: AMD's
// compressing store to memory is microcoded).
[[gnu::always_inline]] inline void put(float* dst, M which, int count, F v) {
  _mm512_mask_storeu_ps(dst, first_lanes(size_t(count)), _mm512_maskz_compress_ps(which, v));
}
[[gnu::always_inline]] inline void put(uint32_t* dst, M which, int count, I v) {
  _mm512_mask_storeu_epi32(dst, first_lanes(size_t(count)), _mm512_maskz_compress_epi32(which, v));
}

// Mirrors u32_to_unit_float: the top 24 bits (exact as a float) times 2^-24.
// (Here and in lookup the zero-masked forms of all lanes: GCC 12's unmasked
// ones start from an undefined vector it then warns of as uninitialised.)
[[gnu::always_inline]] inline F unit_floats(I bits) {
  const M all = 0xffff;
  return _mm512_mul_ps(_mm512_maskz_cvtepi32_ps(all, _mm512_maskz_srli_epi32(all, bits, 8)), _mm512_set1_ps(0x1p-24f));
}
// table[index] in each lane, from a table of up to 16 in a register.
[[gnu::always_inline]] inline F lookup(F table, I index) { return _mm512_maskz_permutexvar_ps(M(0xffff), index, table); }

[[gnu::always_inline]] inline I lane_indices() {
  return _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
}
[[gnu::always_inline]] inline I splat(int x) { return _mm512_set1_epi32(x); }
[[gnu::always_inline]] inline F splat(float x) { return _mm512_set1_ps(x); }
[[gnu::always_inline]] inline I add(I a, I b) { return _mm512_add_epi32(a, b); }
[[gnu::always_inline]] inline F add(F a, F b) { return _mm512_add_ps(a, b); }
[[gnu::always_inline]] inline F sub(F a, F b) { return _mm512_sub_ps(a, b); }
[[gnu::always_inline]] inline F mul(F a, F b) { return _mm512_mul_ps(a, b); }
[[gnu::always_inline]] inline F div(F a, F b) { return _mm512_div_ps(a, b); }
[[gnu::always_inline]] inline F negate(F v) { return _mm512_xor_ps(v, _mm512_set1_ps(-0.0f)); }

// Compares in the lanes of m: a > b, a == b, !(a < b); words a != b.
[[gnu::always_inline]] inline M greater(M m, F a, F b) { return _mm512_mask_cmp_ps_mask(m, a, b, _CMP_GT_OQ); }
[[gnu::always_inline]] inline M equal(M m, F a, F b) { return _mm512_mask_cmp_ps_mask(m, a, b, _CMP_EQ_OQ); }
[[gnu::always_inline]] inline M not_less(M m, F a, F b) { return _mm512_mask_cmp_ps_mask(m, a, b, _CMP_NLT_UQ); }
[[gnu::always_inline]] inline M differ(M m, I a, I b) { return _mm512_mask_cmpneq_epu32_mask(m, a, b); }

#include "integrator/path_lanes_body.inc"

}  // namespace v4
PV_LANES_TARGET_END

// AVX2: 8 lanes, no mask registers and no compress. A mask is kept as bits
// (lane j's bit j, as the AVX-512 masks are, so that the bodies' tests,
// counts and bit loops are the same) and widened to a vector mask, lane j's
// sign bit, for the masked loads, stores and gathers; compress is a
// permutation from a table, by the mask's bits.
PV_LANES_TARGET_V3
namespace v3 {

using F = __m256;
using I = __m256i;
using M = unsigned;  // lane j's bit j
constexpr int kWidth = 8;

// The first min(count, 8) lanes.
[[gnu::always_inline]] inline M first_lanes(size_t count) { return count >= 8 ? 0xffu : (1u << count) - 1u; }
// m as AVX2 reads a mask: lane j's sign bit is bit j.
[[gnu::always_inline]] inline I lanes_of(M m) {
  return _mm256_sllv_epi32(_mm256_set1_epi32(int(m)), _mm256_setr_epi32(31, 30, 29, 28, 27, 26, 25, 24));
}
[[gnu::always_inline]] inline M bits_of(F compared) { return unsigned(_mm256_movemask_ps(compared)); }

// Loads and stores under a mask (loads: 0 in the lanes outside it); stores
// of all lanes to 32-byte aligned arrays.
[[gnu::always_inline]] inline F load(M m, const float* p) { return _mm256_maskload_ps(p, lanes_of(m)); }
[[gnu::always_inline]] inline I load(M m, const int32_t* p) { return _mm256_maskload_epi32(p, lanes_of(m)); }
[[gnu::always_inline]] inline I load(M m, const uint32_t* p) {
  return _mm256_maskload_epi32(reinterpret_cast<const int32_t*>(p), lanes_of(m));
}
[[gnu::always_inline]] inline void store(M m, float* p, F v) { _mm256_maskstore_ps(p, lanes_of(m), v); }
[[gnu::always_inline]] inline void store_all(float* p, F v) { _mm256_store_ps(p, v); }
[[gnu::always_inline]] inline void store_all(uint32_t* p, I v) { _mm256_store_si256(reinterpret_cast<I*>(p), v); }

// Gathers under a mask (0 in the lanes outside it) by element index.
[[gnu::always_inline]] inline I gather_words(M m, I index, const uint32_t* base) {
  return _mm256_mask_i32gather_epi32(_mm256_setzero_si256(), reinterpret_cast<const int32_t*>(base), index,
                                     lanes_of(m), 4);
}
[[gnu::always_inline]] inline F gather_floats(M m, I index, const float* base) {
  return _mm256_mask_i32gather_ps(_mm256_setzero_ps(), base, index, _mm256_castsi256_ps(lanes_of(m)), 4);
}

// For each 8-bit mask, the lanes it selects in order, one per 4 bits (the
// first in the lowest): the permutation that moves them to the front.
constexpr std::array<uint32_t, 256> kPacking = [] {
  std::array<uint32_t, 256> table{};
  for (unsigned m = 0; m < 256; ++m)
    for (unsigned lane = 0, at = 0; lane < 8; ++lane)
      if (m & (1u << lane)) table[m] |= lane << (4 * at++);
  return table;
}();
// The permutation's lane indices (permutevar8x32 reads an index's low 3
// bits: the 4-bit fields need no masking).
[[gnu::always_inline]] inline I packing(M which) {
  return _mm256_srlv_epi32(_mm256_set1_epi32(int(kPacking[which])), _mm256_setr_epi32(0, 4, 8, 12, 16, 20, 24, 28));
}
// The lanes of v selected by `which` (count of them), moved to the front and
// stored at dst (permuted, then a masked store of the first count lanes).
[[gnu::always_inline]] inline void put(float* dst, M which, int count, F v) {
  store(first_lanes(size_t(count)), dst, _mm256_permutevar8x32_ps(v, packing(which)));
}
[[gnu::always_inline]] inline void put(uint32_t* dst, M which, int count, I v) {
  _mm256_maskstore_epi32(reinterpret_cast<int32_t*>(dst), lanes_of(first_lanes(size_t(count))),
                         _mm256_permutevar8x32_epi32(v, packing(which)));
}

// Mirrors u32_to_unit_float: the top 24 bits (exact as a float) times 2^-24.
[[gnu::always_inline]] inline F unit_floats(I bits) {
  return _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_srli_epi32(bits, 8)), _mm256_set1_ps(0x1p-24f));
}
// table[index] in each lane, from a table of up to 8 in a register.
[[gnu::always_inline]] inline F lookup(F table, I index) { return _mm256_permutevar8x32_ps(table, index); }

[[gnu::always_inline]] inline I lane_indices() { return _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7); }
[[gnu::always_inline]] inline I splat(int x) { return _mm256_set1_epi32(x); }
[[gnu::always_inline]] inline F splat(float x) { return _mm256_set1_ps(x); }
[[gnu::always_inline]] inline I add(I a, I b) { return _mm256_add_epi32(a, b); }
[[gnu::always_inline]] inline F add(F a, F b) { return _mm256_add_ps(a, b); }
[[gnu::always_inline]] inline F sub(F a, F b) { return _mm256_sub_ps(a, b); }
[[gnu::always_inline]] inline F mul(F a, F b) { return _mm256_mul_ps(a, b); }
[[gnu::always_inline]] inline F div(F a, F b) { return _mm256_div_ps(a, b); }
[[gnu::always_inline]] inline F negate(F v) { return _mm256_xor_ps(v, _mm256_set1_ps(-0.0f)); }

// Compares in the lanes of m: a > b, a == b, !(a < b); words a != b.
[[gnu::always_inline]] inline M greater(M m, F a, F b) { return m & bits_of(_mm256_cmp_ps(a, b, _CMP_GT_OQ)); }
[[gnu::always_inline]] inline M equal(M m, F a, F b) { return m & bits_of(_mm256_cmp_ps(a, b, _CMP_EQ_OQ)); }
[[gnu::always_inline]] inline M not_less(M m, F a, F b) { return m & bits_of(_mm256_cmp_ps(a, b, _CMP_NLT_UQ)); }
[[gnu::always_inline]] inline M differ(M m, I a, I b) {
  return m & ~bits_of(_mm256_castsi256_ps(_mm256_cmpeq_epi32(a, b)));
}

#include "integrator/path_lanes_body.inc"

}  // namespace v3
PV_LANES_TARGET_END

#undef PV_LANES_TARGET_V4
#undef PV_LANES_TARGET_V3
#undef PV_LANES_TARGET_END

}  // namespace

bool path_lanes_available(const Scene& scene, LaneIsa isa) {
  constexpr uint64_t kMax = uint64_t(std::numeric_limits<int32_t>::max());
  return isa >= LaneIsa::x86_64_v3 && scene.material_lanes.size() == scene.materials.size() &&
         uint64_t(scene.positions.size()) * 3 < kMax && uint64_t(scene.triangles.size()) * 3 < kMax &&
         uint64_t(scene.materials.size()) < kMax;
}

// (isa is AVX2 or AVX-512: path_lanes_available.)
size_t hit_lanes(const HitLanesStep& step, LambertLanes& lanes, uint32_t* slot_k, uint32_t* slot_path,
                 uint32_t* escaped, size_t& n_escaped, uint32_t* emitting, size_t& n_emitting, LaneIsa isa) {
  return isa == LaneIsa::x86_64_v4
             ? v4::hit_lanes(step, lanes, slot_k, slot_path, escaped, n_escaped, emitting, n_emitting)
             : v3::hit_lanes(step, lanes, slot_k, slot_path, escaped, n_escaped, emitting, n_emitting);
}
void number_lanes(const SobolPairLanes& pairs, size_t n, int bounce, bool light, LambertLanes& lanes, LaneIsa isa) {
  if (isa == LaneIsa::x86_64_v4) v4::number_lanes(pairs, n, bounce, light, lanes);
  else v3::number_lanes(pairs, n, bounce, light, lanes);
}
size_t leave_lanes(const LeaveLanesStep& step, PathLanes& paths, uint32_t* path, ShadowLanes& shadow,
                   size_t& n_shadow, ZeroLight* zero, size_t& n_zero, LaneIsa isa) {
  return isa == LaneIsa::x86_64_v4 ? v4::leave_lanes(step, paths, path, shadow, n_shadow, zero, n_zero)
                                   : v3::leave_lanes(step, paths, path, shadow, n_shadow, zero, n_zero);
}

}  // namespace pv::path
