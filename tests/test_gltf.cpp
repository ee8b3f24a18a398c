// glTF 2.0 scenes: a file written here (a node tree with a mirrored node, the
// material fields, strips and fans, cameras, lying accessors) loads to the
// expected Scene or fails with the reason; BoxTextured renders its texture;
// every file of assimp's glTF2 test models loads and renders, or is refused
// with a message naming it.
#include "accuracy_util.h"
#include "load/load_gltf.h"
#include "load/open_scene.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>

namespace pv::test {
namespace {

namespace fs = std::filesystem;

std::string base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const uint32_t b0 = uint8_t(bytes[i]), b1 = i + 1 < bytes.size() ? uint8_t(bytes[i + 1]) : 0,
                   b2 = i + 2 < bytes.size() ? uint8_t(bytes[i + 2]) : 0;
    const uint32_t n = b0 << 16 | b1 << 8 | b2;
    out += k[n >> 18 & 63];
    out += k[n >> 12 & 63];
    out += i + 1 < bytes.size() ? k[n >> 6 & 63] : '=';
    out += i + 2 < bytes.size() ? k[n & 63] : '=';
  }
  return out;
}

template <class T>
void put(std::string& buffer, std::initializer_list<T> values) {
  for (T v : values) buffer.append(reinterpret_cast<const char*>(&v), sizeof v);
}

// One triangle's data: positions (bytes 0-35), normals (36-71), uvs (72-95),
// unsigned short indices 0 1 2 (96-101, padded to 104).
std::string triangle_buffer(uint16_t last_index = 2) {
  std::string b;
  put<float>(b, {0, 0, 0, 1, 0, 0, 0, 1, 0});
  const float s = 1.0f / std::sqrt(2.0f);
  put<float>(b, {s, 0, s, s, 0, s, s, 0, s});
  put<float>(b, {0, 0, 1, 0, 0, 1});
  put<uint16_t>(b, {0, 1, last_index, 0});
  return b;
}

// The accessors and views over triangle_buffer, with `positions` elements
// claimed for POSITION.
std::string triangle_accessors(int positions = 3) {
  return R"("bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 96},
                            {"buffer": 0, "byteOffset": 96, "byteLength": 6}],
  "accessors": [
    {"bufferView": 0, "byteOffset": 0, "componentType": 5126, "count": )" + std::to_string(positions) + R"(, "type": "VEC3"},
    {"bufferView": 0, "byteOffset": 36, "componentType": 5126, "count": 3, "type": "VEC3"},
    {"bufferView": 0, "byteOffset": 72, "componentType": 5126, "count": 3, "type": "VEC2"},
    {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}])";
}

const char* kTrianglePrimitive = R"({"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3)";

// A glTF of the triangle under `nodes`, its buffer a data URI.
std::string node_tree_gltf(const std::string& nodes, const std::string& scenes = R"("scenes": [{"nodes": [0]}], "scene": 0,)",
                           const std::string& buffer = triangle_buffer(), int positions = 3) {
  return R"({"asset": {"version": "2.0"}, )" + scenes + R"(
  "nodes": )" + nodes + R"(,
  "meshes": [{"primitives": [)" + kTrianglePrimitive + R"(}]}],
  "buffers": [{"byteLength": )" + std::to_string(buffer.size()) +
         R"(, "uri": "data:application/octet-stream;base64,)" + base64(buffer) + R"("}],
  )" + triangle_accessors(positions) + "}";
}

// A root translated by (1, 2, 3) over a node mirrored in x (TRS) and a node
// translated by (0, 0, 5) and scaled by (2, 1, 1) (a matrix).
const char* kMirroredTree = R"([
  {"translation": [1, 2, 3], "children": [1, 2]},
  {"mesh": 0, "scale": [-1, 1, 1]},
  {"mesh": 0, "matrix": [2,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,5,1]}])";

void expect_near(const vec3& got, const vec3& want, const std::string& what) {
  EXPECT_LT(glm::length(got - want), 1e-5f) << what << ": got " << got.x << "," << got.y << "," << got.z << " want "
                                            << want.x << "," << want.y << "," << want.z;
}

std::string load_error(const std::string& path) {
  try {
    load_gltf(path);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

TEST(Gltf, NodeTreeWithAMirroredNodeGivesWorldPositionsAndNormals) {
  TempDir dir;
  const Scene scene = load_gltf(dir.write("tree.gltf", node_tree_gltf(kMirroredTree)));
  ASSERT_EQ(scene.triangles.size(), 2u);
  ASSERT_TRUE(scene.has_shading_normals());
  ASSERT_TRUE(scene.has_uvs());
  auto corner = [&](uint32_t t, int k) { return scene.positions[scene.triangles[t][k]]; };
  auto normal = [&](uint32_t t, int k) { return scene.shading_normals[scene.normal_corners[t][k]]; };
  // Mirrored: p -> (1 - x, 2 + y, 3 + z), wound the other way round (corners
  // 0, 2, 1), so the face still faces +z as the unmirrored triangle does.
  expect_near(corner(0, 0), vec3(1, 2, 3), "mirrored corner 0");
  expect_near(corner(0, 1), vec3(1, 3, 3), "mirrored corner 1");
  expect_near(corner(0, 2), vec3(0, 2, 3), "mirrored corner 2");
  expect_near(scene.normals[0], vec3(0, 0, 1), "mirrored geometric normal");
  // Normals by the inverse transpose: (1, 0, 1) -> (-1, 0, 1).
  expect_near(normal(0, 0), glm::normalize(vec3(-1, 0, 1)), "mirrored shading normal");
  // Scaled: p -> (1 + 2x, 2 + y, 8 + z); the normal (1, 0, 1) -> (0.5, 0, 1), not (2, 0, 1).
  expect_near(corner(1, 0), vec3(1, 2, 8), "scaled corner 0");
  expect_near(corner(1, 1), vec3(3, 2, 8), "scaled corner 1");
  expect_near(corner(1, 2), vec3(1, 3, 8), "scaled corner 2");
  expect_near(scene.normals[1], vec3(0, 0, 1), "scaled geometric normal");
  expect_near(normal(1, 2), glm::normalize(vec3(0.5f, 0, 1)), "scaled shading normal");
  // glTF's v runs down the image, the renderer's up.
  EXPECT_EQ(scene.uvs[scene.uv_corners[1][0]], vec2(0, 1));
  EXPECT_EQ(scene.uvs[scene.uv_corners[1][2]], vec2(0, 0));
  EXPECT_FALSE(scene.camera);
}

TEST(Gltf, StripsAndFansAreTriangulatedAndPointsSkippedWithOneWarning) {
  TempDir dir;
  std::string b;
  put<float>(b, {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0});
  const std::string gltf = R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}],
    "nodes": [{"mesh": 0}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 5}, {"attributes": {"POSITION": 0}, "mode": 6},
                               {"attributes": {"POSITION": 0}, "mode": 0}, {"attributes": {"POSITION": 0}, "mode": 1}]}],
    "buffers": [{"byteLength": 48, "uri": "data:application/octet-stream;base64,)" + base64(b) + R"("}],
    "bufferViews": [{"buffer": 0, "byteLength": 48}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"}]})";
  const Scene scene = load_gltf(dir.write("modes.gltf", gltf));
  // Strip 0 1 2 3: (0 1 2), (2 1 3); fan: (1 2 0), (2 3 0); vertices per primitive.
  ASSERT_EQ(scene.triangles.size(), 4u);
  EXPECT_EQ(scene.triangles[0], uvec3(0, 1, 2));
  EXPECT_EQ(scene.triangles[1], uvec3(2, 1, 3));
  EXPECT_EQ(scene.triangles[2], uvec3(5, 6, 4));
  EXPECT_EQ(scene.triangles[3], uvec3(6, 7, 4));
  size_t skipped = 0;
  for (const std::string& w : scene.warnings) skipped += w.find("skipped 2 primitives of points or lines") != std::string::npos;
  EXPECT_EQ(skipped, 1u);
}

TEST(Gltf, MaterialFieldsLandOnTheirParameters) {
  TempDir dir;
  std::vector<glm::u8vec3> texels(4, glm::u8vec3(10, 128, 250));
  write_ppm((dir.path() / "tex.ppm").string(), 2, 2, texels);
  const std::string buffer = triangle_buffer();
  std::ofstream((dir.path() / "tri.bin").string(), std::ios::binary) << buffer;
  std::string primitives;
  for (int m = 0; m < 5; ++m)
    primitives += std::string(m ? ", " : "") + kTrianglePrimitive + R"(, "material": )" + std::to_string(m) + "}";
  const std::string gltf = R"({"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}],
    "extensionsUsed": ["KHR_texture_transform", "KHR_materials_transmission", "KHR_materials_ior",
                       "KHR_materials_emissive_strength", "KHR_materials_sheen", "KHR_lights_punctual"],
    "nodes": [{"mesh": 0}],
    "meshes": [{"primitives": [)" + primitives + R"(]}],
    "images": [{"uri": "tex.ppm"}],
    "samplers": [{"wrapS": 33071, "wrapT": 33071}, {}],
    "textures": [{"source": 0, "sampler": 0}, {"source": 0, "sampler": 1}],
    "materials": [
      {"name": "pbr", "alphaMode": "MASK", "alphaCutoff": 0.3,
       "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.6, 0.4, 0.5], "metallicFactor": 0.25, "roughnessFactor": 0.6,
         "baseColorTexture": {"index": 0, "extensions": {"KHR_texture_transform": {"offset": [0.25, 0.5], "scale": [2, 3]}}},
         "metallicRoughnessTexture": {"index": 1}},
       "normalTexture": {"index": 1, "scale": 0.7}},
      {"name": "glass", "pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.8, 0.7, 1], "roughnessFactor": 0.5},
       "extensions": {"KHR_materials_transmission": {"transmissionFactor": 1}, "KHR_materials_ior": {"ior": 1.33}}},
      {"name": "lamp", "emissiveFactor": [1, 0.5, 0.25], "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 4}}},
      {"name": "veil", "alphaMode": "BLEND", "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 0.4], "metallicFactor": 1}},
      {"name": "hole", "alphaMode": "MASK", "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 0.2]}}],
    "buffers": [{"byteLength": )" + std::to_string(buffer.size()) + R"(, "uri": "tri.bin"}],
    )" + triangle_accessors() + "}";
  const std::string path = dir.write("materials.gltf", gltf);
  const Scene scene = load_gltf(path);
  ASSERT_EQ(scene.materials.size(), 5u);

  const Material& pbr = scene.materials[0];
  EXPECT_EQ(pbr.name, "pbr");
  EXPECT_EQ(pbr.kind, MaterialKind::plastic);
  ASSERT_TRUE(pbr.pbr);
  EXPECT_EQ(pbr.pbr->base, vec3(0.8f, 0.6f, 0.4f));
  EXPECT_FLOAT_EQ(pbr.pbr->roughness, 0.6f);
  EXPECT_FLOAT_EQ(pbr.pbr->metallic, 0.25f);
  EXPECT_FLOAT_EQ(pbr.alpha, 0.36f);  // roughness^2
  ASSERT_TRUE(pbr.maps.kd.present());
  EXPECT_EQ(pbr.maps.kd.factor, vec3(0.8f, 0.6f, 0.4f));
  EXPECT_EQ(pbr.maps.kd.scale, vec2(2, 3));
  EXPECT_EQ(pbr.maps.kd.offset, vec2(0.25f, 1.0f - 3.0f - 0.5f));  // v flipped: 1 - sv - ov
  EXPECT_TRUE(scene.textures[size_t(pbr.maps.kd.texture)].clamp);
  EXPECT_EQ(scene.textures[size_t(pbr.maps.kd.texture)].encoding, TextureEncoding::srgb8);
  ASSERT_TRUE(pbr.maps.roughness.present() && pbr.maps.metallic.present());
  EXPECT_EQ(pbr.maps.roughness.channel, 1);  // G
  EXPECT_EQ(pbr.maps.metallic.channel, 2);   // B
  EXPECT_FLOAT_EQ(pbr.maps.roughness.factor.x, 0.6f);
  EXPECT_FLOAT_EQ(pbr.maps.metallic.factor.x, 0.25f);
  const Texture& packed = scene.textures[size_t(pbr.maps.roughness.texture)];
  EXPECT_FALSE(packed.clamp);
  EXPECT_EQ(packed.encoding, TextureEncoding::linear8);
  EXPECT_FLOAT_EQ(texel(packed, 0, 0)[pbr.maps.roughness.channel], 128.0f / 255.0f);
  ASSERT_TRUE(pbr.maps.normal.present());
  EXPECT_EQ(scene.textures[size_t(pbr.maps.normal.texture)].encoding, TextureEncoding::snorm8);
  EXPECT_FLOAT_EQ(pbr.maps.normal.bump, 0.7f);
  EXPECT_FLOAT_EQ(pbr.coverage, 0.5f);
  EXPECT_FLOAT_EQ(pbr.alpha_cutoff, 0.3f);
  EXPECT_FALSE(pbr.maps.alpha.present());  // the image has no alpha channel
  EXPECT_EQ(coverage_at(scene, 0, 0.2f, 0.2f), 1.0f);  // 0.5 >= 0.3

  const Material& glass = scene.materials[1];
  EXPECT_EQ(glass.kind, MaterialKind::dielectric);
  EXPECT_FLOAT_EQ(glass.eta, 1.33f);
  EXPECT_FLOAT_EQ(glass.alpha, 0.25f);
  EXPECT_EQ(glass.tint, vec3(0.9f, 0.8f, 0.7f));

  const Material& lamp = scene.materials[2];
  EXPECT_EQ(lamp.ke, vec3(4.0f, 2.0f, 1.0f));
  // glTF's default: metallic 1, roughness 1, white: a rough white conductor.
  EXPECT_EQ(lamp.kind, MaterialKind::conductor);
  EXPECT_EQ(lamp.ks, vec3(1.0f));

  const Material& veil = scene.materials[3];
  EXPECT_FLOAT_EQ(veil.coverage, 0.4f);
  EXPECT_EQ(veil.alpha_cutoff, 0.0f);
  EXPECT_FLOAT_EQ(coverage_at(scene, 3, 0.2f, 0.2f), 0.4f);
  EXPECT_EQ(coverage_at(scene, 4, 0.2f, 0.2f), 0.0f);  // MASK: 0.2 < the default cutoff 0.5

  auto warned = [&](const std::string& text) {
    return std::any_of(scene.warnings.begin(), scene.warnings.end(),
                       [&](const std::string& w) { return w.find(text) != std::string::npos; });
  };
  EXPECT_TRUE(warned(path + ": extension KHR_materials_sheen is not supported; ignored"));
  EXPECT_TRUE(warned("punctual lights are not supported yet"));
  EXPECT_FALSE(warned("KHR_texture_transform"));
}

TEST(Gltf, PerspectiveCamerasComeFromTheirNodes) {
  TempDir dir;
  const std::string nodes = R"([{"mesh": 0}, {"camera": 0, "translation": [0.25, 0.5, 10]}])";
  std::string gltf = node_tree_gltf(nodes, R"("scenes": [{"nodes": [0, 1]}],)");
  gltf.insert(gltf.rfind('}'), R"(, "cameras": [{"type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.1}}])");
  const std::string path = dir.write("camera.gltf", gltf);
  const Scene scene = load_gltf(path);
  ASSERT_EQ(scene.cameras.size(), 1u);
  ASSERT_TRUE(scene.camera);
  const CameraSpec& c = scene.cameras[0];
  expect_near(c.eye, vec3(0.25f, 0.5f, 10), "eye");
  expect_near(glm::normalize(c.target - c.eye), vec3(0, 0, -1), "view direction");
  expect_near(c.up, vec3(0, 1, 0), "up");
  EXPECT_NEAR(c.fov_y_deg, 0.5 * 180.0 / 3.14159265358979, 1e-4);
  SceneOptions o;
  o.scene_path = path;
  o.camera = 0;
  EXPECT_EQ(resolve_camera(o, scene).eye, c.eye);
  o.camera = 1;
  try {
    resolve_camera(o, scene);
    ADD_FAILURE() << "--camera 1 accepted";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": --camera 1: the scene has 1 camera");
  }
}

TEST(Gltf, LyingFilesAreRefusedWithTheReason) {
  TempDir dir;
  const std::string one_node = R"([{"mesh": 0}])";
  struct Case {
    std::string name, gltf, reason;
  };
  std::string no_bin = node_tree_gltf(one_node);
  no_bin.replace(no_bin.find("data:"), no_bin.find('"', no_bin.find("data:")) - no_bin.find("data:"), "missing.bin");
  std::string draco = node_tree_gltf(one_node);
  draco.insert(1, R"("extensionsRequired": ["KHR_draco_mesh_compression"], )");
  std::string bad_stride = node_tree_gltf(one_node);
  bad_stride.replace(bad_stride.find(R"("byteLength": 96)"), 16, R"("byteLength": 96, "byteStride": 4)");
  // A sparse accessor over POSITION: one substitution, its index read at
  // `index_at` of the index view (0 1 last), its value at `value_at` of view 0.
  auto sparse_gltf = [&](uint16_t last, int index_at, int value_at) {
    std::string s = node_tree_gltf(one_node, R"("scenes": [{"nodes": [0]}],)", triangle_buffer(last));
    s.replace(s.find(R"("count": 3, "type": "VEC3"})"), 27,
              R"("count": 3, "type": "VEC3", "sparse": {"count": 1, "indices": {"bufferView": 1, "componentType": 5123, "byteOffset": )" +
                  std::to_string(index_at) + R"(}, "values": {"bufferView": 0, "byteOffset": )" + std::to_string(value_at) + "}}}");
    return s;
  };
  const std::vector<Case> cases = {
      {"index.gltf", node_tree_gltf(one_node, R"("scenes": [{"nodes": [0]}],)", triangle_buffer(7)),
       "mesh 0 primitive 0: index 7 is out of range (the primitive has 3 vertices)"},
      {"count.gltf", node_tree_gltf(one_node, R"("scenes": [{"nodes": [0]}],)", triangle_buffer(), 9),
       "mesh 0 primitive 0 POSITION (accessor 0): 9 elements reach past the end of bufferView 0"},
      {"stride.gltf", bad_stride, "byteStride 4 is less than an element"},
      {"cycle.gltf", node_tree_gltf(R"([{"children": [1]}, {"mesh": 0, "children": [0]}])"), "node 0 is its own ancestor"},
      {"twice.gltf", node_tree_gltf(one_node, R"("scenes": [{"nodes": [0, 0]}],)"), "node 0 has more than one parent"},
      {"child.gltf", node_tree_gltf(R"([{"children": [4]}])"), "node 0 names node 4, which does not exist (the file has 1 nodes)"},
      {"noscene.gltf", node_tree_gltf(one_node, ""), "the file has no scene"},
      {"missing.gltf", no_bin, "missing.bin"},
      {"draco.gltf", draco, "requires KHR_draco_mesh_compression, which pathview does not read"},
      {"sparse.gltf", sparse_gltf(7, 4, 0), "sparse index 7 is out of range (3 elements)"},
      {"notjson.gltf", "{\"asset\": ", ""},
  };
  for (const Case& c : cases) {
    const std::string path = dir.write(c.name, c.gltf);
    const std::string error = load_error(path);
    EXPECT_EQ(error.rfind(path + ": ", 0), 0u) << c.name << ": " << error;
    EXPECT_NE(error.find(c.reason), std::string::npos) << c.name << ": " << error;
  }
  // With an index in range the value is substituted: position 0 becomes the
  // first normal's value, (s, 0, s).
  const Scene substituted = load_gltf(dir.write("sparse_ok.gltf", sparse_gltf(2, 0, 36)));
  expect_near(substituted.positions[substituted.triangles[0][0]], vec3(1, 0, 1) / std::sqrt(2.0f), "sparse value");
  expect_near(substituted.positions[substituted.triangles[0][1]], vec3(1, 0, 0), "dense value");
  // The commands exit with status 2 and the message.
  const std::string bad = (dir.path() / "index.gltf").string();
  const auto r = run_command(pathview_exe() + " render " + bad + " --out " + (dir.path() / "x.png").string());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find(bad + ": mesh 0 primitive 0: index 7 is out of range"), std::string::npos) << r.err;
}

const std::string kAssimpGltf = "/usr/share/assimp/models/glTF2";

TEST(Gltf, BoxTexturedRendersItsTexture) {
  const std::string box = kAssimpGltf + "/BoxTextured-glTF/BoxTextured.gltf";
  if (!fs::exists(box)) GTEST_SKIP() << "assimp-testmodels is not installed (./setup.sh installs it)";
  Scene loaded = load_gltf(box);
  ASSERT_EQ(loaded.textures.size(), 1u);
  ASSERT_EQ(loaded.materials.size(), 1u);
  ASSERT_TRUE(loaded.materials[0].maps.kd.present());
  // The base colour map on a Lambert surface: under constant light each
  // sample is albedo(uv) * L, so each pixel is the texture over its footprint.
  const TextureMap map = loaded.materials[0].maps.kd;
  loaded.materials[0] = make_lambert(vec3(0.5f));
  loaded.materials[0].maps.kd = map;
  const auto scene = prepare_scene(std::move(loaded));
  const Texture& tex = scene->scene.textures[0];
  // The box spans [-0.5, 0.5]^3; the +z face fills the view.
  const CameraSpec cam{vec3(0.1f, -0.05f, 1.5f), vec3(0.1f, -0.05f, 0.0f), vec3(0, 1, 0), 40.0f};
  vec3 lo(1e9f), hi(-1e9f);  // of the texels seen
  size_t misses = 0;
  const AlbedoRender check = render_albedo(scene, cam, 24, vec3(0.8f, 1.0f, 1.25f), 8, 0.03, 2e-3, [&](const vec3& d) {
    const auto hit = scene->embree->intersect(Ray{cam.eye, d});
    if (!hit) return vec3(++misses, 0, 0);
    const vec3 albedo(eval_texture(tex, map.transform(uv_at(scene->scene, hit->prim, hit->u, hit->v))));
    lo = glm::min(lo, albedo), hi = glm::max(hi, albedo);
    return albedo;
  });
  EXPECT_EQ(misses, 0u);
  EXPECT_EQ(check.result.stats.nonfinite, 0u);
  EXPECT_EQ(check.rejected, 0) << "of " << check.checked << " pixel channels; worst |diff| / tolerance " << check.worst;
  // The texture varies over the view (the logo on white), so a constant colour would fail.
  EXPECT_GT(max_component(hi - lo), 0.3f);
}

// Every glTF file under the folder, below it too.
std::vector<fs::path> gltf_files(const std::string& folder) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string ext = it->path().extension().string();
    if (ext == ".gltf" || ext == ".glb") files.push_back(it->path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(Gltf, AssimpCorpusLoadsAndRendersOrIsRefusedWithAReason) {
  if (!fs::exists(kAssimpGltf)) GTEST_SKIP() << "assimp-testmodels is not installed (./setup.sh installs it)";
  const std::vector<fs::path> files = gltf_files(kAssimpGltf);
  ASSERT_GE(files.size(), 40u);
  size_t loaded = 0, refused = 0;
  for (const fs::path& file : files) {
    const std::string path = file.string();
    std::shared_ptr<const PreparedScene> scene;
    try {
      scene = prepare_scene(load_gltf(path));
    } catch (const SceneError& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
      EXPECT_GT(message.size(), path.size() + 8) << message;  // a reason follows the name
      ++refused;
      continue;
    }
    ++loaded;
    RenderSettings s = small_settings(8, 1, 1);
    s.environment = vec3(1.0f);
    const RenderResult r = render(scene, s, frame_bounds(scene->scene.bounds, 40.0f, 1.0f));
    EXPECT_EQ(r.stats.nonfinite, 0u) << path;
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) EXPECT_TRUE(is_finite(r.film.mean(x, y))) << path << " pixel " << x << "," << y;
  }
  // As docs/gltf.md lists them.
  EXPECT_EQ(loaded, 28u);
  EXPECT_EQ(refused, 18u);
}

}  // namespace
}  // namespace pv::test
