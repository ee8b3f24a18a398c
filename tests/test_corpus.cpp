// The hostile-input corpus (tests/corpus): every file either loads, with at
// least one triangle, or fails with a one-line SceneError naming the file;
// through the command line, exit status 0 or 2 and never a crash or a hang.
// Each file's expected outcome is listed, so a new file must be classified.
#include "load/load_obj.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <map>

namespace pv {
namespace {

const std::string kCorpus = std::string(PATHVIEW_TESTS_DIR) + "/corpus";

// "" = loads; otherwise a fragment the error message must contain.
const std::map<std::string, std::string> kExpected = {
    {"all-degenerate.obj", "no triangles"},
    {"bad-vt-index.obj", ""},
    {"binary-garbage.obj", "no triangles"},
    {"concave-star-polygon.obj", ""},
    {"crlf-no-final-newline.obj", ""},
    {"degenerate-triangles.obj", ""},
    {"empty.obj", "no triangles"},
    {"face-0-vertices.obj", ""},
    {"face-1-vertex.obj", ""},
    {"face-2-vertices.obj", ""},
    {"huge-coordinate-1e38.obj", ":2: vertex 2 coordinate 1e38 is beyond the supported range"},
    {"huge-index.obj", ":4: face index 123456789012345678901234567890 is out of range"},
    {"index-out-of-range.obj", ":4: face references vertex 4"},
    {"index-zero.obj", ":4: face index 0 is invalid"},
    {"inf-coordinate.obj", ":2: vertex 2 has a non-finite coordinate"},
    {"int-max-index.obj", ":4: face references vertex 2147483647"},
    {"missing-mtl.obj", ""},
    {"missing-usemtl.obj", ""},
    {"mixed-vt-vn-indices.obj", ""},
    {"mtl-many-bad-lines.obj", ""},
    {"mtllib-empty-name.obj", ""},
    {"mtllib-names-a-folder.obj", ""},
    {"mtl-unparsable-values.obj", ""},
    {"nan-coordinate.obj", ":3: vertex 3 has a non-finite coordinate"},
    {"negative-out-of-range.obj", ":4: face index -7 points before the first vertex"},
    {"negative-relative-indices.obj", ""},
    {"nul-bytes.obj", "no triangles"},
    {"odd-mtl-values.obj", ""},
    {"only-comments.obj", "no triangles"},
    {"overflow-coordinate-1e39.obj", ":2: vertex 2 has a non-finite coordinate"},
    {"polygon-300-vertices.obj", ""},
    {"tabs-and-spaces.obj", ""},
    {"tiny-coordinates-1e-30.obj", "no triangles with non-zero area"},
    {"truncated-lines.obj", ""},
    {"unknown-statements.obj", ""},
    {"utf16.obj", "UTF-16"},
    {"utf8-names.obj", ""},
    {"very-long-face.obj", ""},
    {"very-long-line.obj", ""},
};

std::vector<std::string> corpus_files() {
  std::vector<std::string> names;
  for (const auto& f : test::files_with_extension(kCorpus, ".obj")) names.push_back(f.filename().string());
  return names;
}

TEST(Corpus, EveryFileIsClassified) {
  const auto names = corpus_files();
  EXPECT_EQ(names.size(), kExpected.size());
  for (const std::string& n : names) EXPECT_TRUE(kExpected.count(n)) << n << " has no expected outcome";
}

TEST(Corpus, LoadsOrFailsClearly) {
  for (const std::string& name : corpus_files()) {
    const auto it = kExpected.find(name);
    if (it == kExpected.end()) continue;
    const std::string path = kCorpus + "/" + name;
    try {
      const Scene s = load_obj(path);
      EXPECT_EQ(it->second, "") << name << " loaded but should fail with: " << it->second;
      EXPECT_GT(s.triangles.size(), 0u) << name;
      for (const vec3& p : s.positions) ASSERT_TRUE(is_finite(p)) << name;
      for (const Material& m : s.materials) {
        EXPECT_TRUE(is_finite(m.kd) && is_finite(m.ke)) << name;
        EXPECT_TRUE(glm::all(glm::greaterThanEqual(m.kd, vec3(0.0f))) && glm::all(glm::lessThanEqual(m.kd, vec3(1.0f))))
            << name;
        EXPECT_TRUE(glm::all(glm::greaterThanEqual(m.ke, vec3(0.0f)))) << name;
      }
    } catch (const SceneError& e) {
      const std::string msg = e.what();
      EXPECT_NE(it->second, "") << name << " should load but failed: " << msg;
      EXPECT_NE(msg.find(path + ":"), std::string::npos) << msg;
      EXPECT_NE(msg.find(it->second), std::string::npos) << msg << " lacks " << it->second;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
  }
}

TEST(Corpus, WarningsSayWhatWasIgnored) {
  auto has = [](const Scene& s, const std::string& fragment) {
    for (const auto& w : s.warnings)
      if (w.find(fragment) != std::string::npos) return true;
    return false;
  };
  const Scene u = load_obj(kCorpus + "/unknown-statements.obj");
  EXPECT_TRUE(has(u, "ignored 1 'frobnicate' statement"));
  EXPECT_TRUE(has(u, "ignored 1 'l' statement"));
  const Scene m = load_obj(kCorpus + "/odd-mtl-values.obj");
  const std::string mtl = kCorpus + "/odd-values.mtl";
  EXPECT_TRUE(has(m, "material 'negative': Kd above 1, clamped to 1"));
  EXPECT_TRUE(has(m, mtl + ":2: Kd: -0.5 is negative; read as 0 1 0.5"));
  EXPECT_TRUE(has(m, mtl + ":3: Ke: -1, -1, -1 are negative; read as 0 0 0"));
  EXPECT_TRUE(has(m, mtl + ":7: Ke: 'nan', 'nan', 'nan' are not finite numbers; read as 0 0 0"));
  EXPECT_TRUE(has(m, mtl + ":10: Kd: 'red', 'green', 'blue' are not numbers; read as 0 0 0"));
  EXPECT_TRUE(has(m, mtl + ":11: Ke: no values; the statement is ignored"));
  EXPECT_EQ(load_obj(kCorpus + "/polygon-300-vertices.obj").triangles.size(), 298u);
  EXPECT_EQ(load_obj(kCorpus + "/concave-star-polygon.obj").triangles.size(), 8u);
}

// Each bad Kd/Ke line is one warning naming the MTL file, the line and the
// statement, and the value the renderer uses; in order, then capped per file.
TEST(Corpus, MtlValueWarningsNameFileLineAndStatement) {
  auto mtl_warnings = [](const Scene& s, const std::string& mtl) {
    std::vector<std::string> out;
    for (const auto& w : s.warnings)
      if (w.rfind(mtl + ":", 0) == 0) out.push_back(w);
    return out;
  };
  const std::string mtl = kCorpus + "/mtl-unparsable-values.mtl";
  const Scene s = load_obj(kCorpus + "/mtl-unparsable-values.obj");
  const std::vector<std::string> expected = {
      mtl + ":3: Kd: 'red', 'green', 'blue' are not numbers; read as 0 0 0",
      mtl + ":6: Ke: 'nan', 'inf', '-inf' are not finite numbers; read as 0 0 0",
      mtl + ":10: Kd: expected 3 numbers (r g b) or 1 (grey), got 4; read as 0.1 0.2 0.3",
      mtl + ":12: Kd: 1e999 is beyond the float range; read as 0 0.5 0.5",
      mtl + ":13: Ke: 1e39 is beyond the float range; read as 1 0 1",
      mtl + ":15: Ke: -2, -0.5 are negative; read as 0 4 0",
      mtl + ":17: Kd: 'xyz' colours are not supported; read as 0 0.3 0.3",
      mtl + ":19: Ke: no values; the statement is ignored",
      mtl + ":21: Kd: '0.25abc' is not a number; read as 0.25 0.5 0.75",
  };
  EXPECT_EQ(mtl_warnings(s, mtl), expected);
  std::map<std::string, Material> by_name;
  for (const Material& m : s.materials) by_name[m.name] = m;
  EXPECT_EQ(by_name["overflow"].kd, vec3(0.0f, 0.5f, 0.5f));
  EXPECT_EQ(by_name["overflow"].ke, vec3(1.0f, 0.0f, 1.0f));
  EXPECT_EQ(by_name["nan_emitter"].ke, vec3(0.0f));
  EXPECT_EQ(by_name["good"].kd, vec3(0.2f, 0.4f, 0.6f));
  EXPECT_EQ(by_name["grey"].kd, vec3(0.5f));  // "Kd 0.5": one number is grey, no warning
  EXPECT_EQ(by_name["good"].ke, vec3(15.0f, 2.0f, 3.0f));

  // CRLF line endings: the lines still count from 1.
  const std::string many = kCorpus + "/mtl-many-bad-lines.mtl";
  const auto capped = mtl_warnings(load_obj(kCorpus + "/mtl-many-bad-lines.obj"), many);
  ASSERT_EQ(capped.size(), 21u);
  EXPECT_EQ(capped.front(), many + ":3: Kd: 'grey0' is not a number; read as 0 0.5 0.5");
  EXPECT_EQ(capped[19], many + ":41: Kd: 'grey19' is not a number; read as 0 0.5 0.5");
  EXPECT_EQ(capped.back(), many + ": 5 more bad Kd/Ke lines not listed");
}

TEST(Corpus, CommandLineExitsZeroOrTwo) {
  test::TempDir dir;
  const std::string out = (dir.path() / "x.exr").string();
  for (const std::string& name : corpus_files()) {
    const auto it = kExpected.find(name);
    if (it == kExpected.end()) continue;
    const auto r = test::run_command("timeout 60 " + test::pathview_exe() + " render " + kCorpus + "/" + name +
                                     " --spp 1 --width 8 --height 8 --out " + out);
    EXPECT_EQ(r.status, it->second.empty() ? 0 : 2) << name << "\n" << r.err;
    if (r.status == 0) {
      EXPECT_NE(r.err.find("0 non-finite samples"), std::string::npos) << name << "\n" << r.err;
    }
  }
}

TEST(Corpus, DirectoryAndUnreadablePaths) {
  test::TempDir dir;
  const auto r = test::run_command(test::pathview_exe() + " render " + dir.path().string() + " --out x.exr");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace pv
