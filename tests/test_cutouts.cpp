// Alpha cut-outs (MTL d on non-glass materials, map_d): a black occluder of
// coverage c between a Lambert plane and a square emitter lets exactly 1 - c
// of the light through, to shadow rays (nee), extension rays (bsdf) and both
// (mis); a fully transparent face is invisible to every ray kind; camera
// rays see through in the same proportion.
#include "accuracy_util.h"
#include "load/load_obj.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <fstream>

namespace pv::test {
namespace {

// The LambertScene (plane under a square emitter) with a large black quad
// just under the emitter: every segment from the plane to the emitter crosses it.
// coverage_map: a 2 x 2 linear alpha texture instead of a constant.
std::shared_ptr<const PreparedScene> occluded_scene(const LambertScene& l, float coverage, bool alpha_map) {
  Scene base = l.build();
  std::vector<vec3> p = base.positions;
  std::vector<uvec3> t = base.triangles;
  std::vector<uint32_t> mats = base.material_ids;
  std::vector<Material> materials = base.materials;
  const float e = 3.0f, z = 0.9f * l.h;  // above the camera (lambert_camera at 0.8 h): camera rays never cross it
  const auto first = uint32_t(p.size());
  for (const vec3& v : {vec3(-e, -e, z), vec3(e, -e, z), vec3(e, e, z), vec3(-e, e, z)}) p.push_back(v);
  t.push_back(uvec3(first, first + 1, first + 2));
  t.push_back(uvec3(first, first + 2, first + 3));
  mats.push_back(uint32_t(materials.size()));
  mats.push_back(uint32_t(materials.size()));
  Material occluder = make_lambert(vec3(0.0f));
  occluder.name = "occluder";
  SceneAttributes attributes;
  if (alpha_map) {
    // Alpha texels 0 and 255 in a checker: coverage 1/2 on average; the
    // quad's uvs repeat it 40 times each way, finer than any pixel's view.
    attributes.textures.push_back(make_texture(2, 2, {vec4(1, 1, 1, 0), vec4(1, 1, 1, 1), vec4(1, 1, 1, 1), vec4(1, 1, 1, 0)},
                                               TextureEncoding::linear8));
    occluder.maps.alpha.texture = 0;
    attributes.uvs = {vec2(0, 0), vec2(40, 0), vec2(40, 40), vec2(0, 40)};
    attributes.uv_corners.assign(t.size(), uvec3(kNoAttribute));
    attributes.uv_corners[t.size() - 2] = uvec3(0, 1, 2);
    attributes.uv_corners[t.size() - 1] = uvec3(0, 2, 3);
  } else {
    occluder.coverage = coverage;
  }
  materials.push_back(occluder);
  return prepare_scene(make_scene(p, t, mats, materials, "<occluded>", attributes));
}

void expect_fraction_of_light(const std::shared_ptr<const PreparedScene>& scene, const LambertScene& l,
                              double transmitted, LightSampling mode) {
  const CameraSpec camera = lambert_camera();
  const std::vector<vec3> full = l.expected_image(camera, 24, 24);
  // Full sample counts in every build: fewer cannot resolve a 5% error.
  RenderSettings s = small_settings(24, mode == LightSampling::bsdf ? 512 : 128, 17);
  s.light_sampling = mode;
  s.max_bounces = 1;  // direct light only: the occluder is black, so nothing else arrives
  s.rr_alpha = 0.0f;
  const RenderResult r = render(scene, s, camera);
  EXPECT_EQ(r.stats.nonfinite, 0u);
  const Deviation d = deviation(r.film, [&](int x, int y) { return float(transmitted) * full[size_t(y * 24 + x)]; });
  EXPECT_LE(std::abs(d.difference), kSigma * d.std_error + 1e-6)
      << to_string(mode) << ": mean " << d.mean_value << " expected " << d.mean_expected;
  EXPECT_LT(kSigma * d.std_error, 0.05 * d.mean_expected) << "too noisy to see a 5% error";
}

TEST(Cutouts, PartialCoverageLetsThroughItsShareOfTheLightForEveryRayKind) {
  const LambertScene l;
  for (const LightSampling mode : kAllLightSampling) {
    for (const float c : {0.0f, 0.3f, 0.75f}) {
      SCOPED_TRACE("coverage " + std::to_string(c));
      expect_fraction_of_light(occluded_scene(l, c, false), l, 1.0 - c, mode);
    }
    SCOPED_TRACE("checker alpha map");
    expect_fraction_of_light(occluded_scene(l, 1.0f, true), l, 0.5, mode);
  }
}

TEST(Cutouts, CameraRaysSeeThroughAndOpaqueScenesInstallNoFilter) {
  // A black quad of coverage 0.4 fills the view in front of a constant
  // environment: 60% of camera rays pass.
  std::vector<vec3> p = {{-5, -5, 0}, {5, -5, 0}, {5, 5, 0}, {-5, 5, 0}};
  std::vector<uvec3> t = {{0, 1, 2}, {0, 2, 3}};
  Material m = make_lambert(vec3(0.0f));
  m.coverage = 0.4f;
  const auto scene = prepare_scene(make_scene(p, t, {0, 0}, {m}));
  EXPECT_TRUE(scene->scene.features.cut_outs);
  EXPECT_FALSE(scene->embree->quads());  // a quad face, kept as triangles for the filter
  RenderSettings s = small_settings(16, 256, 2);  // in every build: fewer cannot resolve 2%
  s.environment = vec3(1.0f, 2.0f, 3.0f);
  const CameraSpec cam{vec3(0, 0, 2), vec3(0), vec3(0, 1, 0), 40.0f};
  const RenderResult r = render(scene, s, cam);
  const Deviation d = deviation(r.film, [&](int, int) { return 0.6f * s.environment; });
  EXPECT_LE(std::abs(d.difference), kSigma * d.std_error) << "mean " << d.mean_value;
  EXPECT_LT(kSigma * d.std_error, 0.02 * d.mean_expected);

  // Emitters stay opaque (light samples land anywhere on them).
  Material light = make_lambert(vec3(0.0f), vec3(1.0f));
  light.coverage = 0.5f;
  const Scene lit = make_scene(p, t, {0, 0}, {light});
  EXPECT_EQ(lit.materials[0].coverage, 1.0f);
  EXPECT_FALSE(lit.features.cut_outs);
}

TEST(Cutouts, LoaderReadsDAsCoverageAndMapDAsAlpha) {
  TempDir dir;
  dir.write("c.mtl",
            "newmtl leaf\nKd 0.2 0.6 0.1\nd 0.25\n"
            "newmtl glass\nillum 2\nd 0.5\nNi 1.5\n"
            "newmtl fence\nKd 0.5 0.5 0.5\nmap_d fence.pgm\n");
  {
    std::ofstream f((dir.path() / "fence.pgm").string(), std::ios::binary);
    f << "P5\n2 1\n255\n";
    f.put(char(0));
    f.put(char(255));
  }
  const Scene s = load_obj(dir.write("c.obj",
                                     "mtllib c.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n"
                                     "usemtl leaf\nf 1/1 2/2 3/3\nusemtl glass\nf 1/1 3/3 2/2\nusemtl fence\nf 1/1 2/2 3/3\n"));
  ASSERT_EQ(s.materials.size(), 3u);
  EXPECT_EQ(s.materials[0].coverage, 0.25f);
  EXPECT_EQ(s.materials[1].kind, MaterialKind::dielectric);
  EXPECT_EQ(s.materials[1].coverage, 1.0f) << "d < 1 with Ni > 1 is glass, not a cut-out";
  ASSERT_TRUE(s.materials[2].maps.alpha.present());
  EXPECT_FALSE(s.textures[0].has_alpha) << "a grey image: its value is the alpha";
  EXPECT_TRUE(s.features.cut_outs);
  // Coverage follows the map: texel 0 (u < 0.5) transparent, texel 1 opaque.
  EXPECT_FLOAT_EQ(coverage_at(s, 2, 0.25f, 0.0f), 0.0f);  // uv (0.25, 0): the centre of texel 0
  EXPECT_FLOAT_EQ(coverage_at(s, 2, 0.75f, 0.0f), 1.0f);
  for (const std::string& w : s.warnings) EXPECT_EQ(w.find("map_d"), std::string::npos) << w;
}

}  // namespace
}  // namespace pv::test
