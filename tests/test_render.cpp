// Foundation render tests: an analytic scene, NEE on/off agreement, thread
// determinism, light selection, and the work skipped when a scene does not
// need it. Tolerances are k standard errors with k = 5: for a normally
// distributed statistic a false failure has probability below 1e-6, while a
// real bias of a few standard errors still fails. Seeds are fixed.
#include "lights/lights.h"
#include "load/load_obj.h"
#include "render/renderer.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <cstring>
#include <xmmintrin.h>
#include <limits>

namespace pv {
namespace {

constexpr double kSigmas = 5.0;

std::shared_ptr<const PreparedScene> cornell_box() {
  static auto scene = prepare_scene(load_obj(std::string(PATHVIEW_ASSETS_DIR) + "/cornell-box/cornell-box.obj"));
  return scene;
}

std::unique_ptr<Renderer> render(std::shared_ptr<const PreparedScene> scene, const RenderSettings& s,
                                 const CameraSpec& cam) {
  auto r = std::make_unique<Renderer>(std::move(scene), s, cam);
  for (int i = 0; i < s.spp; ++i) r->render_pass();
  return r;
}

// A diffuse sphere (icosphere, convex) of albedo rho in a constant environment.
std::shared_ptr<const PreparedScene> furnace_sphere(const vec3& rho) {
  std::vector<vec3> p;
  std::vector<uvec3> t;
  std::vector<uint32_t> m;
  test::append_icosphere(p, t, m, vec3(0.0f), 1.0f, 3, 0);
  Material mat;
  mat.name = "sphere";
  mat.kd = rho;
  return prepare_scene(make_scene(p, t, m, {mat}));
}

// Pixels whose whole filter footprint sees the sphere / only the background.
struct Regions {
  std::vector<std::pair<int, int>> sphere, background;
};
Regions sphere_regions(int size) {
  Regions r;
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const float dx = (x + 0.5f) / size - 0.5f, dy = (y + 0.5f) / size - 0.5f;
      const float d = std::sqrt(dx * dx + dy * dy);
      if (d < 0.15f) r.sphere.push_back({x, y});
      if (d > 0.40f) r.background.push_back({x, y});
    }
  }
  return r;
}

TEST(Render, DiffuseSphereInConstantEnvironmentShowsRhoTimesL) {
  const vec3 rho(0.3f, 0.5f, 0.8f), env(1.5f, 1.0f, 0.5f);
  const auto scene = furnace_sphere(rho);
  // Camera at distance 5 with a field of view such that the sphere's
  // silhouette (radius ~ 0.204 of the image height) covers the centre.
  const CameraSpec cam{vec3(0, 0, 5), vec3(0), vec3(0, 1, 0), 30.0f};
  const int size = 48;
  const Regions regions = sphere_regions(size);
  for (SamplerKind sampler : {SamplerKind::independent, SamplerKind::sobol})
  for (LightSampling mode : kAllLightSampling) {
    for (int max_bounces : {1, 3, -1}) {
      RenderSettings s;
      s.sampler = sampler;
      s.width = s.height = size;
      s.spp = 32;
      s.light_sampling = mode;
      s.max_bounces = max_bounces;
      s.rr_alpha = max_bounces < 0 ? 0.5f : 0.0f;
      s.rr_start = 0;
      s.environment = env;
      s.seed = 7;
      const auto r = render(scene, s, cam);
      EXPECT_EQ(r->stats().nonfinite, 0u);
      for (int c = 0; c < 3; ++c) {
        std::vector<double> values;
        for (auto [x, y] : regions.sphere) values.push_back(r->film().mean(x, y)[c]);
        const auto me = test::mean_and_error(values);
        const double expected = double(rho[c]) * env[c];
        // Without roulette every path gives exactly rho L (cosine sampling
        // cancels the BSDF), so the spread is only float rounding: allow a few
        // float ulps on top of the k-sigma bound.
        const double rounding = 8.0 * std::numeric_limits<float>::epsilon() * expected;
        // Roulette at bounce 0 with alpha 0.5: independent numbers add
        // variance; Sobol's roulette dimension is stratified (32 spp = two
        // 16-point nets, the half-buffers), so exactly half the paths of
        // every pixel survive, doubled: rho L again, up to rounding.
        if (s.rr_alpha > 0.0f && sampler == SamplerKind::independent) {
          EXPECT_GT(me.std_error, 1e-3 * expected) << "roulette must add variance";
        }
        if (s.rr_alpha > 0.0f && sampler == SamplerKind::sobol) {
          EXPECT_LE(me.std_error, rounding) << "sobol's roulette is stratified";
        }
        EXPECT_NEAR(me.mean, expected, kSigmas * me.std_error + rounding)
            << "channel " << c << " " << to_string(sampler) << " " << to_string(mode) << " max_bounces " << max_bounces << " se " << me.std_error;
        for (auto [x, y] : regions.background) ASSERT_FLOAT_EQ(r->film().mean(x, y)[c], env[c]);
      }
    }
  }
}

// Mean over the image and the standard error of that mean, from the film's
// per-pixel variance estimates (pixels are independent).
test::MeanAndError image_mean(const Film& f) {
  double sum = 0.0, var = 0.0;
  const double n = double(f.width()) * f.height();
  for (int y = 0; y < f.height(); ++y)
    for (int x = 0; x < f.width(); ++x) {
      sum += luminance(f.mean(x, y));
      const vec3 v = f.variance_of_mean(x, y);
      var += 0.2126 * 0.2126 * v.x + 0.7152 * 0.7152 * v.y + 0.0722 * 0.0722 * v.z;  // channels taken independent
    }
  return {sum / n, std::sqrt(var) / n};
}

TEST(Render, CornellBoxNeeOnAndOffAgree) {
  RenderSettings s;
  s.width = s.height = 32;
  s.spp = 256;
  s.max_bounces = 4;
  s.rr_alpha = 0.0f;
  const auto scene = cornell_box();
  const CameraSpec cam = *scene->scene.camera;
  s.light_sampling = LightSampling::nee;
  s.seed = 1;
  const auto on = image_mean(render(scene, s, cam)->film());
  s.light_sampling = LightSampling::bsdf;
  s.seed = 2;
  const auto off = image_mean(render(scene, s, cam)->film());
  const double se = std::sqrt(on.std_error * on.std_error + off.std_error * off.std_error);
  EXPECT_GT(on.mean, 0.1);
  EXPECT_LT(on.std_error, off.std_error) << "light sampling must reduce the noise";
  EXPECT_NEAR(on.mean, off.mean, kSigmas * se) << "on " << on.mean << " off " << off.mean << " se " << se;
}

void expect_same_seed_bit_identical_for_any_thread_count(SamplerKind sampler) {
  RenderSettings s;
  s.width = 40;  // not a multiple of the tile size
  s.height = 24;
  s.spp = 3;
  s.seed = 42;
  s.filter = FilterType::gaussian;
  s.sampler = sampler;
  std::vector<vec4> reference;
  for (int threads : {1, 2, 3, 8}) {
    s.threads = threads;
    const std::vector<vec4> sums = render(cornell_box(), s, *cornell_box()->scene.camera)->film().weighted_sums();
    if (reference.empty()) {
      reference = sums;
      continue;
    }
    ASSERT_EQ(sums.size(), reference.size());
    EXPECT_EQ(std::memcmp(sums.data(), reference.data(), sums.size() * sizeof(vec4)), 0) << threads << " threads";
  }
  s.threads = 2;
  s.seed = 43;
  const std::vector<vec4> other = render(cornell_box(), s, *cornell_box()->scene.camera)->film().weighted_sums();
  EXPECT_NE(std::memcmp(other.data(), reference.data(), other.size() * sizeof(vec4)), 0) << "seed must matter";
}

TEST(Render, SameSeedIsBitIdenticalForAnyThreadCount) {
  expect_same_seed_bit_identical_for_any_thread_count(SamplerKind::independent);
}
TEST(Render, SameSeedIsBitIdenticalForAnyThreadCountSobol) {
  expect_same_seed_bit_identical_for_any_thread_count(SamplerKind::sobol);
}

// Camera rays go to Embree in packets of 8 (rtcIntersect8). A packet, full or
// partial, must find what single rays find: the same triangle, and distance and
// barycentrics within Embree's float rounding (the kernels differ).
TEST(Render, CameraRayPacketsMatchSingleRays) {
  const PreparedScene& scene = *cornell_box();
  const Camera camera(*scene.scene.camera, 64, 64);
  constexpr int kPacket = 8;
  int compared = 0, misses = 0, reversed_misses = 0;
  for (int count = 1; count <= kPacket; ++count) {
    for (int row = 0; row < 64; row += 7) {
      Ray rays[kPacket];
      for (int k = 0; k < count; ++k) rays[k] = Ray{camera.origin(), camera.direction(8.0f * k + 0.3f, row + 0.6f), kInf};
      if (count == 3) rays[1].d = -rays[1].d;  // out through the open front: a miss inside a packet
      std::optional<RayHit> hits[kPacket];
      scene.embree->intersect_batch(rays, size_t(count), hits, RayBatchCall::packet8, /*coherent=*/true);
      for (int k = 0; k < count; ++k) {
        const auto single = scene.embree->intersect(rays[k]);
        ASSERT_EQ(single.has_value(), hits[k].has_value()) << count << " " << row << " " << k;
        if (!single) {
          ++misses;
          reversed_misses += count == 3 && k == 1;
          continue;
        }
        EXPECT_EQ(single->prim, hits[k]->prim);
        EXPECT_NEAR(single->t, hits[k]->t, 1e-5f * single->t);
        EXPECT_NEAR(single->u, hits[k]->u, 1e-4f);
        EXPECT_NEAR(single->v, hits[k]->v, 1e-4f);
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared + misses, 10 * (1 + 2 + 3 + 4 + 5 + 6 + 7 + 8));
  EXPECT_EQ(reversed_misses, 10);  // every reversed ray leaves through the open front
  EXPECT_GT(compared, 150);        // most rays see the box (the rest pass beside it)
}

// Embree reads make_scene's vertex array in place, which needs room past the
// last vertex; a Scene copied without that room is copied into Embree instead.
// Both find exactly the same hits.
TEST(Render, EmbreeSharesTheVertexArrayOrCopiesIt) {
  const Scene& original = cornell_box()->scene;
  EXPECT_GT(original.positions.capacity(), original.positions.size()) << "make_scene must leave room for Embree";
  Scene copy = original;
  copy.positions.shrink_to_fit();
  ASSERT_EQ(copy.positions.capacity(), copy.positions.size());
  const EmbreeScene copied(copy);
  const Camera camera(*original.camera, 32, 32);
  int hits = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      const Ray ray{camera.origin(), camera.direction(x + 0.5f, y + 0.5f), kInf};
      const auto a = cornell_box()->embree->intersect(ray), b = copied.intersect(ray);
      ASSERT_EQ(a.has_value(), b.has_value());
      if (!a) continue;
      ++hits;
      EXPECT_EQ(a->prim, b->prim);
      EXPECT_EQ(a->t, b->t);
      EXPECT_EQ(a->u, b->u);
      EXPECT_EQ(a->v, b->v);
    }
  EXPECT_GT(hits, 500);
}

// An image width that is a multiple of neither the tile (16) nor the packet
// (8): every pixel still gets exactly one path per pass.
TEST(Render, PartialPacketsRenderEveryPixel) {
  RenderSettings s;
  s.width = 13;
  s.height = 5;
  s.spp = 3;
  const auto r = render(cornell_box(), s, *cornell_box()->scene.camera);
  EXPECT_EQ(r->stats().paths, uint64_t(13 * 5 * 3));
  EXPECT_EQ(r->stats().nonfinite, 0u);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 13; ++x) EXPECT_EQ(r->film().pixel(x, y).count, 3u) << x << " " << y;
  // The middle of the image (the box's back wall) is lit in the last partial packet too.
  EXPECT_GT(luminance(r->film().mean(8, 2)), 0.0f);
  EXPECT_GT(luminance(r->film().mean(6, 2)), 0.0f);
}

TEST(Render, AbortedPassKeepsTheFilmConsistent) {
  RenderSettings s;
  s.width = s.height = 64;
  Renderer r(cornell_box(), s, *cornell_box()->scene.camera);
  std::atomic<bool> stop{true};
  const RenderStats aborted = r.render_pass(&stop);
  EXPECT_EQ(aborted.passes, 0u);
  EXPECT_EQ(r.stats().passes, 0u);
  r.render_pass();
  EXPECT_EQ(r.stats().passes, 1u);
  EXPECT_EQ(r.stats().paths, uint64_t(64 * 64));
}

// Tiles may run on the calling thread (TBB's arena takes it in); the
// denormal flush they run under must not stay behind on it, or the caller's
// own arithmetic would change by rendering.
TEST(Render, LeavesTheCallersFloatModeAsItWas) {
  const unsigned before = _mm_getcsr();
  ASSERT_EQ(before & (_MM_FLUSH_ZERO_ON | _MM_DENORMALS_ZERO_ON), 0u);  // the C++ default: denormals kept
  for (int threads : {1, 2}) {
    RenderSettings s;
    s.width = s.height = 32;
    s.threads = threads;
    Renderer r(cornell_box(), s, *cornell_box()->scene.camera);
    r.render_pass();
    // The mode bits (the low six are sticky exception flags, set by any arithmetic).
    EXPECT_EQ(_mm_getcsr() & ~0x3fu, before & ~0x3fu) << threads << " threads";
    volatile float tiny = std::numeric_limits<float>::min();
    EXPECT_GT(tiny / 2.0f, 0.0f) << "a denormal flushed to zero after a render on " << threads << " threads";
  }
}

TEST(Lights, SelectionIsProportionalToPower) {
  // Three emitters: areas 0.5, 2, 0.5 with luminances 1, 1, 4 -> powers 1 : 4 : 4.
  std::vector<vec3> p;
  std::vector<uvec3> t;
  std::vector<uint32_t> m;
  test::append_quad(p, t, m, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, 0);  // 2 triangles, area 0.5 each
  test::append_quad(p, t, m, {0, 0, 1}, {2, 0, 1}, {2, 2, 1}, {0, 2, 1}, 1);  // 2 triangles, area 2 each
  Material a, b, grey;
  a.ke = vec3(1.0f);
  b.ke = vec3(4.0f);
  m[1] = 2;  // second triangle of the first quad: not emissive
  m[2] = 1;  // first triangle of the second quad: luminance 4, area 2
  m[3] = 0;  // second triangle of the second quad: luminance 1, area 2
  const Scene s = make_scene(p, t, m, {a, b, grey});
  const LightSet lights = make_light_set(s);
  ASSERT_EQ(lights.triangles.size(), 3u);
  double total = 0.0;
  for (uint32_t tri : lights.triangles) total += light_power_weight(s, tri);
  EXPECT_DOUBLE_EQ(total, 0.5 * 1 + 2 * 4 + 2 * 1);
  for (size_t i = 0; i < lights.triangles.size(); ++i)
    EXPECT_NEAR(lights.selection.pmf(i), light_power_weight(s, lights.triangles[i]) / total, 1e-6);
  // Stratified u: the observed frequencies match the pmf to within 1/N per
  // alias bucket an item can be reached from (at most one per item, plus its own).
  const int n = 100000;
  std::vector<int> counts(3, 0);
  for (int i = 0; i < n; ++i) ++counts[lights.selection.sample((i + 0.5f) / n).index];
  for (size_t i = 0; i < 3; ++i) EXPECT_NEAR(double(counts[i]) / n, lights.selection.pmf(i), (lights.selection.size() + 1.0) / n);
}

TEST(Skip, NoEmittersMeansNoShadowRays) {
  RenderSettings s;
  s.width = s.height = 16;
  s.spp = 2;
  s.environment = vec3(1.0f);
  s.light_sampling = LightSampling::mis;
  Renderer r(furnace_sphere(vec3(0.5f)), s, CameraSpec{vec3(0, 0, 5), vec3(0), vec3(0, 1, 0), 30.0f});
  EXPECT_EQ(r.light_sampling(), LightSampling::bsdf);
  r.render_pass();
  r.render_pass();
  EXPECT_EQ(r.stats().shadow_rays, 0u);
  EXPECT_GT(r.stats().extension_rays, r.stats().paths);
}

TEST(Skip, CameraRaysThatMissDoNoFurtherWork) {
  RenderSettings s;
  s.width = s.height = 16;
  s.spp = 1;
  s.environment = vec3(0.25f);
  // Look away from the sphere: every camera ray misses.
  Renderer r(furnace_sphere(vec3(0.5f)), s, CameraSpec{vec3(0, 0, 5), vec3(0, 0, 10), vec3(0, 1, 0), 30.0f});
  r.render_pass();
  EXPECT_EQ(r.stats().extension_rays, r.stats().paths);
  EXPECT_EQ(r.stats().shadow_rays, 0u);
  EXPECT_EQ(r.film().mean(3, 5), vec3(0.25f));
}

TEST(Skip, LightBehindTheSurfaceCastsNoShadowRay) {
  // A floor lit by an emitter facing away from it (one-sided): NEE finds every
  // light point behind the emitter's face and must not trace a shadow ray.
  std::vector<vec3> p;
  std::vector<uvec3> t;
  std::vector<uint32_t> m;
  test::append_quad(p, t, m, {-5, 0, -5}, {-5, 0, 5}, {5, 0, 5}, {5, 0, -5}, 0);  // floor, normal +y
  test::append_quad(p, t, m, {-1, 2, -1}, {-1, 2, 1}, {1, 2, 1}, {1, 2, -1}, 1);  // light, normal +y (up)
  Material floor, light;
  light.ke = vec3(10.0f);
  const auto scene = prepare_scene(make_scene(p, t, m, {floor, light}));
  RenderSettings s;
  s.width = s.height = 16;
  s.max_bounces = 1;
  s.rr_alpha = 0.0f;
  Renderer r(scene, s, CameraSpec{vec3(0, 6, 6), vec3(0), vec3(0, 1, 0), 40.0f});
  r.render_pass();
  EXPECT_EQ(r.stats().shadow_rays, 0u);
  EXPECT_EQ(r.film().mean(8, 12), vec3(0.0f));
}

}  // namespace
}  // namespace pv
