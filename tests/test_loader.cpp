// Scene loading: the bundled Cornell box, and each kind of bad input giving a
// clear SceneError that names the file (and line where there is one).
#include "load/load_obj.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <set>
#include <stdexcept>

namespace pv {
namespace {

using test::TempDir;

const char* kTriangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

// Loads and expects a one-line SceneError that names the file at fault (the
// scene itself unless `culprit` says otherwise) and contains every fragment.
void expect_load_error(const std::string& path, std::initializer_list<std::string> fragments,
                       std::string culprit = "") {
  if (culprit.empty()) culprit = path;
  try {
    load_obj(path);
    FAIL() << "expected a SceneError for " << path;
  } catch (const SceneError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "message is not one line: " << msg;
    EXPECT_NE(msg.find(culprit), std::string::npos) << "message does not name the file: " << msg;
    for (const std::string& f : fragments) EXPECT_NE(msg.find(f), std::string::npos) << msg << " lacks " << f;
  }
}

TEST(Loader, CornellBoxGeometryMaterialsAndCamera) {
  const Scene s = load_obj(std::string(PATHVIEW_ASSETS_DIR) + "/cornell-box/cornell-box.obj");
  EXPECT_EQ(s.triangles.size(), 32u);  // 16 quads: 5 walls, the light, 2 x 5 block faces
  EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
  // Bounds are the measured extents.
  EXPECT_FLOAT_EQ(s.bounds.lo.x, 0.0f);
  EXPECT_FLOAT_EQ(s.bounds.hi.x, 556.0f);
  EXPECT_FLOAT_EQ(s.bounds.hi.y, 548.8f);
  EXPECT_FLOAT_EQ(s.bounds.hi.z, 559.2f);
  int emissive = 0;
  float light_area = 0.0f;
  for (uint32_t t = 0; t < s.triangles.size(); ++t) {
    const Material& m = s.material_of(t);
    if (m.emissive()) {
      ++emissive;
      light_area += s.areas[t];
      EXPECT_EQ(m.ke, vec3(17.0f, 12.0f, 4.0f));
      EXPECT_NEAR(s.normals[t].y, -1.0f, 1e-6f) << "light must face down";
    }
    if (m.name == "red") {
      EXPECT_EQ(m.kd, vec3(0.63f, 0.065f, 0.05f));
    }
    if (m.name == "green") {
      EXPECT_EQ(m.kd, vec3(0.14f, 0.45f, 0.091f));
    }
  }
  EXPECT_EQ(emissive, 2);
  EXPECT_NEAR(light_area, 130.0f * 105.0f, 0.01f);
  ASSERT_TRUE(s.camera.has_value());
  EXPECT_EQ(s.camera->eye, vec3(278.0f, 273.0f, -800.0f));
  EXPECT_NEAR(s.camera->fov_y_deg, 39.3077f, 1e-4f);
}

TEST(Loader, MissingFile) { expect_load_error("/nonexistent/scene.obj", {"no such file"}); }

TEST(Loader, Directory) {
  TempDir dir;
  expect_load_error(dir.path().string(), {"is a directory"});
}

TEST(Loader, UnreadableFile) {
  if (geteuid() == 0) GTEST_SKIP() << "root can read any file";
  TempDir dir;
  const std::string p = dir.write("locked.obj", kTriangle);
  std::filesystem::permissions(p, std::filesystem::perms::none);
  expect_load_error(p, {"cannot open"});
}

TEST(Loader, EmptyAndGarbageHaveNoTriangles) {
  TempDir dir;
  expect_load_error(dir.write("empty.obj", ""), {"no triangles"});
  expect_load_error(dir.write("points.obj", kTriangle), {"no triangles"});
  std::string garbage;
  for (int i = 0; i < 4096; ++i) garbage.push_back(char((i * 7919 + 13) % 251 + 1));
  expect_load_error(dir.write("garbage.obj", garbage), {"no triangles"});
}

TEST(Loader, NonFiniteVertexNamesTheLine) {
  TempDir dir;
  expect_load_error(dir.write("nan.obj", "v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n"), {":3:", "vertex 3", "non-finite"});
  expect_load_error(dir.write("inf.obj", "v 0 0 0\n\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n"), {":3:", "vertex 2"});
  expect_load_error(dir.write("big.obj", "v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n"), {":2:"});
}

// The pre-scan reads plain decimals without strtod: the range check still
// holds at its edge (18 digits before the point are within +-1e18, 19 are
// not), and every other spelling still goes through strtod.
TEST(Loader, CoordinateRangeIsCheckedForEverySpelling) {
  TempDir dir;
  const Scene edge = load_obj(dir.write("edge.obj", "v 0 0 0\nv -999999999999999999.9 0 0\nv 0 1. -.5\nf 1 2 3\n"));
  EXPECT_EQ(edge.positions[1].x, -1e18f);
  EXPECT_EQ(edge.positions[2], vec3(0.0f, 1.0f, -0.5f));
  expect_load_error(dir.write("digits.obj", "v 0 0 0\nv 0 0 0\nv 0 1999999999999999999 0\nf 1 2 3\n"),
                    {":3:", "vertex 3", "1999999999999999999", "beyond the supported range"});
  expect_load_error(dir.write("exp.obj", "v 0 0 0\nv 0 2e18 0\nv 0 1 0\nf 1 2 3\n"), {":2:", "2e18", "beyond"});
  expect_load_error(dir.write("hex.obj", "v 0 0 0\nv 0 0x1p62 0\nv 0 1 0\nf 1 2 3\n"), {":2:", "0x1p62", "beyond"});
  expect_load_error(dir.write("word.obj", "v 0 0 0\nv 0 1 0\nv 0 +INF 0\nf 1 2 3\n"), {":3:", "non-finite"});
}

TEST(Loader, OutOfRangeIndicesNameTheLine) {
  TempDir dir;
  expect_load_error(dir.write("high.obj", std::string(kTriangle) + "f 1 2 9\n"), {":4:", "vertex 9", "only 3"});
  expect_load_error(dir.write("neg.obj", std::string(kTriangle) + "f -1 -2 -4\n"), {":4:", "before the first"});
  expect_load_error(dir.write("zero.obj", std::string(kTriangle) + "f 0 1 2\n"), {":4:", "index 0"});
  expect_load_error(dir.write("huge.obj", std::string(kTriangle) + "f 1 2 99999999999999\n"), {":4:", "out of range"});
}

TEST(Loader, NegativeRelativeIndicesWork) {
  TempDir dir;
  const Scene s = load_obj(dir.write("rel.obj", std::string(kTriangle) + "f -3 -2 -1\n"));
  ASSERT_EQ(s.triangles.size(), 1u);
  EXPECT_EQ(s.triangles[0], uvec3(0, 1, 2));
}

TEST(Loader, DegenerateTrianglesAreDroppedWithACount) {
  TempDir dir;
  const Scene s = load_obj(dir.write("degen.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\nf 1 1 4\n"));
  EXPECT_EQ(s.triangles.size(), 1u);
  bool counted = false;
  for (const auto& w : s.warnings) counted |= w.find("dropped 2 degenerate") != std::string::npos;
  EXPECT_TRUE(counted);
  expect_load_error(dir.write("all-degen.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"), {"no triangles"});
}

TEST(Loader, NoMtlGivesDefaultGreyWithWarning) {
  TempDir dir;
  const Scene s = load_obj(dir.write("plain.obj", std::string(kTriangle) + "f 1 2 3\n"));
  ASSERT_EQ(s.triangles.size(), 1u);
  EXPECT_EQ(s.material_of(0).kd, vec3(0.5f));
  EXPECT_FALSE(s.material_of(0).emissive());
  ASSERT_FALSE(s.warnings.empty());
  EXPECT_NE(s.warnings.back().find("default grey"), std::string::npos);
}

TEST(Loader, MissingMtlFileIsAWarning) {
  TempDir dir;
  const Scene s = load_obj(dir.write("m.obj", "mtllib nowhere.mtl\n" + std::string(kTriangle) + "usemtl a\nf 1 2 3\n"));
  EXPECT_EQ(s.triangles.size(), 1u);
  bool mentioned = false;
  for (const auto& w : s.warnings) mentioned |= w.find("nowhere.mtl") != std::string::npos;
  EXPECT_TRUE(mentioned);
}

TEST(Loader, UnsupportedMtlFeaturesWarnOncePerFeature) {
  TempDir dir;
  dir.write("m.mtl",
            "newmtl a\nKd 0.5 0.5 0.5\nKs 0.9 0.9 0.9\nmap_Kd tex.png\n"
            "newmtl b\nKd 2 -1 0.5\nKs 0.1 0.1 0.1\nKe -1 3 0\n");
  const Scene s = load_obj(dir.write("m.obj", "mtllib m.mtl\n" + std::string(kTriangle) +
                                                  "v 0 0 1\nusemtl a\nf 1 2 3\nusemtl b\nf 1 2 4\n"));
  int specular = 0, textures = 0, clamped = 0, negative = 0;
  for (const auto& w : s.warnings) {
    specular += w.find("Ks") != std::string::npos;
    textures += w.find("map_Kd 'tex.png': no such file") != std::string::npos;
    clamped += w.find("clamped") != std::string::npos;
    negative += w.find("is negative") != std::string::npos;
  }
  EXPECT_EQ(specular, 0) << "Ks with illum absent is a plastic coat, not a warning";
  EXPECT_EQ(textures, 1) << "a missing texture is one warning";
  EXPECT_EQ(clamped, 1);   // Kd above 1
  EXPECT_EQ(negative, 2);  // one per line: Kd -1, Ke -1
  const std::string mtl = (dir.path() / "m.mtl").string();
  EXPECT_NE(std::find(s.warnings.begin(), s.warnings.end(), mtl + ":6: Kd: -1 is negative; read as 1 0 0.5"),
            s.warnings.end());
  EXPECT_NE(std::find(s.warnings.begin(), s.warnings.end(), mtl + ":8: Ke: -1 is negative; read as 0 3 0"),
            s.warnings.end());
  for (uint32_t t = 0; t < s.triangles.size(); ++t) {
    EXPECT_EQ(s.material_of(t).kind, MaterialKind::plastic);
    if (s.material_of(t).name == "b") {
      EXPECT_EQ(s.material_of(t).kd, vec3(1.0f, 0.0f, 0.5f));
      EXPECT_EQ(s.material_of(t).ke, vec3(0.0f, 3.0f, 0.0f));
    }
  }
}

// The warnings that name a given MTL file, in order.
std::vector<std::string> warnings_about(const Scene& s, const std::string& mtl) {
  std::vector<std::string> out;
  for (const auto& w : s.warnings)
    if (w.rfind(mtl + ":", 0) == 0) out.push_back(w);
  return out;
}

const Material& material_named(const Scene& s, const std::string& name) {
  for (const Material& m : s.materials)
    if (m.name == name) return m;
  throw std::runtime_error("no material " + name);
}

TEST(Loader, MtlUnreadableColoursWarnWithTheLine) {
  TempDir dir;
  const std::string mtl = dir.write("m.mtl",
                                    "newmtl a\nKd red 0.5 0.5\nKe nan 2 2\n"
                                    "newmtl b\nKd 0.5 0.25\nKe 1e999 1 -3\n");
  const Scene s = load_obj(dir.write("m.obj", "mtllib m.mtl\n" + std::string(kTriangle) +
                                                  "v 0 0 1\nusemtl a\nf 1 2 3\nusemtl b\nf 1 2 4\n"));
  const std::vector<std::string> expected = {
      mtl + ":2: Kd: 'red' is not a number; read as 0 0.5 0.5",
      mtl + ":3: Ke: 'nan' is not a finite number; read as 0 2 2",
      mtl + ":5: Kd: expected 3 numbers (r g b) or 1 (grey), got 2; read as 0.5 0.25 0",
      mtl + ":6: Ke: 1e999 is beyond the float range; -3 is negative; read as 0 1 0",
  };
  EXPECT_EQ(warnings_about(s, mtl), expected);
  EXPECT_EQ(material_named(s, "a").kd, vec3(0.0f, 0.5f, 0.5f));
  EXPECT_EQ(material_named(s, "a").ke, vec3(0.0f, 2.0f, 2.0f));
  EXPECT_EQ(material_named(s, "b").kd, vec3(0.5f, 0.25f, 0.0f));
  EXPECT_EQ(material_named(s, "b").ke, vec3(0.0f, 1.0f, 0.0f));  // the infinity never reaches the scene
}

TEST(Loader, MtlCleanColoursGiveNoWarnings) {
  TempDir dir;
  dir.write("m.mtl", "newmtl a\r\nKd 0.25 .5 1.\r\nKe +1e1 2E-1 0\r\n# Kd red\r\n\tKe  0.5e+1\t1 2 \r\n");
  const Scene s = load_obj(dir.write("m.obj", "mtllib m.mtl\n" + std::string(kTriangle) + "usemtl a\nf 1 2 3\n"));
  EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
  EXPECT_EQ(material_named(s, "a").kd, vec3(0.25f, 0.5f, 1.0f));
  EXPECT_EQ(material_named(s, "a").ke, vec3(5.0f, 1.0f, 2.0f));
}

// The MTL format: a colour given as one number is grey (g = b = r), which
// tinyobjloader alone reads as (r, 0, 0). With any line ending, and without
// shifting the line numbers of later warnings.
TEST(Loader, MtlSingleNumberColourIsGrey) {
  TempDir dir;
  const std::string mtl = dir.write("m.mtl", "newmtl a\r\nKd 0.5\r\n\tKe  2 \rnewmtl b\nKd .25\nKe 1 red 1\n");
  const Scene s = load_obj(dir.write("m.obj", "mtllib m.mtl\n" + std::string(kTriangle) +
                                                  "v 0 0 1\nusemtl a\nf 1 2 3\nusemtl b\nf 1 2 4\n"));
  EXPECT_EQ(material_named(s, "a").kd, vec3(0.5f));
  EXPECT_EQ(material_named(s, "a").ke, vec3(2.0f));
  EXPECT_EQ(material_named(s, "b").kd, vec3(0.25f));
  const std::vector<std::string> expected = {mtl + ":6: Ke: 'red' is not a number; read as 1 0 1"};
  EXPECT_EQ(warnings_about(s, mtl), expected);
}

// `mtllib` naming a folder (or nothing, which names the search folder) must
// not reach the reader as a file to open: reading a folder throws an I/O
// exception. It is a material file that is not found: a warning, grey default.
TEST(Loader, MtllibNamingAFolderIsNotFound) {
  TempDir dir;
  std::filesystem::create_directory(dir.path() / "sub");
  for (const std::string name : {"sub", "", "."}) {
    SCOPED_TRACE("mtllib '" + name + "'");
    const Scene s = load_obj(dir.write("m.obj", "mtllib " + name + "\n" + std::string(kTriangle) + "f 1 2 3\n"));
    ASSERT_EQ(s.materials.size(), 1u);
    EXPECT_EQ(s.materials[0].kd, vec3(0.5f));
    bool not_found = false;
    for (const std::string& w : s.warnings) not_found |= w.find("not found") != std::string::npos;
    EXPECT_TRUE(not_found);
  }
}

TEST(Loader, MtlWarningsAreCappedPerFile) {
  TempDir dir;
  std::string bad;
  for (int i = 0; i < 25; ++i) bad += "Ke x 0 0\n";
  const std::string a = dir.write("a.mtl", "newmtl a\n" + bad);
  const std::string b = dir.write("b.mtl", "newmtl b\n" + bad + bad);
  const Scene s = load_obj(dir.write("m.obj", "mtllib a.mtl\nmtllib b.mtl\n" + std::string(kTriangle) + "f 1 2 3\n"));
  const auto wa = warnings_about(s, a), wb = warnings_about(s, b);
  ASSERT_EQ(wa.size(), 21u);
  EXPECT_EQ(wa[0], a + ":2: Ke: 'x' is not a number; read as 0 0 0");
  EXPECT_EQ(wa[19], a + ":21: Ke: 'x' is not a number; read as 0 0 0");
  EXPECT_EQ(wa[20], a + ": 5 more bad Kd/Ke lines not listed");
  ASSERT_EQ(wb.size(), 21u);
  EXPECT_EQ(wb[20], b + ": 30 more bad Kd/Ke lines not listed");
}

// The fuzzer's entry: OBJ text in memory, MTL files looked up in mtl_dir.
TEST(Loader, LoadObjTextWithoutMtlOnDisk) {
  TempDir dir;
  const std::string text = "mtllib gone.mtl\n" + std::string(kTriangle) + "usemtl a\nf 1 2 3\n";
  const std::string empty_dir = dir.path().string() + "/";
  const Scene s = load_obj_text(text, "mem.obj", empty_dir);
  ASSERT_EQ(s.triangles.size(), 1u);
  EXPECT_EQ(s.material_of(0).kd, vec3(0.5f));
  std::vector<std::string> about_gone;
  for (const auto& w : s.warnings)
    if (w.find("gone.mtl") != std::string::npos) about_gone.push_back(w);
  const std::vector<std::string> expected = {"mem.obj: Material file [ gone.mtl ] not found in a path : " + empty_dir};
  EXPECT_EQ(about_gone, expected) << "one warning for a missing MTL file";
  EXPECT_EQ(load_obj_text(text, "mem.obj", "").triangles.size(), 1u);
  EXPECT_EQ(load_obj_text(std::string(kTriangle) + "f 1 2 3\n", "mem.obj", "").triangles.size(), 1u);
}

// mtl_dir may list folders separated by ':', tried in order as tinyobjloader does.
TEST(Loader, MtlIsCheckedInTheFolderItIsFoundIn) {
  TempDir dir;
  const std::string mtl = dir.write("m.mtl", "newmtl a\nKd 0.5 red 0.5\n");
  const std::string text = "mtllib m.mtl\n" + std::string(kTriangle) + "usemtl a\nf 1 2 3\n";
  const Scene s = load_obj_text(text, "mem.obj", "/nonexistent-folder:" + dir.path().string());
  const std::vector<std::string> expected = {mtl + ":2: Kd: 'red' is not a number; read as 0.5 0 0.5"};
  EXPECT_EQ(warnings_about(s, mtl), expected);
  EXPECT_EQ(material_named(s, "a").kd, vec3(0.5f, 0.0f, 0.5f));
}

// `mtllib /abs/path.mtl` is used as given (tinyobjloader would look for it in
// the OBJ's folder); a relative name stays relative to the OBJ.
TEST(Loader, AbsoluteMtllibIsUsedAsGiven) {
  TempDir obj_dir, mtl_dir;
  const std::string mtl = mtl_dir.write("lamp.mtl", "newmtl light\nKd 0 0 0\nKe 5 4 3\nnewmtl red\nKd 0.6 0.1 0.1\n");
  obj_dir.write("lamp.mtl", "newmtl light\nKd 0 1 0\n");  // the OBJ folder's namesake must not be read
  const std::string triangles = std::string(kTriangle) + "v 0 0 1\nusemtl light\nf 1 2 3\nusemtl red\nf 1 2 4\n";
  const Scene s = load_obj(obj_dir.write("abs.obj", "mtllib " + mtl + "\n" + triangles));
  ASSERT_EQ(s.triangles.size(), 2u);
  EXPECT_EQ(s.material_of(0).ke, vec3(5.0f, 4.0f, 3.0f));
  EXPECT_TRUE(s.material_of(0).emissive());
  EXPECT_EQ(s.material_of(1).kd, vec3(0.6f, 0.1f, 0.1f));
  for (const std::string& w : s.warnings) EXPECT_EQ(w.find("not found"), std::string::npos) << w;

  const Scene relative = load_obj(obj_dir.write("rel.obj", "mtllib lamp.mtl\n" + triangles));
  EXPECT_EQ(relative.material_of(0).kd, vec3(0.0f, 1.0f, 0.0f)) << "a relative name is looked up beside the OBJ";
  EXPECT_FALSE(relative.material_of(0).emissive());
}

TEST(Loader, Utf16IsRejectedAndCrlfWorks) {
  TempDir dir;
  expect_load_error(dir.write("u16.obj", std::string("\xFF\xFE v\0 \0", 8)), {"UTF-16"});
  const Scene s = load_obj(dir.write("crlf.obj", "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 3"));
  EXPECT_EQ(s.triangles.size(), 1u);
}

TEST(Loader, CameraSidecar) {
  TempDir dir;
  const std::string obj = dir.write("s.obj", std::string(kTriangle) + "f 1 2 3\n");
  dir.write("s.camera.json", R"({"eye":[0,0,5],"target":[0,0,0],"up":[0,1,0],"fov":30})");
  const Scene s = load_obj(obj);
  ASSERT_TRUE(s.camera);
  EXPECT_EQ(s.camera->eye, vec3(0, 0, 5));
  EXPECT_EQ(s.camera->fov_y_deg, 30.0f);
  dir.write("s.camera.json", R"({"eye":[0,0,5],"target":[0,0,5],"fov":30})");
  const std::string json = (dir.path() / "s.camera.json").string();
  expect_load_error(obj, {"coincide"}, json);
  dir.write("s.camera.json", "{not json");
  expect_load_error(obj, {"bad camera file"}, json);
}

TEST(Scene, MakeSceneValidates) {
  std::vector<vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_THROW(make_scene(p, {{0, 1, 3}}, {0}, {Material{}}), SceneError);
  EXPECT_THROW(make_scene({{0, 0, 0}, {1, 0, 0}, {0, NAN, 0}}, {{0, 1, 2}}, {0}, {Material{}}), SceneError);
  const Scene s = make_scene(p, {{0, 1, 2}}, {0}, {Material{}});
  EXPECT_FLOAT_EQ(s.areas[0], 0.5f);
  EXPECT_EQ(s.normals[0], vec3(0, 0, 1));
}

// A load's outcome, to compare two ways of parsing: the scene or the error.
struct Loaded {
  std::optional<Scene> scene;
  std::string error;
  LoadTimes times;
};
Loaded load_text(const std::string& text, const std::string& path, const std::string& mtl_dir,
                 const ObjChunking& chunking) {
  Loaded out;
  try {
    out.scene = load_obj_text(text, path, mtl_dir, chunking, &out.times);
  } catch (const SceneError& e) {
    out.error = e.what();
  }
  return out;
}

// Every array, warning and material the two scenes hold are the same.
void expect_same_scene(const Scene& x, const Scene& y) {
  EXPECT_EQ(x.positions, y.positions);
  EXPECT_EQ(x.triangles, y.triangles);
  EXPECT_EQ(x.material_ids, y.material_ids);
  EXPECT_EQ(x.normals, y.normals);
  EXPECT_EQ(x.areas, y.areas);
  EXPECT_EQ(x.error_bounds, y.error_bounds);
  EXPECT_EQ(x.bounds.lo, y.bounds.lo);
  EXPECT_EQ(x.bounds.hi, y.bounds.hi);
  EXPECT_EQ(x.shading_normals, y.shading_normals);
  EXPECT_EQ(x.normal_corners, y.normal_corners);
  EXPECT_EQ(x.uvs, y.uvs);
  EXPECT_EQ(x.uv_corners, y.uv_corners);
  EXPECT_EQ(x.textures.size(), y.textures.size());
  EXPECT_EQ(x.warnings, y.warnings);
  ASSERT_EQ(x.materials.size(), y.materials.size());
  for (size_t i = 0; i < x.materials.size(); ++i) {
    EXPECT_EQ(x.materials[i].name, y.materials[i].name);
    EXPECT_EQ(x.materials[i].kind, y.materials[i].kind);
    EXPECT_EQ(x.materials[i].kd, y.materials[i].kd);
  }
}

void expect_same_load(const Loaded& a, const Loaded& b) {
  ASSERT_EQ(a.error, b.error);
  ASSERT_EQ(a.scene.has_value(), b.scene.has_value());
  if (a.scene) expect_same_scene(*a.scene, *b.scene);
}

// The text parsed in chunks (concurrently) gives the scene one parse of the
// whole gives: same triangles in the same order, same corners, materials and
// warnings, for any cut; chunks that cannot stand alone (a relative index, a
// quad) make the loader parse the whole text at once.
TEST(Loader, ChunkedParseMatchesWholeParse) {
  TempDir dir;
  dir.write("m.mtl", "newmtl red\nKd 0.8 0.1 0.1\nnewmtl blue\nKd 0.1 0.1 0.8\n");
  std::string head = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvn 0 0 1\nvt 0 0\nvt 1 0\nvt 0 1\n"
                     "usemtl red\nf 1/1/1 2/2/1 4/3/1 3/1/1\nfoo bar\nusemtl blue\n";
  std::string tail;
  for (int i = 0; i < 300; ++i) {
    const int b = 5 + 3 * i;
    tail += "v " + std::to_string(i) + " 0 1\nv " + std::to_string(i + 1) + " 0 1\nv " + std::to_string(i) + " 1 1\n";
    tail += i % 3 ? "f " + std::to_string(b) + " " + std::to_string(b + 1) + " " + std::to_string(b + 2) + "\n"
                  : "f " + std::to_string(b) + "/1 " + std::to_string(b + 1) + "/2/1 " + std::to_string(b + 2) + "/3\n";
    if (i % 50 == 0) tail += "g part" + std::to_string(i) + "\nbar 1\n";
  }
  for (const std::string& extra : {std::string(), std::string("f -1 -2 -3\n"), std::string("usemtl red\nf 1 2 3\n")}) {
    const std::string text = head + tail + extra;
    const Scene whole = load_obj_text(text, "mem.obj", dir.path().string(), ObjChunking{text.size() + 1});
    for (size_t bytes : {size_t(1), size_t(64), size_t(1000), size_t(4096)}) {
      LoadTimes times;
      const Scene cut = load_obj_text(text, "mem.obj", dir.path().string(), ObjChunking{bytes}, &times);
      SCOPED_TRACE("chunk bytes " + std::to_string(bytes) + ", chunks " + std::to_string(times.chunks));
      expect_same_scene(cut, whole);
      if (extra.empty()) {
        EXPECT_GT(times.chunks, 1u);  // the cut was used
      }
    }
    EXPECT_EQ(whole.triangles.size(), 302u + (extra.empty() ? 0u : 1u));
  }
}

// load_obj's cut: about 8 chunks, each 1 to 8 MiB, from the file size alone
// (never the thread count), so a 3 MB file is parsed on several cores.
TEST(Loader, FilesOfAFewMegabytesAreCutIntoSeveralChunks) {
  EXPECT_EQ(chunking_for(1000).chunk_bytes, size_t(1) << 20);
  EXPECT_EQ(chunking_for(size_t(24) << 20).chunk_bytes, size_t(3) << 20);
  EXPECT_EQ(chunking_for(size_t(1) << 30).chunk_bytes, size_t(8) << 20);
  TempDir dir;
  std::string text;
  for (int i = 0; text.size() < (size_t(3) << 20); ++i)
    text += "v " + std::to_string(i) + " 0 0\nv " + std::to_string(i) + " 1 0\nv " + std::to_string(i) + " 0 1\nf " +
            std::to_string(3 * i + 1) + " " + std::to_string(3 * i + 2) + " " + std::to_string(3 * i + 3) + "\n";
  LoadTimes times;
  const Scene s = load_obj(dir.write("three-mb.obj", text), &times);
  EXPECT_EQ(times.chunks, 3u);
  EXPECT_EQ(s.triangles.size(), s.positions.size() / 3);
}

// tinyobjloader's callback API, where the loader uses it, gives the scene
// LoadObj gives (same arrays, warnings and errors), whole or in chunks, for
// every bundled scene, every corpus file and texts that are plain but for
// one line each.
TEST(Loader, CallbackParseMatchesLoadObj) {
  std::vector<std::filesystem::path> files;
  for (const char* folder : {"/cornell-box", "/env-spheres", "/cornell-caustics", "/veach-mis", "/textured-garden"})
    for (const auto& f : test::files_with_extension(std::string(PATHVIEW_ASSETS_DIR) + folder, ".obj")) files.push_back(f);
  for (const char* folder : {"/corpus", "/corpus/textures"})
    for (const auto& f : test::files_with_extension(std::string(PATHVIEW_TESTS_DIR) + folder, ".obj")) files.push_back(f);
  ASSERT_GT(files.size(), 40u);
  size_t callback_loads = 0;
  for (const auto& file : files) {
    SCOPED_TRACE(file.string());
    const std::string text = test::slurp(file);
    const std::string dir = file.parent_path().string();
    const Loaded whole = load_text(text, file.string(), dir, ObjChunking{text.size() + 1, false});
    for (size_t bytes : {text.size() + 1, size_t(64)}) {
      const Loaded loadobj = load_text(text, file.string(), dir, ObjChunking{bytes, false});
      const Loaded callback = load_text(text, file.string(), dir, ObjChunking{bytes, true});
      expect_same_load(whole, loadobj);
      expect_same_load(whole, callback);
      EXPECT_EQ(loadobj.times.callback_chunks, 0u);
      callback_loads += callback.times.callback_chunks > 0;
    }
  }
  EXPECT_GT(callback_loads, 5u);

  // A plain text of triangles with vt and vn, and lines that each make it
  // not plain (LoadObj then parses it: the same outcome either way).
  std::string plain = "o thing\ns 1\ng a b\nvn 0 0 1\nvt 0 0\nvt 1 0\nvt 0 1 0\n";
  for (int i = 0; i < 200; ++i) {
    const std::string b = std::to_string(3 * i + 1), c = std::to_string(3 * i + 2), d = std::to_string(3 * i + 3);
    plain += "v " + std::to_string(i) + " 0 1\nv " + std::to_string(i + 1) + " 0 1 0.5\n\tv " + std::to_string(i) +
             " 1 1 1 0 0\n";
    plain += i % 4 == 0   ? "f " + b + " " + c + " " + d + "\n"
             : i % 4 == 1 ? "f " + b + "/1 " + c + "/2/1\t" + d + "/3  \n"
             : i % 4 == 2 ? "f " + b + "//1 " + c + "//1 " + d + "//1\r\n"
                          : " f 0" + b + "/1 " + c + " " + d + "/3/1\n";
    if (i % 50 == 0) plain += "g part" + std::to_string(i) + "\n# comment\nvp 1 2\n";
  }
  for (const std::string odd : {"", "g \n", "f 1/0/1 2/1/1 3/1/1\n", "f 1 2 3 # comment\n", "l 1 2\n", "l 0 1\n",
                                 "p 1\n", "vw 0 0 1\n", "f 1//9 2//9 3//9\n", "f 1/9 2/9 3/9\n", "f 1 2 3 4\n",
                                 "f 1 2\n", "f -1 -2 -3\n", "f 1/ 2/ 3/\n", "f 1 2 9999\n", "v\nf 1 2 3\n",
                                 "usemtl x\n", "usemtl\n", "usemtlx y\n", "usemtl x y\n", "mtllib x.mtl\n",
                                 "f 1 2 3\r", "f 1 2 \v3\n"}) {
    for (const std::string& text : {plain + odd, odd + plain, plain.substr(0, plain.size() / 2) + odd + plain}) {
      SCOPED_TRACE("odd line '" + odd + "' at " + std::to_string(text.find(odd)));
      const Loaded whole = load_text(text, "mem.obj", "", ObjChunking{text.size() + 1, false});
      for (size_t bytes : {text.size() + 1, size_t(64), size_t(1000)}) {
        const Loaded loadobj = load_text(text, "mem.obj", "", ObjChunking{bytes, false});
        const Loaded callback = load_text(text, "mem.obj", "", ObjChunking{bytes, true});
        expect_same_load(whole, loadobj);
        expect_same_load(whole, callback);
        if (odd.empty()) {
          EXPECT_EQ(callback.times.callback_chunks, callback.times.chunks);
        }
      }
    }
  }
}

// OBJ text with materials (usemtl all through it, mtllib at its top) is
// parsed in chunks, concurrently, through the callback API: each chunk past
// the first starts with the material of the last usemtl before it. The
// scene is the one LoadObj gives for the whole text at once (arrays,
// per-triangle materials, warnings), for cuts from 1 byte to 4 KiB, for every
// bundled scene and corpus file with materials, and for texts with the odd
// material statements (unknown names, usemtl before mtllib, a missing MTL
// file, a material defined twice, mtllib after usemtl).
TEST(Loader, MaterialChunksMatchOneLoadObjParse) {
  const auto expect_as_loadobj = [](const std::string& text, const std::string& path, const std::string& dir,
                                    std::initializer_list<size_t> cuts) {
    const Loaded whole = load_text(text, path, dir, ObjChunking{text.size() + 1, false});
    size_t most_chunks = 0;
    for (bool callback_api : {false, true})
      for (size_t bytes : cuts) {
        SCOPED_TRACE("chunk bytes " + std::to_string(bytes) + (callback_api ? ", callback API" : ", LoadObj"));
        const Loaded cut = load_text(text, path, dir, ObjChunking{bytes, callback_api});
        expect_same_load(whole, cut);
        if (callback_api) most_chunks = std::max(most_chunks, cut.times.chunks);
      }
    return std::pair{whole, most_chunks};
  };

  // The bundled scenes and the corpus: those with material statements.
  std::vector<std::filesystem::path> files;
  for (const char* folder : {"/cornell-box", "/env-spheres", "/cornell-caustics", "/veach-mis", "/textured-garden"})
    for (const auto& f : test::files_with_extension(std::string(PATHVIEW_ASSETS_DIR) + folder, ".obj")) files.push_back(f);
  for (const char* folder : {"/corpus", "/corpus/textures"})
    for (const auto& f : test::files_with_extension(std::string(PATHVIEW_TESTS_DIR) + folder, ".obj")) files.push_back(f);
  size_t with_materials = 0;
  for (const auto& file : files) {
    const std::string text = test::slurp(file);
    if (text.find("usemtl") == std::string::npos && text.find("mtllib") == std::string::npos) continue;
    SCOPED_TRACE(file.string());
    ++with_materials;
    // The larger scenes are quads, which keep the text whole; a few cuts suffice.
    const auto [whole, most_chunks] =
        text.size() > 100000
            ? expect_as_loadobj(text, file.string(), file.parent_path().string(), {4096})
            : expect_as_loadobj(text, file.string(), file.parent_path().string(), {64, 100, 1000, 4096});
    // The garden is triangles with five materials: it is cut and parsed in
    // chunks, the triangles keep their materials.
    if (file.filename() == "textured-garden.obj") {
      EXPECT_GT(most_chunks, 20u);
      ASSERT_TRUE(whole.scene);
      std::set<uint32_t> used(whole.scene->material_ids.begin(), whole.scene->material_ids.end());
      EXPECT_EQ(used.size(), 5u);
    }
  }
  EXPECT_GE(with_materials, 17u);

  // Generated: 300 triangles, a usemtl every 7 (red, blue, green in turn),
  // MTL files in a folder of their own.
  TempDir dir;
  dir.write("a.mtl", "newmtl red\nKd 0.8 0.1 0.1\nnewmtl blue\nKd 0.1 0.1 0.8\n");
  dir.write("b.mtl", "newmtl green\nKd 0.1 0.8 0.1\nnewmtl red\nKd 0.5 0.5 0.5\n");
  const std::vector<std::string> names = {"red", "blue", "green"};
  const auto body = [&](const std::string& every_7th) {
    std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\n";
    for (int i = 0; i < 300; ++i) {
      if (i % 7 == 0) text += every_7th.empty() ? "usemtl " + names[size_t(i / 7) % 3] + "\n" : every_7th;
      text += "v " + std::to_string(i) + " 0 1\nv " + std::to_string(i + 1) + " 0 1\nv " + std::to_string(i) + " 1 1\n";
      const std::string b = std::to_string(4 + 3 * i), c = std::to_string(5 + 3 * i), d = std::to_string(6 + 3 * i);
      text += i % 2 ? "f " + b + "/1/1 " + c + "/1/1 " + d + "/1/1\n" : "f " + b + " " + c + " " + d + "\n";
    }
    return text;
  };
  // (Of the names on one mtllib line tinyobjloader reads the first it finds.)
  const std::string clean = "mtllib a.mtl\nmtllib b.mtl\n" + body("");
  {
    const auto [whole, most_chunks] = expect_as_loadobj(clean, "mem.obj", dir.path().string(), {1, 64, 333, 1000, 4096});
    ASSERT_TRUE(whole.scene);
    ASSERT_EQ(whole.scene->triangles.size(), 300u);
    for (size_t i = 0; i < 300; ++i)
      ASSERT_EQ(whole.scene->materials[whole.scene->material_ids[i]].name, names[(i / 7) % 3]) << "triangle " << i;
    EXPECT_GT(most_chunks, 100u);
    // Every chunk goes through the callback API.
    const Loaded cut = load_text(clean, "mem.obj", dir.path().string(), ObjChunking{256, true});
    EXPECT_GT(cut.times.chunks, 20u);
    EXPECT_EQ(cut.times.callback_chunks, cut.times.chunks);
  }
  // Only a.mtl: "green" is unknown (a warning per usemtl, in file order).
  {
    const std::string text = "mtllib a.mtl\n" + body("");
    const auto [whole, most_chunks] = expect_as_loadobj(text, "mem.obj", dir.path().string(), {1, 64, 1000});
    ASSERT_TRUE(whole.scene);
    EXPECT_EQ(std::count_if(whole.scene->warnings.begin(), whole.scene->warnings.end(),
                            [](const std::string& w) { return w == "mem.obj: material [ 'green' ] not found in .mtl"; }),
              14);
    EXPECT_GT(most_chunks, 100u);
  }
  // Odd material statements, each somewhere in the text.
  for (const std::string odd : {"usemtl nothing\n", "usemtl\n", "usemtl \n", "usemtlred\n", "usemtl blue extra\n",
                                "usemtl\tgreen\n", "usemtl  red  \r\n", "mtllib a.mtl\n", "mtllib missing.mtl\n",
                                "mtllib b.mtl\n", "mtllib \n", "usemtl red\nmtllib b.mtl\n", "g \n"}) {
    const size_t middle = clean.find('\n', clean.size() / 2) + 1;
    for (const std::string& text : {odd + clean, clean + odd, clean.substr(0, middle) + odd + clean.substr(middle),
                                    odd + body(""), body(odd)}) {
      SCOPED_TRACE("odd line '" + odd + "' at " + std::to_string(text.find(odd)));
      expect_as_loadobj(text, "mem.obj", dir.path().string(), {64, 1000});
    }
  }
}

}  // namespace
}  // namespace pv
