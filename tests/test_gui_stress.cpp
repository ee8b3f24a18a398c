// The render threads against the window thread, for ThreadSanitizer (and
// useful in any build): restarts, pauses, stop rules, camera and settings
// changes and screenshots arriving while a pass runs, first on the render
// session alone and then through the real viewer under Xvfb with a script that
// leaves almost no frames between changes. Under TSan a race makes the viewer
// exit with status 66 and prints the report, so `status == 0` is the check.
#include "gui_util.h"
#include "load/load_obj.h"
#include "orbit_camera.h"
#include "render_session.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>

namespace pv {
namespace {

namespace fs = std::filesystem;

std::shared_ptr<const PreparedScene> cornell_box() {
  static auto scene = prepare_scene(load_obj(std::string(PATHVIEW_ASSETS_DIR) + "/cornell-box/cornell-box.obj"));
  return scene;
}

// Waits (without a time limit: ctest's timeout is the backstop) until the
// session shows a frame of its current job, started since the last wait, and
// has finished it. Needs the session unpaused with an at_spp stop rule.
std::shared_ptr<const SessionFrame> wait_finished(const RenderSession& session) {
  for (;;) {
    const SessionState state = session.state();
    auto frame = session.latest();
    if (state == SessionState::finished && frame && frame->generation == session.generation())
      return frame;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

void expect_whole_and_finite(const SessionFrame& f) {
  ASSERT_FALSE(f.sides.empty());
  for (const SideFrame& s : f.sides) {
    ASSERT_EQ(s.sums.size(), size_t(s.width) * size_t(s.height));
    ASSERT_EQ(s.pixel_relmse.size(), s.sums.size());
    for (const vec4& v : s.sums) ASSERT_TRUE(std::isfinite(v.x + v.y + v.z + v.w));
    EXPECT_EQ(s.stats.nonfinite, 0u);
  }
}

TEST(GuiStress, SessionTakesRestartsPausesAndStopRulesWhileAPassRuns) {
  const auto scene = cornell_box();
  RenderJob job;
  job.scene = scene;
  job.settings.width = 40;
  job.settings.height = 32;
  job.settings.threads = 2;
  job.settings.max_bounces = 6;
  job.camera = *scene->scene.camera;
  RenderSession session;
  session.start(job);

  const int rounds = test::samples(240, 4);
  uint64_t last_serial = 0;
  for (int i = 0; i < rounds; ++i) {
    job.settings.seed = uint64_t(i);
    job.settings.light_sampling = LightSampling(i % 3);
    job.settings.width = 40 + (i % 5) * 4;  // the film changes size under the reader
    job.compare = i % 7 == 0;
    job.compare_left = LightSampling((i / 7) % 3);  // every pair of modes, equal ones too
    job.compare_right = LightSampling((i / 21) % 3);
    job.preview = i % 4 == 1;
    job.camera = orbit(job.camera, 3.0f, i % 2 ? 1.0f : -1.0f);
    session.start(job);
    session.set_paused(i % 9 == 4);
    StopRule rule;
    if (i % 5 == 2) {
      rule.kind = StopRule::Kind::at_spp;
      rule.target_spp = 1 + i % 3;
    }
    session.set_stop_rule(rule);
    // Read whatever the worker published last while it keeps rendering.
    if (auto f = session.latest()) {
      EXPECT_GE(f->serial, last_serial);
      last_serial = f->serial;
      expect_whole_and_finite(*f);
    }
    if (i % 20 == 19) {  // now and then let a job settle, so passes complete
      session.set_paused(false);
      StopRule at2;
      at2.kind = StopRule::Kind::at_spp;
      at2.target_spp = 2;
      session.set_stop_rule(at2);
      const auto f = wait_finished(session);
      EXPECT_EQ(f->spp(), 2u);
      expect_whole_and_finite(*f);
    }
  }

  // The last job renders to its stop rule with the last settings.
  session.set_paused(false);
  StopRule at3;
  at3.kind = StopRule::Kind::at_spp;
  at3.target_spp = 3;
  session.set_stop_rule(at3);
  job.compare = true;
  job.preview = false;
  session.start(job);
  const auto f = wait_finished(session);
  EXPECT_EQ(session.state(), SessionState::finished);
  EXPECT_EQ(f->generation, uint64_t(rounds) + 2u);
  ASSERT_EQ(f->sides.size(), 2u);
  EXPECT_EQ(f->sides[0].light_sampling, job.compare_left);
  EXPECT_EQ(f->sides[1].light_sampling, job.compare_right);
  EXPECT_EQ(f->sides[0].stats.passes, 3u);
  EXPECT_EQ(f->sides[1].stats.passes, 3u);
  EXPECT_EQ(f->sides[0].width, job.settings.width);
  EXPECT_EQ(f->settings.seed, job.settings.seed);
  expect_whole_and_finite(*f);
}

TEST(GuiStress, ViewerTakesChangesAndScreenshotsDuringPasses) {
  REQUIRE_XVFB();
  test::TempDir dir;
  const fs::path d = dir.path();
  const int rounds = test::samples(40, 4);
  std::ostringstream script;
  // Forever: a pass is always running when the next change arrives.
  script << "set forever on\nwait-spp 1\n";
  int shots = 0;
  for (int i = 0; i < rounds; ++i) {
    script << "set threads " << i % 3 << "\n"
           << "orbit 7 " << (i % 2 ? 3 : -3) << "\n"
           << "set exposure " << (i % 4) * 0.5 - 0.75 << "\n"
           << "screenshot " << (d / ("shot-" + std::to_string(shots++) + ".png")).string() << "\n"
           << "key N\n"  // bsdf -> nee -> mis, as the user presses it
           << "set compare-" << (i % 2 ? "left " : "right ") << to_string(LightSampling(i % 3)) << "\n"
           << "wait-frames 0\n";
    if (i % 4 == 0) script << "set compare " << (i % 8 ? "off" : "on") << "\nset split 0.4\n";
    if (i % 5 == 1) script << "set target-spp 1\nwait-frames 1\nset forever on\n";  // stop, then restart
    if (i % 6 == 2) script << "pause\nscreenshot " << (d / ("shot-" + std::to_string(shots++) + ".png")).string()
                           << "\nresume\n";
    script << "set scale " << (i % 3 ? "1" : "0.5") << "\n"
           << "dolly " << (i % 2 ? "0.97" : "1.03") << "\n"
           << "set view " << (i % 5 == 3 ? "error" : "beauty") << "\n"
           << "wait-frames " << i % 2 << "\n";
    if (i % 10 == 9) script << "resize " << 64 + 8 * (i % 3) << " 64\nwait-frames 1\n";
  }
  script << "set compare off\nset view beauty\nset scale 1\nset target-spp 2\nwait-spp 2\ndump-state "
         << (d / "s.json").string() << "\nquit\n";

  const auto r = test::run_viewer(dir, script.str(), 64, 64);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("WARNING: ThreadSanitizer"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("runtime error"), std::string::npos) << r.err;
  const auto s = test::load_json((d / "s.json").string());
  ASSERT_TRUE(s.is_object()) << r.err;
  EXPECT_EQ(s["last_error"].get<std::string>(), "") << r.err;
  EXPECT_EQ(s["screenshots"].size(), size_t(shots));
  EXPECT_GE(s["restarts"].get<int>(), 2 * rounds);
  EXPECT_TRUE(s["displayed_is_current"].get<bool>());
  EXPECT_EQ(s["spp"].get<int>(), 2);
  EXPECT_EQ(s["nonfinite_samples_total"].get<uint64_t>(), 0u);
  for (int i = 0; i < shots; ++i) {
    const test::Rgb8Image img = test::load_png((d / ("shot-" + std::to_string(i) + ".png")).string());
    EXPECT_GE(img.width, 4) << i;  // a preview frame is a quarter of 32 (scale 0.5) at the least
    EXPECT_GE(img.height, 4) << i;
  }
}

}  // namespace
}  // namespace pv
