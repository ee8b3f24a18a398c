// Render-level tests of the materials beyond Lambert: white furnaces whose
// answer is known. A closed object that neither absorbs nor emits, in a
// constant environment L, shows exactly L on every pixel: a perfect mirror
// (reflectance 1) and smooth glass (no tint; the 1 / eta^2 of entering and
// the eta^2 of leaving cancel) conserve energy exactly, index-matched glass
// is invisible. Rough GGX lobes scatter once and lose what would scatter
// again, so a rough object shows at most L.
//
// With the environment as the only light the renderer samples no lights
// (there are none: every mode is BSDF sampling), so each furnace is also
// built as a closed box of black walls that emit Le = L inwards around the
// object: every path ends on a wall, the walls are the lights, nee and mis
// really differ from bsdf, and the image must be the same as in the
// environment.
//
// Glass and roulette: in a faceted (icosphere) glass sphere, light entering
// near the silhouette meets the inside near the critical angle, and the
// facets tip some of it beyond: it is trapped by total internal reflection
// along the surface (whispering-gallery paths) for hundreds of bounces
// (0.3% of paths still inside after 64 bounces, none after 1000, at 1.5).
// Roulette's variance is then infinite (a path's survival odds fall more
// slowly than (1 - alpha)^k) and its sample mean sits low (0.9945 +- 0.001
// at alpha 0.25). So the smooth-glass sphere renders without roulette, 1000
// bounces (measured exact to 3e-9), and the roulette furnaces use a glass
// cube, which traps nothing: light that enters a face meets the side faces
// beyond the critical angle and the opposite face below it.
//
// Checks: per pixel channel a Z-test against the expected value with the
// pixel's own variance (Sidak, 1% over the image; channels with a relative
// standard error above 10% skipped, at most 10% of them), noiseless pixels to
// float rounding (2e-5 relative), the image mean within kSigma standard
// errors; every test asserts it could see a 2% bias in the mean (4% with
// PATHVIEW_TEST_QUICK, which halves the samples).
#include "accuracy_util.h"
#include "materials/bsdf.h"
#include "sampling/rng.h"
#include "test_util.h"

#include <glm/gtc/matrix_transform.hpp>

#include <gtest/gtest.h>

#include <iostream>
#include <sstream>

namespace pv::test {
namespace {

constexpr double kRoundingFloor = 2e-5;
// The bias a furnace must be able to see in the image mean; twice that with
// PATHVIEW_TEST_QUICK (half the samples, and NEE comparisons are noisier).
double mean_resolution() { return quick_tests() ? 0.04 : 0.02; }
const vec3 kEnvironment(0.5f, 1.0f, 2.0f);

// An axis-aligned box of half-size `half` about the origin, faces outwards or inwards.
void append_box(std::vector<vec3>& p, std::vector<uvec3>& t, std::vector<uint32_t>& mats, float half, bool outwards,
                uint32_t mat) {
  const float a = half;
  auto quad = [&](vec3 p0, vec3 p1, vec3 p2, vec3 p3) {
    if (outwards) append_quad(p, t, mats, p0, p1, p2, p3, mat);
    else append_quad(p, t, mats, p3, p2, p1, p0, mat);
  };
  quad({-a, -a, -a}, {a, -a, -a}, {a, -a, a}, {-a, -a, a});  // y = -a, normal -y
  quad({-a, a, -a}, {-a, a, a}, {a, a, a}, {a, a, -a});      // y = +a, +y
  quad({-a, -a, -a}, {-a, -a, a}, {-a, a, a}, {-a, a, -a});  // x = -a, -x
  quad({a, -a, -a}, {a, a, -a}, {a, a, a}, {a, -a, a});      // x = +a, +x
  quad({-a, -a, -a}, {-a, a, -a}, {a, a, -a}, {a, -a, -a});  // z = -a, -z
  quad({-a, -a, a}, {a, -a, a}, {a, a, a}, {-a, a, a});      // z = +a, +z
}

enum class Shape { sphere, cube };

// The object (a unit icosphere, 3 subdivisions, or a cube of half-size 0.8,
// turned so the camera sees three faces) with material m, alone or inside a
// closed box [-6, 6]^3 of black walls that emit le inwards.
std::shared_ptr<const PreparedScene> furnace_scene(const Material& m, Shape shape = Shape::sphere,
                                                   const std::optional<vec3>& box_le = std::nullopt) {
  std::vector<vec3> p;
  std::vector<uvec3> t;
  std::vector<uint32_t> mats;
  if (shape == Shape::sphere) {
    append_icosphere(p, t, mats, vec3(0.0f), 1.0f, 3, 0);
  } else {
    append_box(p, t, mats, 0.8f, true, 0);
    const glm::mat3 r = glm::mat3(glm::rotate(glm::mat4(1.0f), 0.6f, glm::normalize(glm::vec3(1.0f, 1.0f, 0.2f))));
    for (vec3& v : p) v = r * v;
  }
  std::vector<Material> materials = {m};
  if (box_le) {
    append_box(p, t, mats, 6.0f, false, 1);
    materials.push_back(make_lambert(vec3(0.0f), *box_le));
  }
  Scene s = make_scene(p, t, mats, materials);
  if (box_le) {
    for (uint32_t i = 0; i < s.triangles.size(); ++i)
      if (s.material_ids[i] == 1) {
        EXPECT_LT(glm::dot(s.normals[i], s.positions[s.triangles[i].x]), 0.0f) << "wall faces out";
      }
  }
  return prepare_scene(std::move(s));
}

// The object covers the middle of the image, background (or walls) around it.
const CameraSpec kCamera{vec3(0.0f, 0.0f, 4.0f), vec3(0.0f), vec3(0.0f, 1.0f, 0.0f), 36.0f};

RenderSettings furnace_settings(LightSampling mode, int spp, uint64_t seed) {
  RenderSettings s = small_settings(20, spp, seed);
  s.light_sampling = mode;
  s.rr_alpha = 0.25f;  // unlimited bounces with roulette after the third
  s.rr_start = 3;
  s.max_bounces = -1;
  return s;
}

std::string describe(const std::string& what, const RenderSettings& s) {
  return what + " light_sampling=" + to_string(s.light_sampling) + " spp=" + std::to_string(s.spp);
}

// Every pixel equals `value`: per-pixel Z-tests, noiseless pixels exactly,
// the mean to kSigma standard errors and a 2% resolution.
void expect_every_pixel(const RenderResult& r, const vec3& value) {
  EXPECT_EQ(r.stats.nonfinite, 0u);
  const Film& film = r.film;
  const int channels = 3 * film.width() * film.height();
  const double level = sidak(kChi2FamilyAlpha, channels);
  int rejected = 0, skipped = 0, noiseless_off = 0;
  double max_z = 0.0;
  for (int y = 0; y < film.height(); ++y)
    for (int x = 0; x < film.width(); ++x) {
      const vec3 mean = film.mean(x, y), var = film.variance_of_mean(x, y);
      for (int c = 0; c < 3; ++c) {
        const double d = double(mean[c]) - value[c];
        if (var[c] <= 0.0f) {
          noiseless_off += std::abs(d) > kRoundingFloor * value[c];
          continue;
        }
        const double se = std::sqrt(double(var[c]));
        if (se > 0.1 * value[c]) {
          ++skipped;
          continue;
        }
        max_z = std::max(max_z, std::abs(d) / se);
        rejected += normal_two_sided_p(d / se) < level;
      }
    }
  EXPECT_EQ(rejected, 0) << "pixel channels off the expected value; max |z| " << max_z;
  EXPECT_EQ(noiseless_off, 0) << "noiseless pixel channels off by more than float rounding";
  EXPECT_LT(skipped, channels / 10) << "too many pixel channels too noisy to test";
  const Deviation dev = deviation(film, [&](int, int) { return value; });
  EXPECT_LE(std::abs(dev.difference), kSigma * dev.std_error + kRoundingFloor * dev.mean_expected)
      << "image mean " << dev.mean_value << " expected " << dev.mean_expected << " std error " << dev.std_error;
  EXPECT_LE(kSigma * dev.std_error, mean_resolution() * dev.mean_expected) << "too noisy to see the bias";
}

// The exact furnaces, in the environment and in the emissive box, every mode.
void expect_exact_furnace(const std::string& what, const Material& m, Shape shape, int spp, bool roulette = true) {
  const auto open = furnace_scene(m, shape);
  const auto box = furnace_scene(m, shape, kEnvironment);
  uint64_t seed = 11;
  for (const LightSampling mode : kAllLightSampling) {
    RenderSettings s = furnace_settings(mode, spp, seed++);
    if (!roulette) {
      s.rr_alpha = 0.0f;
      s.max_bounces = 1000;
    }
    s.environment = kEnvironment;
    {
      SCOPED_TRACE(describe(what + " in the environment", s));
      expect_every_pixel(render(open, s, kCamera), kEnvironment);
    }
    s.environment = vec3(0.0f);
    SCOPED_TRACE(describe(what + " in the emissive box", s));
    const RenderResult r = render(box, s, kCamera);
    expect_every_pixel(r, kEnvironment);
    EXPECT_EQ(r.stats.shadow_rays, 0u) << "a light sample at a delta vertex (or a black wall)";
  }
}

TEST(MaterialsRender, PerfectMirrorSphereIsExactlyTheFurnace) {
  // Reflectance 1 (Schlick with f0 1 is 1 at every angle): each path is
  // camera, mirror, wall or sky; noiseless.
  expect_exact_furnace("mirror", make_conductor(vec3(1.0f), 0.0f), Shape::sphere, 16);
}

TEST(MaterialsRender, IndexMatchedGlassIsInvisible) {
  // Smooth and rough: at eta 1 light passes straight through, weight 1; noiseless.
  expect_exact_furnace("glass 1.0", make_dielectric(1.0f, 0.0f), Shape::sphere, 16);
  expect_exact_furnace("rough glass 1.0", make_dielectric(1.0f, 0.5f), Shape::sphere, 16);
}

TEST(MaterialsRender, SmoothGlassSphereIsExactlyTheFurnace) {
  // No roulette (see the top of the file): 1000 bounces.
  expect_exact_furnace("glass 1.5 sphere", make_dielectric(1.5f, 0.0f), Shape::sphere, samples(256, 2), false);
}

TEST(MaterialsRender, SmoothGlassCubeWithRouletteIsExactlyTheFurnace) {
  // eta < 1 (total internal reflection from outside), glass, diamond.
  for (const float eta : {1.5f, 0.7f, 2.4f}) {
    std::ostringstream what;
    what << "glass " << eta << " cube";
    expect_exact_furnace(what.str(), make_dielectric(eta, 0.0f), Shape::cube, samples(256, 2));
  }
}

// The image mean relative to `value` (per channel, then averaged), with its
// standard error from the pixels' variances (independent pixels; a pixel's
// channels counted as fully correlated, the worst case).
struct MeanRatio {
  double ratio = 0.0, std_error = 0.0;
};
MeanRatio mean_ratio(const Film& film, const vec3& value) {
  const double n = double(film.width()) * film.height();
  double sum = 0.0, var = 0.0;
  for (int y = 0; y < film.height(); ++y)
    for (int x = 0; x < film.width(); ++x) {
      const vec3 m = film.mean(x, y), v = film.variance_of_mean(x, y);
      double r = 0.0, sd = 0.0;
      for (int c = 0; c < 3; ++c) {
        r += m[c] / value[c] / 3.0;
        sd += std::sqrt(double(v[c])) / value[c] / 3.0;
      }
      sum += r;
      var += sd * sd;
    }
  return {sum / n, std::sqrt(var) / n};
}

// Rough spheres lose the energy single-scattering GGX loses, so a pixel is
// at most L; the emissive box in every mode gives the image of the open
// furnace (nee and mis evaluate f and pdf towards the walls, bsdf only
// samples). NEE alone is noisy on glossy lobes: 8 times the samples, 4 x 4 blocks, 5% resolution.
void expect_lossy_furnace(const std::string& what, const Material& m, double lower_bound, int spp) {
  SCOPED_TRACE(what);
  RenderSettings open_settings = furnace_settings(LightSampling::mis, spp, 20);
  open_settings.environment = kEnvironment;
  const RenderResult open = render(furnace_scene(m), open_settings, kCamera);
  EXPECT_EQ(open.stats.nonfinite, 0u);
  const MeanRatio mean = mean_ratio(open.film, kEnvironment);
  std::cout << "[ furnace ] " << what << ": image mean / L = " << mean.ratio << " +- " << mean.std_error
            << " (open furnace, " << spp << " spp; lower bound " << lower_bound << ")\n";
  EXPECT_LE(mean.ratio, 1.0 + kSigma * mean.std_error) << "brighter than the furnace: energy gained";
  EXPECT_GT(mean.ratio, lower_bound);
  EXPECT_LE(kSigma * mean.std_error, mean_resolution());

  const auto box = furnace_scene(m, Shape::sphere, kEnvironment);
  uint64_t seed = 21;
  for (const LightSampling mode : kAllLightSampling) {
    const bool nee = mode == LightSampling::nee;
    const RenderSettings s = furnace_settings(mode, nee ? 8 * spp : spp, seed++);
    SCOPED_TRACE(describe(what + " in the emissive box", s));
    const RenderResult r = render(box, s, kCamera);
    EXPECT_EQ(r.stats.nonfinite, 0u);
    if (mode != LightSampling::bsdf) {
      EXPECT_GT(r.stats.shadow_rays, 0u);
    }
    expect_images_agree(open.film, r.film, nee ? 4 : 2, nee ? 2.5 * mean_resolution() : mean_resolution());
  }
}

TEST(MaterialsRender, RoughGlassSphereLosesOnlyWhatSingleScatteringLoses) {
  // A path enters once and leaves once, a minority reflecting inside first;
  // each crossing keeps at least the smallest single-scattering energy of
  // its side at alpha 0.3 (BsdfEnergy.SingleScatteringGgxLoss, cos >= 0.05:
  // 0.926 outside, 0.785 inside), so a path reflected nowhere inside keeps
  // at least 0.72. Measured 0.86; a transmission without its eta^2 on the
  // way out would give about 0.4, a lost lobe far less.
  expect_lossy_furnace("rough glass 1.5 alpha 0.3", make_dielectric(1.5f, 0.3f), 0.72, samples(256, 2));
}

// One bounce each (convex sphere, reflectors): a sphere pixel is the
// directional albedo averaged over its footprint, at least the smallest
// albedo over all angles (computed here by sampling), the background exactly 1.
double smallest_albedo(const Material& m) {
  double smallest = 1.0;
  Material f = m;
  EXPECT_FALSE(finalize_material(f));
  Rng rng(31, 0, 0);
  for (int k = 1; k <= 40; ++k) {
    const float c = float(k) / 40.0f;
    const vec3 wo(std::sqrt(1.0f - c * c), 0.0f, c);
    double sum = 0.0, sum2 = 0.0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
      const float u_lobe = rng.next_float();
      const auto s = sample_bsdf(f, wo, u_lobe, rng.next_2d());
      const double w = s ? s->weight.x : 0.0;
      sum += w;
      sum2 += w * w;
    }
    const double mean = sum / n, se = std::sqrt(std::max(0.0, sum2 / n - mean * mean) / n);
    smallest = std::min(smallest, mean - kSigma * se);
  }
  return smallest;
}

TEST(MaterialsRender, RoughConductorAndPlasticSpheresLoseEnergyButGainNone) {
  const Material conductor = make_conductor(vec3(1.0f), 0.3f), plastic = make_plastic(vec3(1.0f), vec3(0.04f), 0.1f);
  expect_lossy_furnace("rough conductor alpha 0.3", conductor, smallest_albedo(conductor), samples(128, 2));
  expect_lossy_furnace("plastic kd 1 ks 0.04 alpha 0.1", plastic, smallest_albedo(plastic), samples(128, 2));
}

}  // namespace
}  // namespace pv::test
