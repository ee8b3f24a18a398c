// The batch loop's Lambert step in AVX-512 lanes (internal to core/), 16
// paths at a time, on either side of the Lambert lanes' kernel
// (lambert_lanes.h), with the paths' rays and state in structure-of-arrays
// form in live order: hit_lanes gathers each hit's surface point and
// material and compresses the shaded ones into the kernel's slots;
// number_lanes reads their Sobol numbers; leave_lanes compresses the light
// samples' shadow rays into their queue and the paths that go on, with their
// next rays and state, to the front.
// Per path it is lambert_step's scalar passes (path_batch.cpp), bit for
// bit: the same surface_point, wo, numbers, throughput and roulette. What a
// few paths need one at a time (an escaped ray, an emitter whose emission
// counts, a light sample's zero for a throughput that is not finite) is
// listed for the caller.
#pragma once

#include "scene/embree_scene.h"
#include "integrator/lambert_lanes.h"
#include "integrator/path_vertex.h"
#include "base/ray.h"
#include "sampling/sampler.h"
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
  PathState state(size_t k, int bounce) const { return {get(bx, k), (*this)[prev_pdf][k], bounce == 0}; }
};

// A step's light samples waiting for their shadow rays (tmax 1): the ray,
// the contribution, the throughput at the vertex, the path.
class ShadowLanes : public LaneArrays {
 public:
  enum Field : size_t { ox, oy, oz, dx, dy, dz, cx, cy, cz, bx, by, bz, kFields };
  explicit ShadowLanes(size_t capacity)
      : LaneArrays(kFields, capacity), path_(std::make_unique_for_overwrite<uint32_t[]>(capacity)) {}
  RayArrays rays() const { return {{(*this)[ox], (*this)[oy], (*this)[oz]}, {(*this)[dx], (*this)[dy], (*this)[dz]}, 1.0f}; }
  uint32_t* path() { return path_.get(); }

 private:
  std::unique_ptr<uint32_t[]> path_;
};

struct HitLanesStep {
  const Scene& scene;
  const PathLanes& paths;  // the live paths' rays, k < live
  HitArrays hits;          // their hits
  const uint32_t* path;    // their paths' indices
  size_t live;
  bool emission_counts;  // length_counts(bounce): an emitter seen from its front adds
};

// Whether these passes can run: an AVX-512 machine, and every index they gather
// by fits in 32 bits.
bool path_lanes_available(const Scene& scene, size_t batch_paths);

// The shaded hits (those that hit a surface that is not black) get slots in
// k order: slot_k, slot_path (the path's index) and the lanes' p, g, err,
// wo, kd (the numbers are number_lanes'). Escaped rays go to escaped[], hits on an
// emitter's front with emission_counts to emitting[], both in k order (an
// emitter hit that is not black also gets a slot). Returns the slot count;
// n_escaped and n_emitting are set.
size_t hit_lanes(const HitLanesStep& step, LambertLanes& lanes, uint32_t* slot_k, uint32_t* slot_path,
                 uint32_t* escaped, size_t& n_escaped, uint32_t* emitting, size_t& n_emitting);
// The slots' numbers: us, ul (with light) and ud, from samplers[slot_path[q]]
// holding the step's pair (make_sobol_pairs).
void number_lanes(const SobolSampler* samplers, const uint32_t* slot_path, size_t n, int bounce, bool light,
                  LambertLanes& lanes);

struct LeaveLanesStep {
  const LambertLanes& lanes;  // after shade_lambert_lanes
  const uint32_t* slot_k;     // hit_lanes' slots
  size_t n;
  const SobolSampler* samplers;
  int bounce;
  bool take_light;  // the light samples count (length_counts(bounce + 1))
  float rr_alpha;   // > 0: the roulette is played at this bounce (roulette_plays)
  bool next_rays;   // traces_next_ray; false: every path ends here
};
// A light sample without a shadow ray at a throughput that is not finite:
// the path adds beta * 0 (lambert_step), which marks the sample.
struct ZeroLight {
  uint32_t path;
  vec3 beta;
};
// The shadow rays of the slots whose light sample has one go to `shadow`
// (n_shadow), in slot order; the paths that go on are compressed to the
// front of paths and path (in place: slot q's path is at k >= q), with the
// throughput leave makes, prev_pdf and the next ray. Returns how many.
size_t leave_lanes(const LeaveLanesStep& step, PathLanes& paths, uint32_t* path, ShadowLanes& shadow,
                   size_t& n_shadow, ZeroLight* zero, size_t& n_zero);

}  // namespace pv::path
