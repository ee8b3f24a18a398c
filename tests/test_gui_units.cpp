// The viewer's window-free parts: orbit camera, script parsing, the named
// shortcuts, the bundled-scene list, screenshot names, the CPU mirror of the
// display shader, the convergence slope fit.
#include "bundled_scenes.h"
#include "convergence_plot.h"
#include "key_actions.h"
#include "orbit_camera.h"
#include "screenshot.h"
#include "script.h"
#include "test_util.h"
#include "view_image.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

namespace pv {
namespace {

CameraSpec test_camera() {
  CameraSpec c;
  c.eye = vec3(1.0f, 2.0f, 10.0f);
  c.target = vec3(1.0f, 2.0f, 0.0f);
  c.up = vec3(0.0f, 1.0f, 0.0f);
  c.fov_y_deg = 40.0f;
  return c;
}

TEST(GuiOrbitCamera, OrbitKeepsDistanceAndTarget) {
  const CameraSpec c = test_camera();
  const CameraSpec o = orbit(c, 37.0f, 21.0f);
  EXPECT_NEAR(glm::length(o.eye - o.target), 10.0f, 1e-4f);
  EXPECT_EQ(o.target, c.target);
  EXPECT_GT(glm::length(o.eye - c.eye), 1.0f);
  // Yaw by 90 degrees about +y takes the eye from +z to the x axis.
  const CameraSpec yaw = orbit(c, 90.0f, 0.0f);
  EXPECT_NEAR(std::abs(yaw.eye.x - 1.0f), 10.0f, 1e-3f);
  EXPECT_NEAR(yaw.eye.z, 0.0f, 1e-3f);
  // A positive pitch raises the eye.
  EXPECT_GT(orbit(c, 0.0f, 30.0f).eye.y, c.eye.y + 1.0f);
}

TEST(GuiOrbitCamera, FullTurnReturnsAndPitchStopsAtThePole) {
  const CameraSpec c = test_camera();
  CameraSpec o = c;
  for (int i = 0; i < 8; ++i) o = orbit(o, 45.0f, 0.0f);
  EXPECT_NEAR(glm::length(o.eye - c.eye), 0.0f, 1e-3f);
  const CameraSpec top = orbit(c, 0.0f, 500.0f);
  EXPECT_FALSE(validate(top).has_value()) << *validate(top);
  const vec3 dir = glm::normalize(top.eye - top.target);
  EXPECT_LT(dir.y, 1.0f);
  EXPECT_GT(dir.y, 0.999f);
}

TEST(GuiOrbitCamera, DollyPanAndFrame) {
  const CameraSpec c = test_camera();
  EXPECT_NEAR(glm::length(dolly(c, 0.5f).eye - c.target), 5.0f, 1e-4f);
  EXPECT_EQ(dolly(c, -1.0f).eye, c.eye);                          // bad factor: unchanged
  EXPECT_NEAR(glm::length(dolly(c, 1e-9f).eye - c.target), 1e-4f, 1e-6f);  // never onto the target
  const CameraSpec p = pan(c, 0.25f, 0.0f);
  EXPECT_NEAR(glm::length((p.eye - c.eye) - (p.target - c.target)), 0.0f, 1e-5f);
  // A quarter of the visible height at the target's depth.
  EXPECT_NEAR(glm::length(p.target - c.target), 0.25f * 2.0f * 10.0f * std::tan(glm::radians(20.0f)), 1e-4f);
  Bounds3 b;
  b.extend(vec3(-1.0f));
  b.extend(vec3(3.0f));
  const CameraSpec f = frame_scene(c, b, 1.0f);
  EXPECT_EQ(f.target, vec3(1.0f));
  const float radius = 0.5f * glm::length(b.diagonal());
  EXPECT_NEAR(glm::length(f.eye - f.target), radius / std::sin(glm::radians(20.0f)), 1e-3f);
}

TEST(GuiScript, ParsesCommandsAndReportsTheLineOfAnUnknownOne) {
  const Script s = parse_script("# demo\nwait-frames 3\n\norbit 10 -5  # comment\nset nee off\nquit\n", "demo.txt");
  ASSERT_EQ(s.commands.size(), 4u);
  EXPECT_EQ(s.commands[1].name, "orbit");
  EXPECT_EQ(s.commands[1].line, 4);
  EXPECT_EQ(s.commands[1].args, (std::vector<std::string>{"10", "-5"}));
  try {
    parse_script("wait-frames 1\nfly 3\n", "demo.txt");
    FAIL() << "no error";
  } catch (const ScriptError& e) {
    EXPECT_STREQ(e.what(), "demo.txt:2: unknown command 'fly'");
  }
  EXPECT_THROW(parse_script("orbit 1\n", "x"), ScriptError);        // argument count
  EXPECT_THROW(parse_script("wait-frames many\n", "x"), ScriptError);
  EXPECT_THROW(parse_script("set rr 1.5\n", "x"), ScriptError);     // value out of range
  EXPECT_THROW(parse_script("set colour red\n", "x"), ScriptError); // unknown setting
  EXPECT_THROW(parse_script("dolly 0\n", "x"), ScriptError);
  EXPECT_THROW(load_script("/nonexistent/script.txt"), ScriptError);
}

TEST(GuiScript, LoadScriptReadsTheFileAndNamesOneItCannot) {
  test::TempDir dir;
  const Script s = load_script(dir.write("demo.txt", "wait-frames 2\norbit 10 -5\n"));
  ASSERT_EQ(s.commands.size(), 2u);
  EXPECT_EQ(s.commands[1].name, "orbit");
  EXPECT_EQ(s.commands[1].line, 2);
  for (const std::string& path : {(dir.path() / "missing.txt").string(), dir.path().string()}) {
    try {
      load_script(path);
      FAIL() << "no error for " << path;
    } catch (const ScriptError& e) {
      EXPECT_EQ(std::string(e.what()), path + ": cannot open the script");
    }
  }
}

TEST(GuiScript, ApplySettingChangesOnlyValidCombinations) {
  ViewParams p;
  EXPECT_FALSE(apply_setting(p, "nee", "off"));
  EXPECT_EQ(p.settings.light_sampling, LightSampling::bsdf);
  EXPECT_FALSE(apply_setting(p, "light-sampling", "mis"));
  EXPECT_EQ(p.settings.light_sampling, LightSampling::mis);
  EXPECT_FALSE(apply_setting(p, "nee", "on"));
  EXPECT_EQ(p.settings.light_sampling, LightSampling::nee);
  EXPECT_TRUE(apply_setting(p, "light-sampling", "both"));
  EXPECT_EQ(p.settings.light_sampling, LightSampling::nee);
  EXPECT_FALSE(apply_setting(p, "max-bounces", "3"));
  EXPECT_EQ(p.settings.max_bounces, 3);
  EXPECT_FALSE(apply_setting(p, "rr", "0"));
  EXPECT_FALSE(apply_setting(p, "view", "error"));
  EXPECT_EQ(p.view, ViewMode::relative_error);
  EXPECT_FALSE(apply_setting(p, "target-spp", "32"));
  EXPECT_EQ(p.stop.kind, StopRule::Kind::at_spp);
  EXPECT_EQ(p.stop.target_spp, 32);
  // Unlimited bounces without roulette never terminate: rejected, unchanged.
  const auto err = apply_setting(p, "max-bounces", "-1");
  ASSERT_TRUE(err.has_value());
  EXPECT_EQ(p.settings.max_bounces, 3);
  // A camera whose up is the view direction is rejected too.
  EXPECT_TRUE(apply_setting(p, "up", "0,0,1").has_value());
}

TEST(GuiScript, CompareModesAreValidatedAndMayBeEqual) {
  ViewParams p;
  EXPECT_EQ(p.compare_left, LightSampling::bsdf);  // the defaults: brute force | the robust one
  EXPECT_EQ(p.compare_right, LightSampling::mis);
  EXPECT_FALSE(apply_setting(p, "compare-left", "nee"));
  EXPECT_FALSE(apply_setting(p, "compare-right", "bsdf"));
  EXPECT_EQ(p.compare_left, LightSampling::nee);
  EXPECT_EQ(p.compare_right, LightSampling::bsdf);
  EXPECT_FALSE(apply_setting(p, "compare-right", "nee"));  // equal: allowed
  EXPECT_EQ(p.compare_right, LightSampling::nee);
  const auto err = apply_setting(p, "compare-left", "on");
  ASSERT_TRUE(err.has_value());
  EXPECT_NE(err->find("bsdf|nee|mis"), std::string::npos) << *err;
  EXPECT_EQ(p.compare_left, LightSampling::nee);
  EXPECT_TRUE(apply_setting(p, "compare-right", "MIS").has_value());  // names are lower case
  EXPECT_FALSE(p.compare);  // choosing the modes does not turn the split on
  EXPECT_THROW(parse_script("set compare-left both\n", "x"), ScriptError);
  EXPECT_NO_THROW(parse_script("set compare-left mis\nset compare-right mis\n", "x"));
}

// Every key setting_keys() lists is accepted with a typical value, and every
// one has a value here: a new setting must come with a test of its value.
TEST(GuiScript, EverySettingKeyTakesItsValue) {
  const std::map<std::string, std::string> example = {
      {"light-sampling", "nee"}, {"nee", "off"},         {"rr", "0.5"},         {"rr-start", "2"},
      {"max-bounces", "5"},      {"min-bounces", "2"},   {"filter", "tent"},     {"sampler", "sobol"},  {"path-loop", "batch"}, {"seed", "7"},         {"threads", "1"},
      {"env", "0.1,0.2,0.3"},    {"env-rotate", "45"},   {"env-scale", "2"},    {"sun-elevation", "30"},
      {"sun-azimuth", "-20"},    {"turbidity", "4"},     {"exposure", "-1"},     {"tonemap", "aces"},   {"view", "weight"},
      {"scale", "0.5"},          {"preview", "off"},     {"compare", "on"},     {"compare-left", "mis"},
      {"compare-right", "nee"},  {"split", "0.25"},      {"target-spp", "9"},   {"target-time", "2.5"},
      {"forever", "on"},         {"paused", "on"},       {"fov", "30"},         {"aperture", "0.5"},   {"focus-distance", "4"},  {"eye", "0,0,5"},
      {"target", "0,1,0"},       {"up", "0,1,0"},        {"panel", "off"},      {"overlay", "off"},
      {"path-lengths", "on"}};
  std::set<std::string> keys(setting_keys().begin(), setting_keys().end());
  EXPECT_EQ(keys.size(), setting_keys().size()) << "a key is listed twice";
  for (const std::string& k : setting_keys()) {
    const auto v = example.find(k);
    ASSERT_NE(v, example.end()) << "no example value for '" << k << "'";
    ViewParams p;
    EXPECT_FALSE(apply_setting(p, k, v->second).has_value()) << k << " " << v->second;
    EXPECT_TRUE(apply_setting(p, k, "@").has_value()) << k << " accepts anything";
  }
  EXPECT_EQ(example.size(), keys.size()) << "an example for a key setting_keys() does not list";
}

TEST(GuiKeys, NCyclesTheLightSamplingThroughAllModes) {
  ViewParams p;
  p.settings.light_sampling = LightSampling::bsdf;
  PanelActions a;
  const LightSampling expected[] = {LightSampling::nee, LightSampling::mis, LightSampling::bdpt, LightSampling::bsdf,
                                    LightSampling::nee};
  for (LightSampling e : expected) {
    ASSERT_TRUE(press_key("N", p, a));
    EXPECT_EQ(p.settings.light_sampling, e);
  }
  EXPECT_TRUE(press_key("n", p, a));  // letters in any case
  EXPECT_EQ(p.settings.light_sampling, LightSampling::mis);
  // N changes only the mode: no other setting, no one-shot action.
  ViewParams q;
  q.settings.light_sampling = LightSampling::mis;
  EXPECT_TRUE(same_settings(p.settings, q.settings));
  EXPECT_FALSE(a.screenshot || a.frame_scene || a.reset_camera || a.copy_command || a.quit || a.restart);
}

TEST(GuiKeys, EachShortcutDoesWhatTheKeyTableSays) {
  ViewParams p;
  PanelActions a;
  ASSERT_TRUE(press_key("B", p, a));
  EXPECT_TRUE(p.compare);
  ASSERT_TRUE(press_key("B", p, a));
  EXPECT_FALSE(p.compare);
  EXPECT_EQ(p.compare_left, LightSampling::bsdf);  // B never changes the sides' modes
  EXPECT_EQ(p.compare_right, LightSampling::mis);
  press_key("V", p, a);
  EXPECT_EQ(p.view, ViewMode::relative_error);
  press_key("V", p, a);
  press_key("V", p, a);
  EXPECT_EQ(p.view, ViewMode::beauty);
  press_key("T", p, a);
  EXPECT_EQ(p.display.tonemap, Tonemap((int(DisplaySettings{}.tonemap) + 1) % 3));
  press_key("+", p, a);
  press_key("+", p, a);
  press_key("-", p, a);
  EXPECT_FLOAT_EQ(p.display.exposure, 0.5f);
  for (int i = 0; i < 100; ++i) press_key("+", p, a);
  EXPECT_FLOAT_EQ(p.display.exposure, 20.0f);  // the range `set exposure` accepts
  press_key("Space", p, a);
  EXPECT_TRUE(p.paused);
  press_key("O", p, a);
  EXPECT_FALSE(p.show_overlay);
  press_key("tab", p, a);
  EXPECT_FALSE(p.show_panel);
  EXPECT_FALSE(a.frame_scene || a.reset_camera || a.screenshot || a.copy_command || a.quit);
  press_key("F", p, a);
  press_key("R", p, a);
  press_key("F12", p, a);
  press_key("C", p, a);
  press_key("Ctrl+Q", p, a);
  EXPECT_TRUE(a.frame_scene && a.reset_camera && a.screenshot && a.copy_command && a.quit);
  // Not a shortcut: nothing changes.
  const ViewParams before = p;
  PanelActions none;
  EXPECT_FALSE(press_key("Q", p, none));
  EXPECT_FALSE(press_key("", p, none));
  EXPECT_EQ(p.paused, before.paused);
  EXPECT_EQ(p.view, before.view);
  EXPECT_FALSE(none.quit || none.screenshot);
  // Every named key works, in the script too; an unknown one is a parse error naming the line.
  for (const std::string& k : key_names()) {
    ViewParams q;
    PanelActions b;
    EXPECT_TRUE(press_key(k, q, b)) << k;
    EXPECT_NO_THROW(parse_script("key " + k + "\n", "x")) << k;
  }
  try {
    parse_script("key N\nkey Q\n", "keys.txt");
    FAIL() << "no error";
  } catch (const ScriptError& e) {
    EXPECT_NE(std::string(e.what()).find("keys.txt:2: key: unknown key 'Q'"), std::string::npos) << e.what();
  }
}

// A folder tree like assets/: one scene per folder (named by the folder),
// several OBJs in one folder (folder/stem), folders without an OBJ skipped,
// and a second asset folder that adds new names but never repeats one.
TEST(GuiBundledScenes, FindsEveryObjOneFolderDownAndNamesItByItsFolder) {
  test::TempDir temp;
  struct {
    const test::TempDir& t;
    void write(const std::string& rel, const std::string& text) const {
      std::filesystem::create_directories((t.path() / rel).parent_path());
      t.write(rel, text);
    }
    std::filesystem::path path() const { return t.path(); }
  } dir{temp};
  const std::filesystem::path a = dir.path() / "assets", b = dir.path() / "installed";
  dir.write("assets/cornell-box/cornell-box.obj", "v 0 0 0\n");
  dir.write("assets/cornell-box/cornell-box.mtl", "");
  dir.write("assets/cornell-box/README.md", "");
  dir.write("assets/veach-mis/veach-mis.obj", "");
  dir.write("assets/pair/b.obj", "");
  dir.write("assets/pair/a.obj", "");
  dir.write("assets/textures/wood.png", "");
  dir.write("assets/top-level.obj", "");  // not in a scene folder
  dir.write("assets/deep/nested/inner.obj", "");  // two folders down
  dir.write("installed/cornell-box/another.obj", "");  // the name is taken: skipped
  dir.write("installed/cornell-caustics/cornell-caustics.obj", "");
  const auto scenes =
      find_bundled_scenes({a.string(), (dir.path() / "missing").string(), "", b.string(), a.string()});
  std::vector<std::string> names;
  for (const BundledScene& s : scenes) names.push_back(s.name);
  EXPECT_EQ(names, (std::vector<std::string>{"cornell-box", "pair/a", "pair/b", "veach-mis", "cornell-caustics"}));
  ASSERT_EQ(scenes.size(), 5u);
  EXPECT_EQ(std::filesystem::path(scenes[0].path), a / "cornell-box" / "cornell-box.obj");
  EXPECT_EQ(std::filesystem::path(scenes[4].path), b / "cornell-caustics" / "cornell-caustics.obj");
  ASSERT_NE(find_scene_by_name(scenes, "veach-mis"), nullptr);
  EXPECT_EQ(std::filesystem::path(find_scene_by_name(scenes, "veach-mis")->path), a / "veach-mis" / "veach-mis.obj");
  EXPECT_EQ(find_scene_by_name(scenes, "inner"), nullptr);
  EXPECT_TRUE(find_bundled_scenes({(dir.path() / "missing").string()}).empty());
  // The source tree's own assets: the Cornell box at least, whatever else exists.
  const auto real = find_bundled_scenes({PATHVIEW_ASSETS_DIR});
  ASSERT_NE(find_scene_by_name(real, "cornell-box"), nullptr);
  EXPECT_TRUE(std::filesystem::exists(find_scene_by_name(real, "cornell-box")->path));
  // The viewer's search path starts with that folder.
  EXPECT_EQ(bundled_scene_folders().front(), PATHVIEW_ASSETS_DIR);
}

TEST(GuiScreenshot, AutomaticNamesAreNumberedPastExistingOnes) {
  test::TempDir dir;
  const auto now = std::chrono::system_clock::now();
  const std::string folder = dir.path().string() + "/";
  const ScreenshotPaths first = screenshot_paths(folder, now);
  EXPECT_NE(first.png.find("pathview-0001-"), std::string::npos) << first.png;
  EXPECT_EQ(first.exr.substr(0, first.exr.size() - 4), first.png.substr(0, first.png.size() - 4));
  std::ofstream(dir.path() / "pathview-0041-older.json") << "{}";
  const ScreenshotPaths next = screenshot_paths(dir.path().string(), now);
  EXPECT_NE(next.png.find("pathview-0042-"), std::string::npos) << next.png;
  // An explicit file name is used as given.
  EXPECT_EQ(screenshot_paths(dir.path().string() + "/mine.png", now).json, dir.path().string() + "/mine.json");
}

SessionFrame two_pixel_frame() {
  SessionFrame f;
  SideFrame s;
  s.width = 2;
  s.height = 1;
  s.sums = {vec4(0.5f, 1.0f, 2.0f, 2.0f), vec4(0.0f)};  // mean (0.25, 0.5, 1); nothing
  s.pixel_relmse = {1e-4f, -1.0f};
  s.max_weight = 2.0f;
  f.sides = {s};
  return f;
}

TEST(GuiViewImage, BeautyIsTheCoreTonemapOfTheMean) {
  const SessionFrame f = two_pixel_frame();
  DisplayOptions o;
  o.display.exposure = 1.0f;
  o.display.tonemap = Tonemap::aces;
  const ViewImage img = make_view_image(f, o);
  ASSERT_EQ(img.width, 2);
  const glm::u8vec3 expected = to_display_srgb8(vec3(0.25f, 0.5f, 1.0f), o.display);
  EXPECT_EQ(img.rgb[0], expected.x);
  EXPECT_EQ(img.rgb[1], expected.y);
  EXPECT_EQ(img.rgb[2], expected.z);
  EXPECT_EQ(img.rgb[3], 0);  // no sample: black
  EXPECT_EQ(img.linear.at(0, 0), vec3(0.25f, 0.5f, 1.0f));
}

TEST(GuiViewImage, HeatmapAndWeightViews) {
  const SessionFrame f = two_pixel_frame();
  DisplayOptions o;
  o.view = ViewMode::relative_error;
  // relMSE 1e-4 (1% relative error) sits a quarter of the way up the log
  // scale 1e-6 .. 100 (0.1% .. 1000%).
  EXPECT_NEAR(relmse_to_unit(1e-4f), 0.25f, 1e-6f);
  const glm::u8vec3 c = display_pixel(f.sides[0], 0, 0, o);
  const vec3 h = heatmap_color(0.25f);
  EXPECT_NEAR(c.x, h.x * 255.0f, 1.0f);
  EXPECT_NEAR(c.z, h.z * 255.0f, 1.0f);
  EXPECT_EQ(display_pixel(f.sides[0], 1, 0, o), glm::u8vec3(0));  // undefined: black
  o.view = ViewMode::sample_weight;
  EXPECT_EQ(display_pixel(f.sides[0], 0, 0, o), glm::u8vec3(255));
  EXPECT_EQ(display_pixel(f.sides[0], 1, 0, o), glm::u8vec3(0));
}

TEST(GuiConvergence, SlopeOfInverseSquareRootIsMinusOneHalf) {
  std::vector<ConvergencePoint> points;
  for (int i = 1; i <= 40; ++i) points.push_back({0.1 * i, 0.3 / std::sqrt(0.1 * i)});
  const auto slope = fit_loglog_slope(points);
  ASSERT_TRUE(slope.has_value());
  EXPECT_NEAR(*slope, -0.5, 1e-9);
  EXPECT_FALSE(fit_loglog_slope({{1.0, 0.1}, {2.0, 0.07}}).has_value());
}

}  // namespace
}  // namespace pv
