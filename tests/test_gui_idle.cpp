// The viewer draws only when something needs a frame (Xvfb): a finished or
// paused render leaves the window asleep, and each pass that lands wakes it.
#include "gui_util.h"
#include "test_util.h"

#include <gtest/gtest.h>

namespace pv {
namespace {

using test::load_json;

// A few frames settle ImGui after the script's own steps; a window drawing
// at display rate would draw about 60 over the same second.
constexpr uint64_t kIdleFrames = 8;

TEST(GuiIdle, AFinishedOrPausedWindowSleepsAndEachPassWakesIt) {
  REQUIRE_XVFB();
  test::TempDir dir;
  auto state = [&](const char* name) { return (dir.path() / name).string(); };
  const std::string script = "set target-spp 4\nwait-spp 4\nwait-seconds 0.3\ndump-state " + state("a.json") +
                             "\nwait-seconds 1\ndump-state " + state("b.json") +  // finished
                             "\nset target-spp 24\nwait-spp 24\ndump-state " + state("c.json") +  // passes land
                             "\nset forever on\nwait-spp 26\npause\nwait-seconds 0.3\ndump-state " + state("d.json") +
                             "\nwait-seconds 1\ndump-state " + state("e.json") + "\nquit\n";  // paused
  const auto r = test::run_viewer(dir, script, 256, 256);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json a = load_json(state("a.json")), b = load_json(state("b.json")), c = load_json(state("c.json")),
                       d = load_json(state("d.json")), e = load_json(state("e.json"));
  for (const nlohmann::json* j : {&a, &b, &c, &d, &e}) ASSERT_TRUE(j->is_object()) << r.err;
  auto frames = [](const nlohmann::json& j) { return j["frames"].get<uint64_t>(); };

  EXPECT_EQ(a["state"], "finished");
  EXPECT_EQ(b["spp"], 4);
  EXPECT_LE(frames(b) - frames(a), kIdleFrames) << "a finished render's window kept drawing";

  // 20 passes of 256 x 256, each handed over as it lands: the window shows them.
  EXPECT_EQ(c["spp"], 24);
  EXPECT_GE(frames(c) - frames(b), 5u) << "the passes did not wake the window";

  EXPECT_EQ(d["state"], "paused");
  EXPECT_EQ(e["state"], "paused");
  EXPECT_LE(frames(e) - frames(d), kIdleFrames) << "a paused render's window kept drawing";
}

// wait-frames counts drawn frames: the window draws them without waiting
// for anything, as many as asked.
TEST(GuiIdle, WaitFramesStillDrawsEveryFrame) {
  REQUIRE_XVFB();
  test::TempDir dir;
  auto state = [&](const char* name) { return (dir.path() / name).string(); };
  const std::string script = "set target-spp 1\nwait-spp 1\nwait-seconds 0.2\ndump-state " + state("a.json") +
                             "\nwait-frames 30\ndump-state " + state("b.json") + "\nquit\n";
  const auto r = test::run_viewer(dir, script, 64, 64);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json a = load_json(state("a.json")), b = load_json(state("b.json"));
  ASSERT_TRUE(a.is_object() && b.is_object()) << r.err;
  EXPECT_GE(b["frames"].get<uint64_t>() - a["frames"].get<uint64_t>(), 30u);
  EXPECT_LE(b["frames"].get<uint64_t>() - a["frames"].get<uint64_t>(), 32u);
}

}  // namespace
}  // namespace pv
