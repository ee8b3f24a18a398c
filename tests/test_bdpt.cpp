// Bidirectional path tracing (core/integrator/bdpt.h) against the path
// tracer: bdpt and mis estimate the same image on the Cornell box, the
// caustics box and Veach's MIS scene (block Z-tests and image means, as
// EstimatorsAgree and MisScenes compare the path tracer's modes), and the
// same comparison rejects a bdpt whose s = 2 strategy weighs double; the MIS
// weights of every sampled path's strategies sum to one; the image is the
// same bit for bit for any thread count. The closed furnace and the plane
// under a square emitter (test_analytic.cpp) hold bdpt to closed forms.
#include "accuracy_util.h"
#include "film/filter.h"
#include "integrator/bdpt.h"
#include "load/load_obj.h"
#include "scene/camera.h"
#include "test_util.h"

#include <gtest/gtest.h>

namespace pv::test {
namespace {

std::shared_ptr<const PreparedScene> bundled(const std::string& name) {
  return prepare_scene(load_obj(std::string(PATHVIEW_ASSETS_DIR) + "/" + name + "/" + name + ".obj"));
}

// Independent numbers: the Z-tests take each pixel's samples as independent
// draws (MisScenes says why).
RenderSettings mode_settings(LightSampling mode, int w, int h, int spp, uint64_t seed) {
  RenderSettings s = small_settings(w, spp, seed);
  s.height = h;
  s.light_sampling = mode;
  s.sampler = SamplerKind::independent;
  return s;
}

RenderResult render_mode(const std::shared_ptr<const PreparedScene>& scene, const CameraSpec& camera,
                         LightSampling mode, int w, int h, int spp, uint64_t seed) {
  const RenderResult r = render(scene, mode_settings(mode, w, h, spp, seed), camera);
  EXPECT_EQ(r.stats.nonfinite, 0u) << to_string(mode);
  return r;
}

// bdpt through trace_bdpt itself, with hooks: the renderer's film point and
// camera ray per sample (box filter), the camera ray intersected alone.
Film render_hooked(const PreparedScene& scene, const CameraSpec& spec, const RenderSettings& s,
                   const BdptHooks& hooks) {
  const Camera camera(spec, s.width, s.height);
  const IntegratorContext ctx{scene.scene, *scene.embree, scene.lights, s, LightSampling::bdpt};
  Film film(s.width, s.height);
  for (int i = 0; i < s.spp; ++i)
    for (int y = 0; y < s.height; ++y)
      for (int x = 0; x < s.width; ++x) {
        IndependentSampler sampler(uint64_t(y) * uint64_t(s.width) + uint64_t(x), uint32_t(i), s.seed);
        const FilterSample fs = sample_filter(FilterType::box, sampler.get_2d(sample_layout::filter()));
        const vec2 p = vec2(float(x), float(y)) + 0.5f + fs.offset;
        const Ray ray{camera.origin(), camera.direction(p.x, p.y), kInf};
        const PathSample ps = trace_bdpt(ctx, ray, scene.embree->intersect(ray), sampler, {}, &hooks);
        EXPECT_TRUE(is_finite(ps.radiance));
        film.add_sample(x, y, uint32_t(i), ps.radiance, fs.weight);
      }
  return film;
}

const std::shared_ptr<const PreparedScene>& cornell() {
  static const auto scene = prepare_scene(cornell_scene());
  return scene;
}

TEST(Bdpt, CornellBoxEqualsMis) {
  const RenderResult mis = render_mode(cornell(), cornell_camera(), LightSampling::mis, 24, 24, 1024, 1);
  const RenderResult bdpt = render_mode(cornell(), cornell_camera(), LightSampling::bdpt, 24, 24, 512, 2);
  expect_images_agree(mis.film, bdpt.film, 2);
  // The negative control: the same test rejects a bdpt whose light paths of
  // two vertices (s = 2, the light's first bounce joined to the camera
  // subpath) count double.
  BdptHooks wrong;
  wrong.scaled_strategy = 2;
  wrong.weight_scale = 2.0f;
  const Film doubled = render_hooked(*cornell(), cornell_camera(), mode_settings(LightSampling::bdpt, 24, 24, 512, 3),
                                     wrong);
  EXPECT_GT(z_test_images(mis.film, doubled, 0.01, 1.0f, 0.1, 2).rejected, 0)
      << "a doubled s = 2 strategy goes unseen";
}

TEST(Bdpt, CornellCausticsEqualsMis) {
  const auto scene = bundled("cornell-caustics");
  const CameraSpec camera = *scene->scene.camera;
  const RenderResult mis = render_mode(scene, camera, LightSampling::mis, 32, 32, 1024, 5);
  const RenderResult bdpt = render_mode(scene, camera, LightSampling::bdpt, 32, 32, 1024, 6);
  expect_images_agree(mis.film, bdpt.film, 4, 0.05);
}

TEST(Bdpt, VeachMisEqualsMis) {
  const auto scene = bundled("veach-mis");
  const CameraSpec camera = *scene->scene.camera;
  const RenderResult mis = render_mode(scene, camera, LightSampling::mis, 24, 16, 2048, 7);
  const RenderResult bdpt = render_mode(scene, camera, LightSampling::bdpt, 24, 16, 1024, 8);
  expect_dark_images_agree(mis.film, bdpt.film, 0.08);
}

// Every strategy that finds a path weighs it against all the strategies
// that could have: over the valid ones (t >= 2, no join at a delta vertex)
// bdpt_mis_weight sums to one, for paths through glass, glossy metal and
// diffuse walls, with roulette and without.
TEST(Bdpt, MisWeightsOfEveryPathSumToOne) {
  for (const std::string name : {"cornell-box", "cornell-caustics", "veach-mis"}) {
    SCOPED_TRACE(name);
    const auto scene = bundled(name);
    int paths = 0, worst_s = -1;
    double worst = 0.0;
    BdptHooks hooks;
    hooks.on_strategy = [&](const BdptPathDensities& p, int s) {
      const int n = p.size();
      ASSERT_GE(n, 2);
      ASSERT_LE(s, n - 2);
      double sum = 0.0;
      for (int k = 0; k <= n - 2; ++k)
        if (k == 0 || (!p.is_delta(k - 1) && !p.is_delta(k))) sum += double(bdpt_mis_weight(p, k));
      ++paths;
      if (std::abs(sum - 1.0) > worst) {
        worst = std::abs(sum - 1.0);
        worst_s = s;
      }
    };
    for (const float rr : {0.0f, 0.25f}) {
      RenderSettings s = mode_settings(LightSampling::bdpt, 16, 16, 4, 9);
      s.rr_alpha = rr;
      if (rr == 0.0f) s.max_bounces = 8;
      render_hooked(*scene, *scene->scene.camera, s, hooks);
    }
    EXPECT_GT(paths, 1000);
    EXPECT_LT(worst, 1e-5) << "a path found by s = " << worst_s;
  }
}

// Seeded by pixel and sample index: 1, 2 and 7 threads give the same film,
// on a size whose tiles do not divide it.
TEST(Bdpt, SameImageForAnyThreadCount) {
  const auto scene = bundled("cornell-caustics");
  for (const SamplerKind sampler : {SamplerKind::sobol, SamplerKind::independent}) {
    SCOPED_TRACE(to_string(sampler));
    RenderSettings s = mode_settings(LightSampling::bdpt, 40, 36, 4, 4);
    s.sampler = sampler;
    std::vector<std::vector<vec4>> films;
    for (const int threads : {1, 2, 7}) {
      s.threads = threads;
      const RenderResult r = render(scene, s, *scene->scene.camera);
      EXPECT_EQ(r.stats.nonfinite, 0u);
      films.push_back(r.film.weighted_sums());
    }
    EXPECT_EQ(films[0], films[1]);
    EXPECT_EQ(films[0], films[2]);
  }
}

// bdpt starts light subpaths on emitters only: with the sky it renders as mis.
TEST(Bdpt, EnvironmentLightRendersAsMis) {
  RenderSettings s = mode_settings(LightSampling::bdpt, 8, 8, 1, 1);
  s.env_kind = EnvironmentKind::sky;
  const Renderer r(cornell(), s, cornell_camera());
  EXPECT_EQ(r.light_sampling(), LightSampling::mis);
  EXPECT_EQ(r.path_loop(), PathLoop::batch);
  s.env_kind = EnvironmentKind::constant;
  const Renderer b(cornell(), s, cornell_camera());
  EXPECT_EQ(b.light_sampling(), LightSampling::bdpt);
  EXPECT_EQ(b.path_loop(), PathLoop::scalar);
}

}  // namespace
}  // namespace pv::test
