// The viewer's window-free parts: orbit camera, script parsing, screenshot
// names, the CPU mirror of the display shader, the convergence slope fit.
#include "convergence_plot.h"
#include "orbit_camera.h"
#include "screenshot.h"
#include "script.h"
#include "test_util.h"
#include "view_image.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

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
  s.pixel_error = {0.01f, -1.0f};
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
  // 1% error sits a third of the way up the log scale 0.1% .. 100%.
  EXPECT_NEAR(error_to_unit(0.01f), 1.0f / 3.0f, 1e-6f);
  const glm::u8vec3 c = display_pixel(f.sides[0], 0, 0, o);
  const vec3 h = heatmap_color(1.0f / 3.0f);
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
