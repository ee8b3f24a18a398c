#include "throughput.h"

#include "measure.h"
#include "progress.h"

#include <tbb/info.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <optional>
#include <vector>

namespace pv::bench {

namespace {

// A tile's recorded rays as the batch loop cast them: each run of one kind
// (a step's extension rays, then its shadow rays) in one array, so the
// packet replay casts them in place, as the loop does.
struct RecordedRuns {
  struct Run {
    bool shadow;
    size_t first, count;
  };
  std::vector<Ray> rays;
  std::vector<Run> runs;
};

RecordedRuns split_into_runs(const RayRecord& record) {
  RecordedRuns r;
  r.rays.reserve(record.size());
  for (size_t first = 0; first < record.size();) {
    size_t end = first;
    while (end < record.size() && record[end].shadow == record[first].shadow) r.rays.push_back(record[end++].ray);
    r.runs.push_back({record[first].shadow, first, end - first});
    first = end;
  }
  return r;
}

}  // namespace

ReplayResult replay_recorded_rays(const Renderer& renderer, bool batched) {
  const auto& record = renderer.recorded_rays();
  const EmbreeScene& embree = *renderer.scene().embree;
  const BatchCalls calls = renderer.batch_calls();
  // The packet replay's rays split into runs before the clock starts: only
  // Embree's calls and the hits' arrays are timed, not the copy out of the
  // records (32 bytes a ray), which the render loop does not make.
  std::vector<RecordedRuns> runs;
  if (batched) {
    runs.resize(record.size());
    for_each_tile(renderer.arena(), int(record.size()),
                  [&](int tile) { runs[size_t(tile)] = split_into_runs(record[size_t(tile)]); });
  }
  std::atomic<uint64_t> hits{0};
  const Stopwatch watch;
  for_each_tile(renderer.arena(), int(record.size()), [&](int tile) {
    uint64_t local = 0;
    if (!batched) {
      for (const RecordedRay& rr : record[size_t(tile)])
        local += rr.shadow ? embree.occluded(rr.ray) : embree.intersect_only(rr.ray);
    } else {
      // Each run is one call, as it was cast, into hit arrays as the loop's
      // are, so the replay makes no copy of a hit that the loop does not.
      const RecordedRuns& r = runs[size_t(tile)];
      // The hits and blocked flags allocated once a tile, not per call.
      size_t most = 0;
      for (const RecordedRuns::Run& run : r.runs) most = std::max(most, run.count);
      const auto ht = std::make_unique_for_overwrite<float[]>(most), hu = std::make_unique_for_overwrite<float[]>(most),
                 hv = std::make_unique_for_overwrite<float[]>(most);
      const auto hp = std::make_unique_for_overwrite<uint32_t[]>(most);
      const auto blocked = std::make_unique_for_overwrite<bool[]>(most);
      const HitArrays found{ht.get(), hp.get(), hu.get(), hv.get()};
      for (const RecordedRuns::Run& run : r.runs) {
        const Ray* rays = r.rays.data() + run.first;
        if (run.shadow) {
          embree.occluded_batch(rays, run.count, blocked.get(), calls.shadow);
          for (size_t k = 0; k < run.count; ++k) local += blocked[k];
        } else {
          embree.intersect_batch(rays, run.count, found, calls.extension);
          for (size_t k = 0; k < run.count; ++k) local += found.hit(k);
        }
      }
    }
    hits.fetch_add(local, std::memory_order_relaxed);
  });
  return {watch.seconds(), hits.load()};
}

EmbreeAloneRates measure_embree_alone(Renderer& recording, bool batched_too) {
  const RenderStats rec = recording.render_pass();
  const double rays = double(rec.extension_rays + rec.shadow_rays);
  EmbreeAloneRates r;
  r.single = per_second(rays, replay_recorded_rays(recording).seconds);
  if (batched_too) r.batched = per_second(rays, replay_recorded_rays(recording, true).seconds);
  return r;
}

ThroughputResult measure_throughput(const ThroughputRequest& req, std::shared_ptr<const PreparedScene> scene) {
  RenderSettings all = req.settings, one = req.settings;
  one.threads = 1;
  Renderer full(scene, all, req.camera), single(scene, one, req.camera), recording(scene, all, req.camera);
  recording.set_ray_recording(true);

  // Warm up caches, the thread pools and the record's allocations.
  full.render_pass();
  single.render_pass();
  measure_embree_alone(recording, false);

  std::vector<double> paths_s, ext_s, shadow_s, rays_s, embree_s, ratio, batched_s, batched_ratio, single_s, scaling,
      rays_per_path;
  ProgressBar progress("throughput", req.rounds, "rounds");
  for (int round = 0; round < req.rounds; ++round) {
    // Integrator, all threads.
    const RenderStats a = full.render_pass();
    const double rays = double(a.extension_rays + a.shadow_rays);
    paths_s.push_back(per_second(double(a.paths), a.seconds));
    ext_s.push_back(per_second(double(a.extension_rays), a.seconds));
    shadow_s.push_back(per_second(double(a.shadow_rays), a.seconds));
    rays_s.push_back(per_second(rays, a.seconds));
    rays_per_path.push_back(rays / double(a.paths));

    // The limit: one pass's rays, recorded, then cast through Embree alone.
    const EmbreeAloneRates alone = measure_embree_alone(recording, true);
    embree_s.push_back(alone.single);
    ratio.push_back(rays_s.back() / embree_s.back());
    batched_s.push_back(alone.batched);
    batched_ratio.push_back(rays_s.back() / batched_s.back());

    // One thread.
    const RenderStats b = single.render_pass();
    single_s.push_back(per_second(double(b.paths), b.seconds));
    scaling.push_back(paths_s.back() / single_s.back());
    progress.update(round + 1);
  }
  progress.finish();

  ThroughputResult r;
  r.width = all.width;
  r.height = all.height;
  r.threads = all.threads > 0 ? all.threads : tbb::info::default_concurrency();
  r.rounds = req.rounds;
  r.paths_per_second = median(paths_s);
  r.extension_rays_per_second = median(ext_s);
  r.shadow_rays_per_second = median(shadow_s);
  r.rays_per_second = median(rays_s);
  r.embree_rays_per_second = median(embree_s);
  r.ratio_to_embree = median(ratio);
  r.embree_batched_rays_per_second = median(batched_s);
  r.ratio_to_embree_batched = median(batched_ratio);
  r.one_thread_paths_per_second = median(single_s);
  r.thread_scaling = median(scaling);
  r.rays_per_path = median(rays_per_path);
  return r;
}

}  // namespace pv::bench
