// Texture maps in renders: a textured Lambertian quad under constant light
// shows albedo(u, v) * L per pixel; MTL map statements as real files write
// them (options, backslashes, quotes, letter case) load, and broken ones are
// one warning each with the material keeping its constant colour.
#include "accuracy_util.h"
#include "scene/camera.h"
#include "load/load_obj.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace pv::test {
namespace {

// A 4 x 4 texture of distinct colours.
std::vector<glm::u8vec3> test_texels() {
  std::vector<glm::u8vec3> px;
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) px.push_back(glm::u8vec3(40 + 60 * x, 230 - 50 * y, (37 * (x + 4 * y)) % 256));
  return px;
}

// Quad z = 0 over [-1, 1]^2, uv = (p + 1) / 2, facing +z.
const char* kQuadObj =
    "mtllib quad.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
    "usemtl tex\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n";

TEST(TexturesRender, TexturedQuadUnderConstantLightIsAlbedoTimesL) {
  TempDir dir;
  write_ppm((dir.path() / "tiles.ppm").string(), 4, 4, test_texels());
  dir.write("quad.mtl", "newmtl tex\nKd 0.5 0.5 0.5\nmap_Kd tiles.ppm\n");
  const auto scene = prepare_scene(load_obj(dir.write("quad.obj", kQuadObj)));
  ASSERT_EQ(scene->scene.textures.size(), 1u);
  ASSERT_TRUE(scene->scene.features.textured);
  const Texture& tex = scene->scene.textures[0];

  // Looking straight at the quad from z = 1.5 (it overfills the image): every
  // path reflects once and escapes, so each sample is albedo(uv) * L exactly.
  // Expected: the texture averaged over each pixel's footprint on the quad
  // (16 x 16 midpoint rule through the same camera).
  const CameraSpec cam{vec3(0.1f, -0.05f, 1.5f), vec3(0.1f, -0.05f, 0.0f), vec3(0, 1, 0), 60.0f};
  const vec3 env(0.8f, 1.0f, 1.25f);
  const AlbedoRender check = render_albedo(scene, cam, 24, env, 16, 2e-3, 0.0, [&](const vec3& d) {
    const vec3 p = cam.eye + d * (-cam.eye.z / d.z);
    return vec3(eval_texture(tex, 0.5f * (vec2(p.x, p.y) + vec2(1.0f))));
  });
  const RenderResult& r = check.result;
  EXPECT_EQ(r.stats.nonfinite, 0u);
  EXPECT_EQ(check.rejected, 0) << "of " << check.checked << " pixel channels; worst |diff| / tolerance " << check.worst;
  // Power: the constant Kd (0.5) would be far off, and so would an unflipped v.
  const vec3 corner = r.film.mean(0, 0);
  EXPECT_GT(glm::length(corner - 0.5f * env), 0.05f);
}

TEST(TexturesRender, MapStatementsAsRealFilesWriteThem) {
  TempDir dir;
  std::filesystem::create_directories(dir.path() / "Maps" / "sub dir");
  write_ppm((dir.path() / "Maps" / "sub dir" / "Wall.PPM").string(), 4, 4, test_texels());
  write_ppm((dir.path() / "plain.ppm").string(), 4, 4, test_texels());
  dir.write("quad.mtl",
            "newmtl tex\nKd 0.5 0.5 0.5\n"
            "map_Kd -s 2 2 1 -o 0.5 0 -clamp on \"maps\\sub dir\\wall.ppm\"\n"  // quotes, backslashes, case
            "newmtl shared\nmap_Kd plain.ppm\n"
            "newmtl shared2\nmap_Kd ./plain.ppm\n"
            "newmtl missing\nKd 0.25 0.5 0.75\nmap_Kd nowhere.png\n"
            "newmtl folder\nmap_Kd Maps\n"
            "newmtl corrupt\nmap_Kd broken.png\n"
            "newmtl escape\nmap_Kd ../../../../../../nonexistent/x.png\n");
  dir.write("broken.png", "\x89PNG\r\n\x1a\nnot an image");
  const std::string obj = std::string(kQuadObj) + "usemtl shared\nf 1/1 2/2 3/3\nusemtl shared2\nf 1/1 3/3 4/4\n"
                          "usemtl missing\nf 1/1 2/2 3/3\nusemtl folder\nf 1/1 2/2 3/3\n"
                          "usemtl corrupt\nf 1/1 2/2 3/3\nusemtl escape\nf 1/1 2/2 3/3\n";
  const Scene s = load_obj(dir.write("quad.obj", obj));
  const std::string mtl = (dir.path() / "quad.mtl").string();
  auto material = [&](const std::string& name) -> const Material& {
    for (const Material& m : s.materials)
      if (m.name == name) return m;
    throw std::runtime_error("no material " + name);
  };
  ASSERT_EQ(s.textures.size(), 2u) << "plain.ppm is loaded once for both materials";
  EXPECT_TRUE(material("tex").maps.kd.present());
  EXPECT_EQ(material("tex").maps.kd.scale, vec2(2.0f));
  EXPECT_EQ(material("tex").maps.kd.offset, vec2(0.5f, 0.0f));
  EXPECT_TRUE(s.textures[size_t(material("tex").maps.kd.texture)].clamp);
  EXPECT_EQ(material("shared").maps.kd.texture, material("shared2").maps.kd.texture);
  for (const char* name : {"missing", "folder", "corrupt", "escape"}) EXPECT_FALSE(material(name).maps.kd.present()) << name;
  EXPECT_EQ(material("missing").kd, vec3(0.25f, 0.5f, 0.75f)) << "keeps its constant colour";
  auto count = [&](const std::string& text) {
    int n = 0;
    for (const std::string& w : s.warnings) n += w.find(text) != std::string::npos;
    return n;
  };
  EXPECT_EQ(count(mtl + ":3: material 'tex': map_Kd 'maps/sub dir/wall.ppm' found as"), 1);
  EXPECT_EQ(count(mtl + ":10: material 'missing': map_Kd 'nowhere.png': no such file"), 1);
  EXPECT_EQ(count("material 'folder': map_Kd"), 1);
  EXPECT_EQ(count("is a folder"), 1);
  EXPECT_EQ(count("material 'corrupt': map_Kd"), 1);
  EXPECT_EQ(count("not a readable image"), 1);
  EXPECT_EQ(count("material 'escape': map_Kd"), 1);
}

// The bundled garden (assets/make_scenes.py) uses each feature it shows:
// three maps, smooth normals on the sphere, the fence's cut-out.
TEST(TexturesRender, BundledGardenUsesTexturesSmoothNormalsAndCutOuts) {
  const Scene s = load_obj(std::string(PATHVIEW_ASSETS_DIR) + "/textured-garden/textured-garden.obj");
  EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
  EXPECT_EQ(s.textures.size(), 3u);
  EXPECT_TRUE(s.has_shading_normals());
  EXPECT_TRUE(s.features.textured);
  EXPECT_TRUE(s.features.cut_outs);
  const auto scene = prepare_scene(Scene(s));
  const RenderResult r = render(scene, small_settings(16, 4, 1), frame_bounds(s.bounds, 40.0f, 1.0f));
  EXPECT_EQ(r.stats.nonfinite, 0u);
}

// The OBJ files Debian's assimp-testmodels ships (setup.sh installs them):
// written by other tools, with backslash texture paths.
TEST(TexturesRender, AssimpSpiderLoadsItsFiveTexturesAndRendersInColour) {
  const std::string spider = "/usr/share/assimp/models/OBJ/spider.obj";
  if (!std::filesystem::exists(spider)) GTEST_SKIP() << "assimp-testmodels is not installed (./setup.sh installs it)";
  const auto scene = prepare_scene(load_obj(spider));
  EXPECT_EQ(scene->scene.textures.size(), 5u);
  for (const std::string& w : scene->scene.warnings) EXPECT_EQ(w.find("map_Kd"), std::string::npos) << w;
  EXPECT_TRUE(scene->scene.has_shading_normals());
  RenderSettings s = small_settings(32, 8, 1);
  s.environment = vec3(1.0f);
  const CameraSpec cam = frame_bounds(scene->scene.bounds, 40.0f, 1.0f);
  const RenderResult r = render(scene, s, cam);
  EXPECT_EQ(r.stats.nonfinite, 0u);
  // Colour: some spider pixel is clearly not grey (the constant Kd are near-grey),
  // and so is the mean of all spider pixels (brown: red above blue).
  auto saturation = [](const vec3& v) {
    return double(max_component(v) - glm::min(v.x, glm::min(v.y, v.z))) / std::max(1e-3, double(max_component(v)));
  };
  double most_saturated = 0.0;
  dvec3 spider_sum(0.0);
  int spider_pixels = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      const vec3 v = r.film.mean(x, y);
      if (v == vec3(1.0f)) continue;  // background
      most_saturated = std::max(most_saturated, saturation(v));
      spider_sum += dvec3(v);
      ++spider_pixels;
    }
  EXPECT_GT(most_saturated, 0.3);
  ASSERT_GT(spider_pixels, 20);
  const vec3 spider_mean = vec3(spider_sum / double(spider_pixels));
  // Measured (32 x 32, 8 spp): with the maps, mean (0.347, 0.327, 0.308),
  // saturation 0.112, luminance 0.33; with the map_Kd lines removed, the
  // constant Kd give (0.817, 0.799, 0.790), saturation 0.033, luminance 0.80.
  EXPECT_GT(saturation(spider_mean), 0.07);
  EXPECT_LT(luminance(spider_mean), 0.55f);
}

TEST(TexturesRender, WusonLoadsAsWrittenByAnotherTool) {
  const std::string wuson = "/usr/share/assimp/models/OBJ/WusonOBJ.obj";
  if (!std::filesystem::exists(wuson)) GTEST_SKIP() << "assimp-testmodels is not installed (./setup.sh installs it)";
  const auto scene = prepare_scene(load_obj(wuson));
  EXPECT_GT(scene->scene.triangles.size(), 1000u);
  RenderSettings s = small_settings(16, 4, 1);
  s.environment = vec3(1.0f);
  const RenderResult r = render(scene, s, frame_bounds(scene->scene.bounds, 40.0f, 1.0f));
  EXPECT_EQ(r.stats.nonfinite, 0u);
}

}  // namespace
}  // namespace pv::test
