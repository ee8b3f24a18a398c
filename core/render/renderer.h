// The progressive renderer: a prepared scene + settings + camera -> one path
// per pixel per pass into the Film, in parallel over tiles.
#pragma once

#include "scene/camera.h"
#include "scene/embree_scene.h"
#include "film/film.h"
#include "integrator/integrator.h"
#include "lights/lights.h"
#include "scene/scene.h"
#include "render/settings.h"
#include "render/shard.h"

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <tbb/task_arena.h>

namespace pv {

// A loaded scene with what rendering needs built once: Embree's BVH and the
// light set. Shared (read-only) by every renderer that draws it.
struct PreparedScene {
  Scene scene;
  std::unique_ptr<EmbreeScene> embree;
  LightSet lights;
};
std::shared_ptr<const PreparedScene> prepare_scene(Scene scene, EmbreeOptions embree = {}, LoadProgress* progress = nullptr);

// The distance along the camera's view axis to the surface that the
// pinhole ray through film point (x, y) hits: where a thin lens must focus
// to make that surface sharp (the viewer's ctrl+click). Nothing when the ray
// leaves the scene.
std::optional<float> surface_depth(const EmbreeScene& embree, const Camera& camera, float x, float y);

// Runs body(tile) for every tile in [0, n_tiles) on `arena`'s threads, one
// tile per task, with denormals flushed on each thread. TBB's fork and join
// happen inside libtbb, which ThreadSanitizer does not see, so they are
// declared to it here: everything before the call happens before every
// body, and every body before the return. The render pass and the bench's
// ray replay both use it.
void for_each_tile(tbb::task_arena& arena, int n_tiles, const std::function<void(int tile)>& body);

// Counters of work done; summed over passes.
struct RenderStats {
  uint64_t passes = 0;          // completed passes (= samples per pixel)
  uint64_t paths = 0;
  uint64_t extension_rays = 0;
  uint64_t shadow_rays = 0;
  uint64_t nonfinite = 0;       // samples discarded for NaN/Inf radiance
  double seconds = 0.0;         // wall time spent in passes
  RenderStats& operator+=(const RenderStats& o);
};

class Renderer {
 public:
  // settings must be valid (validate()); the camera spec too. Throws
  // EnvironmentError when the settings' environment map cannot be read.
  Renderer(std::shared_ptr<const PreparedScene> scene, const RenderSettings& settings, const CameraSpec& camera);
  ~Renderer();

  // Adds one sample to every pixel. If *stop becomes true the pass ends early:
  // tiles already done keep their sample (the film's per-pixel weights keep
  // the image unbiased), the pass is not counted in stats().passes (the
  // returned stats have passes == 0), and the next pass uses a fresh sample
  // index so no sample is repeated.
  RenderStats render_pass(const std::atomic<bool>* stop = nullptr);

  const Film& film() const { return film_; }
  const RenderStats& stats() const { return stats_; }
  const RenderSettings& settings() const { return settings_; }
  const CameraSpec& camera() const { return camera_spec_; }
  const PreparedScene& scene() const { return *scene_; }
  // The light sampling really used: bsdf when the scene has no light.
  LightSampling light_sampling() const { return light_sampling_; }
  // The path loop really used: scalar for bdpt, which has no batch loop.
  PathLoop path_loop() const { return light_sampling_ == LightSampling::bdpt ? PathLoop::scalar : settings_.path_loop; }
  // The environment light (a map or the sky), null for a constant environment.
  const EnvironmentLight* environment() const { return environment_.get(); }
  float environment_probability() const { return p_environment_; }

  // Clears the film and the stats.
  void reset();

  // Renders only the shard's samples: pass p takes sample index K + M p
  // (the default, shard 0 of 1, takes p). Set before the first pass.
  void set_shard(const ShardSpec& shard) { shard_ = shard; }
  const ShardSpec& shard() const { return shard_; }

  // While on, each pass also counts energy and path ends by path length
  // (per tile, summed in tile order: the same table for any thread count).
  // Off by default: the plain path loop then runs, with no counting at all.
  // It may be switched between passes: counting changes no random number and
  // no sample, so the image goes on as if it had never been switched.
  // Switching it on starts a fresh count from the next pass.
  void set_path_length_stats(bool on);
  bool collects_path_length_stats() const { return collect_path_lengths_; }
  // Summed over the passes rendered since it was last switched on (or since
  // the last reset, if it has stayed on): every path of those passes, an
  // aborted pass's finished tiles included, as in the film.
  const PathLengthStats& path_length_stats() const { return path_lengths_; }
  // stats() when the count began: stats().paths - this.paths paths are
  // counted, over stats().passes - this.passes passes. Zero when the count
  // covers the whole image.
  const RenderStats& path_length_stats_from() const { return path_lengths_from_; }

  // While on, each pass records every ray it casts, per tile in casting order
  // (recorded_rays()[tile]), replacing the previous pass's record. Recording
  // changes no random number: the image stays bit-identical.
  void set_ray_recording(bool on);
  const std::vector<RayRecord>& recorded_rays() const { return recorded_rays_; }
  // Tiles per pass, and the arena the passes run in (for replaying the record
  // on the same threads).
  int tile_count() const;
  tbb::task_arena& arena() const { return *arena_; }

  // How the batch loop (settings path_loop batch) hands its rays to Embree;
  // default_batch_calls unless set.
  void set_batch_calls(BatchCalls calls) { batch_calls_ = calls; }
  BatchCalls batch_calls() const { return batch_calls_; }

 private:
  void render_tile(int tile, uint32_t sample_index, RenderStats& local, PathLengthStats* lengths);

  std::shared_ptr<const PreparedScene> scene_;
  RenderSettings settings_;
  CameraSpec camera_spec_;
  Camera camera_;
  std::shared_ptr<const EnvironmentLight> environment_;
  float p_environment_ = 0.0f;
  LightSampling light_sampling_;
  Film film_;
  RenderStats stats_;
  ShardSpec shard_;
  uint32_t next_pass_ = 0;  // advances on every pass, aborted or not
  std::unique_ptr<tbb::task_arena> arena_;
  BatchCalls batch_calls_;
  bool record_rays_ = false;
  std::vector<RayRecord> recorded_rays_;  // one per tile while recording
  bool collect_path_lengths_ = false;
  PathLengthStats path_lengths_;
  RenderStats path_lengths_from_;  // stats_ when the count began
  std::vector<PathLengthStats> tile_path_lengths_;  // one per tile, for the pass under way
};

// Tile edge in pixels: the unit of parallel work, and the batch loop's batch
// in all-Lambert scenes (1024 paths; core/integrator/batch_loop.cpp). Larger
// batches spread a step's fixed costs and its partly filled last packets over
// more rays; at 64 x 64 the paths' state leaves the caches
// (docs/performance.md has the measurements).
inline constexpr int kTileSize = 32;

}  // namespace pv
