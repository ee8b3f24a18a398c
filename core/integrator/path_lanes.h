// The Lambert batch loop's passes (batch_loop_lambert.cpp), on either side
// of the Lambert lanes' kernel (lambert_lanes.h), with the live paths' rays
// and state in structure-of-arrays form in live order: the hit pass shades
// each hit up to its vertex (escape, emission, the end checks) and gives
// the shaded ones the kernel's slots; the number pass reads their numbers;
// the leave pass queues the light samples' shadow rays and moves the paths
// that go on, with their next rays and state, to the front.
// Each pass is written twice, side by side: as a scalar function of the
// steps of path_vertex.h (any sampler and instrumentation), and in lanes
// (hit_lanes, number_lanes, leave_lanes: the Sobol sampler; one body, path_lanes_body.inc, built for AVX-512's 16
// lanes and AVX2's 8, the caller naming the level) that mirror it bit for
// bit: the same
// surface_point, wo, numbers, throughput and roulette. What a few paths
// need one at a time (an escaped ray, an emitter whose emission counts, a
// light sample's zero for a throughput that is not finite) the lane passes
// list for the loop, which does it by the same scalar steps; so does the
// path-length tally, whose ends the lane passes' callers count after
// (count_hit_ends, count_leave_ends). Internal to core/.
#pragma once

#include "base/ray.h"
#include "integrator/lambert_lanes.h"
#include "integrator/path_vertex.h"
#include "sampling/sampler.h"
#include "sampling/sobol_lanes.h"
#include "scene/embree_scene.h"
#include "scene/scene.h"

#include <cstddef>
#include <cstdint>

namespace pv::path {

// The live paths, k < live: each one's ray and its state (PathState's
// throughput and prev_pdf; prev_delta is bounce == 0: no Lambert lobe is a
// delta).
class PathLanes : public LaneArrays {
 public:
  enum Field : size_t { ox, oy, oz, dx, dy, dz, bx, by, bz, prev_pdf, kFields };
  explicit PathLanes(size_t capacity) : LaneArrays(kFields, capacity) {}
  RayArrays rays() const { return {{(*this)[ox], (*this)[oy], (*this)[oz]}, {(*this)[dx], (*this)[dy], (*this)[dz]}, kInf}; }
  Ray ray(size_t k) const { return {get(ox, k), get(dx, k), kInf}; }
  PathState state(size_t k, int bounce) const { return {get(bx, k), (*this)[prev_pdf][k], bounce == 0}; }
};

// A step's light samples waiting for their shadow rays (tmax 1): the ray,
// the contribution, the throughput at the vertex, the path (shadow_step's
// queue).
class ShadowLanes : public LaneArrays {
 public:
  enum Field : size_t { ox, oy, oz, dx, dy, dz, cx, cy, cz, bx, by, bz, kFields };
  explicit ShadowLanes(size_t capacity)
      : LaneArrays(kFields, capacity), path_(std::make_unique_for_overwrite<uint32_t[]>(capacity)) {}
  RayArrays rays() const { return {{(*this)[ox], (*this)[oy], (*this)[oz]}, {(*this)[dx], (*this)[dy], (*this)[dz]}, 1.0f}; }
  Ray ray(size_t q) const { return {get(ox, q), get(dx, q), 1.0f}; }
  uint32_t* path() { return path_.get(); }
  uint32_t path_of(size_t q) const { return path_[q]; }
  vec3 beta(size_t q) const { return get(bx, q); }
  vec3 contribution(size_t q) const { return get(cx, q); }

 private:
  std::unique_ptr<uint32_t[]> path_;
};

// Whether the lane passes can run at level isa: AVX2 or AVX-512, the
// scene's material lanes made (make_scene), and every index they gather by
// fits in 32 bits. The passes below take such an isa.
bool path_lanes_available(const Scene& scene, LaneIsa isa = best_lane_isa());

// ---- The hit pass ----

// The live paths' hits, k < live.
struct HitLanesStep {
  const Scene& scene;
  const PathLanes& paths;  // the live paths' rays
  HitArrays hits;          // their hits
  const uint32_t* path;    // their paths' indices
  size_t live;
  bool emission_counts;  // length_counts(bounce): an emitter seen from its front adds
};

// Each live path at its hit after `bounce` reflections: an escaped ray sees
// the environment (shade_escape); a hit adds its emission and ends at the
// cap or on a black surface (arrive). The paths that go on get slots in k
// order: slot_k, slot_path (the path's index) and the lanes' p, g, err, wo
// and kd (the numbers are the number pass'). Returns the slot count.
// (hit_lanes looks the materials up in the scene's material_lanes.)
template <class Instruments>
size_t hit_pass(const IntegratorContext& ctx, const PathLimits& lim, const HitLanesStep& step, int bounce,
                PathRadiance<Instruments>* radiance, LambertLanes& lanes, uint32_t* slot_k, uint32_t* slot_path) {
  using L = LambertLanes;
  size_t n = 0;
  for (size_t k = 0; k < step.live; ++k) {
    const uint32_t i = step.path[k];
    const PathState st = step.paths.state(k, bounce);
    if (!step.hits.hit(k)) {
      shade_escape(ctx, lim, st, step.paths.ray(k), bounce, radiance[i]);
      continue;
    }
    const RayHit hit = step.hits[k];
    const SurfacePoint sp = surface_point(ctx.scene, hit);
    const Material& m = ctx.scene.material_of(hit.prim);
    const vec3 wo_world = -step.paths.get(PathLanes::dx, k);
    const float cos_o = glm::dot(sp.ng, wo_world);
    if (!arrive<LambertVertex>(ctx, lim, st, hit, m, cos_o, bounce, radiance[i])) continue;
    slot_k[n] = uint32_t(k);
    slot_path[n] = i;
    lanes.set(L::px, n, sp.p);
    lanes.set(L::gx, n, sp.ng);
    lanes[L::err][n] = sp.p_error;
    lanes.set(L::wox, n, wo_world);
    lanes.set(L::kdx, n, m.kd);
    ++n;
  }
  return n;
}
// The ends arrive counts for the hits of a lane hit pass that gave n slots
// (slot_k, in k order): at the cap every hit is capped, below it the hits
// without a slot (a black surface) are absorbed. (Ends are counts: their
// order does not matter.)
template <class Instruments>
void count_hit_ends(const PathLimits& lim, const HitLanesStep& step, int bounce, const uint32_t* slot_k, size_t n,
                    PathRadiance<Instruments>* radiance) {
  const bool capped = bounce >= lim.max_bounces;
  for (size_t k = 0, q = 0; k < step.live; ++k) {
    if (!step.hits.hit(k)) continue;
    const bool slotted = q < n && slot_k[q] == k;
    q += slotted;
    if (capped) radiance[step.path[k]].ended(&PathLengthStats::capped, bounce);
    else if (!slotted) radiance[step.path[k]].ended(&PathLengthStats::absorbed, bounce);
  }
}
// The same in lanes, up to the hits' emission: the slots of the hits that
// hit a surface that is not black (at the cap too: the loop ends there).
// Escaped rays go to escaped[], hits on an emitter's front with
// emission_counts to emitting[], both in k order, for shade_escape and
// add_emission. Returns the slot count; n_escaped and n_emitting are set.
size_t hit_lanes(const HitLanesStep& step, LambertLanes& lanes, uint32_t* slot_k, uint32_t* slot_path,
                 uint32_t* escaped, size_t& n_escaped, uint32_t* emitting, size_t& n_emitting, LaneIsa isa);
// hit_pass in lanes: hit_lanes, then what it lists by the scalar steps
// (escaped and emitting: room for step.live each). Below the cap it is
// hit_pass; at the cap hit_pass gives no slots, this the hits' (the loop
// ends there). With a tally, the ends that arrive counts are counted after
// (count_hit_ends).
template <class Instruments>
size_t hit_pass_lanes(const IntegratorContext& ctx, const PathLimits& lim, const HitLanesStep& step, int bounce,
                      PathRadiance<Instruments>* radiance, LambertLanes& lanes, uint32_t* slot_k,
                      uint32_t* slot_path, uint32_t* escaped, uint32_t* emitting, LaneIsa isa) {
  size_t n_escaped = 0, n_emitting = 0;
  const size_t n = hit_lanes(step, lanes, slot_k, slot_path, escaped, n_escaped, emitting, n_emitting, isa);
  for (size_t e = 0; e < n_escaped; ++e) {
    const uint32_t k = escaped[e];
    shade_escape(ctx, lim, step.paths.state(k, bounce), step.paths.ray(k), bounce, radiance[step.path[k]]);
  }
  for (size_t e = 0; e < n_emitting; ++e) {
    const uint32_t k = emitting[e];
    const RayHit hit = step.hits[k];
    const float cos_o = glm::dot(surface_point(ctx.scene, hit).ng, -step.paths.get(PathLanes::dx, k));
    add_emission(ctx, lim, step.paths.state(k, bounce), hit, ctx.scene.material_of(hit.prim), cos_o, bounce,
                 radiance[step.path[k]]);
  }
  if constexpr (Instruments::kCounts) count_hit_ends(lim, step, bounce, slot_k, n, radiance);
  return n;
}

// ---- The number pass ----

// The slots' numbers, us, ul (with light) and ud, from samplers[slot_path[q]]
// (draw_vertex_numbers for the Lambert vertex).
template <class Sampler>
void number_pass(Sampler* samplers, const uint32_t* slot_path, size_t n, int bounce, bool light, LambertLanes& lanes) {
  using L = LambertLanes;
  for (size_t q = 0; q < n; ++q) {
    const VertexNumbers u = draw_vertex_numbers(samplers[slot_path[q]], light, LambertVertex::kChoosesLobe, bounce);
    lanes[L::us][q] = u.u_select;
    lanes[L::ulx][q] = u.u_point.x;
    lanes[L::uly][q] = u.u_point.y;
    lanes[L::udx][q] = u.u_direction.x;
    lanes[L::udy][q] = u.u_direction.y;
  }
}
// The same in lanes, from the slots' pairs (make_sobol_pairs into lanes,
// slot q's of the path slot_path[q]).
void number_lanes(const SobolPairLanes& pairs, size_t n, int bounce, bool light, LambertLanes& lanes, LaneIsa isa);

// ---- The leave pass ----

// Each slot after the kernel (shade_lambert_lanes): with take_light (the
// light samples count, length_counts(bounce + 1)) its light sample's shadow
// ray, if it has one, goes to `shadow` (n_shadow of them, in slot order),
// else the sample's zero to its path; then the path leaves by the sampled
// direction (absorbed where it has no density), and those that go on move
// to the front of paths and path (in place: slot q's path is at k >= q),
// with the throughput leave makes, prev_pdf and the next ray. Returns how
// many go on.
template <class Instruments, class Sampler>
size_t leave_pass(const PathLimits& lim, const LambertLanes& lanes, const uint32_t* slot_k, size_t n, int bounce,
                  bool take_light, Sampler* samplers, PathLanes& paths, uint32_t* path, ShadowLanes& shadow,
                  size_t& n_shadow, PathRadiance<Instruments>* radiance) {
  using L = LambertLanes;
  using P = PathLanes;
  using S = ShadowLanes;
  n_shadow = 0;
  size_t next = 0;
  for (size_t q = 0; q < n; ++q) {
    const uint32_t k = slot_k[q], i = path[k];
    PathState st = paths.state(k, bounce);
    const vec3 origin = lanes.get(L::ox, q);
    if (take_light) {
      // Whether the light sample has a shadow ray is as hard to predict as
      // the roulette: the ray is written either way and kept by the count.
      const bool ok = lanes.light_ok()[q] != 0;
      shadow.set(S::ox, n_shadow, origin);
      shadow.set(S::dx, n_shadow, lanes.get(L::sx, q));  // spawn_ray_to's direction, tmax 1
      shadow.set(S::cx, n_shadow, lanes.get(L::cx, q));
      shadow.set(S::bx, n_shadow, st.beta);
      shadow.path()[n_shadow] = i;
      n_shadow += ok;
      if (!ok & zero_light_sample_matters(st.beta)) radiance[i].add(bounce + 1, zero_light_sample(st.beta));
    }
    const float pdf = lanes[L::pdf][q];
    if (!(pdf > 0.0f)) {
      radiance[i].ended(&PathLengthStats::absorbed, bounce);
      continue;
    }
    const VertexSample bs{lanes.get(L::wx, q), lanes.get(L::kdx, q), pdf, false, false};  // weight kd
    Ray ray{origin, bs.wi, kInf};
    const bool goes_on = leave(lim, st, ray, bs, origin, bounce, samplers[i], radiance[i]);
    paths.set(P::ox, next, ray.o);
    paths.set(P::dx, next, ray.d);
    paths.set(P::bx, next, st.beta);
    paths[P::prev_pdf][next] = st.prev_pdf;
    path[next] = i;
    next += goes_on;
  }
  return next;
}
// The same in lanes, with the roulette's numbers from the slots' pairs.
struct LeaveLanesStep {
  const LambertLanes& lanes;  // after shade_lambert_lanes
  const uint32_t* slot_k;     // the hit pass' slots
  size_t n;
  const uint32_t* roulette;  // slot q's roulette number, as bits (SobolPairLanes::bits)
  bool take_light;  // the light samples count (length_counts(bounce + 1))
  float rr_alpha;   // > 0: the roulette is played at this bounce (roulette_plays)
  bool next_rays;   // traces_next_ray; false: every path ends here
};
// A light sample without a shadow ray at a throughput that is not finite
// (zero_light_sample_matters): the path adds zero_light_sample(beta).
struct ZeroLight {
  uint32_t path;
  vec3 beta;
};
// Those samples are listed in zero (n_zero of them), for the loop to add.
size_t leave_lanes(const LeaveLanesStep& step, PathLanes& paths, uint32_t* path, ShadowLanes& shadow,
                   size_t& n_shadow, ZeroLight* zero, size_t& n_zero, LaneIsa isa);
// The ends leave counts for the slots of a lane leave pass, before it
// moves the paths (path: the live paths' indices, as the hit pass left
// them): no density, absorbed; stopped by the roulette; past the last
// traced ray, alive and capped one length on.
template <class Instruments>
void count_leave_ends(const LeaveLanesStep& step, int bounce, const uint32_t* path,
                      PathRadiance<Instruments>* radiance) {
  for (size_t q = 0; q < step.n; ++q) {
    PathRadiance<Instruments>& out = radiance[path[step.slot_k[q]]];
    if (!(step.lanes[LambertLanes::pdf][q] > 0.0f)) {
      out.ended(&PathLengthStats::absorbed, bounce);
      continue;
    }
    const bool goes_on =
        !(step.rr_alpha > 0.0f) || roulette_survives(u32_to_unit_float(step.roulette[q]), step.rr_alpha);
    if (!goes_on) out.ended(&PathLengthStats::roulette, bounce);
    else if (!step.next_rays) {
      out.alive(bounce + 1);
      out.ended(&PathLengthStats::capped, bounce + 1);
    }
  }
}
// leave_pass in lanes: leave_lanes, then the zeros it lists (zero: room for
// step.n); with a tally, count_leave_ends first.
template <class Instruments>
size_t leave_pass_lanes(const LeaveLanesStep& step, int bounce, PathLanes& paths, uint32_t* path,
                        ShadowLanes& shadow, size_t& n_shadow, ZeroLight* zero,
                        PathRadiance<Instruments>* radiance, LaneIsa isa) {
  if constexpr (Instruments::kCounts) count_leave_ends(step, bounce, path, radiance);
  size_t n_zero = 0;
  const size_t next = leave_lanes(step, paths, path, shadow, n_shadow, zero, n_zero, isa);
  for (size_t z = 0; z < n_zero; ++z) radiance[zero[z].path].add(bounce + 1, zero_light_sample(zero[z].beta));
  return next;
}

}  // namespace pv::path
