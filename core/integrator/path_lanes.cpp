// Compiled with -ffp-contract=off (core/CMakeLists.txt): GCC's intrinsics
// are vector expressions it would otherwise fuse into multiply-adds, which
// the scalar pass, built for baseline x86-64, rounds twice.
#include "integrator/path_lanes.h"

#include "base/lane_isa.h"

#include <immintrin.h>

#include <bit>
#include <limits>

namespace pv::path {

namespace {

#define PV_V4 gnu::target("arch=x86-64-v4"), gnu::always_inline

// The first min(count, 16) lanes.
inline __mmask16 first_lanes(size_t count) {
  return count >= 16 ? __mmask16(0xffff) : __mmask16((1u << count) - 1u);
}

// The lanes of v selected by `which` (count of them), moved to the front and
// stored at dst (compressed in a register, then a masked store: AMD's
// compressing store to memory is microcoded).
[[PV_V4]] inline void put(float* dst, __mmask16 which, int count, __m512 v) {
  _mm512_mask_storeu_ps(dst, first_lanes(size_t(count)), _mm512_maskz_compress_ps(which, v));
}
[[PV_V4]] inline void put(uint32_t* dst, __mmask16 which, int count, __m512i v) {
  _mm512_mask_storeu_epi32(dst, first_lanes(size_t(count)), _mm512_maskz_compress_epi32(which, v));
}

// Gathers under a mask (0 in the lanes outside it) by element index.
[[PV_V4]] inline __m512i gather_words(__mmask16 m, __m512i index, const uint32_t* base) {
  return _mm512_mask_i32gather_epi32(_mm512_setzero_si512(), m, index, base, 4);
}
[[PV_V4]] inline __m512 gather_floats(__mmask16 m, __m512i index, const float* base) {
  return _mm512_mask_i32gather_ps(_mm512_setzero_ps(), m, index, base, 4);
}
// Mirrors u32_to_unit_float: the top 24 bits (exact as a float) times 2^-24.
// (Here and in hit_lanes the zero-masked forms of all lanes: GCC 12's
// unmasked ones start from an undefined vector it then warns of as
// uninitialised.)
[[PV_V4]] inline __m512 unit_floats(__m512i bits) {
  const __mmask16 all = 0xffff;
  return _mm512_mul_ps(_mm512_maskz_cvtepi32_ps(all, _mm512_maskz_srli_epi32(all, bits, 8)), _mm512_set1_ps(0x1p-24f));
}
#undef PV_V4

[[gnu::target("arch=x86-64-v4")]] size_t hit_lanes_v4(const HitLanesStep& step, LambertLanes& lanes,
                                                      uint32_t* slot_k, uint32_t* slot_path, uint32_t* escaped,
                                                      size_t& n_escaped, uint32_t* emitting, size_t& n_emitting) {
  using L = LambertLanes;
  const Scene& s = step.scene;
  n_escaped = n_emitting = 0;
  if (step.live == 0) return 0;
  // What is gathered, as bases and byte offsets.
  // (vec3 and uvec3 are three packed 32-bit values, as Embree reads them too.)
  static_assert(sizeof(vec3) == 3 * sizeof(float) && sizeof(uvec3) == 3 * sizeof(uint32_t));
  const float* positions = reinterpret_cast<const float*>(s.positions.data());
  const uint32_t* triangles = reinterpret_cast<const uint32_t*>(s.triangles.data());
  const float* normals = reinterpret_cast<const float*>(s.normals.data());
  const float* error_bounds = s.error_bounds.data();
  const uint32_t* material_ids = s.material_ids.data();
  // The materials' kd and whether they emit (1 or 0), by material index:
  // up to 16 materials in registers, else gathered.
  const MaterialLanes& materials = s.material_lanes;
  const bool few = materials.size() <= 16;
  const __mmask16 table = few ? first_lanes(materials.size()) : __mmask16(0);
  const __m512 table_kd[3] = {_mm512_maskz_loadu_ps(table, materials.kd[0].data()),
                              _mm512_maskz_loadu_ps(table, materials.kd[1].data()),
                              _mm512_maskz_loadu_ps(table, materials.kd[2].data())};
  const __m512 table_emits = _mm512_maskz_loadu_ps(table, materials.emits.data());

  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m512i one_i = _mm512_set1_epi32(1);
  const __m512 zero = _mm512_setzero_ps(), one = _mm512_set1_ps(1.0f), sign = _mm512_set1_ps(-0.0f);

  size_t n = 0;
  for (size_t k0 = 0; k0 < step.live; k0 += 16) {
    const __mmask16 in = first_lanes(step.live - k0);
    const __m512i k = _mm512_add_epi32(_mm512_set1_epi32(int(k0)), lane);
    const __m512i prim = _mm512_maskz_loadu_epi32(in, step.hits.prim + k0);
    const __mmask16 hit = _mm512_mask_cmpneq_epu32_mask(in, prim, _mm512_set1_epi32(int(kMissed)));
    if (const __mmask16 miss = in & __mmask16(~hit)) {
      const int c = std::popcount(unsigned(miss));
      put(escaped + n_escaped, miss, c, k);
      n_escaped += size_t(c);
    }
    if (!hit) continue;

    // surface_point: the barycentric blend of the corners, in its order.
    const __m512i p3 = _mm512_add_epi32(_mm512_add_epi32(prim, prim), prim);
    const __m512i p3y = _mm512_add_epi32(p3, one_i), p3z = _mm512_add_epi32(p3y, one_i);
    const __m512 u = _mm512_maskz_loadu_ps(in, step.hits.u + k0), v = _mm512_maskz_loadu_ps(in, step.hits.v + k0);
    const __m512 w = _mm512_sub_ps(_mm512_sub_ps(one, u), v);
    __m512 p[3];
    {
      __m512i corner[3] = {gather_words(hit, p3, triangles), gather_words(hit, p3y, triangles), gather_words(hit, p3z, triangles)};
      for (__m512i& c : corner) c = _mm512_add_epi32(_mm512_add_epi32(c, c), c);
      for (int axis = 0; axis < 3; ++axis) {
        const __m512i a = _mm512_set1_epi32(axis);
        const __m512 q0 = gather_floats(hit, _mm512_add_epi32(corner[0], a), positions);
        const __m512 q1 = gather_floats(hit, _mm512_add_epi32(corner[1], a), positions);
        const __m512 q2 = gather_floats(hit, _mm512_add_epi32(corner[2], a), positions);
        p[axis] = _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(w, q0), _mm512_mul_ps(u, q1)), _mm512_mul_ps(v, q2));
      }
    }
    const __m512 g[3] = {gather_floats(hit, p3, normals), gather_floats(hit, p3y, normals), gather_floats(hit, p3z, normals)};
    const __m512 err = gather_floats(hit, prim, error_bounds);
    const __m512i material = gather_words(hit, prim, material_ids);
    // kd, and whether the material emits (only where it counts).
    __m512 kd[3];
    for (int axis = 0; axis < 3; ++axis)
      kd[axis] = few ? _mm512_maskz_permutexvar_ps(__mmask16(0xffff), material, table_kd[axis])
                     : gather_floats(hit, material, materials.kd[axis].data());
    // wo = -ray.d, and cos_o = dot(ng, wo) as glm sums it.
    __m512 wo[3];
    for (int axis = 0; axis < 3; ++axis)
      wo[axis] = _mm512_xor_ps(_mm512_maskz_loadu_ps(hit, step.paths[PathLanes::dx + axis] + k0), sign);

    if (step.emission_counts) {
      // Mirrors emits_towards: seen from its front, an emitter.
      const __m512 cos_o =
          _mm512_add_ps(_mm512_add_ps(_mm512_mul_ps(g[0], wo[0]), _mm512_mul_ps(g[1], wo[1])), _mm512_mul_ps(g[2], wo[2]));
      const __mmask16 front = _mm512_mask_cmp_ps_mask(hit, cos_o, zero, _CMP_GT_OQ);
      if (front) {
        const __m512 emitter = few ? _mm512_maskz_permutexvar_ps(__mmask16(0xffff), material, table_emits)
                                   : gather_floats(front, material, materials.emits.data());
        const __mmask16 emits = _mm512_mask_cmp_ps_mask(front, emitter, zero, _CMP_GT_OQ);
        if (emits) {
          const int c = std::popcount(unsigned(emits));
          put(emitting + n_emitting, emits, c, k);
          n_emitting += size_t(c);
        }
      }
    }
    // Mirrors LambertVertex::black: kd == 0.
    const __mmask16 black = _mm512_mask_cmp_ps_mask(hit, kd[0], zero, _CMP_EQ_OQ) &
                            _mm512_mask_cmp_ps_mask(hit, kd[1], zero, _CMP_EQ_OQ) &
                            _mm512_mask_cmp_ps_mask(hit, kd[2], zero, _CMP_EQ_OQ);
    const __mmask16 shade = hit & __mmask16(~black);
    if (!shade) continue;
    const int c = std::popcount(unsigned(shade));
    put(slot_k + n, shade, c, k);
    for (int axis = 0; axis < 3; ++axis) {
      put(lanes[L::Field(L::px + axis)] + n, shade, c, p[axis]);
      put(lanes[L::Field(L::gx + axis)] + n, shade, c, g[axis]);
      put(lanes[L::Field(L::wox + axis)] + n, shade, c, wo[axis]);
      put(lanes[L::Field(L::kdx + axis)] + n, shade, c, kd[axis]);
    }
    put(lanes[L::err] + n, shade, c, err);
    put(slot_path + n, shade, c, _mm512_maskz_loadu_epi32(shade, step.path + k0));
    n += size_t(c);
  }
  return n;
}

[[gnu::target("arch=x86-64-v4")]] void number_lanes_v4(const SobolPairLanes& pairs, size_t n, int bounce,
                                                       bool light, LambertLanes& lanes) {
  using L = LambertLanes;
  // Mirrors draw_vertex_numbers (the Lambert vertex chooses no lobe): each
  // number's field and its dimension's coordinates, the light's only with
  // light.
  const SampleDimension direction = sample_layout::bsdf_direction(bounce), point = sample_layout::light_point(bounce);
  const std::pair<L::Field, const uint32_t*> wanted[5] = {
      {L::udx, pairs.bits(direction)},
      {L::udy, pairs.bits({direction.group, direction.dim + 1})},
      {L::us, pairs.bits(sample_layout::light_choice(bounce))},
      {L::ulx, pairs.bits(point)},
      {L::uly, pairs.bits({point.group, point.dim + 1})}};
  for (size_t q0 = 0; q0 < n; q0 += 16) {
    const __mmask16 in = first_lanes(n - q0);
    for (int w = 0; w < (light ? 5 : 2); ++w)
      _mm512_mask_storeu_ps(lanes[wanted[w].first] + q0, in,
                            unit_floats(_mm512_maskz_loadu_epi32(in, wanted[w].second + q0)));
  }
}

[[gnu::target("arch=x86-64-v4")]] size_t leave_lanes_v4(const LeaveLanesStep& step, PathLanes& paths,
                                                        uint32_t* path, ShadowLanes& shadow, size_t& n_shadow,
                                                        ZeroLight* zero, size_t& n_zero) {
  using L = LambertLanes;
  using P = PathLanes;
  using S = ShadowLanes;
  const LambertLanes& lanes = step.lanes;
  n_shadow = n_zero = 0;
  const __m512 zero_f = _mm512_setzero_ps(), alpha = _mm512_set1_ps(step.rr_alpha);
  const __m512 keep = _mm512_set1_ps(1.0f - step.rr_alpha);  // leave's divisor
  size_t next = 0;
  for (size_t q0 = 0; q0 < step.n; q0 += 16) {
    const __mmask16 in = first_lanes(step.n - q0);
    // Every load of the chunk comes before its stores: they go to slots
    // below q0 + 16, and the later chunks' paths sit at k >= their slot.
    const __m512i k = _mm512_maskz_loadu_epi32(in, step.slot_k + q0);
    const __m512i i = gather_words(in, k, path);
    __m512 beta[3], origin[3];
    for (int axis = 0; axis < 3; ++axis) {
      beta[axis] = gather_floats(in, k, paths[P::bx + axis]);
      origin[axis] = _mm512_maskz_loadu_ps(in, lanes[L::ox + axis] + q0);
    }
    if (step.take_light) {
      const __mmask16 ok = _mm512_mask_cmpneq_epi32_mask(in, _mm512_maskz_loadu_epi32(in, lanes.light_ok() + q0),
                                                         _mm512_setzero_si512());
      if (ok) {
        const int c = std::popcount(unsigned(ok));
        for (int axis = 0; axis < 3; ++axis) {
          put(shadow[S::ox + axis] + n_shadow, ok, c, origin[axis]);
          put(shadow[S::dx + axis] + n_shadow, ok, c, _mm512_maskz_loadu_ps(ok, lanes[L::sx + axis] + q0));
          put(shadow[S::cx + axis] + n_shadow, ok, c, _mm512_maskz_loadu_ps(ok, lanes[L::cx + axis] + q0));
          put(shadow[S::bx + axis] + n_shadow, ok, c, beta[axis]);
        }
        put(shadow.path() + n_shadow, ok, c, i);
        n_shadow += size_t(c);
      }
      // Mirrors zero_light_sample_matters (is_finite: x - x is 0 for finite
      // x, NaN for infinities and NaN): those are listed.
      __mmask16 finite = in;
      for (int axis = 0; axis < 3; ++axis)
        finite &= _mm512_cmp_ps_mask(_mm512_sub_ps(beta[axis], beta[axis]), zero_f, _CMP_EQ_OQ);
      if (const __mmask16 odd = in & __mmask16(~ok) & __mmask16(~finite)) {
        alignas(64) uint32_t odd_path[16];
        alignas(64) float odd_beta[3][16];
        _mm512_store_epi32(odd_path, i);
        for (int axis = 0; axis < 3; ++axis) _mm512_store_ps(odd_beta[axis], beta[axis]);
        for (unsigned bits = odd; bits; bits &= bits - 1) {
          const int j = std::countr_zero(bits);
          zero[n_zero++] = {odd_path[j], vec3(odd_beta[0][j], odd_beta[1][j], odd_beta[2][j])};
        }
      }
    }
    if (!step.next_rays) continue;
    // Mirrors leave: a direction with a density goes on, unless the roulette
    // stops it (roulette_survives, roulette_beta).
    const __m512 pdf = _mm512_maskz_loadu_ps(in, lanes[L::pdf] + q0);
    __mmask16 go = _mm512_mask_cmp_ps_mask(in, pdf, zero_f, _CMP_GT_OQ);
    for (int axis = 0; axis < 3; ++axis)
      beta[axis] = _mm512_mul_ps(beta[axis], _mm512_maskz_loadu_ps(in, lanes[L::kdx + axis] + q0));
    if (step.rr_alpha > 0.0f) {
      const __m512 u = unit_floats(_mm512_maskz_loadu_epi32(go, step.roulette + q0));
      go = _mm512_mask_cmp_ps_mask(go, u, alpha, _CMP_NLT_UQ);  // !(u < alpha)
      for (int axis = 0; axis < 3; ++axis) beta[axis] = _mm512_div_ps(beta[axis], keep);
    }
    if (!go) continue;
    const int c = std::popcount(unsigned(go));
    for (int axis = 0; axis < 3; ++axis) {
      put(paths[P::ox + axis] + next, go, c, origin[axis]);
      put(paths[P::dx + axis] + next, go, c, _mm512_maskz_loadu_ps(go, lanes[L::wx + axis] + q0));
      put(paths[P::bx + axis] + next, go, c, beta[axis]);
    }
    put(paths[P::prev_pdf] + next, go, c, pdf);
    put(path + next, go, c, i);
    next += size_t(c);
  }
  return next;
}

}  // namespace

bool path_lanes_available(const Scene& scene) {
  constexpr uint64_t kMax = uint64_t(std::numeric_limits<int32_t>::max());
  return best_lane_isa() == LaneIsa::x86_64_v4 && scene.material_lanes.size() == scene.materials.size() &&
         uint64_t(scene.positions.size()) * 3 < kMax && uint64_t(scene.triangles.size()) * 3 < kMax &&
         uint64_t(scene.materials.size()) < kMax;
}

size_t hit_lanes(const HitLanesStep& step, LambertLanes& lanes, uint32_t* slot_k, uint32_t* slot_path,
                 uint32_t* escaped, size_t& n_escaped, uint32_t* emitting, size_t& n_emitting) {
  return hit_lanes_v4(step, lanes, slot_k, slot_path, escaped, n_escaped, emitting, n_emitting);
}
void number_lanes(const SobolPairLanes& pairs, size_t n, int bounce, bool light, LambertLanes& lanes) {
  number_lanes_v4(pairs, n, bounce, light, lanes);
}

size_t leave_lanes(const LeaveLanesStep& step, PathLanes& paths, uint32_t* path, ShadowLanes& shadow,
                   size_t& n_shadow, ZeroLight* zero, size_t& n_zero) {
  return leave_lanes_v4(step, paths, path, shadow, n_shadow, zero, n_zero);
}

}  // namespace pv::path
