// Analytic scenes whose pixel values are known in closed form, rendered with
// NEE on and off, Russian roulette alpha in {0, 0.25, 0.5, 0.9} and several
// bounce limits. Each render must match the analytic value within k standard
// errors, the standard error measured from the spread of the per-pixel
// differences (pixels are independent streams; with the Sobol sampler each
// pixel has its own random scramble, so its mean is an independent draw too,
// and the spread measured per sampler sets that sampler's tolerance).
//
// k = kSigma = 4 (see accuracy_util.h: Bonferroni over ~200 comparisons at a
// 1% family-wise rate). Every comparison also asserts
// its own sensitivity: k standard errors must be below 5% of the expected
// value, so a test cannot pass by being too noisy to notice a bias.
// Noiseless configurations (zero variance) are held to float rounding:
// 2e-5 relative (about 170 float ulps, over at most a few dozen bounces).
#include "accuracy_util.h"
#include "scene/camera.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <string>

namespace pv::test {
namespace {

constexpr double kSensitivity = 0.05;
constexpr double kRoundingFloor = 2e-5;
constexpr std::array<float, 4> kRussianRoulette = {0.0f, 0.25f, 0.5f, 0.9f};

RenderSettings base_settings(int size, int spp, LightSampling mode, float rr_alpha, int max_bounces,
                             SamplerKind sampler) {
  RenderSettings s;
  s.sampler = sampler;
  s.width = s.height = size;
  s.light_sampling = mode;
  s.rr_alpha = rr_alpha;
  s.rr_start = 0;  // play roulette from the first bounce, so every alpha matters
  s.max_bounces = max_bounces;
  // Roulette multiplies the variance by up to 1 / (1 - alpha): buy it back.
  s.spp = int(std::ceil(spp / (1.0f - rr_alpha)));
  s.seed = 1234;
  s.threads = 2;
  return s;
}

std::string describe(const RenderSettings& s) {
  return std::string("sampler=") + to_string(s.sampler) + " light_sampling=" + to_string(s.light_sampling) + " rr_alpha=" + std::to_string(s.rr_alpha) +
         " max_bounces=" + std::to_string(s.max_bounces) + " spp=" + std::to_string(s.spp);
}

// Renders and compares against the analytic image.
void expect_analytic(const std::shared_ptr<const PreparedScene>& scene, const CameraSpec& camera,
                     const RenderSettings& settings, const std::function<vec3(int, int)>& expected) {
  SCOPED_TRACE(describe(settings));
  const RenderResult r = render(scene, settings, camera);
  EXPECT_EQ(r.stats.nonfinite, 0u);
  const Deviation d = deviation(r.film, expected);
  const double tolerance = kSigma * d.std_error + kRoundingFloor * std::abs(d.mean_expected);
  EXPECT_LE(std::abs(d.difference), tolerance)
      << "mean " << d.mean_value << " expected " << d.mean_expected << " std error " << d.std_error;
  EXPECT_LE(kSigma * d.std_error, kSensitivity * std::abs(d.mean_expected) + 1e-12)
      << "too noisy to detect a " << 100 * kSensitivity << "% bias: std error " << d.std_error;
}

// ---- white furnace ------------------------------------------------------------
// A convex diffuse sphere of albedo rho in a constant environment L: every
// reflected ray escapes, so with at least one bounce each pixel is exactly
// rho * L (with rho = 1, exactly L: no energy gained or lost), and with
// max_bounces = 0 (emission only) it is black.

void furnace_sphere(LightSampling mode, SamplerKind sampler) {
  const CameraSpec camera{vec3(0.0f, 0.0f, 4.0f), vec3(0.0f), vec3(0.0f, 1.0f, 0.0f), 12.0f};  // sphere fills the image
  for (const float rho : {1.0f, 0.6f}) {
    std::vector<vec3> positions;
    std::vector<uvec3> triangles;
    std::vector<uint32_t> mats;
    append_icosphere(positions, triangles, mats, vec3(0.0f), 1.0f, 3, 0);
    Material m;
    m.kd = vec3(rho);
    const auto scene = prepare_scene(make_scene(positions, triangles, mats, {m}));
    const vec3 env(0.5f, 1.0f, 2.0f);
    for (const float alpha : kRussianRoulette) {
      for (const int bounces : {0, 1, 3, -1}) {
        if (bounces < 0 && alpha == 0.0f) continue;  // unlimited needs roulette
        RenderSettings s = base_settings(16, 256, mode, alpha, bounces, sampler);
        s.environment = env;
        const vec3 value = bounces == 0 ? vec3(0.0f) : rho * env;
        expect_analytic(scene, camera, s, [&](int, int) { return value; });
      }
    }
  }
}

TEST(Analytic, WhiteFurnaceSphereBsdf) { furnace_sphere(LightSampling::bsdf, SamplerKind::independent); }
TEST(Analytic, WhiteFurnaceSphereBsdfSobol) { furnace_sphere(LightSampling::bsdf, SamplerKind::sobol); }
TEST(Analytic, WhiteFurnaceSphereNee) { furnace_sphere(LightSampling::nee, SamplerKind::independent); }
TEST(Analytic, WhiteFurnaceSphereNeeSobol) { furnace_sphere(LightSampling::nee, SamplerKind::sobol); }
TEST(Analytic, WhiteFurnaceSphereMis) { furnace_sphere(LightSampling::mis, SamplerKind::independent); }
TEST(Analytic, WhiteFurnaceSphereMisSobol) { furnace_sphere(LightSampling::mis, SamplerKind::sobol); }

// ---- closed furnace -------------------------------------------------------------
// Inside a closed box whose walls all have albedo rho and emit Le (inwards),
// every direction sees Le plus reflected light: L = Le sum_{k=0..N} rho^k for
// N bounces, Le / (1 - rho) unlimited. With NEE every wall is a light and
// every shadow ray ends on a neighbouring wall or across the box.
//
// Roulette with a fixed alpha has infinite variance once rho^2 > 1 - alpha
// (each survival multiplies the weight by rho / (1 - alpha)); a k-sigma test
// also needs a trustworthy standard error, i.e. a finite fourth moment,
// rho^4 < (1 - alpha)^3. So the albedo shrinks with alpha:
// max rho = 0.8 (1 - alpha)^(3/4).

vec3 partial_geometric_sum(const vec3& le, const vec3& rho, int bounces) {
  if (bounces < 0) return le / (vec3(1.0f) - rho);
  vec3 sum(0.0f), term = le;
  for (int k = 0; k <= bounces; ++k) {
    sum += term;
    term *= rho;
  }
  return sum;
}

std::shared_ptr<const PreparedScene> closed_box(const vec3& le, const vec3& rho) {
  std::vector<vec3> p;
  std::vector<uvec3> t;
  std::vector<uint32_t> mats;
  // Six inward-facing faces of [-1, 1]^3.
  const float a = 1.0f;
  append_quad(p, t, mats, {-a, -a, -a}, {-a, -a, a}, {a, -a, a}, {a, -a, -a}, 0);  // floor, normal +y
  append_quad(p, t, mats, {-a, a, -a}, {a, a, -a}, {a, a, a}, {-a, a, a}, 0);      // ceiling, -y
  append_quad(p, t, mats, {-a, -a, -a}, {-a, a, -a}, {-a, a, a}, {-a, -a, a}, 0);  // x = -1, +x
  append_quad(p, t, mats, {a, -a, -a}, {a, -a, a}, {a, a, a}, {a, a, -a}, 0);      // x = +1, -x
  append_quad(p, t, mats, {-a, -a, -a}, {a, -a, -a}, {a, a, -a}, {-a, a, -a}, 0);  // z = -1, +z
  append_quad(p, t, mats, {-a, -a, a}, {-a, a, a}, {a, a, a}, {a, -a, a}, 0);      // z = +1, -z
  Material m;
  m.kd = rho;
  m.ke = le;
  Scene s = make_scene(p, t, mats, {m});
  for (uint32_t i = 0; i < s.triangles.size(); ++i)
    EXPECT_GT(glm::dot(s.normals[i], -s.positions[s.triangles[i].x]), 0.0f) << "face " << i << " faces outwards";
  return prepare_scene(std::move(s));
}

void closed_furnace(LightSampling mode, SamplerKind sampler) {
  const vec3 le(0.25f, 0.5f, 1.0f);
  const CameraSpec camera{vec3(0.1f, 0.2f, 0.3f), vec3(0.5f, -0.2f, -0.9f), vec3(0.0f, 1.0f, 0.0f), 70.0f};
  for (const float alpha : kRussianRoulette) {
    const vec3 rho = 0.8f * std::pow(1.0f - alpha, 0.75f) * vec3(0.4f, 0.7f, 1.0f);
    const auto scene = closed_box(le, rho);
    for (const int bounces : {0, 1, 2, 4, -1}) {
      if (bounces < 0 && alpha == 0.0f) continue;
      const RenderSettings settings = base_settings(16, 256, mode, alpha, bounces, sampler);
      const vec3 value = partial_geometric_sum(le, rho, bounces);
      expect_analytic(scene, camera, settings, [&](int, int) { return value; });
    }
  }
}

TEST(Analytic, ClosedFurnaceBsdf) { closed_furnace(LightSampling::bsdf, SamplerKind::independent); }
TEST(Analytic, ClosedFurnaceBsdfSobol) { closed_furnace(LightSampling::bsdf, SamplerKind::sobol); }
TEST(Analytic, ClosedFurnaceNee) { closed_furnace(LightSampling::nee, SamplerKind::independent); }
TEST(Analytic, ClosedFurnaceNeeSobol) { closed_furnace(LightSampling::nee, SamplerKind::sobol); }
TEST(Analytic, ClosedFurnaceMis) { closed_furnace(LightSampling::mis, SamplerKind::independent); }
TEST(Analytic, ClosedFurnaceMisSobol) { closed_furnace(LightSampling::mis, SamplerKind::sobol); }
TEST(Analytic, ClosedFurnaceBdpt) { closed_furnace(LightSampling::bdpt, SamplerKind::independent); }

// ---- Lambertian plane under a square emitter ------------------------------------
// The irradiance from a Lambertian polygon is Lambert's formula (see
// LambertScene), and the plane shows rho E / pi. The emitter is black (kd 0),
// so there are no interreflections: one bounce is the whole answer.

TEST(Analytic, LambertPolygonFormulaMatchesKnownCase) {
  // The formula itself, against two independent closed forms: a huge square
  // covers the hemisphere, E -> pi Le; a centred square of half-side a at
  // height h gives E/Le = 4 (a/sqrt(a^2+h^2)) atan(a/sqrt(a^2+h^2)).
  const double big = 1e6;
  EXPECT_NEAR(polygon_irradiance_factor({{-big, -big, 1}, {big, -big, 1}, {big, big, 1}, {-big, big, 1}}, {0, 0, 0},
                                        {0, 0, 1}),
              M_PI, 1e-5);
  const double s = 1.0 / std::sqrt(2.0);
  EXPECT_NEAR(polygon_irradiance_factor({{-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}}, {0, 0, 0}, {0, 0, 1}),
              4.0 * s * std::atan(s), 1e-12);
}

void lambert_plane(LightSampling mode, SamplerKind sampler) {
  const LambertScene lambert;
  const auto scene = prepare_scene(lambert.build());
  const CameraSpec camera = lambert_camera();
  const int size = 24;
  const std::vector<vec3> expected = lambert.expected_image(camera, size, size);
  for (const float alpha : kRussianRoulette) {
    for (const int bounces : {0, 1, 3, -1}) {
      if (bounces < 0 && alpha == 0.0f) continue;
      const RenderSettings settings =
          base_settings(size, mode != LightSampling::bsdf ? 64 : 256, mode, alpha, bounces, sampler);
      expect_analytic(scene, camera, settings, [&](int x, int y) {
        return bounces == 0 ? vec3(0.0f) : expected[size_t(y * size + x)];
      });
    }
  }
}

TEST(Analytic, LambertPlaneUnderSquareEmitterBsdf) { lambert_plane(LightSampling::bsdf, SamplerKind::independent); }
TEST(Analytic, LambertPlaneUnderSquareEmitterBsdfSobol) { lambert_plane(LightSampling::bsdf, SamplerKind::sobol); }
TEST(Analytic, LambertPlaneUnderSquareEmitterNee) { lambert_plane(LightSampling::nee, SamplerKind::independent); }
TEST(Analytic, LambertPlaneUnderSquareEmitterNeeSobol) { lambert_plane(LightSampling::nee, SamplerKind::sobol); }
TEST(Analytic, LambertPlaneUnderSquareEmitterMis) { lambert_plane(LightSampling::mis, SamplerKind::independent); }
TEST(Analytic, LambertPlaneUnderSquareEmitterMisSobol) { lambert_plane(LightSampling::mis, SamplerKind::sobol); }
TEST(Analytic, LambertPlaneUnderSquareEmitterBdpt) { lambert_plane(LightSampling::bdpt, SamplerKind::independent); }

}  // namespace
}  // namespace pv::test
