// The hostile texture corpus (tests/corpus/textures, made by make_corpus.py):
// a textured quad per file whose map_Kd is missing, corrupt, empty, huge, a
// folder, outside the model's folder, or written with backslashes, quotes or
// the wrong letter case. Each loads with the one warning that names the MTL
// file, line 3 and the path; the material keeps its constant Kd where the map
// cannot be used; the render is finite; the command line exits 0.
#include "accuracy_util.h"
#include "scene/camera.h"
#include "load/load_obj.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>

namespace pv::test {
namespace {

const std::string kFolder = std::string(PATHVIEW_TESTS_DIR) + "/corpus/textures";

struct Expected {
  bool loads_map;        // the map is used (else the material keeps Kd 0.25 0.5 0.75)
  std::string warning;   // the whole warning after "FILE.mtl:3: material 'm': map_Kd", "" = none
};

// The resolved paths the loader names (lexically normal, as it prints them).
std::string in_folder(const std::string& name) {
  return (std::filesystem::path(kFolder) / name).lexically_normal().string();
}

const std::map<std::string, Expected>& expected_outcomes() {
  static const std::map<std::string, Expected> kExpected = {
      {"missing-texture", {false, " 'does-not-exist.png': no such file; the material keeps its constant value"}},
      {"corrupt-png",
       {false, " '" + in_folder("corrupt.png") + "': cannot decode (unknown); the material keeps its constant value"}},
      {"zero-by-zero-png",
       {false, " '" + in_folder("zero-by-zero.png") +
                   "': image is 0x0 (at most 268435456 pixels); the material keeps its constant value"}},
      {"huge-header-png",
       {false, " '" + in_folder("huge-header.png") +
                   "': image is 65536x65536 (at most 268435456 pixels); the material keeps its constant value"}},
      {"texture-is-a-folder",
       {false, " '" + in_folder("folder.png") + "': is a folder, not an image; the material keeps its constant value"}},
      {"dotdot-escape-missing",
       {false, " '../../../../nowhere/x.png': no such file; the material keeps its constant value"}},
      // A path out of the model's folder is followed (real files write
      // "../textures/x.png"), and what it reaches is read as an image or refused.
      {"dotdot-escape-not-an-image",
       {false, " '/etc/passwd': not a readable image (unknown image type); the material keeps its constant value"}},
      {"backslash-quoted-name", {true, ""}},
      {"case-mismatch", {true, " 'Checker.PNG' found as '" + in_folder("checker.png") + "' (letter case differs)"}},
      {"no-file-name", {false, ": no file name; the material keeps its constant value"}},
  };
  return kExpected;
}

std::vector<std::string> corpus_cases() {
  std::vector<std::string> names;
  for (const auto& f : test::files_with_extension(kFolder, ".obj")) names.push_back(f.stem().string());
  return names;
}

TEST(TextureCorpus, EveryFileIsClassified) {
  const auto names = corpus_cases();
  EXPECT_EQ(names.size(), expected_outcomes().size());
  for (const std::string& n : names) EXPECT_TRUE(expected_outcomes().count(n)) << n << " has no expected outcome";
}

TEST(TextureCorpus, EachCaseIsOneWarningNamingTheMtlLineAndPath) {
  if (!std::filesystem::exists("/etc/passwd")) GTEST_SKIP() << "the '..' case reads /etc/passwd";
  for (const auto& [name, expected] : expected_outcomes()) {
    SCOPED_TRACE(name);
    const Scene s = load_obj(kFolder + "/" + name + ".obj");
    std::vector<std::string> map_warnings;
    for (const std::string& w : s.warnings)
      if (w.find("map_Kd") != std::string::npos) map_warnings.push_back(w);
    if (expected.warning.empty()) {
      EXPECT_TRUE(map_warnings.empty()) << map_warnings.front();
    } else {
      const std::string mtl = kFolder + "/" + name + ".mtl";
      EXPECT_EQ(map_warnings, std::vector<std::string>{mtl + ":3: material 'm': map_Kd" + expected.warning});
    }
    ASSERT_EQ(s.materials.size(), 1u);
    const Material& m = s.materials[0];
    EXPECT_EQ(m.maps.kd.present(), expected.loads_map);
    EXPECT_EQ(s.textures.size(), expected.loads_map ? 1u : 0u);
    EXPECT_EQ(m.kd, vec3(0.25f, 0.5f, 0.75f));
    if (expected.loads_map) {
      const Texture& t = s.textures[0];
      EXPECT_EQ(t.width, 4);
      EXPECT_EQ(t.height, 4);
    }
  }
}

// Options before a quoted name with a backslash: the scale is read and the
// file under "sub dir" is found.
TEST(TextureCorpus, BackslashQuotedNameKeepsItsOptions) {
  const Scene s = load_obj(kFolder + "/backslash-quoted-name.obj");
  ASSERT_EQ(s.textures.size(), 1u);
  EXPECT_EQ(s.materials[0].maps.kd.scale, vec2(2.0f));
  EXPECT_EQ(s.textures[0].path, in_folder("sub dir/checker tile.png"));
}

// Texture maps that load change the picture, those that fail leave the
// constant colour; either way every sample is finite.
TEST(TextureCorpus, EveryCaseRendersFinite) {
  const CameraSpec cam{vec3(0.0f, 0.0f, 1.5f), vec3(0.0f), vec3(0, 1, 0), 60.0f};
  RenderSettings settings = small_settings(8, 4, 1);
  settings.environment = vec3(1.0f);
  for (const auto& [name, expected] : expected_outcomes()) {
    SCOPED_TRACE(name);
    const auto scene = prepare_scene(load_obj(kFolder + "/" + name + ".obj"));
    const RenderResult r = render(scene, settings, cam);
    EXPECT_EQ(r.stats.nonfinite, 0u);
    // The quad fills the view: without its map, each pixel is exactly Kd * L.
    const vec3 kd(0.25f, 0.5f, 0.75f), centre = r.film.mean(4, 4), var = r.film.variance_of_mean(4, 4);
    for (int c = 0; c < 3; ++c) {
      const float diff = std::abs(centre[c] - kd[c]), tol = 5.0f * std::sqrt(var[c]) + 1e-3f;
      if (!expected.loads_map) {
        EXPECT_LE(diff, tol) << "channel " << c << ": " << centre[c];
      }
    }
    if (expected.loads_map) {
      EXPECT_GT(glm::length(centre - kd), 0.2f) << centre.x << " " << centre.y << " " << centre.z;
    }
  }
}

TEST(TextureCorpus, CommandLineExitsZeroAndPrintsTheWarning) {
  TempDir dir;
  const std::string out = (dir.path() / "x.exr").string();
  for (const auto& [name, expected] : expected_outcomes()) {
    const auto r = test::run_command("timeout 60 " + test::pathview_exe() + " render " + kFolder + "/" + name +
                                     ".obj --spp 1 --width 8 --height 8 --out " + out);
    EXPECT_EQ(r.status, 0) << name << "\n" << r.err;
    EXPECT_NE(r.err.find("0 non-finite samples"), std::string::npos) << name << "\n" << r.err;
    if (!expected.warning.empty()) {
      EXPECT_NE(r.err.find(name + ".mtl:3:"), std::string::npos) << name << "\n" << r.err;
    }
  }
}

}  // namespace
}  // namespace pv::test
