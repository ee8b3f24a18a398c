// Normal and height maps, and the metallic-roughness maps (map_Pr, map_Pm).
// A flat map changes nothing, bit for bit; a tilted one follows the cosine
// law; a normal-mapped sphere in the white furnace still shows rho * L, with
// no black pixels and no leaks even for hostile maps; a half-metal
// half-plastic texture renders each half as its constant material does.
#include "accuracy_util.h"
#include "scene/bump.h"
#include "integrator/integrator.h"
#include "load/load_obj.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <random>

namespace pv::test {
namespace {

// A floor quad [-1, 1]^2 (uv = (p + 1) / 2, facing +z) under a square
// emitter at z = 1 facing down, with the MTL file `mtl`.
std::string floor_obj(const std::string& mtl) {
  return "mtllib " + mtl +
         "\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
         "v -0.3 -0.3 1\nv 0.3 -0.3 1\nv 0.3 0.3 1\nv -0.3 0.3 1\n"
         "usemtl floor\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\nusemtl light\nf 5 7 6\nf 5 8 7\n";
}
const char* kLightMtl = "newmtl light\nKd 0 0 0\nKe 3 3 3\n";

std::vector<glm::u8vec3> constant_texels(int n, glm::u8vec3 value) { return std::vector<glm::u8vec3>(size_t(n), value); }

// The same seed, the same paths: a map whose normals are all (0, 0, 1)
// (the byte 128 is exactly 0) or a constant height leaves every pixel as it was.
TEST(NormalMaps, FlatMapsChangeNothingBitForBit) {
  TempDir dir;
  std::vector<glm::u8vec3> tiles;
  for (int i = 0; i < 16; ++i) tiles.push_back(glm::u8vec3(40 + 13 * i, 200 - 9 * i, 90));
  write_ppm((dir.path() / "tiles.ppm").string(), 4, 4, tiles);
  write_ppm((dir.path() / "flat.ppm").string(), 4, 4, constant_texels(16, {128, 128, 255}));
  write_ppm((dir.path() / "grey.ppm").string(), 4, 4, constant_texels(16, {90, 90, 90}));
  const std::string floor = "newmtl floor\nKd 0.5 0.5 0.5\nmap_Kd tiles.ppm\n";
  dir.write("plain.mtl", floor + kLightMtl);
  dir.write("norm.mtl", floor + "norm flat.ppm\n" + kLightMtl);
  dir.write("bump.mtl", floor + "map_Bump -bm 3 flat.ppm\n" + kLightMtl);
  dir.write("height.mtl", floor + "bump -bm 2 grey.ppm\n" + kLightMtl);

  const CameraSpec cam{vec3(0.2f, -1.4f, 0.7f), vec3(0.0f), vec3(0, 0, 1), 50.0f};
  RenderSettings s = small_settings(24, 16, 5);
  s.environment = vec3(0.2f, 0.3f, 0.4f);
  const auto render_with = [&](const std::string& mtl, bool bumped) {
    const std::string name = mtl.substr(0, mtl.find('.'));
    Scene scene = load_obj(dir.write(name + ".obj", floor_obj(mtl)));
    EXPECT_EQ(scene.features.bumped, bumped) << mtl;
    return render(prepare_scene(std::move(scene)), s, cam);
  };
  const RenderResult plain = render_with("plain.mtl", false);
  for (const char* mtl : {"norm.mtl", "bump.mtl", "height.mtl"}) {
    const RenderResult mapped = render_with(mtl, true);
    EXPECT_EQ(mapped.stats.nonfinite, 0u);
    int differ = 0;
    for (int y = 0; y < 24; ++y)
      for (int x = 0; x < 24; ++x) differ += mapped.film.mean(x, y) != plain.film.mean(x, y);
    EXPECT_EQ(differ, 0) << mtl << ": pixels that differ from the render without the map";
  }
}

// A Lambertian plane whose normal map tilts every normal by 30 degrees
// about the v axis, lit by a square emitter right above: each pixel is
// rho Le E(n) / pi with E the polygon irradiance for the tilted normal n
// (the emitter stays above both horizons where the camera looks, so no
// direction is folded). The untilted plane is 13% brighter.
TEST(NormalMaps, TiltedMapFollowsTheCosineLaw) {
  LambertScene ls;
  const Scene base = ls.build();
  const float tilt = glm::radians(30.0f);
  SceneAttributes attributes;
  attributes.textures = {make_texture(1, 1, {vec4(std::sin(tilt), 0.0f, std::cos(tilt), 1.0f)}, TextureEncoding::snorm8)};
  for (const vec3& p : base.positions) attributes.uvs.push_back(vec2(p.x, p.y));  // dp/du = +x, dp/dv = +y
  for (size_t t = 0; t < base.triangles.size(); ++t)
    attributes.uv_corners.push_back(base.material_ids[t] == 0 ? base.triangles[t] : uvec3(kNoAttribute));
  Material plane = base.materials[0];
  plane.maps.normal.texture = 0;
  const auto scene = prepare_scene(make_scene(base.positions, base.triangles, base.material_ids,
                                              {plane, base.materials[1]}, "<tilted>", attributes));
  ASSERT_TRUE(scene->scene.features.bumped);
  // The normal the map stores (snorm8 rounds it), in world space: red is +u = +x.
  const vec3 n = glm::normalize(vec3(texel(scene->scene.textures[0], 0, 0)));
  EXPECT_NEAR(std::acos(n.z), tilt, 0.01f);
  EXPECT_NEAR(glm::length(bumped_normal(scene->scene, 0, 0.3f, 0.3f, plane, vec3(0, 0, 1), vec3(0, 0, 1)) - n), 0.0f, 1e-6f);

  const CameraSpec cam{vec3(0.0f, -0.2f, 0.8f), vec3(0.0f), vec3(0, 0, 1), 40.0f};
  const int size = 16;
  for (const LightSampling mode : kAllLightSampling) {
    RenderSettings s = small_settings(size, mode == LightSampling::bsdf ? 512 : 128, 11);
    s.light_sampling = mode;
    s.max_bounces = 4;
    const RenderResult r = render(scene, s, cam);
    EXPECT_EQ(r.stats.nonfinite, 0u);
    LambertScene tilted = ls;
    tilted.normal = dvec3(n);
    const std::vector<vec3> expected = tilted.expected_image(cam, size, size);
    const std::vector<vec3> flat = ls.expected_image(cam, size, size);
    const Deviation d = deviation(r.film, [&](int x, int y) { return expected[size_t(y * size + x)]; });
    EXPECT_LE(std::abs(d.difference), kSigma * d.std_error + 1e-4 * d.mean_expected)
        << to_string(mode) << ": mean " << d.mean_value << " expected " << d.mean_expected << " (std error "
        << d.std_error << ")";
    const Deviation untilted = deviation(r.film, [&](int x, int y) { return flat[size_t(y * size + x)]; });
    EXPECT_GT(std::abs(untilted.difference), 10.0 * untilted.std_error) << "the test must see the tilt";
  }
}

// An icosphere with its exact vertex normals and spherical uvs (the seam
// and the poles give stretched or degenerate uvs: part of the test), in a
// material with the given normal or height map.
Scene mapped_sphere(int subdivisions, float rho, const Texture& map, bool height, float bump = 1.0f) {
  std::vector<vec3> positions;
  std::vector<uvec3> triangles;
  std::vector<uint32_t> mats;
  append_icosphere(positions, triangles, mats, vec3(0.0f), 1.0f, subdivisions, 0);
  SceneAttributes attributes;
  attributes.normals = positions;
  attributes.normal_corners = triangles;
  for (const vec3& p : positions)
    attributes.uvs.push_back(vec2(std::atan2(p.y, p.x) / (2.0f * kPi) + 0.5f, std::acos(std::clamp(p.z, -1.0f, 1.0f)) / kPi));
  attributes.uv_corners = triangles;
  attributes.textures = {map};
  Material m = make_lambert(vec3(rho));
  (height ? m.maps.height : m.maps.normal) = TextureMap{0, vec2(3.0f, 2.0f), vec2(0.0f), bump};
  return make_scene(positions, triangles, mats, {m}, "<mapped sphere>", attributes);
}

// Random unit normals within 70 degrees of +z (snorm8), or random heights.
Texture random_map(bool height, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<vec4> texels;
  for (int i = 0; i < 64; ++i) {
    if (height) {
      const float h = u(rng);
      texels.push_back(vec4(h, h, h, 1.0f));
      continue;
    }
    const float cos_theta = 1.0f - u(rng) * (1.0f - std::cos(glm::radians(70.0f))), phi = 2.0f * kPi * u(rng);
    const float sin_theta = std::sqrt(1.0f - cos_theta * cos_theta);
    texels.push_back(vec4(sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta, 1.0f));
  }
  return make_texture(8, 8, texels, height ? TextureEncoding::linear8 : TextureEncoding::snorm8);
}

const CameraSpec kFurnaceCamera{vec3(0.0f, 0.3f, 3.0f), vec3(0.0f), vec3(0.0f, 1.0f, 0.0f), 45.0f};

// In the furnace every path that hits the convex sphere reflects once (the
// folded Lambert lobe has weight rho exactly) and escapes: every pixel mixes
// rho L and L, so each channel lies in [rho, 1] L (no black pixel), and
// from inside nothing is seen.
void expect_furnace_exact(const Scene& sphere, float rho, const std::string& what) {
  RenderSettings s = small_settings(32, 16, 9);
  s.environment = vec3(0.5f, 1.0f, 2.0f);
  s.max_bounces = 8;
  s.rr_alpha = 0.0f;
  const CameraSpec inside{vec3(0.1f, -0.2f, 0.05f), vec3(1.0f, 0.3f, 0.2f), vec3(0.0f, 1.0f, 0.0f), 100.0f};
  const FurnaceBounds f = furnace_bounds(prepare_scene(sphere), rho, s, kFurnaceCamera, inside);
  EXPECT_EQ(f.nonfinite, 0u) << what;
  EXPECT_GT(f.object_pixels, 200) << what << ": the sphere must cover a good part of the image";
  EXPECT_EQ(f.off, 0) << what << ": pixels darker than rho L or brighter than L";
  EXPECT_EQ(f.brightest_inside, 0.0f) << what << ": light leaked through the normal-mapped surface";
}

TEST(NormalMaps, MappedSphereInTheWhiteFurnaceShowsRhoTimesL) {
  // Power: the maps perturb the normal on most triangles, some beyond the
  // geometric horizon's fold.
  for (const bool height : {false, true}) {
    const Scene sphere = mapped_sphere(3, 0.7f, random_map(height, 1), height, height ? 0.05f : 1.0f);
    int perturbed = 0;
    for (uint32_t t = 0; t < sphere.triangles.size(); ++t) {
      const vec3 ns = shading_normal(sphere, RayHit{1.0f, t, 0.3f, 0.3f}, sphere.normals[t]);
      perturbed += glm::dot(bumped_normal(sphere, t, 0.3f, 0.3f, sphere.materials[0], sphere.normals[t], ns), ns) < 0.9999f;
    }
    EXPECT_GT(perturbed, int(sphere.triangles.size()) / 2) << (height ? "height" : "normal") << " map";
  }
  for (const int subdivisions : {3, 1}) {
    expect_furnace_exact(mapped_sphere(subdivisions, 0.7f, random_map(false, 1), false), 0.7f,
                         "normal map, subdivisions " + std::to_string(subdivisions));
    expect_furnace_exact(mapped_sphere(subdivisions, 0.7f, random_map(true, 2), true, 0.05f), 0.7f,
                         "height map, subdivisions " + std::to_string(subdivisions));
  }
  // The k-sigma form of the furnace, in every light-sampling mode.
  const auto scene = prepare_scene(mapped_sphere(3, 0.6f, random_map(false, 3), false, 2.0f));
  for (const LightSampling mode : kAllLightSampling) {
    RenderSettings s = small_settings(16, 64, 5);
    s.light_sampling = mode;
    s.environment = vec3(1.0f);
    const RenderResult r = render(scene, s, CameraSpec{vec3(0, 0, 4), vec3(0.0f), vec3(0, 1, 0), 12.0f});
    const Deviation d = deviation(r.film, [](int, int) { return vec3(0.6f); });
    EXPECT_LE(std::abs(d.difference), kSigma * d.std_error + 2e-5 * d.mean_expected) << to_string(mode);
  }
}

// Maps that decode to no usable normal: black (every normal (-1, -1, -1)),
// all pointing into the surface, non-finite floats, absurd -bm. The normal
// falls back or is mirrored: finite, no black pixel, no leak.
TEST(NormalMaps, HostileMapsGiveNoNanNoBlackPixelsNoLeaks) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  const std::vector<std::pair<std::string, Texture>> maps = {
      {"zeros", make_texture(2, 2, std::vector<vec4>(4, vec4(-1.0f)), TextureEncoding::snorm8)},
      {"pointing down", make_texture(2, 2, std::vector<vec4>(4, vec4(0.0f, 0.0f, -1.0f, 1.0f)), TextureEncoding::snorm8)},
      {"tangent", make_texture(2, 2, std::vector<vec4>(4, vec4(1.0f, 0.0f, 0.0f, 1.0f)), TextureEncoding::snorm8)},
      {"non-finite", make_texture(2, 2, {vec4(nan), vec4(inf), vec4(-inf, 0.0f, 1.0f, 1.0f), vec4(0.0f)},
                                  TextureEncoding::float32)},
  };
  for (const auto& [name, map] : maps) {
    expect_furnace_exact(mapped_sphere(2, 0.8f, map, false), 0.8f, name);
    expect_furnace_exact(mapped_sphere(2, 0.8f, map, false, 1e30f), 0.8f, name + ", -bm 1e30");
  }
  Texture cliff = make_texture(2, 1, {vec4(0.0f), vec4(1.0f)}, TextureEncoding::linear8);
  expect_furnace_exact(mapped_sphere(2, 0.8f, cliff, true, 1e6f), 0.8f, "height cliffs");
  expect_furnace_exact(mapped_sphere(2, 0.8f, cliff, true, -inf), 0.8f, "height -bm -inf");
}

// A quad whose map_Pm is 0 on its left half and 1 on its right, with a
// constant-valued map_Pr: each half renders as the constant material
// (Pr, Pm 0 or 1) does, per pixel within the noise (independent seeds).
// The plastic's texture roughness is rounded to a level of coat_levels():
// the byte 132 (0.518) becomes 16 / 31, the reference's constant Pr.
TEST(NormalMaps, MetallicRoughnessMapsMatchTheConstantMaterials) {
  TempDir dir;
  std::vector<glm::u8vec3> metal;
  for (int x = 0; x < 8; ++x) metal.push_back(glm::u8vec3(x < 4 ? 0 : 255));
  write_ppm((dir.path() / "metal.ppm").string(), 8, 1, metal);
  write_ppm((dir.path() / "rough.ppm").string(), 8, 1, constant_texels(8, {132, 132, 132}));
  ASSERT_EQ(roughness_level(132.0f / 255.0f), 16);
  const std::string pr = "Pr 0.516129032\n";
  dir.write("mapped.mtl", "newmtl floor\nKd 0.9 0.5 0.2\nPr 0.2\nPm 0.5\nmap_Pr -clamp on rough.ppm\nmap_Pm -clamp on metal.ppm\n" +
                              std::string(kLightMtl));
  dir.write("plastic.mtl", "newmtl floor\nKd 0.9 0.5 0.2\n" + pr + "Pm 0\n" + kLightMtl);
  dir.write("metal.mtl", "newmtl floor\nKd 0.9 0.5 0.2\n" + pr + "Pm 1\n" + kLightMtl);
  auto load = [&](const std::string& mtl) {
    return prepare_scene(load_obj(dir.write(mtl.substr(0, mtl.find('.')) + ".obj", floor_obj(mtl))));
  };
  const auto mapped = load("mapped.mtl");
  const Material& m = mapped->scene.materials[0];
  ASSERT_TRUE(m.pbr && m.maps.roughness.present() && m.maps.metallic.present());
  ASSERT_NE(m.coat_levels, nullptr);
  EXPECT_EQ(to_string(load("plastic.mtl")->scene.materials[0].kind), std::string("plastic"));
  EXPECT_EQ(to_string(load("metal.mtl")->scene.materials[0].kind), std::string("conductor"));

  const CameraSpec cam{vec3(0.0f, -1.6f, 0.8f), vec3(0.0f), vec3(0, 0, 1), 50.0f};
  const int size = 24;
  RenderSettings s = small_settings(size, 256, 21);
  s.environment = vec3(0.3f, 0.4f, 0.5f);
  const RenderResult r_mapped = render(mapped, s, cam);
  s.seed = 22;
  const RenderResult r_plastic = render(load("plastic.mtl"), s, cam);
  s.seed = 23;
  const RenderResult r_metal = render(load("metal.mtl"), s, cam);
  EXPECT_EQ(r_mapped.stats.nonfinite, 0u);

  // Per half and channel, over the pixels wholly on that half (clear of the
  // blend at x = 0 and of the quad's edges): the mean difference from the
  // half's constant material within kSigma standard errors, and far from
  // the other material's.
  const Camera camera(cam, size, size);
  struct Sum {
    dvec3 diff{0.0}, var{0.0}, apart{0.0};
    int pixels = 0;
  } sums[2];
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      bool usable = true, sides[2] = {false, false};
      for (const float dx : {0.0f, 1.0f})
        for (const float dy : {0.0f, 1.0f}) {
          const vec3 d = camera.direction(float(x) + dx, float(y) + dy);
          const vec3 p = cam.eye + d * (-cam.eye.z / d.z);
          usable = usable && d.z < 0.0f && std::abs(p.y) < 0.95f && std::abs(p.x) < 0.95f && std::abs(p.x) > 0.3f;
          sides[p.x > 0.0f] = true;
        }
      if (!usable || sides[0] == sides[1]) continue;
      const bool metal_side = sides[1];
      const Film& reference = metal_side ? r_metal.film : r_plastic.film;
      const Film& other = metal_side ? r_plastic.film : r_metal.film;
      Sum& sum = sums[metal_side];
      ++sum.pixels;
      sum.diff += dvec3(r_mapped.film.mean(x, y) - reference.mean(x, y));
      sum.apart += dvec3(r_mapped.film.mean(x, y) - other.mean(x, y));
      sum.var += dvec3(r_mapped.film.variance_of_mean(x, y) + reference.variance_of_mean(x, y));
    }
  }
  for (int half = 0; half < 2; ++half) {
    const Sum& sum = sums[half];
    ASSERT_GT(sum.pixels, 20) << "half " << half;
    for (int c = 0; c < 3; ++c) {
      const double std_error = std::sqrt(sum.var[c]) / sum.pixels;
      EXPECT_LE(std::abs(sum.diff[c] / sum.pixels), kSigma * std_error)
          << (half ? "metal" : "plastic") << " half, channel " << c << ": mean difference " << sum.diff[c] / sum.pixels;
      EXPECT_GT(std::abs(sum.apart[c] / sum.pixels), 10.0 * std_error)
          << (half ? "metal" : "plastic") << " half, channel " << c << ": the test must tell metal from plastic";
    }
  }
}

}  // namespace
}  // namespace pv::test

namespace pv::test {
namespace {

// The MTL statements: norm is a normal map; map_Bump / bump a height map
// when the image is grey, else a normal map (one texture per file and
// meaning); -bm is kept; map_Pr / map_Pm make a metallic-roughness material;
// triangles that cannot carry the map are one warning.
TEST(NormalMaps, LoaderReadsNormBumpAndMetallicRoughnessMaps) {
  TempDir dir;
  write_ppm((dir.path() / "nrm.ppm").string(), 2, 2, {{200, 128, 230}, {128, 60, 240}, {128, 128, 255}, {90, 170, 220}});
  write_ppm((dir.path() / "nrm2.ppm").string(), 2, 1, {{140, 128, 250}, {128, 100, 250}});
  write_ppm((dir.path() / "height.ppm").string(), 2, 2, {{10, 10, 10}, {200, 200, 200}, {0, 0, 0}, {255, 255, 255}});
  write_ppm((dir.path() / "metal.ppm").string(), 2, 1, {{0, 0, 0}, {255, 255, 255}});
  dir.write("m.mtl",
            "newmtl a\nnorm -bm 0.5 nrm.ppm\n"
            "newmtl b\nmap_Bump -bm 2 height.ppm\n"
            "newmtl c\nmap_Bump nrm.ppm\n"
            "newmtl d\nbump nrm2.ppm\n"
            "newmtl e\nnorm nrm.ppm\nbump height.ppm\n"
            "newmtl f\nKd 0.8 0.2 0.1\nmap_Pr height.ppm\n"
            "newmtl g\nKd 1 1 1\nPr 0.5\nmap_Pm metal.ppm\n"
            "newmtl h\nKd 0.5 0.5 0.5\nKs 0.5 0.5 0.5\nillum 2\n");
  std::string obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n";
  for (const char* m : {"a", "b", "c", "d", "e", "f", "g", "h"}) obj += std::string("usemtl ") + m + "\nf 1/1 2/2 3/3\n";
  obj += "usemtl a\nf 1 2 3\nf 1/1 2/1 3/1\n";  // no vt; collinear vt
  const Scene s = load_obj(dir.write("m.obj", obj));
  auto material = [&](const std::string& name) -> const Material& {
    for (const Material& m : s.materials)
      if (m.name == name) return m;
    throw std::runtime_error("no material " + name);
  };
  auto encoding = [&](const TextureMap& map) { return s.textures[size_t(map.texture)].encoding; };
  EXPECT_TRUE(s.features.bumped);
  ASSERT_TRUE(material("a").maps.normal.present());
  EXPECT_EQ(material("a").maps.normal.bump, 0.5f);
  EXPECT_EQ(encoding(material("a").maps.normal), TextureEncoding::snorm8);
  ASSERT_TRUE(material("b").maps.height.present());
  EXPECT_FALSE(material("b").maps.normal.present());
  EXPECT_EQ(material("b").maps.height.bump, 2.0f);
  EXPECT_EQ(encoding(material("b").maps.height), TextureEncoding::linear8);
  EXPECT_EQ(material("c").maps.normal.texture, material("a").maps.normal.texture) << "one texture for nrm.ppm";
  ASSERT_TRUE(material("d").maps.normal.present());
  EXPECT_EQ(encoding(material("d").maps.normal), TextureEncoding::snorm8) << "a colour bump image is a normal map";
  EXPECT_FALSE(material("e").maps.height.present());
  ASSERT_TRUE(material("f").pbr.has_value());
  EXPECT_EQ(material("f").kind, MaterialKind::plastic);
  EXPECT_TRUE(material("f").maps.roughness.present());
  EXPECT_EQ(material("f").maps.roughness.texture, material("b").maps.height.texture) << "both read height.ppm as linear";
  ASSERT_TRUE(material("g").pbr.has_value());
  EXPECT_TRUE(material("g").maps.metallic.present());
  EXPECT_NE(material("g").coat, nullptr) << "a metallic map can make any texel plastic";
  EXPECT_FALSE(material("h").pbr.has_value());
  EXPECT_EQ(s.textures.size(), 4u) << "nrm (signed), nrm2 (relabelled), height, metal";

  auto count = [&](const std::string& text) {
    int n = 0;
    for (const std::string& w : s.warnings) n += w.find(text) != std::string::npos;
    return n;
  };
  EXPECT_EQ(count("m.mtl:11: material 'e': bump ignored: the material's normal comes from norm"), 1);
  EXPECT_EQ(count("2 triangles with a normal or bump map but no vt, or degenerate vt: not perturbed"), 1);
  EXPECT_FALSE(uv_tangents(s, uint32_t(s.triangles.size() - 1)));
  ASSERT_TRUE(uv_tangents(s, 0));
  EXPECT_EQ(uv_tangents(s, 0)->dpdu, vec3(1, 0, 0));
  EXPECT_EQ(uv_tangents(s, 0)->dpdv, vec3(0, 1, 0));
}

}  // namespace
}  // namespace pv::test
