#include "throughput.h"

#include "measure.h"
#include "progress.h"

#include <tbb/info.h>

#include <atomic>
#include <memory>
#include <optional>
#include <vector>

namespace pv::bench {

double replay_recorded_rays(const Renderer& renderer, bool batched) {
  const auto& record = renderer.recorded_rays();
  const EmbreeScene& embree = *renderer.scene().embree;
  const BatchCalls calls = renderer.batch_calls();
  std::atomic<uint64_t> hits{0};  // keeps the results observable
  const Stopwatch watch;
  for_each_tile(renderer.arena(), int(record.size()), [&](int tile) {
    uint64_t local = 0;
    const RayRecord& rays = record[size_t(tile)];
    if (!batched) {
      for (const RecordedRay& rr : rays)
        local += rr.shadow ? embree.occluded(rr.ray) : embree.intersect(rr.ray).has_value();
    } else {
      // The batch loop records a step's extension rays, then its shadow
      // rays: each run of one kind is one call, as it was cast, into hit
      // arrays as the loop's are (through std::optional, one copy a hit
      // more, this replay read about 5% slower).
      std::vector<Ray> run;
      std::vector<float> ht, hu, hv;
      std::vector<uint32_t> hp;
      const auto blocked = std::make_unique<bool[]>(rays.size());  // once, not per call
      for (size_t first = 0; first < rays.size();) {
        size_t end = first;
        run.clear();
        while (end < rays.size() && rays[end].shadow == rays[first].shadow) run.push_back(rays[end++].ray);
        if (rays[first].shadow) {
          embree.occluded_batch(run.data(), run.size(), blocked.get(), calls.shadow);
          for (size_t k = 0; k < run.size(); ++k) local += blocked[k];
        } else {
          for (auto* a : {&ht, &hu, &hv}) a->resize(run.size());
          hp.resize(run.size());
          const HitArrays found{ht.data(), hp.data(), hu.data(), hv.data()};
          embree.intersect_batch(run.data(), run.size(), found, calls.extension);
          for (size_t k = 0; k < run.size(); ++k) local += found.hit(k);
        }
        first = end;
      }
    }
    hits.fetch_add(local, std::memory_order_relaxed);
  });
  return watch.seconds();
}

ThroughputResult measure_throughput(const ThroughputRequest& req, std::shared_ptr<const PreparedScene> scene) {
  RenderSettings all = req.settings, one = req.settings;
  one.threads = 1;
  Renderer full(scene, all, req.camera), single(scene, one, req.camera), recording(scene, all, req.camera);
  recording.set_ray_recording(true);

  // Warm up caches, the thread pools and the record's allocations.
  full.render_pass();
  single.render_pass();
  recording.render_pass();
  replay_recorded_rays(recording);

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
    const RenderStats rec = recording.render_pass();
    const double replay_rays = double(rec.extension_rays + rec.shadow_rays);
    embree_s.push_back(per_second(replay_rays, replay_recorded_rays(recording)));
    ratio.push_back(rays_s.back() / embree_s.back());
    batched_s.push_back(per_second(replay_rays, replay_recorded_rays(recording, true)));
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
