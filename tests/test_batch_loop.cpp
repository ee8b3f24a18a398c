// The batch (wavefront) path loop against the scalar one: the same image bit
// for bit, the same counters, the same path-length table and the same rays,
// on the bundled scenes with every sampler, estimator and bounce setting.
#include "scene/camera.h"
#include "integrator/path_lanes.h"
#include "integrator/lambert_lanes.h"
#include "load/load_obj.h"
#include "integrator/path_vertex.h"
#include "render/renderer.h"
#include "sampling/rng.h"
#include "sampling/sobol_lanes.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>

namespace pv {
namespace {

std::string asset(const std::string& name) { return std::string(PATHVIEW_ASSETS_DIR) + "/" + name + "/" + name + ".obj"; }

struct LoadedAsset {
  std::shared_ptr<const PreparedScene> scene;
  CameraSpec camera;
};
// Embree holds triangles here: the loops are compared bit for bit, and
// Embree's single-ray and packet kernels give the same bits for triangles
// but not for quads (they split a quad's second half in different vertex
// orders). Quads are tested against triangles in test_stability.cpp.
constexpr EmbreeOptions kTriangles{.robust = {}, .quality = {}, .quads = false};
const LoadedAsset& loaded(const std::string& name) {
  static std::map<std::string, LoadedAsset> cache;
  auto it = cache.find(name);
  if (it == cache.end()) {
    const std::string path = asset(name);
    it = cache
             .emplace(name, LoadedAsset{prepare_scene(load_obj(path), kTriangles),
                                        load_camera_json(camera_sidecar_path(path))})
             .first;
  }
  return it->second;
}

// Small, with partial tiles (neither side a multiple of 16) and a partial
// camera packet (width not a multiple of 8).
RenderSettings small_settings() {
  RenderSettings s;
  s.width = 44;
  s.height = 36;
  s.seed = 7;
  s.threads = 1;
  return s;
}

struct Render {
  std::vector<FilmPixel> pixels;
  RenderStats stats;
  PathLengthStats lengths;
  std::vector<RayRecord> rays;  // of the last pass
};
Render render(const LoadedAsset& a, RenderSettings s, PathLoop loop, int passes, bool tally = false,
              bool record = false, std::optional<BatchCalls> calls = std::nullopt) {
  s.path_loop = loop;
  Renderer r(a.scene, s, a.camera);
  if (calls) r.set_batch_calls(*calls);  // else the renderer's default_batch_calls
  r.set_path_length_stats(tally);
  r.set_ray_recording(record);
  for (int p = 0; p < passes; ++p) r.render_pass();
  return {r.film().pixels(), r.stats(), r.path_length_stats(), r.recorded_rays()};
}
Render render(const std::string& scene, RenderSettings s, PathLoop loop, int passes, bool tally = false,
              bool record = false, std::optional<BatchCalls> calls = std::nullopt) {
  return render(loaded(scene), s, loop, passes, tally, record, calls);
}

bool same_bits(const vec4& a, const vec4& b) { return std::memcmp(&a, &b, sizeof(vec4)) == 0; }

// The levels this machine runs the batch loop's lane passes at (AVX2,
// AVX-512), lowest first.
std::vector<LaneIsa> lane_pass_isas() {
  std::vector<LaneIsa> isas;
  for (LaneIsa isa : runnable_lane_isas())
    if (isa >= LaneIsa::x86_64_v3) isas.push_back(isa);
  return isas;
}

// Runs the kernels at one level while in scope (set_lane_isa), then at the
// level before.
class AtLaneIsa {
 public:
  explicit AtLaneIsa(LaneIsa isa) : before_(set_lane_isa(isa)) {}
  ~AtLaneIsa() { set_lane_isa(before_); }
  AtLaneIsa(const AtLaneIsa&) = delete;
  AtLaneIsa& operator=(const AtLaneIsa&) = delete;

 private:
  LaneIsa before_;
};

// Every pixel's sums and moments, bit for bit; the first difference named.
::testing::AssertionResult same_film(const std::vector<FilmPixel>& a, const std::vector<FilmPixel>& b) {
  if (a.size() != b.size()) return ::testing::AssertionFailure() << "film sizes differ";
  for (size_t i = 0; i < a.size(); ++i) {
    const FilmPixel &p = a[i], &q = b[i];
    const bool same = p.count == q.count && same_bits(p.half[0].sum, q.half[0].sum) &&
                      same_bits(p.half[0].c, q.half[0].c) && same_bits(p.half[1].sum, q.half[1].sum) &&
                      same_bits(p.half[1].c, q.half[1].c) && same_bits(p.moments.sum, q.moments.sum) &&
                      same_bits(p.moments.c, q.moments.c);
    if (!same)
      return ::testing::AssertionFailure() << "pixel " << i << " differs: sum w L (" << p.half[0].sum.x << ", "
                                           << p.half[0].sum.y << ", " << p.half[0].sum.z << ") against ("
                                           << q.half[0].sum.x << ", " << q.half[0].sum.y << ", " << q.half[0].sum.z
                                           << ")";
  }
  return ::testing::AssertionSuccess();
}

void expect_same_stats(const RenderStats& a, const RenderStats& b) {
  EXPECT_EQ(a.passes, b.passes);
  EXPECT_EQ(a.paths, b.paths);
  EXPECT_EQ(a.extension_rays, b.extension_rays);
  EXPECT_EQ(a.shadow_rays, b.shadow_rays);
  EXPECT_EQ(a.nonfinite, b.nonfinite);
}

// The image must not be trivially black, or the comparison proves nothing.
double total_luminance(const std::vector<FilmPixel>& px) {
  double sum = 0.0;
  for (const FilmPixel& p : px) sum += double(luminance(vec3(p.half[0].sum) + vec3(p.half[1].sum)));
  return sum;
}

struct Case {
  std::string scene;
  SamplerKind sampler;
  LightSampling light_sampling;
};
std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  std::string scene = info.param.scene;
  std::replace(scene.begin(), scene.end(), '-', '_');
  return scene + "_" + to_string(info.param.sampler) + "_" + to_string(info.param.light_sampling);
}

class BatchLoopMatchesScalar : public ::testing::TestWithParam<Case> {};

// Default bounces (unlimited, roulette from bounce 3), then a length range
// with roulette from bounce 1 (min_bounces > 0 skips contributions but not
// random numbers).
TEST_P(BatchLoopMatchesScalar, BitForBit) {
  const Case& c = GetParam();
  RenderSettings s = small_settings();
  s.sampler = c.sampler;
  s.light_sampling = c.light_sampling;
  if (c.scene == "env-spheres") {
    s.env_kind = EnvironmentKind::map;
    s.env_map = std::string(PATHVIEW_ASSETS_DIR) + "/env/kiara_1_dawn_512.hdr";
  }
  const Render scalar = render(c.scene, s, PathLoop::scalar, 2);
  const Render batch = render(c.scene, s, PathLoop::batch, 2);
  EXPECT_GT(total_luminance(scalar.pixels), 0.0);
  EXPECT_TRUE(same_film(scalar.pixels, batch.pixels));
  expect_same_stats(scalar.stats, batch.stats);

  s.min_bounces = 2;
  s.max_bounces = 6;
  s.rr_start = 1;
  s.rr_alpha = 0.4f;
  const Render scalar_range = render(c.scene, s, PathLoop::scalar, 2);
  const Render batch_range = render(c.scene, s, PathLoop::batch, 2);
  if (c.light_sampling != LightSampling::bsdf) {
    EXPECT_GT(total_luminance(scalar_range.pixels), 0.0);
  }
  EXPECT_TRUE(same_film(scalar_range.pixels, batch_range.pixels));
  expect_same_stats(scalar_range.stats, batch_range.stats);
}

std::vector<Case> all_cases() {
  std::vector<Case> cases;
  for (const char* scene : {"cornell-box", "veach-mis", "textured-garden", "env-spheres", "cornell-caustics"})
    for (SamplerKind sampler : {SamplerKind::independent, SamplerKind::sobol})
      for (LightSampling l : kAllLightSampling) cases.push_back({scene, sampler, l});
  return cases;
}
INSTANTIATE_TEST_SUITE_P(BundledScenes, BatchLoopMatchesScalar, ::testing::ValuesIn(all_cases()), case_name);

// A thin lens: the batch loop's camera rays are Camera::ray's one at a
// time, the lens point from the same sampler dimensions (sample_layout::lens)
// as the scalar loop's, so the image is the scalar loop's, bit for bit, with
// both samplers, at every lane level; and it is not the pinhole's.
TEST(BatchLoop, ThinLensMatchesScalar) {
  for (const auto& [name, aperture] : {std::pair{"cornell-box", 40.0f}, std::pair{"veach-mis", 0.3f}}) {
    LoadedAsset lens = loaded(name);
    lens.camera.aperture = aperture;
    lens.camera.focus_distance = 0.5f * focus_distance_of(lens.camera);
    for (SamplerKind sampler : {SamplerKind::independent, SamplerKind::sobol}) {
      RenderSettings s = small_settings();
      s.sampler = sampler;
      const Render pinhole = render(loaded(name), s, PathLoop::scalar, 2);
      const Render scalar = render(lens, s, PathLoop::scalar, 2);
      EXPECT_GT(total_luminance(scalar.pixels), 0.0);
      EXPECT_FALSE(same_film(pinhole.pixels, scalar.pixels)) << name << ": the lens changes nothing";
      for (LaneIsa isa : runnable_lane_isas()) {
        const AtLaneIsa at(isa);
        const Render batch = render(lens, s, PathLoop::batch, 2);
        EXPECT_TRUE(same_film(scalar.pixels, batch.pixels)) << name << " " << to_string(sampler) << " " << int(isa);
        expect_same_stats(scalar.stats, batch.stats);
      }
    }
  }
}

// The sky and a constant environment (a map is in the cases above).
TEST(BatchLoop, SkyAndConstantEnvironmentMatchScalar) {
  for (EnvironmentKind env : {EnvironmentKind::sky, EnvironmentKind::constant}) {
    RenderSettings s = small_settings();
    s.env_kind = env;
    s.environment = vec3(0.3f, 0.4f, 0.5f);
    for (const char* scene : {"veach-mis", "env-spheres"}) {
      const Render scalar = render(scene, s, PathLoop::scalar, 2);
      const Render batch = render(scene, s, PathLoop::batch, 2);
      EXPECT_GT(total_luminance(scalar.pixels), 0.0) << scene << " " << to_string(env);
      EXPECT_TRUE(same_film(scalar.pixels, batch.pixels)) << scene << " " << to_string(env);
      expect_same_stats(scalar.stats, batch.stats);
    }
  }
}

// A scene too large for the caches, where the batch loop prefetches each
// step's triangles before shading (kPrefetchTriangles): still the scalar
// loop's image, with both samplers.
TEST(BatchLoop, LargeScenePrefetchingMatchesScalar) {
  const LoadedAsset& box = loaded("cornell-box");
  const Scene& base = box.scene->scene;
  std::vector<vec3> positions = base.positions;
  std::vector<uvec3> triangles = base.triangles;
  std::vector<uint32_t> mats = base.material_ids;
  // A sphere of 20 * 4^6 = 81920 triangles on the floor, in white.
  test::append_icosphere(positions, triangles, mats, vec3(278.0f, 150.0f, 280.0f), 150.0f, 6, mats.front());
  Scene scene = make_scene(std::move(positions), std::move(triangles), std::move(mats), base.materials, "big");
  ASSERT_GE(scene.triangles.size(), kPrefetchTriangles);
  const LoadedAsset big{prepare_scene(std::move(scene), kTriangles), box.camera};
  for (SamplerKind sampler : {SamplerKind::independent, SamplerKind::sobol}) {
    RenderSettings s = small_settings();
    s.sampler = sampler;
    const Render scalar = render(big, s, PathLoop::scalar, 2);
    const Render batch = render(big, s, PathLoop::batch, 2);
    EXPECT_GT(total_luminance(scalar.pixels), 0.0);
    EXPECT_TRUE(same_film(scalar.pixels, batch.pixels)) << to_string(sampler);
    expect_same_stats(scalar.stats, batch.stats);
  }
}

// The hit lanes (core/integrator/path_lanes.h) look a material up in
// registers for up to a vector's lanes of materials (16 with AVX-512, 8
// with AVX2) and gather it from the materials beyond: the Cornell box with
// its four plus a black one, with three shades of each of them (15: a table
// for AVX-512, gathers for AVX2), and with each triangle's own material (32,
// some black, the light's two emitting with and without kd), is the scalar
// loop's image with either lookup, at every level this machine runs.
TEST(BatchLoop, HitLanesMaterialLookupsMatchScalar) {
  const LoadedAsset& box = loaded("cornell-box");
  const Scene& base = box.scene->scene;
  enum Variant { few, shades, own };
  for (const Variant variant : {few, shades, own}) {
    std::vector<Material> materials = base.materials;
    std::vector<uint32_t> ids = base.material_ids;
    materials.push_back(make_lambert(vec3(0.0f)));  // black, on the back wall
    for (size_t t = 0; t < ids.size(); ++t)
      if (base.materials[ids[t]].name == "white" && base.normals[t].z < -0.5f) ids[t] = uint32_t(materials.size() - 1);
    if (variant == shades) {
      const std::vector<Material> plain = materials;
      materials.clear();
      for (const Material& m : plain)
        for (const float shade : {1.0f, 0.6f, 0.3f}) {
          materials.push_back(m);
          materials.back().kd *= shade;
        }
      for (size_t t = 0; t < ids.size(); ++t) ids[t] = ids[t] * 3 + uint32_t(t % 3);
      ASSERT_GT(materials.size(), 8u);
      ASSERT_LE(materials.size(), 16u);
    } else if (variant == own) {
      materials.clear();
      ids = base.material_ids;
      for (size_t t = 0; t < ids.size(); ++t) {
        Material m = base.materials[ids[t]];
        m.kd *= 0.4f + 0.3f * float(t % 3);
        if (t % 7 == 2 && !m.emissive()) m.kd = vec3(0.0f);
        materials.push_back(m);
        ids[t] = uint32_t(t);
      }
      size_t emitting_black = 0;
      for (Material& m : materials)
        if (m.emissive() && emitting_black++ == 0) m.kd = vec3(0.0f);
      ASSERT_GT(materials.size(), 16u);
      ASSERT_EQ(emitting_black, 2u);
    }
    Scene scene = make_scene(base.positions, base.triangles, ids, materials, "box");
    ASSERT_TRUE(path::uses_lambert_vertex(scene));
    ASSERT_EQ(scene.materials.size() > 16, variant == own);
    const LoadedAsset lookups{prepare_scene(std::move(scene), kTriangles), box.camera};
    for (LightSampling l : {LightSampling::nee, LightSampling::mis, LightSampling::bsdf}) {
      RenderSettings s = small_settings();
      s.sampler = SamplerKind::sobol;
      s.light_sampling = l;
      const Render scalar = render(lookups, s, PathLoop::scalar, 2);
      EXPECT_GT(total_luminance(scalar.pixels), 0.0);
      for (LaneIsa isa : runnable_lane_isas()) {
        const AtLaneIsa at(isa);
        const Render batch = render(lookups, s, PathLoop::batch, 2);
        EXPECT_TRUE(same_film(scalar.pixels, batch.pixels))
            << int(variant) << " " << to_string(l) << " " << lane_isa_name(isa);
        expect_same_stats(scalar.stats, batch.stats);
      }
    }
  }
}

// The lane tests' settings: Sobol numbers, light sampling l, and with range
// a length range (whose last ray, at the cap of 6, is not traced) and a
// roulette from bounce 1.
RenderSettings lane_settings(LightSampling l, bool range) {
  RenderSettings s = small_settings();
  s.sampler = SamplerKind::sobol;
  s.light_sampling = l;
  if (range) {
    s.min_bounces = 2;
    s.max_bounces = 6;
    s.rr_start = 1;
    s.rr_alpha = 0.4f;
  }
  return s;
}

// The batch loop at every level this machine runs (set_lane_isa: the lane
// passes in AVX2 and in AVX-512 lanes, the scalar passes at baseline
// x86-64), on the bundled scenes whose paths take the lane passes, with
// Sobol numbers and each light sampling: the scalar passes' image, and the
// scalar loop's, bit for bit, with the default bounces and with a length
// range and roulette from bounce 1.
TEST(BatchLoop, EveryLaneLevelGivesTheScalarPassesImage) {
  std::vector<std::string> lane_scenes;
  for (const char* scene : {"cornell-box", "veach-mis", "textured-garden", "env-spheres", "cornell-caustics"}) {
    const Scene& sc = loaded(scene).scene->scene;
    if (path::uses_lambert_vertex(sc) && path::path_lanes_available(sc, LaneIsa::x86_64_v3)) lane_scenes.push_back(scene);
  }
  ASSERT_FALSE(lane_scenes.empty());
  EXPECT_EQ(lane_scenes.front(), "cornell-box");
  for (const std::string& scene : lane_scenes)
    for (LightSampling l : kAllLightSampling)
      for (const bool range : {false, true}) {
        const RenderSettings s = lane_settings(l, range);
        SCOPED_TRACE(testing::Message() << scene << ", " << to_string(l) << (range ? ", a length range" : ""));
        const Render scalar_loop = render(scene, s, PathLoop::scalar, 2);
        Render scalar_passes;
        {
          const AtLaneIsa at(LaneIsa::x86_64);
          scalar_passes = render(scene, s, PathLoop::batch, 2);
        }
        if (l != LightSampling::bsdf || !range) {
          EXPECT_GT(total_luminance(scalar_passes.pixels), 0.0);
        }
        EXPECT_TRUE(same_film(scalar_loop.pixels, scalar_passes.pixels));
        for (LaneIsa isa : lane_pass_isas()) {
          const AtLaneIsa at(isa);
          const Render lanes = render(scene, s, PathLoop::batch, 2);
          EXPECT_TRUE(same_film(scalar_passes.pixels, lanes.pixels)) << lane_isa_name(isa);
          expect_same_stats(scalar_passes.stats, lanes.stats);
        }
      }
}

// PATHVIEW_ISA's values: unset or empty, the CPU's best; a level's name,
// that level if the CPU has it, else an error that names the CPU's best;
// any other value an error that lists the names.
TEST(BatchLoop, PathviewIsaNamesALevel) {
  for (LaneIsa cpu : {LaneIsa::x86_64, LaneIsa::x86_64_v3, LaneIsa::x86_64_v4}) {
    EXPECT_EQ(choose_lane_isa(nullptr, cpu).isa, cpu);
    EXPECT_EQ(choose_lane_isa(nullptr, cpu).error, "");
    EXPECT_EQ(choose_lane_isa("", cpu).isa, cpu);
    EXPECT_EQ(choose_lane_isa("", cpu).error, "");
  }
  const std::pair<const char*, LaneIsa> names[] = {
      {"scalar", LaneIsa::x86_64}, {"avx2", LaneIsa::x86_64_v3}, {"avx512", LaneIsa::x86_64_v4}};
  for (const auto& [name, isa] : names) {
    EXPECT_EQ(lane_isa_name(isa), std::string(name));
    const LaneIsaChoice on_v4 = choose_lane_isa(name, LaneIsa::x86_64_v4);
    EXPECT_EQ(on_v4.isa, isa) << name;
    EXPECT_EQ(on_v4.error, "") << name;
  }
  EXPECT_EQ(choose_lane_isa("avx2", LaneIsa::x86_64_v3).isa, LaneIsa::x86_64_v3);
  EXPECT_EQ(choose_lane_isa("scalar", LaneIsa::x86_64).isa, LaneIsa::x86_64);
  EXPECT_EQ(choose_lane_isa("avx512", LaneIsa::x86_64_v3).error,
            "PATHVIEW_ISA=avx512: this CPU lacks it (its best is avx2)");
  EXPECT_EQ(choose_lane_isa("avx2", LaneIsa::x86_64).error, "PATHVIEW_ISA=avx2: this CPU lacks it (its best is scalar)");
  for (const char* bad : {"AVX2", "sse2", "avx", "avx512 ", "x86-64-v3", "1"})
    EXPECT_EQ(choose_lane_isa(bad, LaneIsa::x86_64_v4).error,
              std::string("PATHVIEW_ISA=") + bad + ": expected scalar, avx2 or avx512")
        << bad;
}

// The hit pass in lanes (hit_lanes and the scalar steps of what it lists)
// against the scalar hit pass: the same slots, the same lanes' fields and
// the same estimates bit for bit, for the Cornell box's hits of rays from
// inside it in every direction (escapes through its open front, the
// light's front and back, from paths in any order), at the first bounce
// (after the camera: emission counts whole) and a later one (mis-weighted),
// in every lane level this machine runs (AVX2, AVX-512).
TEST(BatchLoop, HitPassInLanesMatchesTheScalarHitPass) {
  using namespace pv::path;
  const std::vector<LaneIsa> isas = lane_pass_isas();
  if (isas.empty()) GTEST_SKIP() << "hit_lanes runs on AVX2 and AVX-512 machines only";
  const PreparedScene& box = *loaded("cornell-box").scene;
  RenderSettings s = small_settings();
  s.light_sampling = LightSampling::mis;
  const IntegratorContext ctx{box.scene, *box.embree, box.lights, s, s.light_sampling};
  const PathLimits lim(ctx);
  for (LaneIsa isa : isas) ASSERT_TRUE(path_lanes_available(box.scene, isa)) << lane_isa_name(isa);
  constexpr size_t live = 301;  // a tail shorter than the lanes
  Rng rng(2, 7, 1);
  PathLanes paths(live);
  std::vector<uint32_t> path(live);
  for (size_t k = 0; k < live; ++k) {
    const vec3 o(20.0f + 510.0f * rng.next_float(), 20.0f + 510.0f * rng.next_float(), 20.0f + 510.0f * rng.next_float());
    vec3 d = glm::normalize(vec3(rng.next_float(), rng.next_float(), rng.next_float()) - 0.5f);
    if (k % 5 == 0) d = glm::normalize(vec3(278.0f, 548.0f, 280.0f) - o);  // towards the light
    paths.set(PathLanes::ox, k, o);
    paths.set(PathLanes::dx, k, d);
    paths.set(PathLanes::bx, k, vec3(rng.next_float(), rng.next_float(), rng.next_float()) + 0.1f);
    paths[PathLanes::prev_pdf][k] = rng.next_float() + 0.05f;
    path[k] = uint32_t((k * 47) % live);
  }
  std::vector<float> t(live), u(live), v(live);
  std::vector<uint32_t> prim(live);
  const HitArrays hits{t.data(), prim.data(), u.data(), v.data()};
  box.embree->intersect_batch(paths.rays(), live, hits, RayBatchCall::packet16);
  const auto bits = [](const float* a, const float* b, size_t n) { return std::memcmp(a, b, n * sizeof(float)) == 0; };
  int lit = 0, emitting = 0;
  for (LaneIsa isa : isas)
    for (const int bounce : {0, 2}) {
      SCOPED_TRACE(testing::Message() << lane_isa_name(isa) << ", bounce " << bounce);
      const HitLanesStep step{box.scene, paths, hits, path.data(), live, length_counts(lim, bounce)};
      LambertLanes want(live), got(live);
      std::vector<uint32_t> want_k(live), want_path(live), got_k(live), got_path(live), listed(2 * live);
      std::vector<PathRadiance<Uninstrumented>> want_radiance(live), got_radiance(live);
      const size_t n = hit_pass(ctx, lim, step, bounce, want_radiance.data(), want, want_k.data(), want_path.data());
      ASSERT_EQ(hit_pass_lanes(ctx, lim, step, bounce, got_radiance.data(), got, got_k.data(), got_path.data(),
                               listed.data(), listed.data() + live, isa),
                n);
      EXPECT_GT(n, live / 2);
      want_k.resize(n), want_path.resize(n), got_k.resize(n), got_path.resize(n);
      EXPECT_EQ(got_k, want_k);
      EXPECT_EQ(got_path, want_path);
      for (LambertLanes::Field f : {LambertLanes::px, LambertLanes::py, LambertLanes::pz, LambertLanes::gx,
                                    LambertLanes::gy, LambertLanes::gz, LambertLanes::err, LambertLanes::wox,
                                    LambertLanes::woy, LambertLanes::woz, LambertLanes::kdx, LambertLanes::kdy,
                                    LambertLanes::kdz})
        EXPECT_TRUE(bits(got[f], want[f], n)) << "field " << int(f);
      for (size_t i = 0; i < live; ++i) {
        const vec3 a = got_radiance[i].radiance, b = want_radiance[i].radiance;
        EXPECT_EQ(std::memcmp(&a, &b, sizeof a), 0) << "path " << i;
        lit += b == vec3(0.0f) ? 0 : 1;
      }
    }
  for (size_t k = 0; k < live; ++k) emitting += hits.hit(k) && box.scene.material_of(hits.prim[k]).emissive();
  EXPECT_GT(emitting, 10);
  EXPECT_GT(lit, 10);  // paths that gained emission (the black environment adds none)
}

// leave_lanes against the rules it mirrors (zero_light_sample_matters,
// roulette_survives, roulette_beta) one slot at a time, with what the
// renders above cannot reach: throughputs that are not finite (whose light
// samples without a shadow ray are listed), directions without a density,
// slots that skip paths, and a tail shorter than the lanes, at every lane
// level this machine runs.
TEST(BatchLoop, LeaveLanesMatchLeaveSlotBySlot) {
  using namespace pv::path;
  const std::vector<LaneIsa> isas = lane_pass_isas();
  if (isas.empty()) GTEST_SKIP() << "leave_lanes runs on AVX2 and AVX-512 machines only";
  constexpr size_t live = 150, n = 117;  // slots of some of the live paths
  Rng rng(5, 1, 9);
  std::vector<SobolSampler> samplers;
  for (uint32_t p = 0; p < live; ++p) samplers.emplace_back(p, 3, 11);
  std::vector<uint32_t> live_path(live), slot_k(n);
  for (uint32_t k = 0; k < live; ++k) live_path[k] = (k * 37u) % uint32_t(live);  // a permutation
  for (size_t q = 0, k = 0; q < n; ++q, ++k) {
    if (rng.next_float() < 0.2f) ++k;  // skip some
    slot_k[q] = uint32_t(std::min(k, live - 1 - (n - 1 - q)));
  }
  const int bounce = 4;
  std::vector<uint32_t> slot_path(n);
  for (size_t q = 0; q < n; ++q) slot_path[q] = live_path[slot_k[q]];
  SobolPairLanes pairs(n);
  make_sobol_pairs(samplers.data(), slot_path.data(), n, SobolSampler::pair_of(sample_layout::light_point(bounce)),
                   pairs);
  const auto random_vec = [&] { return vec3(rng.next_float(), rng.next_float(), rng.next_float()); };
  LambertLanes lanes(n);
  PathLanes paths(live);
  for (size_t f = 0; f < PathLanes::kFields; ++f) std::fill_n(paths[f], live, 0.0f);
  for (size_t k = 0; k < live; ++k) {
    vec3 beta = random_vec();
    if (k % 11 == 3) beta.y = std::numeric_limits<float>::infinity();
    if (k % 13 == 5) beta.z = std::numeric_limits<float>::quiet_NaN();
    paths.set(PathLanes::bx, k, beta);
  }
  for (size_t q = 0; q < n; ++q) {
    lanes.set(LambertLanes::ox, q, random_vec());
    lanes.set(LambertLanes::sx, q, random_vec());
    lanes.set(LambertLanes::cx, q, random_vec());
    lanes.set(LambertLanes::wx, q, random_vec());
    lanes.set(LambertLanes::kdx, q, random_vec());
    lanes[LambertLanes::pdf][q] = q % 9 == 4 ? 0.0f : rng.next_float() + 0.1f;
    lanes.light_ok()[q] = rng.next_float() < 0.7f ? 1 : 0;
  }
  const auto bits = [](const vec3& v) { return std::array{std::bit_cast<uint32_t>(v.x), std::bit_cast<uint32_t>(v.y), std::bit_cast<uint32_t>(v.z)}; };
  for (LaneIsa isa : isas)
    for (const float alpha : {0.0f, 0.3f}) {
      for (const bool next_rays : {true, false}) {
        SCOPED_TRACE(testing::Message() << lane_isa_name(isa) << ", alpha " << alpha << " next rays " << next_rays);
        PathLanes out(live);  // leave_lanes compacts in place: a fresh copy each time
        for (size_t f = 0; f < PathLanes::kFields; ++f) std::copy_n(paths[f], live, out[f]);
        std::vector<uint32_t> out_path = live_path;
        ShadowLanes shadow(n);
        std::vector<ZeroLight> zero(n);
        size_t n_shadow = 0, n_zero = 0;
        const LeaveLanesStep step{lanes, slot_k.data(), n, pairs.bits(sample_layout::roulette(bounce)), true, alpha,
                                  next_rays};
        const size_t next = leave_lanes(step, out, out_path.data(), shadow, n_shadow, zero.data(), n_zero, isa);
        size_t want_shadow = 0, want_zero = 0, want_next = 0;
        for (size_t q = 0; q < n; ++q) {
          const uint32_t k = slot_k[q], i = live_path[k];
          const vec3 beta = paths.get(PathLanes::bx, k);
          if (lanes.light_ok()[q]) {
            ASSERT_LT(want_shadow, n_shadow);
            EXPECT_EQ(shadow.path()[want_shadow], i);
            EXPECT_EQ(bits(shadow.get(ShadowLanes::ox, want_shadow)), bits(lanes.get(LambertLanes::ox, q)));
            EXPECT_EQ(bits(shadow.get(ShadowLanes::dx, want_shadow)), bits(lanes.get(LambertLanes::sx, q)));
            EXPECT_EQ(bits(shadow.get(ShadowLanes::cx, want_shadow)), bits(lanes.get(LambertLanes::cx, q)));
            EXPECT_EQ(bits(shadow.get(ShadowLanes::bx, want_shadow)), bits(beta));
            ++want_shadow;
          } else if (zero_light_sample_matters(beta)) {
            ASSERT_LT(want_zero, n_zero);
            EXPECT_EQ(zero[want_zero].path, i);
            EXPECT_EQ(bits(zero[want_zero].beta), bits(beta));
            ++want_zero;
          }
          const float pdf = lanes[LambertLanes::pdf][q];
          if (!next_rays || !(pdf > 0.0f)) continue;
          vec3 b = beta * lanes.get(LambertLanes::kdx, q);  // leave's throughput update (weight kd)
          bool goes_on = true;
          if (alpha > 0.0f) {
            goes_on = roulette_survives(samplers[i].get_1d(sample_layout::roulette(bounce)), alpha);
            b = roulette_beta(b, alpha);
          }
          if (!goes_on) continue;
          ASSERT_LT(want_next, next);
          EXPECT_EQ(out_path[want_next], i);
          EXPECT_EQ(bits(out.get(PathLanes::bx, want_next)), bits(b));
          EXPECT_EQ(bits(out.get(PathLanes::ox, want_next)), bits(lanes.get(LambertLanes::ox, q)));
          EXPECT_EQ(bits(out.get(PathLanes::dx, want_next)), bits(lanes.get(LambertLanes::wx, q)));
          EXPECT_EQ(std::bit_cast<uint32_t>(out[PathLanes::prev_pdf][want_next]), std::bit_cast<uint32_t>(pdf));
          ++want_next;
        }
        EXPECT_EQ(n_shadow, want_shadow);
        EXPECT_EQ(n_zero, want_zero);
        EXPECT_EQ(next, want_next);
        EXPECT_GT(want_zero, 0u);
        if (next_rays) {
          EXPECT_GT(want_next, n / 3);
          if (alpha > 0.0f) {
            EXPECT_LT(want_next, n);
          }
        }
      }
    }
}

// number_lanes reads each slot's numbers from the slots' pairs
// (SobolPairLanes) as draw_vertex_numbers draws them from the sampler for
// the Lambert vertex, with light sampling and without, for slots of some of
// the paths in any order, and a tail shorter than the lanes, at every lane
// level this machine runs.
TEST(BatchLoop, NumberLanesMatchDrawVertexNumbers) {
  using namespace pv::path;
  const std::vector<LaneIsa> isas = lane_pass_isas();
  if (isas.empty()) GTEST_SKIP() << "number_lanes runs on AVX2 and AVX-512 machines only";
  constexpr size_t paths = 90;
  std::vector<SobolSampler> samplers;
  for (uint32_t p = 0; p < paths; ++p) {
    samplers.emplace_back(p * 31u, p % 7, 3);
    samplers.back().leave_pairs_to_batch();
  }
  std::vector<uint32_t> slot_path;
  for (uint32_t p = 0; p < paths; ++p)
    if (p % 4 != 2) slot_path.push_back((p * 17u) % uint32_t(paths));  // a subset, shuffled
  const size_t n = slot_path.size();
  const auto bits = [](float x) { return std::bit_cast<uint32_t>(x); };
  for (LaneIsa isa : isas)
    for (const int bounce : {0, 3})
      for (const bool light : {true, false}) {
        SCOPED_TRACE(testing::Message() << lane_isa_name(isa) << ", bounce " << bounce << " light " << light);
        SobolPairLanes pairs(n);
        make_sobol_pairs(samplers.data(), slot_path.data(), n, SobolSampler::pair_of(sample_layout::light_point(bounce)),
                         pairs);
        LambertLanes lanes(n);
        number_lanes(pairs, n, bounce, light, lanes, isa);
        for (size_t q = 0; q < n; ++q) {
          SobolSampler s = samplers[slot_path[q]];
          const VertexNumbers u = draw_vertex_numbers(s, light, LambertVertex::kChoosesLobe, bounce);
          if (light) {
            EXPECT_EQ(bits(lanes[LambertLanes::us][q]), bits(u.u_select)) << q;
            EXPECT_EQ(bits(lanes[LambertLanes::ulx][q]), bits(u.u_point.x)) << q;
            EXPECT_EQ(bits(lanes[LambertLanes::uly][q]), bits(u.u_point.y)) << q;
          }
          EXPECT_EQ(bits(lanes[LambertLanes::udx][q]), bits(u.u_direction.x)) << q;
          EXPECT_EQ(bits(lanes[LambertLanes::udy][q]), bits(u.u_direction.y)) << q;
        }
      }
}

// Tiles are units of work: one thread or two, the same image.
TEST(BatchLoop, SameImageForAnyThreadCount) {
  for (const char* scene : {"cornell-box", "textured-garden"}) {
    RenderSettings s = small_settings();
    s.width = 70;  // more tiles than threads
    s.height = 50;
    const Render scalar = render(scene, s, PathLoop::scalar, 2);
    s.threads = 1;
    const Render one = render(scene, s, PathLoop::batch, 2);
    s.threads = 2;
    const Render two = render(scene, s, PathLoop::batch, 2);
    EXPECT_TRUE(same_film(one.pixels, two.pixels)) << scene;
    EXPECT_TRUE(same_film(scalar.pixels, two.pixels)) << scene;
    expect_same_stats(one.stats, two.stats);
  }
}

// Both packet widths find the same hits: from Ray structs (veach-mis) and
// from the Lambert loop's ray arrays (the Cornell box, Sobol).
TEST(BatchLoop, EveryPacketWidthGivesTheSameImage) {
  for (const char* scene : {"veach-mis", "cornell-box"}) {
    RenderSettings s = small_settings();
    s.sampler = SamplerKind::sobol;
    const Render scalar = render(scene, s, PathLoop::scalar, 1);
    for (RayBatchCall call : {RayBatchCall::packet8, RayBatchCall::packet16}) {
      const Render batch = render(scene, s, PathLoop::batch, 1, false, false, BatchCalls{call, call});
      EXPECT_TRUE(same_film(scalar.pixels, batch.pixels)) << scene << " packet" << (call == RayBatchCall::packet8 ? 8 : 16);
      expect_same_stats(scalar.stats, batch.stats);
    }
  }
}

// The path-length table (the viewer's chart) counts the same events and
// energy, summed in the same order.
TEST(BatchLoop, PathLengthTableMatchesScalar) {
  for (const char* scene : {"cornell-box", "veach-mis"}) {
    RenderSettings s = small_settings();
    s.min_bounces = 1;
    const Render scalar = render(scene, s, PathLoop::scalar, 2, true);
    const Render batch = render(scene, s, PathLoop::batch, 2, true);
    EXPECT_GT(scalar.lengths.alive[2], 0u) << scene;
    EXPECT_EQ(scalar.lengths, batch.lengths) << scene;
    EXPECT_TRUE(same_film(scalar.pixels, batch.pixels)) << scene;
  }
}

// The lane passes count it too (their callers count the ends, the scalar
// steps add the energy): the same table as the scalar passes', exactly, at
// every level, for every estimator and with a length range whose last ray
// is not traced and a roulette.
TEST(BatchLoop, EveryLaneLevelTalliesAsTheScalarPasses) {
  // The Cornell box with its back wall black: paths end absorbed there.
  LoadedAsset box = loaded("cornell-box");
  {
    Scene black_wall = box.scene->scene;
    const vec3 back = box.camera.target - box.camera.eye;
    uint32_t wall = ~0u;
    for (size_t t = 0; t < black_wall.triangles.size() && wall == ~0u; ++t)
      if (glm::dot(black_wall.normals[t], back) < -0.99f * glm::length(back)) wall = black_wall.material_ids[t];
    ASSERT_NE(wall, ~0u);
    std::vector<Material> materials = black_wall.materials;
    materials.push_back(make_lambert(vec3(0.0f)));
    const uint32_t black = uint32_t(materials.size() - 1);
    std::vector<uint32_t> ids = black_wall.material_ids;
    for (size_t t = 0; t < ids.size(); ++t)
      if (ids[t] == wall && glm::dot(black_wall.normals[t], back) < -0.99f * glm::length(back)) ids[t] = black;
    box.scene = prepare_scene(make_scene(black_wall.positions, black_wall.triangles, ids, materials), kTriangles);
  }
  for (LightSampling l : {LightSampling::bsdf, LightSampling::nee, LightSampling::mis})
    for (const bool range : {false, true}) {
      const RenderSettings s = lane_settings(l, range);
      SCOPED_TRACE(testing::Message() << to_string(l) << (range ? ", a length range" : ""));
      Render scalar_passes;
      {
        const AtLaneIsa at(LaneIsa::x86_64);
        scalar_passes = render(box, s, PathLoop::batch, 2, true);
      }
      const PathLengthStats& t = scalar_passes.lengths;
      EXPECT_GT(t.alive[3], 0u);
      EXPECT_GT(t.absorbed[0] + t.absorbed[1], 0u);
      EXPECT_GT(t.escaped[1] + t.escaped[2], 0u);
      if (range) {
        EXPECT_GT(t.roulette[2], 0u);
        EXPECT_GT(t.capped[6], 0u);
      }
      for (LaneIsa isa : lane_pass_isas()) {
        const AtLaneIsa at(isa);
        const Render lanes = render(box, s, PathLoop::batch, 2, true);
        EXPECT_EQ(scalar_passes.lengths, lanes.lengths) << lane_isa_name(isa);
        EXPECT_TRUE(same_film(scalar_passes.pixels, lanes.pixels)) << lane_isa_name(isa);
      }
    }
}

// Every sample is checked for NaN/Inf: an emitter bright enough to overflow
// its light samples gives non-finite samples, counted and kept out of the
// film by both loops alike.
TEST(BatchLoop, NonFiniteSamplesAreCountedAlike) {
  std::vector<vec3> p;
  std::vector<uvec3> t;
  std::vector<uint32_t> m;
  // A unit emitter just above the floor: light samples of the floor below it
  // see it at a large solid angle, and f Le cos / pdf overflows. (Its power
  // stays small enough that 1 / power is no denormal: the render threads
  // flush those to 0, which would leave the light unsampled.)
  test::append_quad(p, t, m, {-5, 0, -5}, {-5, 0, 5}, {5, 0, 5}, {5, 0, -5}, 0);  // floor, facing up
  test::append_quad(p, t, m, {-0.5f, 0.06f, -0.5f}, {0.5f, 0.06f, -0.5f}, {0.5f, 0.06f, 0.5f}, {-0.5f, 0.06f, 0.5f},
                    1);  // emitter, facing down
  const auto scene =
      prepare_scene(make_scene(p, t, m, {make_lambert(vec3(0.5f)), make_lambert(vec3(0.5f), vec3(3e37f))}), kTriangles);
  const CameraSpec camera{{0.0f, 0.03f, 2.0f}, {0.0f, 0.02f, 0.0f}, {0.0f, 1.0f, 0.0f}, 20.0f};
  RenderSettings s = small_settings();
  s.light_sampling = LightSampling::nee;
  auto run = [&](PathLoop loop) {
    s.path_loop = loop;
    Renderer r(scene, s, camera);
    for (int pass = 0; pass < 4; ++pass) r.render_pass();
    return Render{r.film().pixels(), r.stats(), {}, {}};
  };
  const Render scalar = run(PathLoop::scalar), batch = run(PathLoop::batch);
  EXPECT_GT(scalar.stats.nonfinite, 0u) << scalar.stats.paths << " paths, " << scalar.stats.shadow_rays << " shadow rays, " << total_luminance(scalar.pixels);
  EXPECT_LT(scalar.stats.nonfinite, scalar.stats.paths);
  expect_same_stats(scalar.stats, batch.stats);
  EXPECT_TRUE(same_film(scalar.pixels, batch.pixels));
}

// Every ray cast is recorded (in another order than the scalar loop's).
TEST(BatchLoop, RecordsTheSameRays) {
  const RenderSettings s = small_settings();
  const Render scalar = render("cornell-box", s, PathLoop::scalar, 1, false, true);
  const Render batch = render("cornell-box", s, PathLoop::batch, 1, false, true);
  ASSERT_EQ(scalar.rays.size(), batch.rays.size());
  auto key = [](const RecordedRay& r) {
    return std::make_tuple(r.shadow, std::bit_cast<uint32_t>(r.ray.o.x), std::bit_cast<uint32_t>(r.ray.o.y),
                           std::bit_cast<uint32_t>(r.ray.o.z), std::bit_cast<uint32_t>(r.ray.d.x),
                           std::bit_cast<uint32_t>(r.ray.d.y), std::bit_cast<uint32_t>(r.ray.d.z),
                           std::bit_cast<uint32_t>(r.ray.tmax));
  };
  size_t total = 0, shadow = 0;
  for (size_t t = 0; t < scalar.rays.size(); ++t) {
    std::vector<decltype(key(RecordedRay{}))> a, b;
    for (const RecordedRay& r : scalar.rays[t]) a.push_back(key(r));
    for (const RecordedRay& r : batch.rays[t]) b.push_back(key(r));
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    EXPECT_EQ(a, b) << "tile " << t;
    total += a.size();
    for (const RecordedRay& r : batch.rays[t]) shadow += r.shadow;
  }
  EXPECT_EQ(total, scalar.stats.extension_rays + scalar.stats.shadow_rays);
  EXPECT_EQ(shadow, scalar.stats.shadow_rays);
}


// The lane kernel of the batch loop's Lambert step (lambert_lanes.h), in
// every instruction set this machine runs, against the scalar functions the
// scalar loop calls, slot by slot and bit for bit: one emitter, two (the
// select between two records) and three (the gathered records),
// nee, mis and none, numbers at the ends of [0, 1) (the disk's centre,
// u_select's last bucket), points behind the emitter and in its plane (no
// light sample), and wo at grazing angles, exactly in the surface and on
// either side.
TEST(BatchLoop, LaneKernelsMatchTheScalarFunctionsInEveryInstructionSet) {
  using path::LambertLanes;
  const LightSet& several = loaded("cornell-box").scene->lights;
  ASSERT_GT(several.records.size(), 1u);
  LightSet one;
  one.records = {several.records[0]};
  one.triangles = {several.triangles[0]};
  const float w = 1.0f;
  one.selection = AliasTable(std::span<const float>(&w, 1));
  // Three emitters, the general case of the kernel's record lookup (two,
  // the box's one quad, select between two records).
  LightSet three;
  three.records = {several.records[0], several.records[1], several.records[0]};
  three.records[2].p0 += vec3(-40.0f, 0.0f, 10.0f);
  three.triangles = {several.triangles[0], several.triangles[1], several.triangles[0]};
  const float weights[] = {1.0f, 2.0f, 1.5f};
  three.selection = AliasTable(std::span<const float>(weights, 3));
  ASSERT_EQ(several.records.size(), 2u);
  // The box's two records differ in their corners only; these in every field.
  LightSet two = several;
  two.records[1].radiance *= vec3(0.5f, 0.75f, 1.25f);
  two.records[1].pdf_area *= 1.5f;
  two.records[1].p_error *= 3.0f;
  const float two_weights[] = {1.0f, 3.0f};  // unequal: the alias table's buckets differ too
  two.selection = AliasTable(std::span<const float>(two_weights, 2));

  constexpr size_t n = 203;  // not a multiple of any vector width
  Rng rng(11, 3, 5);
  LambertLanes lanes(n);
  const float ends[] = {0.0f, 0.5f, 0x1.fffffep-1f};
  const vec3 centre = (several.records[0].p0 + several.records[0].p1 + several.records[0].p2) / 3.0f;
  const auto unit = [&] {
    return glm::normalize(vec3(rng.next_float() - 0.5f, rng.next_float() - 0.5f, rng.next_float() - 0.5f));
  };
  for (size_t k = 0; k < n; ++k) {
    const auto u = [&](int which) { return k < 9 ? ends[(k + size_t(which)) % 3] : rng.next_float(); };
    // Points in the box, some above the light (behind it) or in its plane.
    vec3 p(rng.next_float() * 556.0f, rng.next_float() * 600.0f, rng.next_float() * 560.0f);
    if (k % 17 == 5) p.y = centre.y;
    const vec3 ng = unit();
    vec3 wo = unit();
    if (k % 13 == 3) wo = glm::normalize(glm::cross(ng, wo));  // in the surface, or nearly
    if (k % 13 == 4) wo = ng * -1e-30f + glm::normalize(glm::cross(ng, wo));
    lanes.set(LambertLanes::px, k, p);
    lanes.set(LambertLanes::gx, k, ng);
    lanes[LambertLanes::err][k] = 1e-4f * (1.0f + rng.next_float());
    lanes.set(LambertLanes::wox, k, wo);
    lanes.set(LambertLanes::kdx, k, vec3(rng.next_float(), rng.next_float(), rng.next_float()));
    lanes[LambertLanes::us][k] = u(0);
    lanes[LambertLanes::ulx][k] = u(1);
    lanes[LambertLanes::uly][k] = u(2);
    lanes[LambertLanes::udx][k] = u(0);
    lanes[LambertLanes::udy][k] = u(2);
  }
  const auto same = [](const vec3& a, const vec3& b) { return std::memcmp(&a, &b, sizeof(vec3)) == 0; };

  const std::vector<LaneIsa> isas = runnable_lane_isas();
  int with_sample = 0, without = 0;
  for (LaneIsa isa : isas) {
    for (const LightSet* lights : {&several, static_cast<const LightSet*>(&two), static_cast<const LightSet*>(&one),
                                   static_cast<const LightSet*>(&three),
                                   static_cast<const LightSet*>(nullptr)}) {
      for (LightSampling mode : {LightSampling::nee, LightSampling::mis}) {
        SCOPED_TRACE(testing::Message() << "isa " << int(isa) << ", lights "
                                        << (lights ? lights->records.size() : 0) << ", " << to_string(mode));
        const float pdf_scale = 0.75f;
        path::shade_lambert_lanes(lights, mode, pdf_scale, n, lanes, isa);
        for (size_t k = 0; k < n; ++k) {
          const SurfacePoint sp{lanes.get(LambertLanes::px, k), lanes.get(LambertLanes::gx, k),
                                lanes[LambertLanes::err][k]};
          const vec3 wo = lanes.get(LambertLanes::wox, k);
          const path::LambertVertex v(lanes.get(LambertLanes::kdx, k),
                                      path::LambertVertex::facing(sp.ng, glm::dot(sp.ng, wo)));
          const vec3 origin = offset_ray_origin(sp, wo);
          ASSERT_TRUE(same(lanes.get(LambertLanes::nx, k), v.n)) << k;
          ASSERT_TRUE(same(lanes.get(LambertLanes::ox, k), origin)) << k;
          if (lights) {
            const float us = lanes[LambertLanes::us][k];
            const LightSample ls =
                sample_light(*lights, sp.p, us, vec2(lanes[LambertLanes::ulx][k], lanes[LambertLanes::uly][k]));
            const path::VertexEval e = v.eval(ls.wi);
            const bool ok = ls && e.f_cos != vec3(0.0f);
            ASSERT_EQ(lanes.light()[k], choose_light(*lights, us)) << k;
            ASSERT_EQ(lanes.light_ok()[k] != 0, ok) << k;
            (ok ? with_sample : without)++;
            if (ok) {
              ASSERT_TRUE(same(lanes.get(LambertLanes::cx, k),
                               path::light_contribution(mode, e, ls.radiance, ls.pdf * pdf_scale)))
                  << k;
              ASSERT_TRUE(same(lanes.get(LambertLanes::sx, k), spawn_ray_to(origin, ls.point).d)) << k;
            }
          }
          float pdf;
          const vec3 wi =
              v.sample_direction(vec2(lanes[LambertLanes::udx][k], lanes[LambertLanes::udy][k]), pdf);
          ASSERT_EQ(std::bit_cast<uint32_t>(lanes[LambertLanes::pdf][k]), std::bit_cast<uint32_t>(pdf)) << k;
          ASSERT_TRUE(same(lanes.get(LambertLanes::wx, k), wi)) << k;
        }
      }
    }
  }
  // Both outcomes occur in every run with lights.
  EXPECT_GT(with_sample, int(isas.size()) * 8 * 40);
  EXPECT_GT(without, int(isas.size()) * 8 * 40);
}

}  // namespace
}  // namespace pv

namespace pv {
namespace {

// The batch loop's camera rays: Camera::directions in lanes, for every
// instruction set this machine runs, gives Camera::direction's bits.
TEST(BatchLoop, CameraDirectionsInLanesAreTheScalarOnes) {
  Rng rng(7, 0, 1);
  constexpr size_t n = 1029;  // past a multiple of 16: the kernel's tail too
  std::vector<float> x(n), y(n), dx(n), dy(n), dz(n);
  int checked = 0;
  for (const CameraSpec& spec : {CameraSpec{{278, 273, -800}, {278, 273, 0}, {0, 1, 0}, 39.3f},
                                 CameraSpec{{1e4f, -3, 0.25f}, {0, 0, 0}, {0.1f, 1, 0}, 2.0f},
                                 CameraSpec{{0, 0, 0}, {1, 0, 0}, {0, 0, 1}, 170.0f}})
    for (const auto& [width, height] : {std::pair{256, 256}, std::pair{37, 1080}}) {
      const Camera camera(spec, width, height);
      for (size_t k = 0; k < n; ++k) {
        x[k] = rng.next_float() * float(width);
        y[k] = rng.next_float() * float(height);
      }
      x[0] = y[0] = 0.0f;  // the image's corners
      x[1] = float(width), y[1] = float(height);
      for (LaneIsa isa : runnable_lane_isas()) {
        camera.directions(x.data(), y.data(), n, dx.data(), dy.data(), dz.data(), isa);
        for (size_t k = 0; k < n; ++k) {
          const vec3 d = camera.direction(x[k], y[k]);
          ASSERT_EQ(std::bit_cast<uint32_t>(dx[k]), std::bit_cast<uint32_t>(d.x)) << int(isa) << " " << k;
          ASSERT_EQ(std::bit_cast<uint32_t>(dy[k]), std::bit_cast<uint32_t>(d.y)) << int(isa) << " " << k;
          ASSERT_EQ(std::bit_cast<uint32_t>(dz[k]), std::bit_cast<uint32_t>(d.z)) << int(isa) << " " << k;
          ++checked;
        }
      }
    }
  EXPECT_EQ(checked, 3 * 2 * int(runnable_lane_isas().size()) * int(n));
}

}  // namespace
}  // namespace pv
