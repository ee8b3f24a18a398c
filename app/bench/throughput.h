// Throughput against its limit: paths/s and rays/s of the integrator, the same
// rays cast again through Embree alone (the limit), and thread scaling. All
// three are measured in interleaved rounds; medians are reported.
#pragma once

#include "render/renderer.h"

#include <memory>

namespace pv::bench {

struct ThroughputRequest {
  RenderSettings settings;  // the estimator and resolution measured (threads: "all")
  CameraSpec camera;
  int rounds = 5;
};

struct ThroughputResult {
  int width = 0, height = 0, threads = 0, rounds = 0;
  double paths_per_second = 0.0;
  double extension_rays_per_second = 0.0;
  double shadow_rays_per_second = 0.0;
  double rays_per_second = 0.0;           // extension + shadow
  double embree_rays_per_second = 0.0;    // the recorded rays, replayed through Embree alone
  double ratio_to_embree = 0.0;           // median over rounds of integrator / Embree rays/s
  // The same rays through Embree alone in the batch loop's calls (packets of
  // each step's rays of one kind), and the integrator's rays/s against that.
  double embree_batched_rays_per_second = 0.0;
  double ratio_to_embree_batched = 0.0;
  double one_thread_paths_per_second = 0.0;
  double thread_scaling = 0.0;            // median over rounds of all-thread / one-thread paths/s
  double rays_per_path = 0.0;
};

ThroughputResult measure_throughput(const ThroughputRequest& req, std::shared_ptr<const PreparedScene> scene);

// Casts every recorded ray again, tile by tile on the renderer's own threads:
// through Embree alone, one rtcIntersect1 / rtcOccluded1 a ray
// (EmbreeScene::intersect_only / occluded: no hit is made of the result),
// or (batched) each run of consecutive rays of one kind in one
// intersect_batch / occluded_batch call as the renderer's batch loop makes
// them, hits included.
struct ReplayResult {
  double seconds = 0.0;  // wall time of the casts alone
  uint64_t hits = 0;     // extension rays that hit plus shadow rays blocked
};
ReplayResult replay_recorded_rays(const Renderer& renderer, bool batched = false);

// One pass of `recording` (a renderer with set_ray_recording on), its rays
// then cast again through Embree alone: rays per second one at a time and,
// if `batched_too`, in the batch loop's calls (else 0). The throughput and
// sizes parts' measure of the limit.
struct EmbreeAloneRates {
  double single = 0.0;
  double batched = 0.0;
};
EmbreeAloneRates measure_embree_alone(Renderer& recording, bool batched_too);

}  // namespace pv::bench
