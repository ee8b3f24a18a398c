// Environment lighting: the piecewise-constant distributions, a map's and the
// sky's sampling against their densities (chi-square, and E[L / pdf] against
// a quadrature of L), the sky's range, and renders: a constant map equals
// the constant environment, light sampling a map equals BSDF sampling it,
// rotation by 360 degrees changes nothing and by 90 degrees equals the map
// shifted by a quarter.
#include "accuracy_util.h"
#include "lights/environment.h"
#include "film/image_io.h"
#include "sampling/rng.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

namespace pv::test {
namespace {

// The suite's chi-square tests here, for the Sidak correction.
constexpr int kChi2Tests = 3;

TEST(Environment, PiecewiseConstant2DMatchesItsWeights) {
  const int nu = 7, nv = 5;
  std::vector<float> f(nu * nv);
  for (int i = 0; i < nu * nv; ++i) f[size_t(i)] = float((i * 37) % 11) * (i % 4 == 0 ? 0.0f : 1.0f);
  const PiecewiseConstant2D d(f, nu, nv);
  double sum = 0.0;
  for (float w : f) sum += w;
  const int n = 200000;
  std::vector<double> observed(f.size(), 0.0), expected(f.size());
  for (size_t i = 0; i < f.size(); ++i) expected[i] = n * double(f[i]) / sum;
  Rng rng(0, 0, 7);
  for (int k = 0; k < n; ++k) {
    const auto s = d.sample(rng.next_2d());
    ASSERT_GE(s.uv.x, 0.0f);
    ASSERT_LT(s.uv.x, 1.0f);
    ASSERT_LT(s.uv.y, 1.0f);
    ASSERT_GT(s.pdf, 0.0f);
    ASSERT_EQ(d.pdf(s.uv), s.pdf) << "sample and pdf disagree at " << s.uv.x << ", " << s.uv.y;
    const int cell = std::min(int(s.uv.y * nv), nv - 1) * nu + std::min(int(s.uv.x * nu), nu - 1);
    observed[size_t(cell)] += 1.0;
  }
  const Chi2Result r = chi2_test(observed, expected);
  EXPECT_EQ(r.observed_outside, 0.0) << "zero-weight cells were sampled";
  EXPECT_GT(r.p_value, sidak(kChi2FamilyAlpha, kChi2Tests)) << "chi2 " << r.statistic << " dof " << r.dof;
  // The density integrates to 1 (cells of area 1 / (nu nv)).
  double integral = 0.0;
  for (int v = 0; v < nv; ++v)
    for (int u = 0; u < nu; ++u) integral += d.pdf(vec2((u + 0.5f) / nu, (v + 0.5f) / nv)) / (nu * nv);
  EXPECT_NEAR(integral, 1.0, 1e-5);
}

// A small map: a gradient over the sky, a black band and a bright spot.
std::shared_ptr<EnvironmentImage> test_map(int w = 32, int h = 16) {
  auto img = std::make_shared<EnvironmentImage>();
  img->width = w;
  img->height = h;
  img->path = "<test>";
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      vec3 c = vec3(0.2f + 0.5f * float(x) / float(w), 0.3f, 0.1f + 0.8f * float(y) / float(h));
      if (y == h / 2 + 1) c = vec3(0.0f);                               // black band below the horizon
      if (x >= w / 4 && x < w / 4 + 2 && y >= 3 && y < 5) c = vec3(40.0f, 30.0f, 20.0f);  // the spot
      img->texels.push_back(c);
    }
  return img;
}

TEST(Environment, MapSamplingMatchesItsDensity) {
  const EnvironmentLight env(test_map(), 0.0f, 1.0f);
  const SphereBins bins{24, 48};
  const int n = samples(400000, 2);
  std::vector<double> observed(size_t(bins.size()), 0.0);
  Rng rng(0, 0, 11);
  for (int k = 0; k < n; ++k) {
    const float u0 = rng.next_float();
    const vec2 u = rng.next_2d();
    const auto s = env.sample(u0, u);
    ASSERT_TRUE(s) << u0 << " " << u.x << " " << u.y;
    ASSERT_NEAR(glm::length(s->wi), 1.0f, 1e-5f);
    ASSERT_NEAR(env.pdf(s->wi), s->pdf, 1e-3f * s->pdf);
    observed[size_t(bins.index(s->wi))] += 1.0;
  }
  // The density is constant on map cells: refine the quadrature where a bin's
  // sub-cells straddle a cell edge.
  const auto cell = [](const vec3& d) {
    const vec2 uv = equirect_from_direction(d);
    return int(uv.x * 32.0f) + 32 * int(uv.y * 16.0f);
  };
  auto expected = integrate_sphere_pdf(bins, [&](const vec3& d) { return double(env.pdf(d)); }, 6, cell, 3);
  for (double& e : expected) e *= n;
  const Chi2Result r = chi2_test(observed, expected);
  EXPECT_NEAR(r.expected_total, n, 1e-3 * n) << "the density does not integrate to 1";
  EXPECT_GT(r.p_value, sidak(kChi2FamilyAlpha, kChi2Tests)) << "chi2 " << r.statistic << " dof " << r.dof;
}

// E[L(w) / pdf(w)] over the light's own samples is the integral of L over the
// sphere; a fine midpoint quadrature of eval() gives that integral too.
dvec3 quadrature_of_radiance(const EnvironmentLight& env, int n_theta) {
  dvec3 sum(0.0);
  const int n_phi = 2 * n_theta;
  for (int i = 0; i < n_theta; ++i) {
    const double theta = (i + 0.5) * double(kPi) / n_theta;
    for (int j = 0; j < n_phi; ++j) {
      const double phi = (j + 0.5) * 2.0 * double(kPi) / n_phi;
      const vec3 d(float(std::sin(theta) * std::cos(phi)), float(std::cos(theta)), float(std::sin(theta) * std::sin(phi)));
      sum += dvec3(env.eval(d)) * std::sin(theta);
    }
  }
  return sum * (double(kPi) / n_theta) * (2.0 * double(kPi) / n_phi);
}

void expect_unbiased_integral(const EnvironmentLight& env, const dvec3& reference, int n, uint64_t seed) {
  std::vector<double> v[3];
  Rng rng(0, 0, seed);
  for (int k = 0; k < n; ++k) {
    const float u0 = rng.next_float();
    const auto s = env.sample(u0, rng.next_2d());
    const vec3 w = s ? s->radiance / s->pdf : vec3(0.0f);
    for (int c = 0; c < 3; ++c) v[c].push_back(double(w[c]));
  }
  for (int c = 0; c < 3; ++c) {
    const MeanAndError m = mean_and_error(v[c]);
    EXPECT_NEAR(m.mean, reference[c], kSigma * m.std_error + 2e-4 * reference[c]) << "channel " << c;
    EXPECT_LT(m.std_error, 0.01 * reference[c]) << "too few samples to see a 1% bias";
  }
}

TEST(Environment, MapEstimatesItsIntegralRotatedOrNot) {
  const auto img = test_map();
  // The map is bilinear between texel centres: 4 x 4 quadrature points per
  // texel resolve it to about 1e-4.
  const dvec3 reference = quadrature_of_radiance(EnvironmentLight(img, 0.0f, 1.0f), 256);
  expect_unbiased_integral(EnvironmentLight(img, 0.0f, 1.0f), reference, samples(200000, 2), 3);
  expect_unbiased_integral(EnvironmentLight(img, 137.0f, 1.0f), reference, samples(200000, 2), 4);
  expect_unbiased_integral(EnvironmentLight(img, 0.0f, 2.5f), 2.5 * reference, samples(200000, 2), 5);
}

TEST(Environment, RotationTurnsTheMapAboutUp) {
  const auto img = test_map();
  const EnvironmentLight plain(img, 0.0f, 1.0f), turned(img, 90.0f, 1.0f), full(img, 360.0f, 1.0f);
  Rng rng(0, 0, 5);
  for (int k = 0; k < 1000; ++k) {
    const vec3 d = glm::normalize(vec3(rng.next_float() - 0.5f, rng.next_float() - 0.5f, rng.next_float() - 0.5f));
    // +90 degrees by the right-hand rule about +y: what was seen along
    // (x, y, z) is seen along (z, y, -x).
    const vec3 moved(d.z, d.y, -d.x);
    const vec3 a = plain.eval(d), b = turned.eval(moved);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(a[c], b[c], 1e-4f * (1.0f + a[c]));
    EXPECT_EQ(plain.eval(d), full.eval(d));
    EXPECT_EQ(plain.pdf(d), full.pdf(d));
    EXPECT_NEAR(plain.pdf(d), turned.pdf(moved), 1e-3f * plain.pdf(d));
  }
}

TEST(Environment, DirectionsAndMapCoordinatesRoundTrip) {
  EXPECT_NEAR(direction_from_equirect(vec2(0.5f, 0.5f)).z, -1.0f, 1e-6f);   // centre: -z
  EXPECT_NEAR(direction_from_equirect(vec2(0.75f, 0.5f)).x, 1.0f, 1e-6f);   // right quarter: +x
  EXPECT_NEAR(direction_from_equirect(vec2(0.3f, 0.0f)).y, 1.0f, 1e-6f);    // top row: up
  Rng rng(0, 0, 9);
  for (int k = 0; k < 1000; ++k) {
    const vec2 uv(rng.next_float(), 0.01f + 0.98f * rng.next_float());
    const vec2 back = equirect_from_direction(direction_from_equirect(uv));
    EXPECT_NEAR(back.x, uv.x, 2e-5f);
    EXPECT_NEAR(back.y, uv.y, 2e-5f);
  }
  // The sun's azimuth uses the same convention.
  EXPECT_NEAR(sun_direction(0.0f, 0.0f).z, -1.0f, 1e-6f);
  EXPECT_NEAR(sun_direction(0.0f, 90.0f).x, 1.0f, 1e-6f);
  EXPECT_NEAR(sun_direction(90.0f, 30.0f).y, 1.0f, 1e-6f);
}

TEST(Environment, SkyIsFiniteAndPositiveEverywhere) {
  Rng rng(0, 0, 13);
  for (float elevation : {0.0f, 1.0f, 10.0f, 45.0f, 89.0f, 90.0f})
    for (float turbidity : {2.0f, 3.0f, 6.0f, 10.0f}) {
      const SkyModel sky = make_sky(elevation, 20.0f, turbidity);
      SCOPED_TRACE("elevation " + std::to_string(elevation) + " turbidity " + std::to_string(turbidity));
      EXPECT_TRUE(is_finite(sky.sun_radiance));
      EXPECT_GT(luminance(sky.sun_radiance), 0.0f);
      EXPECT_GT(luminance(sky.ground), 0.0f);
      for (int k = 0; k < 2000; ++k) {
        vec3 d = glm::normalize(vec3(rng.next_float() - 0.5f, rng.next_float() - 0.5f, rng.next_float() - 0.5f));
        if (k < 10) d = glm::normalize(vec3(1.0f, float(k) * 1e-4f, 0.0f));  // grazing the horizon
        if (k == 10) d = sky.sun_dir;
        const vec3 l = sky.sky(d);
        ASSERT_TRUE(is_finite(l));
        ASSERT_GE(std::min({l.x, l.y, l.z}), 0.0f);
        ASSERT_GT(luminance(l), 0.0f);
      }
    }
  // Blue overhead, redder sun low down (Rayleigh): the physics the model is for.
  const SkyModel noon = make_sky(60.0f, 0.0f, 3.0f), dusk = make_sky(2.0f, 0.0f, 3.0f);
  const vec3 zenith = noon.sky(vec3(0.0f, 1.0f, 0.0f));
  EXPECT_GT(zenith.z, zenith.x);
  EXPECT_LT(dusk.sun_radiance.z / dusk.sun_radiance.x, noon.sun_radiance.z / noon.sun_radiance.x);
  // The default sun and sky light a white floor to about 1 (the unit's definition), within a factor 2.
  const SkyModel d = make_sky(45.0f, 0.0f, 3.0f);
  const float floor = luminance(d.ground) / kGroundAlbedo;
  EXPECT_GT(floor, 0.5f);
  EXPECT_LT(floor, 2.0f);
}

TEST(Environment, SkyEstimatesItsIntegral) {
  // With the sun: the quadrature misses the tiny disc, so its part is added
  // analytically (radiance x the disc's solid angle).
  for (float elevation : {5.0f, 45.0f, 80.0f}) {
    SCOPED_TRACE("sun elevation " + std::to_string(elevation));
    const SkyModel sky = make_sky(elevation, 30.0f, 3.0f);
    const EnvironmentLight env(sky, 1.0f);
    const Cone sun = make_cone(sky.sun_dir, kSunAngularRadius);
    dvec3 reference(0.0);
    const int n_theta = 512;
    for (int i = 0; i < n_theta; ++i) {
      const double theta = (i + 0.5) * double(kPi) / n_theta;
      for (int j = 0; j < 2 * n_theta; ++j) {
        const double phi = (j + 0.5) * double(kPi) / n_theta;
        const vec3 dd(float(std::sin(theta) * std::cos(phi)), float(std::cos(theta)), float(std::sin(theta) * std::sin(phi)));
        reference += dvec3(sky.sky(dd)) * std::sin(theta) * (double(kPi) / n_theta) * (double(kPi) / n_theta);
      }
    }
    reference += dvec3(sky.sun_radiance) / double(sun.pdf());
    expect_unbiased_integral(env, reference, samples(400000, 2), 21);
  }
}

TEST(Environment, SunLightSamplesAgreeWithCosineSampling) {
  // Irradiance on a horizontal surface, E = integral of L cos: by the
  // environment's own samples and by cosine-weighted directions (what a
  // Lambertian BSDF draws). The real sun is too small for cosine sampling to
  // find it often enough to estimate its variance, so this one is 20 degrees
  // across with the real sun's power: the same code, a cone that cosine
  // samples hit about 1 time in 50.
  SkyModel sky = make_sky(40.0f, 10.0f, 3.0f);
  const float radius = glm::radians(10.0f);
  const Cone big = make_cone(sky.sun_dir, radius), real = make_cone(sky.sun_dir, kSunAngularRadius);
  sky.sun_radiance *= big.pdf() / real.pdf();
  const EnvironmentLight env(sky, 1.0f, radius);
  const int n = samples(2000000, 2);
  std::vector<double> by_light, by_cosine;
  Rng rng(0, 0, 17);
  const Frame up = Frame::from_normal(vec3(0.0f, 1.0f, 0.0f));
  int sun_hits = 0;
  for (int k = 0; k < n; ++k) {
    const float u0 = rng.next_float();
    const auto s = env.sample(u0, rng.next_2d());
    by_light.push_back(s && s->wi.y > 0.0f ? double(luminance(s->radiance)) * s->wi.y / s->pdf : 0.0);
    const vec3 d = up.to_world(sample_cosine_hemisphere(rng.next_2d()));
    sun_hits += big.contains(d);
    by_cosine.push_back(double(luminance(env.eval(d))) * double(kPi));  // L cos / (cos / pi)
  }
  const MeanAndError a = mean_and_error(by_light), b = mean_and_error(by_cosine);
  EXPECT_GT(sun_hits, 10000) << "cosine sampling must find the sun often enough to estimate its variance";
  const double sigma = std::sqrt(a.std_error * a.std_error + b.std_error * b.std_error);
  EXPECT_NEAR(a.mean, b.mean, kSigma * sigma);
  EXPECT_LT(kSigma * sigma, 0.03 * a.mean) << "too noisy to see a 3% difference";
  EXPECT_LT(a.std_error, b.std_error) << "light sampling should be the better estimator of a sun";
}

// ---- renders ------------------------------------------------------------------

// A diffuse sphere on a diffuse floor, no emitter: lit by the environment alone.
std::shared_ptr<const PreparedScene> sphere_on_floor() {
  std::vector<vec3> p;
  std::vector<uvec3> t;
  std::vector<uint32_t> m;
  append_icosphere(p, t, m, vec3(0.0f, 1.0f, 0.0f), 1.0f, 3, 0);
  append_quad(p, t, m, {-4, 0, 4}, {4, 0, 4}, {4, 0, -4}, {-4, 0, -4}, 1);
  return prepare_scene(make_scene(p, t, m, {make_lambert(vec3(0.7f, 0.5f, 0.3f)), make_lambert(vec3(0.5f))}));
}
CameraSpec sphere_camera() { return {vec3(0.0f, 2.5f, 6.0f), vec3(0.0f, 0.8f, 0.0f), vec3(0, 1, 0), 40.0f}; }

std::string write_map(const TempDir& dir, const std::string& name, const EnvironmentImage& img) {
  const std::string path = (dir.path() / name).string();
  write_exr(path, Image{img.width, img.height, img.texels});
  return path;
}

TEST(EnvironmentRender, ConstantMapEqualsConstantEnvironment) {
  TempDir dir;
  EnvironmentImage img;
  img.width = 8;
  img.height = 4;
  const vec3 c(0.6f, 0.8f, 1.1f);
  img.texels.assign(32, c);
  const std::string path = write_map(dir, "constant.exr", img);
  const auto scene = sphere_on_floor();
  RenderSettings flat = small_settings(32, 64, 1);
  flat.environment = c;
  RenderSettings map = flat;
  map.env_kind = EnvironmentKind::map;
  map.env_map = path;
  // BSDF sampling draws the same directions: the images agree to rounding.
  flat.light_sampling = map.light_sampling = LightSampling::bsdf;
  const RenderResult a = render(scene, flat, sphere_camera()), b = render(scene, map, sphere_camera());
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x)
      for (int k = 0; k < 3; ++k) ASSERT_NEAR(a.film.mean(x, y)[k], b.film.mean(x, y)[k], 1e-5f * a.film.mean(x, y)[k]);
  // With light sampling and MIS the map is a light; the image is the same in expectation.
  for (LightSampling mode : {LightSampling::nee, LightSampling::mis}) {
    SCOPED_TRACE(to_string(mode));
    RenderSettings s = map;
    s.light_sampling = mode;
    s.spp = 256;
    s.seed = 2;
    RenderSettings f = flat;
    f.spp = 256;
    const RenderResult lit = render(scene, s, sphere_camera()), ref = render(scene, f, sphere_camera());
    EXPECT_EQ(lit.stats.nonfinite, 0u);
    EXPECT_GT(lit.stats.shadow_rays, 0u);
    expect_images_agree(lit.film, ref.film, 2);
  }
}

TEST(EnvironmentRender, LightSamplingAMapEqualsBsdfSampling) {
  TempDir dir;
  // A milder spot than test_map's, so that BSDF sampling alone converges.
  auto img = test_map();
  for (vec3& c : img->texels)
    if (c.x > 10.0f) c = vec3(6.0f, 5.0f, 4.0f);
  const std::string path = write_map(dir, "spot.exr", *img);
  const auto scene = sphere_on_floor();
  RenderSettings s = small_settings(24, 1024, 3);
  s.env_kind = EnvironmentKind::map;
  s.env_map = path;
  s.env_rotate = 30.0f;
  s.light_sampling = LightSampling::bsdf;
  const RenderResult bsdf = render(scene, s, sphere_camera());
  for (LightSampling mode : {LightSampling::nee, LightSampling::mis}) {
    SCOPED_TRACE(to_string(mode));
    RenderSettings m = s;
    m.light_sampling = mode;
    m.seed = 4;
    m.spp = 512;
    const RenderResult r = render(scene, m, sphere_camera());
    EXPECT_EQ(r.stats.nonfinite, 0u);
    expect_images_agree(r.film, bsdf.film, 2);
  }
}

TEST(EnvironmentRender, RotationBy360ChangesNothingAnd90ShiftsTheMap) {
  TempDir dir;
  const auto img = test_map();
  EnvironmentImage shifted = *img;  // M'(u) = M(u + 1/4): the map turned by +90 degrees
  for (int y = 0; y < img->height; ++y)
    for (int x = 0; x < img->width; ++x)
      shifted.texels[size_t(y * img->width + x)] = img->texels[size_t(y * img->width + (x + img->width / 4) % img->width)];
  const std::string path = write_map(dir, "map.exr", *img), shifted_path = write_map(dir, "shifted.exr", shifted);
  const auto scene = sphere_on_floor();
  RenderSettings s = small_settings(24, 32, 6);
  s.env_kind = EnvironmentKind::map;
  s.env_map = path;
  RenderSettings full = s;
  full.env_rotate = 360.0f;
  const RenderResult a = render(scene, s, sphere_camera()), b = render(scene, full, sphere_camera());
  EXPECT_EQ(a.film.mean_image(), b.film.mean_image());

  RenderSettings turned = s, moved = s;
  turned.env_rotate = 90.0f;
  turned.spp = moved.spp = 512;
  moved.env_map = shifted_path;
  moved.seed = 8;
  expect_images_agree(render(scene, turned, sphere_camera()).film, render(scene, moved, sphere_camera()).film, 2);
}

TEST(EnvironmentRender, MissingOrBadMapIsAClearError) {
  const auto scene = sphere_on_floor();
  RenderSettings s = small_settings(8, 1, 0);
  s.env_kind = EnvironmentKind::map;
  s.env_map = "/no/such/map.exr";
  try {
    Renderer r(scene, s, sphere_camera());
    FAIL() << "a missing map was accepted";
  } catch (const EnvironmentError& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/map.exr"), std::string::npos) << e.what();
  }
  TempDir dir;
  s.env_map = dir.write("garbage.hdr", "#?RADIANCE\nthis is not an image\n");
  EXPECT_THROW(Renderer(scene, s, sphere_camera()), EnvironmentError);
  s.env_map = dir.path().string() + "/";
  EXPECT_THROW(Renderer(scene, s, sphere_camera()), EnvironmentError);
}

TEST(EnvironmentRender, NonFiniteTexelsAreReplacedAndCounted) {
  TempDir dir;
  EnvironmentImage img;
  img.width = 4;
  img.height = 2;
  img.texels.assign(8, vec3(1.0f));
  img.texels[1] = vec3(std::nanf(""), 1.0f, 1.0f);
  img.texels[2] = vec3(-1.0f, kInf, 1.0f);
  const auto loaded = load_environment_image(write_map(dir, "bad.exr", img));
  EXPECT_EQ(loaded->replaced, 3u);
  for (const vec3& t : loaded->texels) EXPECT_TRUE(is_finite(t) && t.x >= 0.0f && t.y >= 0.0f && t.z >= 0.0f);
}

TEST(EnvironmentRender, AutomaticIsTheSkyOnlyWithoutEmitters) {
  RenderSettings s;
  s.env_kind = EnvironmentKind::automatic;
  EXPECT_EQ(resolve_environment(s, false), EnvironmentKind::sky);
  EXPECT_EQ(resolve_environment(s, true), EnvironmentKind::constant);
  EXPECT_TRUE(automatic_environment_notice(s, false));
  EXPECT_FALSE(automatic_environment_notice(s, true));
  s.environment = vec3(0.5f);
  EXPECT_EQ(resolve_environment(s, false), EnvironmentKind::constant);
  // The sky lights an emitter-less scene, finite, through light sampling.
  s = small_settings(16, 16, 0);
  s.env_kind = EnvironmentKind::sky;
  const RenderResult r = render(sphere_on_floor(), s, sphere_camera());
  EXPECT_EQ(r.stats.nonfinite, 0u);
  EXPECT_GT(r.stats.shadow_rays, 0u);
  const auto img = r.film.mean_image();
  double sum = 0.0;
  for (const vec3& p : img) sum += luminance(p);
  EXPECT_GT(sum / double(img.size()), 0.1);
}

}  // namespace
}  // namespace pv::test
