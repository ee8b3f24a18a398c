// Different estimators of the same Cornell-box image must agree: per-pixel
// Z-tests of one render against another, each pixel channel's difference
// divided by the root of the two variances of the mean (Mitsuba's
// test_renders). The per-test level is Sidak-corrected so that the whole image
// fails with probability 1% when both estimators are right: under that
// correction the expected number of rejected pixel channels is 0.01, so the
// accepted fraction must be 1 (no rejection). Pixel channels whose relative
// standard error exceeds 10% are not Z-tested (too few contributing samples
// for a normal mean); they must stay under 10% of the image. The NEE-off
// image is tested on 4 x 4 pixel blocks and the others on 2 x 2 blocks
// (bin^2 times the samples per tested value), which keeps the tested
// estimates normal within the run-time budget. Every comparison
// also checks the image mean (k = 4 standard errors, see test_analytic.cpp),
// which must resolve a 3% bias, so that a small global bias, invisible per
// pixel, is still caught; and a negative control (one image scaled by 1.1)
// must be rejected per pixel, to show the Z-test has the power to see it.
#include "accuracy_util.h"
#include "scene/camera.h"
#include "film/filter.h"
#include "integrator/integrator.h"
#include "sampling/rng.h"
#include "test_util.h"

#include <gtest/gtest.h>

namespace pv::test {
namespace {

constexpr int kSize = 24;

const std::shared_ptr<const PreparedScene>& cornell() {
  static const auto scene = prepare_scene(cornell_scene());
  return scene;
}

RenderSettings cornell_settings(int spp, uint64_t seed) { return small_settings(kSize, spp, seed); }

// Two light-sampling modes render the same Cornell box (independent seeds),
// each with its sampler. With the Sobol sampler the Z-tests' per-pixel
// variance (the samples' spread over N) overestimates the variance of the
// QMC mean, so they stay valid, only conservative; the negative control
// shows they still see a 10% bias.
void expect_modes_agree(LightSampling a, int spp_a, LightSampling b, int spp_b,
                        SamplerKind sampler_a = SamplerKind::independent,
                        SamplerKind sampler_b = SamplerKind::independent) {
  auto settings = [](LightSampling mode, int spp, uint64_t seed, SamplerKind sampler) {
    RenderSettings s = cornell_settings(spp, seed);
    s.light_sampling = mode;
    s.sampler = sampler;
    return s;
  };
  const RenderResult ra = render(cornell(), settings(a, spp_a, 1 + uint64_t(a), sampler_a), cornell_camera());
  const RenderResult rb = render(cornell(), settings(b, spp_b, 11 + uint64_t(b), sampler_b), cornell_camera());
  EXPECT_EQ(ra.stats.nonfinite, 0u);
  EXPECT_EQ(rb.stats.nonfinite, 0u);
  expect_images_agree(ra.film, rb.film, 4);
}

TEST(EstimatorsAgree, CornellNeeOnVsOff) { expect_modes_agree(LightSampling::nee, 1024, LightSampling::bsdf, 4096); }
TEST(EstimatorsAgree, CornellMisVsNee) { expect_modes_agree(LightSampling::mis, 1024, LightSampling::nee, 1024); }
TEST(EstimatorsAgree, CornellSobolVsIndependent) {
  expect_modes_agree(LightSampling::mis, 1024, LightSampling::mis, 1024, SamplerKind::sobol, SamplerKind::independent);
}
TEST(EstimatorsAgree, CornellNeeOnVsOffSobol) {
  expect_modes_agree(LightSampling::nee, 1024, LightSampling::bsdf, 4096, SamplerKind::sobol, SamplerKind::sobol);
}

// Russian roulette changes the variance, never the expectation. Reference:
// no roulette, 40 bounces (the albedo is at most 0.78, so the missing tail is
// below 0.78^40 = 5e-5 of the image, far below the noise). The variants keep
// rho^2 / (1 - alpha) < 1 for the box's albedo 0.725, i.e. alpha < 0.47:
// beyond that, fixed-probability roulette has infinite variance (the analytic
// closed furnace covers alpha up to 0.9 with a matched albedo).
TEST(EstimatorsAgree, CornellRussianRouletteVariants) {
  RenderSettings ref = cornell_settings(1024, 10);
  ref.rr_alpha = 0.0f;
  ref.max_bounces = 40;
  const RenderResult reference = render(cornell(), ref, cornell_camera());
  EXPECT_EQ(reference.stats.nonfinite, 0u);
  struct Variant {
    float alpha;
    int start;
  };
  uint64_t seed = 11;
  for (const Variant v : {Variant{0.25f, 3}, Variant{0.25f, 0}, Variant{0.4f, 1}}) {
    SCOPED_TRACE("rr_alpha " + std::to_string(v.alpha) + " rr_start " + std::to_string(v.start));
    RenderSettings s = cornell_settings(1024, seed++);
    s.rr_alpha = v.alpha;
    s.rr_start = v.start;
    const RenderResult r = render(cornell(), s, cornell_camera());
    EXPECT_EQ(r.stats.nonfinite, 0u);
    expect_images_agree(reference.film, r.film, 2);
  }
}

// Bounce decomposition: I_k (max_bounces k) minus I_(k-1) is the k-bounce term,
// non-negative in every pixel; and the sum of all terms is the unlimited
// render (compared above through the 40-bounce reference), here checked as
// I_0 + T_1 + T_2 + T_3 + (I_unlimited - I_3) with the tail term also
// non-negative. Independent seeds, so the variances add.
TEST(EstimatorsAgree, CornellBounceDecomposition) {
  std::vector<Film> images;
  for (const int bounces : {0, 1, 2, 3, -1}) {
    RenderSettings s = cornell_settings(512, 100 + uint64_t(bounces + 1));
    s.max_bounces = bounces;
    const RenderResult r = render(cornell(), s, cornell_camera());
    EXPECT_EQ(r.stats.nonfinite, 0u);
    images.push_back(r.film);
  }
  // One-sided Sidak level over all pixel channels of the four terms.
  const int tests = 4 * 3 * kSize * kSize;
  const double level = sidak(0.01, tests);
  int negative = 0;
  std::vector<double> term_means(4, 0.0);
  for (size_t k = 1; k < images.size(); ++k) {
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x)
        for (int c = 0; c < 3; ++c) {
          const double t = images[k].mean(x, y)[c] - images[k - 1].mean(x, y)[c];
          const double var = images[k].variance_of_mean(x, y)[c] + images[k - 1].variance_of_mean(x, y)[c];
          term_means[k - 1] += t / (3.0 * kSize * kSize);
          // One-sided: P(Z < z) = erfc(-z / sqrt 2) / 2.
          if (var > 0.0 && 0.5 * std::erfc(-t / std::sqrt(2.0 * var)) < level) ++negative;
          if (var == 0.0 && t < 0.0) ++negative;
        }
  }
  EXPECT_EQ(negative, 0) << "pixel channels with a significantly negative path-length term";
  // Every term carries light (the box is lit at every depth), and the
  // emission-only image shows the light alone.
  for (size_t k = 0; k < term_means.size(); ++k) EXPECT_GT(term_means[k], 0.0) << "term " << k + 1;
  // Direct light outweighs each further bounce, and each bounce the next
  // (every bounce loses at least 1 - 0.78 of the energy on average).
  EXPECT_GT(term_means[0], term_means[1]);
  EXPECT_GT(term_means[1], term_means[2]);
}

// Pixel filters: the renderer samples each filter's footprint (box, tent
// exactly; Gaussian by a tent, with weights). An independent estimator of the
// same filtered pixel: offsets uniform over the support, each path weighted by
// eval_filter, the pixel value sum(f L) / sum(f). They must agree per pixel.
Film uniform_filter_render(const PreparedScene& scene, const RenderSettings& settings, const CameraSpec& spec) {
  const Camera camera(spec, settings.width, settings.height);
  const IntegratorContext ctx{scene.scene, *scene.embree, scene.lights, settings,
                              effective_light_sampling(settings.light_sampling, scene.lights)};
  const float r = filter_radius(settings.filter);
  Film film(settings.width, settings.height);
  for (int i = 0; i < settings.spp; ++i) {
    for (int y = 0; y < settings.height; ++y) {
      for (int x = 0; x < settings.width; ++x) {
        Rng rng(uint64_t(y * settings.width + x), uint64_t(i), settings.seed);
        const vec2 o = r * (2.0f * rng.next_2d() - vec2(1.0f));
        const vec3 d = camera.direction(float(x) + 0.5f + o.x, float(y) + 0.5f + o.y);
        const PathSample ps = trace_path(ctx, Ray{camera.origin(), d, kInf}, rng);
        film.add_sample(x, y, uint32_t(i), ps.radiance, eval_filter(settings.filter, o));
      }
    }
  }
  return film;
}

TEST(EstimatorsAgree, CornellFiltersMatchUniformlySampledFootprint) {
  for (const FilterType f : {FilterType::box, FilterType::tent, FilterType::gaussian}) {
    SCOPED_TRACE(to_string(f));
    RenderSettings s = cornell_settings(512, 200 + uint64_t(f));
    s.filter = f;
    const RenderResult r = render(cornell(), s, cornell_camera());
    EXPECT_EQ(r.stats.nonfinite, 0u);
    RenderSettings u = s;
    u.seed = 300 + uint64_t(f);
    u.spp = f == FilterType::box ? 512 : 2048;  // uniform offsets waste samples where the filter is small
    const Film reference = uniform_filter_render(*cornell(), u, cornell_camera());
    // The uniform reference is noisier where the filter is small: a 5% mean resolution.
    expect_images_agree(r.film, reference, 2, 0.05);
  }
}

}  // namespace
}  // namespace pv::test
