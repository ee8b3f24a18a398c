#include "render/renderer.h"

#include "base/parallel.h"

#include "film/filter.h"
#include "integrator/integrator.h"
#include "sampling/sobol_lanes.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <array>
#include <chrono>

namespace pv {

namespace {
// Camera rays per Embree packet in the scalar path loop (rtcIntersect8).
constexpr int kCameraPacketSize = 8;
}  // namespace

RenderStats& RenderStats::operator+=(const RenderStats& o) {
  passes += o.passes;
  paths += o.paths;
  extension_rays += o.extension_rays;
  shadow_rays += o.shadow_rays;
  nonfinite += o.nonfinite;
  seconds += o.seconds;
  return *this;
}

std::shared_ptr<const PreparedScene> prepare_scene(Scene scene, EmbreeOptions embree, LoadProgress* progress) {
  auto p = std::make_shared<PreparedScene>();
  p->scene = std::move(scene);
  p->embree = std::make_unique<EmbreeScene>(p->scene, embree, progress);
  p->lights = make_light_set(p->scene);
  if (progress) progress->begin(LoadProgress::Stage::done);
  return p;
}

std::optional<float> surface_depth(const EmbreeScene& embree, const Camera& camera, float x, float y) {
  const vec3 d = camera.direction(x, y);
  const std::optional<RayHit> hit = embree.intersect(Ray{camera.origin(), d, kInf});
  if (!hit) return std::nullopt;
  return hit->t * glm::dot(d, camera.forward());
}

void for_each_tile(tbb::task_arena& arena, int n_tiles, const std::function<void(int tile)>& body) {
  parallel_for_index(arena, 0, n_tiles, [&](int tile) {
    const FlushDenormalsScope flush;
    body(tile);
  });
}

Renderer::Renderer(std::shared_ptr<const PreparedScene> scene, const RenderSettings& settings,
                   const CameraSpec& camera)
    : scene_(std::move(scene)),
      settings_(settings),
      camera_spec_(camera),
      camera_(camera, settings.width, settings.height),
      environment_(make_environment_light(settings, !scene_->lights.empty())),
      p_environment_(environment_selection_probability(scene_->lights, environment_.get(), scene_->scene.bounds)),
      light_sampling_(effective_light_sampling(settings.light_sampling, scene_->lights, environment_.get())),
      film_(settings.width, settings.height),
      arena_(std::make_unique<tbb::task_arena>(settings.threads > 0 ? settings.threads
                                                                     : tbb::info::default_concurrency())),
      batch_calls_(default_batch_calls(*scene_->embree)) {}

Renderer::~Renderer() = default;

void Renderer::reset() {
  film_.clear();
  stats_ = RenderStats{};
  path_lengths_ = PathLengthStats{};
  path_lengths_from_ = RenderStats{};
  next_pass_ = 0;
}

void Renderer::set_path_length_stats(bool on) {
  if (on && !collect_path_lengths_) {
    path_lengths_ = PathLengthStats{};
    path_lengths_from_ = stats_;
  }
  collect_path_lengths_ = on;
}

int Renderer::tile_count() const {
  return ((settings_.width + kTileSize - 1) / kTileSize) * ((settings_.height + kTileSize - 1) / kTileSize);
}

void Renderer::set_ray_recording(bool on) {
  record_rays_ = on;
  recorded_rays_.assign(on ? size_t(tile_count()) : 0, RayRecord{});
}

void Renderer::render_tile(int tile, uint32_t sample_index, RenderStats& local, PathLengthStats* lengths) {
  const int tiles_x = (settings_.width + kTileSize - 1) / kTileSize;
  const int x0 = (tile % tiles_x) * kTileSize, y0 = (tile / tiles_x) * kTileSize;
  const int x1 = std::min(x0 + kTileSize, settings_.width), y1 = std::min(y0 + kTileSize, settings_.height);
  RayRecord* record = record_rays_ ? &recorded_rays_[size_t(tile)] : nullptr;
  if (record) record->clear();
  const IntegratorContext ctx{scene_->scene, *scene_->embree, scene_->lights, settings_, light_sampling_,
                              environment_.get(), p_environment_};

  // Counts a finished path and adds its sample. Every sample is checked: a
  // non-finite one is counted, never added.
  auto add_sample = [&](int x, int y, const PathSample& ps, const FilterSample& fs, PathLengthTally* tally) {
    local.paths += 1;
    local.extension_rays += ps.extension_rays;
    local.shadow_rays += ps.shadow_rays;
    const bool finite = is_finite(ps.radiance) && std::isfinite(fs.weight);
    if (tally) tally->commit(fs.weight, finite);
    if (!finite) {
      ++local.nonfinite;
      return;
    }
    film_.add_sample(x, y, sample_index, ps.radiance, fs.weight);
  };
  // Seeded by pixel and sample index: independent of thread and tile.
  auto start_sampler = [&]<class Sampler>(int x, int y, Sampler& sampler) {
    sampler = Sampler(uint64_t(y) * uint64_t(settings_.width) + uint64_t(x), sample_index, settings_.seed);
  };
  // The film point of pixel (x, y)'s sample, its filter weight in fs.
  auto film_point = [&]<class Sampler>(int x, int y, Sampler& sampler, FilterSample& fs) {
    fs = sample_filter(settings_.filter, sampler.get_2d(sample_layout::filter()));
    return vec2(float(x), float(y)) + 0.5f + fs.offset;
  };
  // The lens point's numbers, drawn only by a camera with an aperture: a
  // pinhole's paths read what they always read (the independent sampler's
  // numbers come in the order asked).
  auto lens_point = [&]<class Sampler>(Sampler& sampler) {
    return camera_.has_lens() ? sampler.get_2d(sample_layout::lens()) : vec2(0.0f);
  };
  auto camera_ray = [&]<class Sampler>(int x, int y, Sampler& sampler, FilterSample& fs, Ray& ray) {
    const vec2 film = film_point(x, y, sampler, fs);
    const vec2 lens = lens_point(sampler);
    sampler.prepare(sample_layout::light_point(0));  // the first vertex's numbers, ahead
    ray = camera_.ray(film.x, film.y, lens);
  };

  // Camera rays go to Embree in packets of adjacent pixels along a row (they
  // are coherent); each path then continues on its own. One loop per
  // sampler, each one's calls inlined.
  auto render_packets = [&]<class Sampler>(Sampler* /*type*/) {
    Sampler samplers[kCameraPacketSize];
    FilterSample filter_samples[kCameraPacketSize];
    Ray rays[kCameraPacketSize];
    std::optional<RayHit> hits[kCameraPacketSize];
    PathLengthTally tally{lengths};
    const PathInstruments instruments{record, lengths ? &tally : nullptr};
    for (int y = y0; y < y1; ++y) {
      for (int xp = x0; xp < x1; xp += kCameraPacketSize) {
        const int count = std::min(kCameraPacketSize, x1 - xp);
        for (int k = 0; k < count; ++k) {
          start_sampler(xp + k, y, samplers[k]);
          camera_ray(xp + k, y, samplers[k], filter_samples[k], rays[k]);
        }
        scene_->embree->intersect_batch(rays, size_t(count), hits, RayBatchCall::packet8, /*coherent=*/true);
        for (int k = 0; k < count; ++k)
          add_sample(xp + k, y, trace_path(ctx, rays[k], hits[k], samplers[k], instruments), filter_samples[k],
                     instruments.tallies);
      }
    }
  };
  // The batch loop: the whole tile's camera rays (coherent, in the
  // extension rays' packets: a tile row per 16-wide packet), then all its
  // paths together; samples are added in pixel order. The samplers' first
  // pair is made for the whole tile at once (make_pairs; the vertices' are
  // made by the loop, step by step), and so are a pinhole's directions, in
  // SIMD lanes (Camera::directions); a lens's rays are Camera::ray's, one
  // at a time.
  auto render_batch = [&]<class Sampler>(Sampler* /*type*/) {
    constexpr int kTilePixels = kTileSize * kTileSize;
    const int w = x1 - x0, count = w * (y1 - y0);
    Sampler samplers[kTilePixels];
    FilterSample filter_samples[kTilePixels];
    float hit_t[kTilePixels], hit_u[kTilePixels], hit_v[kTilePixels];
    uint32_t hit_prim[kTilePixels];
    const HitArrays hits{hit_t, hit_prim, hit_u, hit_v};
    PathSample out[kTilePixels];
    static constexpr auto kPixels = [] {
      std::array<uint32_t, kTilePixels> a{};
      for (size_t p = 0; p < a.size(); ++p) a[p] = uint32_t(p);
      return a;
    }();
    const size_t n = size_t(count);
    for (int p = 0; p < count; ++p) {
      start_sampler(x0 + p % w, y0 + p / w, samplers[p]);
      samplers[p].leave_pairs_to_batch();
    }
    make_pairs(samplers, kPixels.data(), n, sample_layout::filter(), best_lane_isa());
    // camera_ray's steps, the directions in lanes for the whole tile.
    float film_x[kTilePixels], film_y[kTilePixels], dx[kTilePixels], dy[kTilePixels], dz[kTilePixels];
    for (int p = 0; p < count; ++p) {
      const vec2 film = film_point(x0 + p % w, y0 + p / w, samplers[p], filter_samples[p]);
      film_x[p] = film.x;
      film_y[p] = film.y;
    }
    float ox[kTilePixels], oy[kTilePixels], oz[kTilePixels];
    if (camera_.has_lens()) {
      for (int p = 0; p < count; ++p) {
        const Ray r = camera_.ray(film_x[p], film_y[p], lens_point(samplers[p]));
        ox[p] = r.o.x, oy[p] = r.o.y, oz[p] = r.o.z;
        dx[p] = r.d.x, dy[p] = r.d.y, dz[p] = r.d.z;
      }
    } else {
      camera_.directions(film_x, film_y, n, dx, dy, dz, best_lane_isa());
      std::fill_n(ox, n, camera_.origin().x);
      std::fill_n(oy, n, camera_.origin().y);
      std::fill_n(oz, n, camera_.origin().z);
    }
    const RayArrays rays{{ox, oy, oz}, {dx, dy, dz}, kInf};
    scene_->embree->intersect_batch(rays, n, hits, batch_calls_.extension, true);
    std::vector<PathLengthTally> tallies(lengths ? size_t(count) : 0, PathLengthTally{lengths});
    trace_tile_paths(ctx, rays, n, hits, std::span<Sampler>(samplers, n), {out, n}, batch_calls_,
                     PathInstruments{record, lengths ? tallies.data() : nullptr});
    for (int p = 0; p < count; ++p)
      add_sample(x0 + p % w, y0 + p / w, out[p], filter_samples[p], lengths ? &tallies[size_t(p)] : nullptr);
  };
  const bool batch = path_loop() == PathLoop::batch;
  switch (settings_.sampler) {
    case SamplerKind::independent:
      batch ? render_batch(static_cast<IndependentSampler*>(nullptr))
            : render_packets(static_cast<IndependentSampler*>(nullptr));
      break;
    case SamplerKind::sobol:
      batch ? render_batch(static_cast<SobolSampler*>(nullptr)) : render_packets(static_cast<SobolSampler*>(nullptr));
      break;
  }
}

RenderStats Renderer::render_pass(const std::atomic<bool>* stop) {
  const auto start = std::chrono::steady_clock::now();
  const uint32_t sample_index = shard_sample_index(shard_, next_pass_++);
  const int n_tiles = tile_count();

  tbb::enumerable_thread_specific<RenderStats> per_thread;
  std::atomic<bool> aborted{false};
  if (collect_path_lengths_) tile_path_lengths_.assign(size_t(n_tiles), PathLengthStats{});
  for_each_tile(*arena_, n_tiles, [&](int tile) {
    if (stop && stop->load(std::memory_order_relaxed)) {
      aborted.store(true, std::memory_order_relaxed);
      return;
    }
    render_tile(tile, sample_index, per_thread.local(),
                collect_path_lengths_ ? &tile_path_lengths_[size_t(tile)] : nullptr);
  });
  // In tile order, so the double sums do not depend on the threads. Tiles
  // an abort skipped add zeros; those done are in the film, and here too.
  if (collect_path_lengths_)
    for (const PathLengthStats& t : tile_path_lengths_) path_lengths_ += t;

  RenderStats pass;
  for (const RenderStats& s : per_thread) pass += s;
  pass.passes = aborted.load() ? 0 : 1;
  pass.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  stats_ += pass;
  return pass;
}

}  // namespace pv
