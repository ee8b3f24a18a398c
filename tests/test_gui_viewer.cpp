// The viewer end to end: `pathview view --script` under Xvfb with Mesa, then
// the screenshots' pixels and the dumped state are checked. Small images and
// few samples keep each run to a few seconds.
#include "gui_util.h"
#include "film/image_io.h"
#include "test_util.h"
#include "film/tonemap.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>

namespace pv {
namespace {

namespace fs = std::filesystem;
constexpr int kSize = 128;  // viewport (= render) width and height

using test::load_json;
using test::load_png;
using test::Rgb8Image;

// Runs the viewer on the Cornell box with `script` (written into dir).
test::CommandResult run_view(const test::TempDir& dir, const std::string& script, const std::string& args = "") {
  return test::run_viewer(dir, script, kSize, kSize, args);
}

// Mean colour of a box of pixels given in fractions of the image.
glm::dvec3 mean_rgb(const Rgb8Image& img, double x0, double y0, double x1, double y1) {
  glm::dvec3 sum(0.0);
  int n = 0;
  for (int y = int(y0 * img.height); y < int(y1 * img.height); ++y)
    for (int x = int(x0 * img.width); x < int(x1 * img.width); ++x, ++n) sum += glm::dvec3(img.at(x, y));
  return n ? sum / double(n) : sum;
}

// Largest channel difference between `image` and the same-sized top-left
// part of `window` (the window capture has the panel to the right).
int largest_difference_in(const Rgb8Image& image, const Rgb8Image& window) {
  int worst = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const glm::ivec3 d = glm::abs(image.at(x, y) - window.at(x, y));
      worst = std::max({worst, d.x, d.y, d.z});
    }
  return worst;
}

// The Cornell box at any sample count: the light is white, the left wall red
// and the right wall green. Returns the walls' mean colours.
std::pair<glm::dvec3, glm::dvec3> expect_cornell_light_and_walls(const Rgb8Image& img) {
  int brightest = 0;
  for (int y = 0; y < img.height / 4; ++y)
    for (int x = img.width / 3; x < 2 * img.width / 3; ++x)
      brightest = std::max(brightest, img.at(x, y).x + img.at(x, y).y);
  EXPECT_GE(brightest, 2 * 250);
  const glm::dvec3 left = mean_rgb(img, 0.01, 0.35, 0.07, 0.65);
  const glm::dvec3 right = mean_rgb(img, 0.93, 0.35, 0.99, 0.65);
  EXPECT_GT(left.x, 2.0 * left.y) << "left wall " << left.x << "," << left.y << "," << left.z;
  // Green under the warm (17:12:4) light: green leads red, blue is far behind.
  EXPECT_GT(right.y, 1.25 * right.x) << "right wall " << right.x << "," << right.y << "," << right.z;
  EXPECT_GT(right.y, 3.0 * right.z) << "right wall " << right.x << "," << right.y << "," << right.z;
  return {left, right};
}

TEST(GuiViewer, CornellBoxScreenshotShowsLightAndColouredWalls) {
  REQUIRE_XVFB();
  test::TempDir dir;
  const std::string shot = (dir.path() / "cornell.png").string();
  const auto r = run_view(dir, "wait-spp 8\nscreenshot " + shot + "\nquit\n");
  ASSERT_EQ(r.status, 0) << r.err;

  const Rgb8Image img = load_png(shot);
  ASSERT_EQ(img.width, kSize) << r.err;
  ASSERT_EQ(img.height, kSize);
  const auto [left, right] = expect_cornell_light_and_walls(img);
  EXPECT_GT(left.x, 40.0);
  EXPECT_GT(right.y, 40.0);

  // The EXR is the linear image behind the PNG: tonemapping it on the CPU
  // gives the PNG exactly (exposure 0, no tonemap curve).
  const Image linear = read_exr((dir.path() / "cornell.exr").string());
  ASSERT_EQ(linear.width, kSize);
  for (int y = 0; y < kSize; y += 7)
    for (int x = 0; x < kSize; x += 5) {
      const glm::u8vec3 c = to_display_srgb8(linear.at(x, y), DisplaySettings{});
      ASSERT_EQ(glm::ivec3(c), img.at(x, y)) << x << "," << y;
    }

  const nlohmann::json side = load_json((dir.path() / "cornell.json").string());
  ASSERT_TRUE(side.is_object());
  EXPECT_GE(side["spp"].get<int>(), 8);
  EXPECT_GT(side["seconds"].get<double>(), 0.0);
  EXPECT_EQ(side["settings"]["light_sampling"], "mis");
  EXPECT_GT(side["relative_error"].get<double>(), 0.0);
  EXPECT_LT(side["relative_error"].get<double>(), 1.0);
  EXPECT_NEAR(side["relmse"].get<double>(), std::pow(side["relative_error"].get<double>(), 2), 1e-12);
  EXPECT_NEAR(side["camera"]["eye"][2].get<double>(), -800.0, 1e-3);  // the box's own camera
}

TEST(GuiViewer, WindowShowsExactlyWhatTheScreenshotSaves) {
  REQUIRE_XVFB();
  test::TempDir dir;
  const std::string shot = (dir.path() / "shot.png").string(), window = (dir.path() / "window.png").string();
  const auto r = run_view(dir,
                          "set overlay off\nset tonemap aces\nset exposure 1.5\nset target-spp 6\nwait-spp 6\nscreenshot " + shot +
                              "\nscreenshot-window " + window + "\nquit\n");
  ASSERT_EQ(r.status, 0) << r.err;
  const Rgb8Image a = load_png(shot), w = load_png(window);
  ASSERT_EQ(a.width, kSize) << r.err;
  ASSERT_GT(w.width, kSize);  // the panel is to the right of the image
  ASSERT_EQ(w.height, kSize);
  EXPECT_LE(largest_difference_in(a, w), 1) << "the display shader and the CPU mirror disagree";
}

// "Copy render command" (C): the command reproduces the view headless,
// with the settings changed in the window and the Embree choices the viewer
// was told to force.
TEST(GuiViewer, CopiedRenderCommandReproducesTheViewAndItsForcedEmbreeChoices) {
  REQUIRE_XVFB();
  test::TempDir dir;
  const auto r = run_view(dir, "set light-sampling nee\nset target-spp 3\nwait-spp 3\ncopy-command\nquit\n",
                          "--robust-traversal on --bvh-quality medium");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string marker = "copied to the clipboard: pathview render ";
  const size_t at = r.err.find(marker);
  ASSERT_NE(at, std::string::npos) << r.err;
  std::string args = r.err.substr(at + marker.size());
  args = args.substr(0, args.find('\n'));
  const std::string out = " --out render.exr";
  const size_t out_at = args.find(out);
  ASSERT_NE(out_at, std::string::npos) << args;
  args.replace(out_at, out.size(), " --out " + (dir.path() / "copied.exr").string());
  const auto render = test::run_command(test::pathview_exe() + " render " + args + " --json");
  ASSERT_EQ(render.status, 0) << args << "\n" << render.err;
  const auto j = nlohmann::json::parse(render.out, nullptr, false);
  ASSERT_TRUE(j.is_object()) << render.out;
  EXPECT_EQ(j["settings"]["light_sampling"], "nee") << args;
  EXPECT_EQ(j["settings"]["width"], kSize);
  EXPECT_EQ(j["spp"], 3);
  EXPECT_EQ(j["robust_traversal"], true) << args;
  EXPECT_EQ(j["bvh_quality"], "medium") << args;
}

// Resizing the window re-renders at the new viewport size: the screenshot has
// the new size, shows the box (red wall left of the middle, green right of it),
// and the window shows that very image.
TEST(GuiViewer, ResizeRendersAtTheNewViewportSize) {
  REQUIRE_XVFB();
  test::TempDir dir;
  const std::string shot = (dir.path() / "wide.png").string(), window = (dir.path() / "window.png").string();
  constexpr int kWide = 224, kLow = 96;
  const auto r = run_view(dir, "set overlay off\nset target-spp 8\nwait-spp 2\nresize " + std::to_string(kWide) + " " +
                                   std::to_string(kLow) + "\nwait-spp 8\nscreenshot " + shot +
                                   "\nscreenshot-window " + window + "\nquit\n");
  ASSERT_EQ(r.status, 0) << r.err;
  const Rgb8Image img = load_png(shot), w = load_png(window);
  ASSERT_EQ(img.width, kWide) << r.err;
  ASSERT_EQ(img.height, kLow);
  ASSERT_EQ(w.height, kLow);
  ASSERT_GT(w.width, kWide);  // the panel is to the right of the image
  EXPECT_LE(largest_difference_in(img, w), 1) << "the window must show the resized render";
  // Along the middle row: the reddest pixel is left of centre, the greenest right.
  int reddest = -1, greenest = -1, red_margin = 0, green_margin = 0;
  for (int x = 0; x < kWide; ++x) {
    const glm::ivec3 c = img.at(x, kLow / 2);
    if (c.x - c.y > red_margin) red_margin = c.x - c.y, reddest = x;
    if (c.y - c.x > green_margin) green_margin = c.y - c.x, greenest = x;
  }
  EXPECT_GT(red_margin, 30);
  EXPECT_GT(green_margin, 10);
  EXPECT_LT(reddest, kWide / 2);
  EXPECT_GT(greenest, kWide / 2);
}

TEST(GuiViewer, OrbitChangesTheImageAndRestartsAccumulation) {
  REQUIRE_XVFB();
  test::TempDir dir;
  const fs::path d = dir.path();
  const auto r = run_view(dir, "wait-spp 8\nscreenshot " + (d / "a.png").string() + "\ndump-state " +
                                   (d / "s1.json").string() + "\norbit 40 0\nwait-frames 1\ndump-state " +
                                   (d / "s2.json").string() + "\nwait-spp 2\ndump-state " + (d / "s3.json").string() +
                                   "\nscreenshot " + (d / "b.png").string() + "\nquit\n");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto s1 = load_json((d / "s1.json").string()), s2 = load_json((d / "s2.json").string()),
             s3 = load_json((d / "s3.json").string());
  ASSERT_TRUE(s1.is_object() && s2.is_object() && s3.is_object()) << r.err;
  const int spp1 = s1["spp"].get<int>();
  EXPECT_GE(spp1, 8);
  // One frame after the orbit the session already renders the new view.
  EXPECT_GT(s2["generation"].get<int>(), s1["generation"].get<int>());
  EXPECT_NE(s2["camera"]["eye"], s1["camera"]["eye"]);
  // The displayed image is a fresh accumulation of the new view.
  EXPECT_TRUE(s3["displayed_is_current"].get<bool>());
  EXPECT_FALSE(s3["preview"].get<bool>());
  EXPECT_GE(s3["spp"].get<int>(), 2);
  EXPECT_LT(s3["spp"].get<int>(), spp1);

  const Rgb8Image a = load_png((d / "a.png").string()), b = load_png((d / "b.png").string());
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.rgb.size(), b.rgb.size());
  double diff = 0.0;
  for (size_t i = 0; i < a.rgb.size(); ++i) diff += std::abs(int(a.rgb[i]) - int(b.rgb[i]));
  EXPECT_GT(diff / double(a.rgb.size()), 10.0);
}

// Each light-sampling mode in turn: the readout names it, and only bsdf
// casts no shadow rays.
TEST(GuiViewer, EachLightSamplingModeShowsInTheReadout) {
  REQUIRE_XVFB();
  test::TempDir dir;
  const fs::path d = dir.path();
  std::string script;
  for (const char* mode : {"bsdf", "nee", "mis"})
    script += std::string("set light-sampling ") + mode + "\nwait-spp 2\ndump-state " + (d / mode).string() + ".json\n";
  const auto r = run_view(dir, script + "quit\n");
  ASSERT_EQ(r.status, 0) << r.err;
  int generation = -1;
  for (const char* mode : {"bsdf", "nee", "mis"}) {
    const auto s = load_json((d / mode).string() + ".json");
    ASSERT_TRUE(s.is_object()) << mode << "\n" << r.err;
    EXPECT_EQ(s["settings"]["light_sampling"], mode);
    ASSERT_EQ(s["sides"].size(), 1u);
    const auto& side = s["sides"][0];
    EXPECT_EQ(side["light_sampling"], mode);
    EXPECT_EQ(side["light_sampling_active"], mode);  // the box has a light
    EXPECT_GE(side["spp"].get<int>(), 2);
    EXPECT_GT(side["extension_rays"].get<double>(), 0.0);
    if (std::string(mode) == "bsdf") EXPECT_EQ(side["shadow_rays"].get<double>(), 0.0) << mode;
    else EXPECT_GT(side["shadow_rays"].get<double>(), 0.1 * side["paths"].get<double>()) << mode;
    EXPECT_GT(s["generation"].get<int>(), generation) << "each mode is a new render";
    generation = s["generation"].get<int>();
  }
}

TEST(GuiViewer, ToggleNeeShowsInTheReadout) {
  REQUIRE_XVFB();
  test::TempDir dir;
  const fs::path d = dir.path();
  const auto r = run_view(dir, "wait-spp 2\ndump-state " + (d / "on.json").string() +
                                   "\nset nee off\nwait-spp 2\ndump-state " + (d / "off.json").string() + "\nquit\n");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto on = load_json((d / "on.json").string()), off = load_json((d / "off.json").string());
  ASSERT_TRUE(on.is_object() && off.is_object()) << r.err;
  EXPECT_EQ(on["settings"]["light_sampling"], "mis");
  EXPECT_EQ(on["sides"][0]["light_sampling_active"], "mis");
  EXPECT_GT(on["sides"][0]["shadow_rays"].get<double>(), 0.0);
  EXPECT_EQ(off["settings"]["light_sampling"], "bsdf");
  EXPECT_EQ(off["sides"][0]["light_sampling"], "bsdf");
  EXPECT_EQ(off["sides"][0]["light_sampling_active"], "bsdf");
  EXPECT_EQ(off["sides"][0]["shadow_rays"].get<double>(), 0.0);
  EXPECT_GT(off["generation"].get<int>(), on["generation"].get<int>());
}

// The default split: bsdf | mis.
TEST(GuiViewer, CompareDefaultsToBsdfAgainstMisWithTheirOwnStats) {
  REQUIRE_XVFB();
  test::TempDir dir;
  const fs::path d = dir.path();
  const auto r = run_view(dir, "set compare on\nset split 0.3\nwait-spp 4\ndump-state " + (d / "s.json").string() +
                                   "\nscreenshot " + (d / "split.png").string() + "\nquit\n");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto s = load_json((d / "s.json").string());
  ASSERT_TRUE(s.is_object()) << r.err;
  ASSERT_EQ(s["sides"].size(), 2u);
  const auto& off = s["sides"][0];
  const auto& on = s["sides"][1];
  EXPECT_EQ(off["light_sampling"], "bsdf");
  EXPECT_EQ(on["light_sampling"], "mis");
  EXPECT_GE(off["spp"].get<int>(), 4);
  EXPECT_GE(on["spp"].get<int>(), 4);
  EXPECT_GT(off["seconds"].get<double>(), 0.0);
  // At equal spp, light sampling is far less noisy in the Cornell box.
  EXPECT_LT(on["relative_error"].get<double>(), 0.7 * off["relative_error"].get<double>());
  const auto side = load_json((d / "split.json").string());
  ASSERT_TRUE(side.is_object());
  EXPECT_EQ(side["compare"]["left"]["settings"]["light_sampling"], "bsdf");
  EXPECT_EQ(side["compare"]["right"]["settings"]["light_sampling"], "mis");
  EXPECT_NEAR(side["compare"]["split"].get<double>(), 0.3, 1e-6);
}

// The split view with chosen modes: each side renders with its own, the
// sidecar names both; N (the single view's mode) does not restart the split;
// equal modes are allowed and render the same image.
TEST(GuiViewer, CompareAnyTwoModesSideBySide) {
  REQUIRE_XVFB();
  test::TempDir dir;
  const fs::path d = dir.path();
  const auto r = run_view(dir, "set compare-left nee\nset compare-right mis\nkey B\nset target-spp 4\nwait-spp 4\n"
                               "dump-state " + (d / "a.json").string() + "\nscreenshot " + (d / "split.png").string() +
                               "\nkey N\nwait-frames 2\ndump-state " + (d / "b.json").string() +
                               "\nset compare-right nee\nwait-spp 4\ndump-state " + (d / "same.json").string() +
                               "\nquit\n");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto a = load_json((d / "a.json").string()), b = load_json((d / "b.json").string()),
             same = load_json((d / "same.json").string());
  ASSERT_TRUE(a.is_object() && b.is_object() && same.is_object()) << r.err;
  EXPECT_TRUE(a["compare"].get<bool>());
  EXPECT_EQ(a["compare_left"], "nee");
  EXPECT_EQ(a["compare_right"], "mis");
  ASSERT_EQ(a["sides"].size(), 2u);
  EXPECT_EQ(a["sides"][0]["light_sampling"], "nee");
  EXPECT_EQ(a["sides"][1]["light_sampling"], "mis");
  for (const auto& side : a["sides"]) {
    EXPECT_EQ(side["spp"].get<int>(), 4);
    EXPECT_GT(side["shadow_rays"].get<double>(), 0.0);
  }
  const auto sidecar = load_json((d / "split.json").string());
  ASSERT_TRUE(sidecar.is_object()) << r.err;
  EXPECT_EQ(sidecar["compare"]["left"]["settings"]["light_sampling"], "nee");
  EXPECT_EQ(sidecar["compare"]["right"]["settings"]["light_sampling"], "mis");
  EXPECT_EQ(sidecar["compare"]["left"]["spp"].get<int>(), 4);
  EXPECT_EQ(load_png((d / "split.png").string()).width, kSize);

  // N cycled the single view's mode (mis -> bdpt) but the split kept rendering.
  EXPECT_EQ(b["settings"]["light_sampling"], "bdpt");
  EXPECT_EQ(b["generation"], a["generation"]);
  EXPECT_EQ(b["sides"][0]["light_sampling"], "nee");

  // Equal modes: the same settings and seed, so the same samples.
  ASSERT_EQ(same["sides"].size(), 2u);
  EXPECT_GT(same["generation"].get<int>(), a["generation"].get<int>());
  const auto& l = same["sides"][0];
  const auto& rr = same["sides"][1];
  EXPECT_EQ(l["light_sampling"], "nee");
  EXPECT_EQ(rr["light_sampling"], "nee");
  EXPECT_EQ(l["spp"], rr["spp"]);
  EXPECT_EQ(l["shadow_rays"], rr["shadow_rays"]);
  EXPECT_EQ(l["extension_rays"], rr["extension_rays"]);
  EXPECT_EQ(l["relative_error"], rr["relative_error"]);
}

// `key NAME` presses the shortcut as the key handler does: N cycles
// bsdf -> nee -> mis -> bdpt -> bsdf, and the render follows; B, V, T, O, Tab too.
TEST(GuiViewer, KeysCycleTheLightSamplingAndToggleTheViews) {
  REQUIRE_XVFB();
  test::TempDir dir;
  const fs::path d = dir.path();
  // (append, not "n" + to_string: GCC 12 warns falsely about the latter)
  auto state = [&](int i) { return (d / std::string("n").append(std::to_string(i)).append(".json")).string(); };
  std::string script = "set light-sampling bsdf\n";
  for (int i = 1; i <= 4; ++i) script += "key N\nwait-spp 1\ndump-state " + state(i) + "\n";
  script += "key B\nkey V\nkey T\nkey O\nkey Tab\nwait-frames 1\ndump-state " + (d / "keys.json").string() +
            "\nquit\n";
  const auto r = run_view(dir, script);
  ASSERT_EQ(r.status, 0) << r.err;
  const char* expected[] = {"nee", "mis", "bdpt", "bsdf"};
  for (int i = 1; i <= 4; ++i) {
    const auto s = load_json(state(i));
    ASSERT_TRUE(s.is_object()) << i << "\n" << r.err;
    EXPECT_EQ(s["settings"]["light_sampling"], expected[i - 1]) << i;
    EXPECT_EQ(s["sides"][0]["light_sampling"], expected[i - 1]) << i;
    EXPECT_TRUE(s["displayed_is_current"].get<bool>());
    const double shadow = s["sides"][0]["shadow_rays"].get<double>();
    if (i == 4) EXPECT_EQ(shadow, 0.0);  // bsdf alone casts none
    else EXPECT_GT(shadow, 0.0);
  }
  const auto k = load_json((d / "keys.json").string());
  ASSERT_TRUE(k.is_object()) << r.err;
  EXPECT_TRUE(k["compare"].get<bool>());
  EXPECT_EQ(k["view"], "error");
  EXPECT_EQ(k["tonemap"], to_string(Tonemap((int(DisplaySettings{}.tonemap) + 1) % 3)));
  EXPECT_FALSE(k["overlay"].get<bool>());
  EXPECT_FALSE(k["panel"].get<bool>());
}

// The Scenes list is found at run time (every assets/*/*.obj); open-bundled
// opens one by name, as a click on the list does; an unknown name is an error
// that lists the names and keeps the scene.
TEST(GuiViewer, ScenesListOpensABundledSceneByName) {
  REQUIRE_XVFB();
  test::TempDir dir;
  const std::string other = dir.write("triangle.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const fs::path d = dir.path();
  const auto r = run_view(dir, "wait-spp 1\nopen " + other + "\nwait-spp 1\ndump-state " + (d / "a.json").string() +
                               "\nopen-bundled no-such-scene\nopen-bundled cornell-box\nwait-spp 1\ndump-state " +
                               (d / "b.json").string() + "\nquit\n");
  EXPECT_EQ(r.status, 1) << "open-bundled of an unknown name failed\n" << r.err;
  const auto a = load_json((d / "a.json").string()), b = load_json((d / "b.json").string());
  ASSERT_TRUE(a.is_object() && b.is_object()) << r.err;
  EXPECT_EQ(a["scene"], other);
  bool listed = false;
  for (const auto& s : a["bundled_scenes"]) {
    EXPECT_TRUE(fs::exists(s["path"].get<std::string>())) << s;
    EXPECT_EQ(fs::path(s["path"].get<std::string>()).extension(), ".obj");
    listed |= s["name"] == "cornell-box";
  }
  EXPECT_TRUE(listed) << a["bundled_scenes"];
  EXPECT_EQ(fs::path(b["scene"].get<std::string>()).filename(), "cornell-box.obj");
  EXPECT_TRUE(fs::equivalent(b["scene"].get<std::string>(), fs::path(PATHVIEW_ASSETS_DIR) / "cornell-box" / "cornell-box.obj"));
  const std::string error = b["last_error"];
  EXPECT_NE(error.find("no bundled scene 'no-such-scene'"), std::string::npos) << error;
  EXPECT_NE(error.find("cornell-box"), std::string::npos) << error;
  EXPECT_GE(b["spp"].get<int>(), 1);
}

TEST(GuiViewer, TwoScreenshotsToOneFolderNeverOverwrite) {
  REQUIRE_XVFB();
  test::TempDir dir;
  const fs::path shots = dir.path() / "shots";
  fs::create_directories(shots);
  // An older screenshot that must survive: numbering continues after it.
  std::ofstream(shots / "pathview-0005-20000101-000000.png") << "old";
  const auto r = run_view(dir, "wait-spp 1\nscreenshot " + shots.string() + "/\nscreenshot " + shots.string() +
                                   "\ndump-state " + (dir.path() / "s.json").string() + "\nquit\n");
  ASSERT_EQ(r.status, 0) << r.err;
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(shots)) names.insert(e.path().filename().string());
  ASSERT_EQ(names.size(), 7u);
  int png = 0, exr = 0, json = 0;
  for (const std::string& n : names) {
    png += n.size() > 4 && n.substr(n.size() - 4) == ".png";
    exr += n.size() > 4 && n.substr(n.size() - 4) == ".exr";
    json += n.size() > 5 && n.substr(n.size() - 5) == ".json";
  }
  EXPECT_EQ(png, 3);
  EXPECT_EQ(exr, 2);
  EXPECT_EQ(json, 2);
  const auto s = load_json((dir.path() / "s.json").string());
  ASSERT_TRUE(s.is_object()) << r.err;
  ASSERT_EQ(s["screenshots"].size(), 2u);
  const std::string a = s["screenshots"][0], b = s["screenshots"][1];
  EXPECT_NE(a, b);
  EXPECT_NE(a.find("pathview-0006-"), std::string::npos) << a;
  EXPECT_NE(b.find("pathview-0007-"), std::string::npos) << b;
  EXPECT_EQ(load_png(a).width, kSize);
  EXPECT_EQ(load_png(b).width, kSize);
  std::ifstream old(shots / "pathview-0005-20000101-000000.png");
  std::string text;
  old >> text;
  EXPECT_EQ(text, "old");
}

TEST(GuiViewer, UnwritableFolderShowsAMessageAndKeepsRunning) {
  REQUIRE_XVFB();
  test::TempDir dir;
  // Tests run as root, where permissions do not stop writes: write below a
  // regular file instead, which fails for everyone.
  const std::string not_a_folder = dir.write("file.txt", "x");
  const fs::path d = dir.path();
  const auto r = run_view(dir, "wait-spp 1\nscreenshot " + not_a_folder + "/shot.png\nscreenshot " + not_a_folder +
                                   "/sub/\ndump-state " + (d / "s1.json").string() + "\nscreenshot " +
                                   (d / "ok.png").string() + "\ndump-state " + (d / "s2.json").string() + "\nquit\n");
  EXPECT_EQ(r.status, 1) << "two screenshots failed\n" << r.err;
  EXPECT_NE(r.err.find("2 script commands failed; exit status 1"), std::string::npos) << r.err;
  const auto s1 = load_json((d / "s1.json").string()), s2 = load_json((d / "s2.json").string());
  ASSERT_TRUE(s1.is_object() && s2.is_object()) << r.err;
  const std::string error = s1["last_error"];
  EXPECT_NE(error.find("cannot save screenshot"), std::string::npos) << error;
  EXPECT_NE(error.find("file.txt"), std::string::npos) << error;
  EXPECT_EQ(s1["screenshots"].size(), 0u);
  EXPECT_NE(r.err.find("cannot save screenshot"), std::string::npos);
  // The viewer carries on: the next screenshot works.
  EXPECT_EQ(s2["screenshots"].size(), 1u);
  EXPECT_EQ(load_png((d / "ok.png").string()).width, kSize);
  EXPECT_FALSE(fs::exists(not_a_folder + ".png"));
}

// A model without emitters (assimp's spider, Debian's assimp-testmodels)
// opens lit by the sky, textured; `set env FILE` relights it with a map, and a
// map that cannot be read is a message while the previous map stays.
TEST(GuiViewer, SpiderIsLitByTheSkyAndAMapRelightsIt) {
  REQUIRE_XVFB();
  const std::string spider = "/usr/share/assimp/models/OBJ/spider.obj";
  if (!fs::exists(spider)) GTEST_SKIP() << spider << " is not installed (assimp-testmodels)";
  test::TempDir dir;
  const fs::path d = dir.path();
  const std::string map = std::string(PATHVIEW_ASSETS_DIR) + "/env/kiara_1_dawn_512.exr";
  const auto r = run_view(dir,
                          "wait-spp 8\nscreenshot " + (d / "sky.png").string() + "\nset env " + map +
                              "\nwait-spp 8\nscreenshot " + (d / "map.png").string() +
                              "\nset env /no/such/map.exr\nwait-spp 1\ndump-state " + (d / "s.json").string() + "\nquit\n",
                          spider);
  EXPECT_EQ(r.status, 1) << "set env of a missing map failed\n" << r.err;
  EXPECT_NE(r.err.find("lit by the built-in sun and sky"), std::string::npos) << r.err;
  const Rgb8Image sky = load_png((d / "sky.png").string()), lit = load_png((d / "map.png").string());
  ASSERT_EQ(sky.width, kSize) << r.err;
  ASSERT_EQ(lit.width, kSize) << r.err;
  // The top of the frame is sky: bright and bluer than red.
  const glm::dvec3 top = mean_rgb(sky, 0.0, 0.0, 1.0, 0.1);
  EXPECT_GT(top.z, 120.0) << top.x << " " << top.y << " " << top.z;
  EXPECT_GT(top.z, top.x + 10.0) << top.x << " " << top.y << " " << top.z;
  // The spider (the middle of the frame) is textured: brown, red above blue.
  const glm::dvec3 body = mean_rgb(sky, 0.35, 0.35, 0.65, 0.65);
  EXPECT_GT(body.x, body.z + 5.0) << body.x << " " << body.y << " " << body.z;
  // The dawn map looks nothing like the sky: its top rows are a warm haze.
  const glm::dvec3 top_map = mean_rgb(lit, 0.0, 0.0, 1.0, 0.1);
  EXPECT_GT(glm::length(top_map - top), 20.0) << top_map.x << " " << top_map.y << " " << top_map.z;
  const auto s = load_json((d / "s.json").string());
  ASSERT_TRUE(s.is_object()) << r.err;
  EXPECT_NE(s["last_error"].get<std::string>().find("/no/such/map.exr"), std::string::npos) << s["last_error"];
  EXPECT_EQ(s["settings"]["env_kind"], "map");
  EXPECT_EQ(s["settings"]["env_map"], map);
}

TEST(GuiViewer, BadSceneShowsTheErrorAndKeepsTheCurrentScene) {
  REQUIRE_XVFB();
  test::TempDir dir;
  const std::string bad = dir.write("broken.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
  const fs::path d = dir.path();
  const auto r = run_view(dir, "wait-spp 1\nopen " + bad + "\nopen " + (d / "missing.obj").string() +
                                   "\nwait-spp 2\ndump-state " + (d / "s.json").string() + "\nquit\n");
  EXPECT_EQ(r.status, 1) << "both opens failed\n" << r.err;
  EXPECT_NE(r.err.find("2 script commands failed"), std::string::npos) << r.err;
  const auto s = load_json((d / "s.json").string());
  ASSERT_TRUE(s.is_object()) << r.err;
  EXPECT_NE(s["scene"].get<std::string>().find("cornell-box.obj"), std::string::npos);
  EXPECT_NE(s["last_error"].get<std::string>().find("missing.obj"), std::string::npos) << s["last_error"];
  EXPECT_NE(r.err.find("broken.obj"), std::string::npos) << r.err;
  EXPECT_GE(s["spp"].get<int>(), 2);
}

// `screenshot` as the very first command waits for the first finished pass
// and saves the image, rather than saying there is nothing to save and going on.
TEST(GuiViewer, ScreenshotBeforeTheFirstPassWaitsForIt) {
  REQUIRE_XVFB();
  test::TempDir dir;
  const std::string shot = (dir.path() / "first.png").string();
  const auto r = run_view(dir, "screenshot " + shot + "\nquit\n");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("nothing to save"), std::string::npos) << r.err;
  const Rgb8Image img = load_png(shot);
  ASSERT_EQ(img.width, kSize) << r.err;
  ASSERT_EQ(img.height, kSize);
  // One or a few samples: noisy, yet the light is white and the walls red and green.
  expect_cornell_light_and_walls(img);
  const nlohmann::json side = load_json((dir.path() / "first.json").string());
  ASSERT_TRUE(side.is_object()) << r.err;
  EXPECT_GE(side["spp"].get<int>(), 1);
}

// A failed script command makes `quit` exit 1, so an automated run that
// saved nothing does not look successful; a clean script exits 0.
TEST(GuiViewer, FailedScriptCommandMakesQuitExitOne) {
  REQUIRE_XVFB();
  test::TempDir dir;
  const auto failed = run_view(dir, "open /no/such.obj\nquit\n");
  EXPECT_EQ(failed.status, 1) << failed.err;
  EXPECT_NE(failed.err.find("/no/such.obj"), std::string::npos) << failed.err;
  EXPECT_NE(failed.err.find("1 script command failed; exit status 1"), std::string::npos) << failed.err;

  const std::string file = dir.write("file.txt", "x");
  const auto dump = run_view(dir, "wait-spp 1\ndump-state " + file + "/state.json\nquit\n");
  EXPECT_EQ(dump.status, 1) << dump.err;
  EXPECT_NE(dump.err.find("dump-state"), std::string::npos) << dump.err;

  const auto clean = run_view(dir, "wait-spp 1\ndump-state " + (dir.path() / "s.json").string() + "\nquit\n");
  EXPECT_EQ(clean.status, 0) << clean.err;
  EXPECT_EQ(clean.err.find("failed"), std::string::npos) << clean.err;
  EXPECT_TRUE(load_json((dir.path() / "s.json").string()).is_object());
}

// A viewport too large for the memory available keeps rendering at the
// previous size with a message that says why, instead of std::bad_alloc.
// PATHVIEW_MEMORY_LIMIT_BYTES stands in for the machine's figure: 8 MiB holds
// the 128 x 128 start (about 2 MiB) but not 1024 x 1024 (about 124 MiB).
TEST(GuiViewer, ResizeBeyondMemoryKeepsThePreviousSize) {
  REQUIRE_XVFB();
  test::TempDir dir;
  const std::string state = (dir.path() / "s.json").string();
  ::setenv("PATHVIEW_MEMORY_LIMIT_BYTES", "8388608", 1);
  const auto r = run_view(dir, "wait-spp 1\nresize 1024 1024\nwait-frames 5\nwait-spp 2\ndump-state " + state + "\nquit\n");
  ::unsetenv("PATHVIEW_MEMORY_LIMIT_BYTES");
  EXPECT_EQ(r.status, 0) << r.err;
  const auto s = load_json(state);
  ASSERT_TRUE(s.is_object()) << r.err;
  EXPECT_EQ(s["settings"]["width"], kSize);
  EXPECT_EQ(s["settings"]["height"], kSize);
  ASSERT_EQ(s["sides"].size(), 1u);
  EXPECT_EQ(s["sides"][0]["width"], kSize);
  EXPECT_GE(s["spp"].get<int>(), 2) << "still rendering";
  const std::string error = s["last_error"];
  EXPECT_NE(error.find("keeping 128 x 128: a "), std::string::npos) << error;
  EXPECT_NE(error.find(" image needs "), std::string::npos) << error;
  EXPECT_NE(error.find("but 8.0 MiB is available"), std::string::npos) << error;
}

TEST(GuiViewer, NoDisplayGivesAClearErrorAndStatusTwo) {
  test::TempDir dir;
  const std::string script = dir.write("script.txt", "quit\n");
  const auto r =
      test::run_command("env -u DISPLAY -u WAYLAND_DISPLAY " + test::pathview_exe() + " view --script " + script);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("cannot open a window"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("pathview render"), std::string::npos) << r.err;
}

TEST(GuiViewer, UnknownScriptCommandIsAnErrorWithItsLine) {
  test::TempDir dir;
  const std::string script = dir.write("script.txt", "wait-frames 1\n\nspin 3\nquit\n");
  const auto r = test::run_command(test::pathview_exe() + " view --script " + script);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("script.txt:3: unknown command 'spin'"), std::string::npos) << r.err;
}

// `pathview SCENE [options]` and `pathview [options]` open the viewer as
// `pathview view` does: the same image, pixel for pixel (a fixed seed and
// --spp: the render stops at the same sample).
TEST(GuiViewer, SceneOrOptionsWithoutTheSubcommandOpenTheViewer) {
  REQUIRE_XVFB();
  test::TempDir dir;
  const fs::path d = dir.path();
  const std::string options = "--width " + std::to_string(kSize) + " --height " + std::to_string(kSize) + " --spp 4";
  auto screenshot = [&](const std::string& name, const std::string& words) {
    const std::string shot = (d / (name + ".png")).string();
    const auto r = test::run_pathview_with_script(dir, "wait-spp 4\nscreenshot " + shot + "\nquit\n", words);
    EXPECT_EQ(r.status, 0) << words << "\n" << r.err;
    return load_png(shot);
  };
  const std::string veach = std::string(PATHVIEW_ASSETS_DIR) + "/veach-mis/veach-mis.obj";
  const Rgb8Image box_view = screenshot("box-view", "view " + options), box = screenshot("box", options);
  const Rgb8Image veach_view = screenshot("veach-view", "view " + veach + " " + options),
                  veach_alone = screenshot("veach", veach + " " + options);
  for (const Rgb8Image* img : {&box_view, &box, &veach_view, &veach_alone}) {
    ASSERT_EQ(img->width, kSize);
    ASSERT_EQ(img->height, kSize);
  }
  // No scene: the Cornell box, as `view` shows it.
  expect_cornell_light_and_walls(box);
  EXPECT_EQ(box.rgb, box_view.rgb);
  // A scene: that scene, as `view SCENE` shows it, and not the box.
  EXPECT_EQ(veach_alone.rgb, veach_view.rgb);
  const glm::dvec3 box_mean = mean_rgb(box, 0, 0, 1, 1), veach_mean = mean_rgb(veach_alone, 0, 0, 1, 1);
  EXPECT_GT(glm::length(box_mean - veach_mean), 10.0)
      << box_mean.x << "," << box_mean.y << "," << box_mean.z << " vs " << veach_mean.x << "," << veach_mean.y << ","
      << veach_mean.z;
  const nlohmann::json side = load_json((d / "veach.json").string());
  ASSERT_TRUE(side.is_object());
  EXPECT_EQ(side["scene"], veach);
  EXPECT_EQ(side["spp"], 4);
}

// The mean absolute difference of two images' pixels (all channels) in
// the rows from y0 to y1 (fractions of the height).
double mean_difference(const Rgb8Image& a, const Rgb8Image& b, double y0, double y1) {
  double sum = 0.0;
  int n = 0;
  for (int y = int(y0 * a.height); y < int(y1 * a.height); ++y)
    for (int x = 0; x < a.width; ++x, ++n) {
      const glm::ivec3 d = glm::abs(a.at(x, y) - b.at(x, y));
      sum += d.x + d.y + d.z;
    }
  return n ? sum / (3.0 * n) : 0.0;
}

// A wide lens focused in front of the box blurs the back wall's edges with
// the side walls; `focus-at` (what ctrl+click does) above the tall box
// focuses at the back wall, 1359.2 along the view axis from the eye, and
// there the image is the pinhole's again but for noise, while the blurred
// one differs from it several times as much.
TEST(GuiViewer, FocusAtFocusesOnTheSurfaceUnderTheCursor) {
  REQUIRE_XVFB();
  test::TempDir dir;
  const fs::path d = dir.path();
  const std::string blurred = (d / "blurred.png").string(), sharp = (d / "sharp.png").string();
  const std::string pinhole = (d / "pinhole.png").string(), state = (d / "state.json").string();
  const auto r = run_view(dir,
                          "set overlay off\nwait-spp 16\nscreenshot " + pinhole +
                              "\nset aperture 30\nset focus-distance 300\nwait-spp 16\nscreenshot " + blurred +
                              "\nfocus-at 0.5 0.25\nwait-spp 16\nscreenshot " + sharp + "\ndump-state " + state +
                              "\nquit\n");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("focus distance 1359.2 "), std::string::npos) << r.err;
  const nlohmann::json j = load_json(state);
  ASSERT_TRUE(j.is_object()) << r.err;
  EXPECT_NEAR(j["camera"]["focus_distance"].get<double>(), 1359.2, 0.05);
  EXPECT_EQ(j["camera"]["aperture"].get<double>(), 30.0);
  const Rgb8Image p = load_png(pinhole), a = load_png(blurred), b = load_png(sharp);
  ASSERT_EQ(p.width, kSize);
  ASSERT_EQ(a.width, kSize);
  ASSERT_EQ(b.width, kSize);
  // The back wall and its edges with the side walls, above the boxes.
  const double off_blurred = mean_difference(a, p, 0.25, 0.45), off_sharp = mean_difference(b, p, 0.25, 0.45);
  EXPECT_GT(off_blurred, 3.0 * off_sharp) << "blurred " << off_blurred << ", sharp " << off_sharp;
}

// The same scene options give the same camera and settings in the viewer
// (its screenshot's sidecar), `render` (--json) and `bench` (the camera its
// reference was rendered with): all three open the scene with open_scene.
TEST(GuiViewer, ViewRenderAndBenchAgreeOnTheCameraAndSettings) {
  REQUIRE_XVFB();
  test::TempDir dir;
  const fs::path d = dir.path();
  const std::string cornell = std::string(PATHVIEW_ASSETS_DIR) + "/cornell-box/cornell-box.obj";
  const std::string options = cornell + " --width 96 --height 64 --spp 2 --eye 250,300,-700 --fov 45 "
                              "--aperture 12 --focus-distance 900 --light-sampling nee --max-bounces 5 --seed 7";
  const std::string shot = (d / "view.png").string();
  const auto view = test::run_pathview_with_script(dir, "wait-spp 2\nscreenshot " + shot + "\nquit\n", "view " + options);
  ASSERT_EQ(view.status, 0) << view.err;
  const auto render = test::run_command(test::pathview_exe() + " render " + options + " --out " +
                                        (d / "render.exr").string() + " --json");
  ASSERT_EQ(render.status, 0) << render.err;
  const auto bench = test::run_command(test::pathview_exe() + " bench " + options + " --out " + (d / "bench").string() +
                                       " --parts convergence --configs nee --quick");
  ASSERT_EQ(bench.status, 0) << bench.err;

  const nlohmann::json v = load_json((d / "view.json").string());
  const nlohmann::json r = nlohmann::json::parse(render.out, nullptr, false);
  const nlohmann::json b = load_json((d / "bench" / "reference.json").string());
  ASSERT_TRUE(v.is_object()) << view.err;
  ASSERT_TRUE(r.is_object()) << render.out;
  ASSERT_TRUE(b.is_object()) << bench.err;
  // The overrides, and the rest of the camera from the box's sidecar.
  const nlohmann::json camera = {{"eye", {250.0, 300.0, -700.0}}, {"target", {278.0, 273.0, 279.6f}},
                                 {"up", {0.0, 1.0, 0.0}}, {"fov", 45.0}, {"aperture", 12.0},
                                 {"focus_distance", 900.0}};
  EXPECT_EQ(r["camera"], camera) << r["camera"];
  EXPECT_EQ(v["camera"], r["camera"]);
  EXPECT_EQ(b["key"]["camera"], r["camera"]);
  EXPECT_EQ(v["settings"], r["settings"]);
  EXPECT_EQ(r["settings"]["light_sampling"], "nee");
  EXPECT_EQ(r["settings"]["max_bounces"], 5);
  EXPECT_EQ(r["settings"]["seed"], 7);
  EXPECT_EQ(v["light_sampling_active"], r["light_sampling_active"]);
  EXPECT_EQ(b["key"]["settings"]["width"], 96);
  EXPECT_EQ(b["key"]["settings"]["height"], 64);
}

}  // namespace
}  // namespace pv
