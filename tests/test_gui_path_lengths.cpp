// The viewer's path-length controls end to end (Xvfb): ] and [ step one
// term (min = max bounces), the screenshot's JSON carries the energy-by-
// length table, and the panel draws its two charts.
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
  const std::string script = "set target-spp 4\nwait-spp 2\ndump-state " + state("full.json") +  //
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

}  // namespace
}  // namespace pv
