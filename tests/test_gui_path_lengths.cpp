// The viewer's path-length controls end to end (Xvfb): ] and [ step one
// term (min = max bounces), the screenshot's JSON carries the energy-by-
// length table, and the panel draws its two charts; the paths are counted
// only while the charts are open, and that changes no pixel.
#include "film/image_io.h"
#include "gui_util.h"
#include "key_actions.h"
#include "test_util.h"

#include <gtest/gtest.h>

namespace pv {
namespace {

using test::load_json;
using test::load_png;

// Pixels of the panel (right of the image) of exactly this colour: the
// charts fill their bars with flat colours no other widget uses.
int panel_pixels(const test::Rgb8Image& w, int image_width, glm::ivec3 colour) {
  int n = 0;
  for (int y = 0; y < w.height; ++y)
    for (int x = image_width; x < w.width; ++x) n += w.at(x, y) == colour;
  return n;
}

// ] from a range shows its shortest length alone, then steps up; [ steps
// down and stops at 0 (the light seen directly).
TEST(GuiPathLengths, BracketKeysStepASingleTerm) {
  ViewParams p;
  PanelActions a;
  auto range = [&] { return std::pair{p.settings.min_bounces, p.settings.max_bounces}; };
  ASSERT_EQ(range(), (std::pair{0, -1}));
  ASSERT_TRUE(press_key("]", p, a));
  EXPECT_EQ(range(), (std::pair{0, 0}));
  press_key("]", p, a);
  press_key("]", p, a);
  EXPECT_EQ(range(), (std::pair{2, 2}));
  press_key("[", p, a);
  press_key("[", p, a);
  press_key("[", p, a);
  EXPECT_EQ(range(), (std::pair{0, 0}));
  p.settings.min_bounces = 3;
  p.settings.max_bounces = 6;
  ASSERT_TRUE(press_key("[", p, a));
  EXPECT_EQ(range(), (std::pair{3, 3}));
  EXPECT_FALSE(validate(p.settings));
}

TEST(GuiPathLengths, BracketKeysStepOneTermAndThePanelChartsTheTable) {
  REQUIRE_XVFB();
  test::TempDir dir;
  const auto d = dir.path();
  auto state = [&](const char* name) { return (d / name).string(); };
  constexpr int kWidth = 160, kHeight = 760;  // tall: the panel shows the charts
  const std::string script = "set path-lengths on\nset target-spp 4\nwait-spp 2\ndump-state " + state("full.json") +  //
                             "\nkey ]\nwait-spp 1\ndump-state " + state("t0.json") +              //
                             "\nkey ]\nkey ]\nwait-spp 1\ndump-state " + state("t2.json") +       //
                             "\nkey [\nwait-spp 1\ndump-state " + state("t1.json") +              //
                             "\nset min-bounces 0\nset max-bounces -1\nset target-spp 32\nwait-spp 32\nscreenshot " +
                             state("shot.png") + "\nscreenshot-window " + state("window.png") + "\nquit\n";
  const auto r = test::run_viewer(dir, script, kWidth, kHeight);
  ASSERT_EQ(r.status, 0) << r.err;

  auto bounces = [&](const char* name) {
    const nlohmann::json j = load_json(state(name));
    EXPECT_FALSE(j.is_null() || j.is_discarded()) << name;
    if (j.is_null() || j.is_discarded()) return std::pair{-99, -99};
    return std::pair{j["settings"]["min_bounces"].get<int>(), j["settings"]["max_bounces"].get<int>()};
  };
  EXPECT_EQ(bounces("full.json"), (std::pair{0, -1}));
  EXPECT_EQ(bounces("t0.json"), (std::pair{0, 0})) << "] from the full range: its shortest term alone";
  EXPECT_EQ(bounces("t2.json"), (std::pair{2, 2}));
  EXPECT_EQ(bounces("t1.json"), (std::pair{1, 1}));

  // The screenshot's JSON has the table: 33 lengths, every path alive at 0.
  const nlohmann::json shot = load_json(state("shot.json"));
  ASSERT_FALSE(shot.is_null() || shot.is_discarded()) << r.err;
  ASSERT_TRUE(shot.contains("path_lengths")) << shot.dump();
  const auto& lengths = shot["path_lengths"]["lengths"];
  ASSERT_EQ(lengths.size(), 33u);
  EXPECT_EQ(lengths[0]["alive"].get<uint64_t>(), shot["paths"].get<uint64_t>());
  EXPECT_GT(lengths[1]["share"].get<double>(), lengths[4]["share"].get<double>());
  ASSERT_TRUE(shot["path_lengths"]["fit"].is_object());
  const double rho = shot["path_lengths"]["fit"]["rho"].get<double>();
  EXPECT_GT(rho, 0.2);
  EXPECT_LT(rho, 0.9);

  // The window shows both charts: the share bars, and the roulette and escape bars.
  const test::Rgb8Image w = load_png(state("window.png"));
  ASSERT_GT(w.width, kWidth) << r.err;
  EXPECT_GT(panel_pixels(w, kWidth, {90, 220, 200}), 200) << "share bars";
  EXPECT_GT(panel_pixels(w, kWidth, {255, 170, 60}), 50) << "roulette bars";
  EXPECT_GT(panel_pixels(w, kWidth, {90, 170, 255}), 50) << "escape bars";
}

// The chart is closed at first and nothing is counted. Opened while the
// render runs, it counts every path of the passes from then on, exactly;
// closed and opened again, it starts afresh. The image is bit for bit the
// one a render with the chart closed throughout makes.
TEST(GuiPathLengths, ChartCountsThePathsSinceItOpenedAndChangesNoPixel) {
  REQUIRE_XVFB();
  test::TempDir dir;
  const auto d = dir.path();
  auto state = [&](const char* name) { return (d / name).string(); };
  constexpr int kWidth = 160, kHeight = 760, kSpp = 16;
  constexpr uint64_t kPassPaths = uint64_t(kWidth) * kHeight;
  const std::string args = "--spp " + std::to_string(kSpp) + " --seed 11";

  const auto closed = test::run_viewer(dir, "wait-spp 16\nscreenshot " + state("closed.png") + "\ndump-state " +
                                                state("closed-state.json") + "\nquit\n",
                                       kWidth, kHeight, args);
  ASSERT_EQ(closed.status, 0) << closed.err;
  const std::string script = "wait-spp 2\nset path-lengths on\nwait-spp 6\ndump-state " + state("open-state.json") +
                             "\nset path-lengths off\nwait-spp 8\nset path-lengths on\nwait-spp 16\nscreenshot " +
                             state("toggled.png") + "\nscreenshot-window " + state("window.png") + "\ndump-state " +
                             state("reopened-state.json") + "\nquit\n";
  const auto toggled = test::run_viewer(dir, script, kWidth, kHeight, args);
  ASSERT_EQ(toggled.status, 0) << toggled.err;

  const nlohmann::json c = load_json(state("closed-state.json"));
  ASSERT_TRUE(c.is_object()) << closed.err;
  EXPECT_FALSE(c["path_length_chart"].get<bool>());
  EXPECT_FALSE(c["sides"][0].contains("path_lengths")) << "counted with the chart closed";
  const nlohmann::json closed_shot = load_json(state("closed.json"));
  ASSERT_TRUE(closed_shot.is_object()) << closed.err;
  EXPECT_FALSE(closed_shot.contains("path_lengths"));

  for (const char* name : {"open-state.json", "reopened-state.json"}) {
    SCOPED_TRACE(name);
    const nlohmann::json j = load_json(state(name));
    ASSERT_TRUE(j.is_object()) << toggled.err;
    EXPECT_TRUE(j["path_length_chart"].get<bool>());
    const nlohmann::json& side = j["sides"][0];
    ASSERT_TRUE(side.contains("path_lengths")) << side.dump();
    const auto& t = side["path_lengths"];
    const uint64_t counted = t["counted_paths"], since = t["paths_since_start"], from = t["from_spp"];
    const uint64_t spp = side["spp"];
    EXPECT_EQ(counted, since);
    EXPECT_EQ(counted, (spp - from) * kPassPaths) << "whole passes since the chart opened";
    EXPECT_GT(counted, 0u);
    EXPECT_GE(from, std::string(name) == "open-state.json" ? 2u : 8u) << "counted before the chart opened";
  }

  // The screenshot's JSON says which paths its table counts.
  const nlohmann::json shot = load_json(state("toggled.json"));
  ASSERT_TRUE(shot.is_object()) << toggled.err;
  ASSERT_TRUE(shot.contains("path_lengths"));
  EXPECT_EQ(shot["path_lengths"]["lengths"][0]["alive"], shot["path_lengths"]["counted_paths"]);
  EXPECT_GE(shot["path_lengths"]["counted_from_spp"].get<uint64_t>(), 8u);

  // Bit for bit the same linear image.
  const Image a = read_exr(state("closed.exr")), b = read_exr(state("toggled.exr"));
  ASSERT_EQ(a.width, kWidth);
  ASSERT_EQ(b.width, kWidth);
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  size_t differ = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) differ += a.pixels[i] != b.pixels[i];
  EXPECT_EQ(differ, 0u) << "pixels changed by counting path lengths";

  // The charts draw the reopened count.
  const test::Rgb8Image w = load_png(state("window.png"));
  ASSERT_GT(w.width, kWidth) << toggled.err;
  EXPECT_GT(panel_pixels(w, kWidth, {90, 220, 200}), 200) << "share bars";
  EXPECT_GT(panel_pixels(w, kWidth, {90, 170, 255}), 50) << "escape bars";
}

}  // namespace
}  // namespace pv
