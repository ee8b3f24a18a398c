// Loading in a real window (Xvfb + Mesa): the window opens before the scene
// is loaded and shows the stage and a progress bar while a large scene
// loads; a scene that cannot be loaded still ends the viewer with status 2.
#include "gui_util.h"

#include <filesystem>
#include <fstream>

namespace pv {
namespace {

namespace fs = std::filesystem;
using test::load_json;
using test::load_png;
using test::Rgb8Image;

// An n x n grid of quads (2 n^2 triangles) under a small emitter: about 40 MB
// of OBJ text for n = 700, which takes seconds to load.
std::string write_grid(const fs::path& dir, int n) {
  const std::string path = (dir / "grid.obj").string();
  std::ofstream f(path);
  f << "mtllib grid.mtl\nusemtl floor\n";
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) f << "v " << float(i) / float(n) - 0.5f << " 0 " << float(j) / float(n) - 0.5f << "\n";
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i + 1, b = a + 1, c = a + n + 1, d = c + 1;
      f << "f " << a << " " << c << " " << b << "\nf " << b << " " << c << " " << d << "\n";
    }
  const int base = (n + 1) * (n + 1);
  f << "usemtl light\nv -0.1 1 -0.1\nv 0.1 1 -0.1\nv 0.1 1 0.1\nv -0.1 1 0.1\n"
    << "f " << base + 1 << " " << base + 2 << " " << base + 3 << "\nf " << base + 1 << " " << base + 3 << " "
    << base + 4 << "\n";
  std::ofstream(dir / "grid.mtl") << "newmtl floor\nKd 0.6 0.6 0.6\nnewmtl light\nKd 0 0 0\nKe 20 20 20\n";
  return path;
}

// Pixels of ImGui's dark-style progress-bar fill (PlotHistogram, 0.90 0.70 0.00).
int progress_fill_pixels(const Rgb8Image& img) {
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const glm::ivec3 c = img.at(x, y);
      if (std::abs(c.r - 230) <= 12 && std::abs(c.g - 179) <= 12 && c.b <= 20) ++n;
    }
  return n;
}

TEST(GuiLoading, WindowShowsTheStageAndABarWhileALargeSceneLoads) {
  REQUIRE_XVFB();
  test::TempDir dir;
  const fs::path d = dir.path();
  const std::string grid = write_grid(d, 700);
  const std::string during = (d / "during.json").string(), after = (d / "after.json").string();
  const std::string before_capture = (d / "before.json").string();
  const std::string capture = (d / "loading.png").string();
  const auto r = test::run_viewer(dir,
                                  "wait-spp 1\nopen " + grid + " nowait\nwait-frames 3\ndump-state " + before_capture +
                                      "\nscreenshot-window " + capture + "\ndump-state " + during +
                                      "\nwait-loaded\nwait-spp 1\ndump-state " + after + "\nquit\n",
                                  320, 240);
  ASSERT_EQ(r.status, 0) << r.err;

  const auto s = load_json(during);
  ASSERT_TRUE(s.is_object()) << r.err;
  ASSERT_TRUE(s["loading"].get<bool>()) << "the load ended before the capture; make the grid larger\n" << r.err;
  const std::string stage = s["loading_stage"].get<std::string>();
  const float fraction = s["loading_fraction"].get<float>();
  EXPECT_TRUE(stage == "reading the file" || stage == "parsing the OBJ" || stage == "reading materials and textures" ||
              stage == "building the scene" || stage == "building the BVH")
      << stage;
  EXPECT_GE(fraction, 0.0f);
  EXPECT_LE(fraction, 1.0f);
  EXPECT_NE(s["scene"].get<std::string>().find("cornell-box.obj"), std::string::npos) << "the old scene stays meanwhile";

  // The bar is drawn: its fill covers a share of its width once the stage has
  // made progress. The capture lies between two dumps; a stage's fraction
  // only grows, so when both dumps show the same stage, the capture shows at
  // least the first dump's fraction (the loader moves in whole chunks, so
  // the two dumps' fractions can differ by an eighth).
  const auto b = load_json(before_capture);
  ASSERT_TRUE(b.is_object()) << r.err;
  const Rgb8Image img = load_png(capture);
  ASSERT_GT(img.width, 0) << r.err;
  const int fill = progress_fill_pixels(img);
  const float fraction_before = b["loading_fraction"].get<float>();
  if (b["loading"].get<bool>() && b["loading_stage"] == stage && fraction_before > 0.1f) {
    EXPECT_GT(fill, 20) << stage << " " << fraction_before << ".." << fraction;
  }

  const auto a = load_json(after);
  ASSERT_TRUE(a.is_object()) << r.err;
  EXPECT_FALSE(a["loading"].get<bool>());
  EXPECT_NE(a["scene"].get<std::string>().find("grid.obj"), std::string::npos);
  EXPECT_GE(a["spp"].get<int>(), 1);
  EXPECT_NE(r.err.find("opened " + grid + " (980002 triangles)"), std::string::npos) << r.err;
  EXPECT_EQ(a["bvh_quality"], "medium") << "a large scene gets the faster build in the viewer";
}

TEST(GuiLoading, SceneThatCannotBeLoadedExitsTwoWithTheReason) {
  REQUIRE_XVFB();
  test::TempDir dir;
  const std::string bad = dir.write("broken.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
  const auto r = test::run_viewer(dir, "wait-spp 1\nquit\n", 64, 64, bad);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("broken.obj"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("vertex 7"), std::string::npos) << r.err;
  const auto missing = test::run_viewer(dir, "quit\n", 64, 64, (dir.path() / "missing.obj").string());
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("missing.obj: no such file"), std::string::npos) << missing.err;
}

}  // namespace
}  // namespace pv
