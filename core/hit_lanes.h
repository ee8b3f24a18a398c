// The batch loop's pass over a step's hits for the Lambert lanes (internal
// to core/), 16 paths at a time in AVX-512 lanes: each hit's surface point,
// material and numbers gathered, the shaded ones compressed into the Lambert
// lanes' slots (lambert_lanes.h). Per path it is the scalar pass of
// lambert_step (path_batch.cpp) up to the vertex: the same surface_point and
// wo, bit for bit, and the same Sobol numbers. What a few paths need one at
// a time (an escaped ray, an emitter whose emission counts) is listed for
// the caller.
#pragma once

#include "embree_scene.h"
#include "lambert_lanes.h"
#include "ray.h"
#include "sampler.h"
#include "scene.h"

#include <cstddef>
#include <cstdint>

namespace pv::path {

struct HitLanesStep {
  const Scene& scene;
  const Ray* rays;         // the live paths' rays, k < live
  HitArrays hits;          // their hits
  const uint32_t* path;    // their paths' indices into samplers
  size_t live;
  const SobolSampler* samplers;  // each holding the step's pair (make_sobol_pairs)
  int bounce;
  bool light;         // the light sample's numbers are wanted
  bool emission_counts;  // bounce >= min_bounces: an emitter seen from its front adds
};

// Whether hit_lanes can run: an AVX-512 machine, and every index it gathers
// by fits in 32 bits.
bool hit_lanes_available(const Scene& scene, size_t batch_paths);

// The shaded hits (those that hit a surface that is not black) get slots in
// k order: slot_k and the lanes' p, g, err, wo, kd, and the numbers us, ul,
// ud (us, ul only with light). Escaped rays go to escaped[], hits on an
// emitter's front with emission_counts to emitting[], both in k order (an
// emitter hit that is not black also gets a slot). Returns the slot count;
// n_escaped and n_emitting are set.
size_t hit_lanes(const HitLanesStep& step, LambertLanes& lanes, uint32_t* slot_k, uint32_t* escaped,
                 size_t& n_escaped, uint32_t* emitting, size_t& n_emitting);

}  // namespace pv::path
