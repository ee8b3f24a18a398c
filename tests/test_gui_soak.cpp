// Soak: the viewer under Xvfb for a few thousand frames of seeded random
// settings, camera motion, screenshots and window resizes. It must exit 0,
// never produce a non-finite sample, and its resident memory must stay flat
// once warmed up (checked from the VmRSS the viewer reports in dump-state).
// PATHVIEW_SOAK_SEED overrides the seed (to reproduce or widen a failure);
// PATHVIEW_SOAK_OUT=FOLDER keeps the script, screenshots and states there.
#include "gui_util.h"
#include "script.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace pv {
namespace {

namespace fs = std::filesystem;

// After warm-up the viewer's RSS may move with the window size and allocator
// caching, but not grow with the number of frames, restarts or screenshots.
constexpr long long kRssGrowthBoundKib = 24 * 1024;

// Under a sanitizer shadow memory and quarantine make RSS meaningless. (GCC
// says so by __SANITIZE_*__, clang by __has_feature.)
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define PV_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define PV_SANITIZED 1
#endif
#endif
#if defined(PV_SANITIZED)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

struct SoakPlan {
  std::string script;
  int frames = 0;                         // frames the script waits for, at least
  std::vector<std::string> checkpoints;   // dump-state files in order; the first right after warm-up
  std::vector<std::string> screenshots;   // PNGs the script saves
  int final_width = 0, final_height = 0;  // the viewport after the last resize
};

uint64_t soak_seed() {
  const char* v = std::getenv("PATHVIEW_SOAK_SEED");
  return v && *v ? std::strtoull(v, nullptr, 10) : 20240611ull;
}

// The script: until `frames` frames are planned, one to three random changes
// then a short wait (0-6 frames), so most changes land while a pass runs; a
// dump-state after warm-up (a fifth of the frames) and every tenth after; at
// the end a settled render at a known size, a screenshot and a last dump.
SoakPlan make_soak_plan(uint64_t seed, int frames, int final_spp, const fs::path& dir) {
  std::mt19937_64 rng(seed);
  auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  auto integer = [&](int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); };
  auto pick = [&](std::initializer_list<const char*> options) {
    return std::string(options.begin()[integer(0, int(options.size()) - 1)]);
  };
  auto fixed = [](double v) {
    std::ostringstream s;
    s.precision(3);
    s << std::fixed << v;
    return s.str();
  };

  SoakPlan plan;
  std::ostringstream out;
  // Something to show (and save) before the first change.
  out << "# pathview soak, seed " << seed << "\nset forever on\nwait-spp 1\n";
  double log_distance = 0.0;  // dolly drift, pulled back towards the start
  int shot = 0;
  const int checkpoint_every = std::max(frames / 10, 20);
  const int warm_up = frames / 5;
  int next_checkpoint = warm_up;

  auto set_random = [&] {
    switch (integer(0, 32)) {
      case 20: out << "set min-bounces 0"; break;  // at most max-bounces, whatever that is now
      case 21: out << "set env-rotate " << fixed(uniform(-360.0, 360.0)); break;
      case 22: out << "set env-scale " << fixed(uniform(0.25, 2.0)); break;
      case 23: out << "set sun-elevation " << fixed(uniform(0.0, 90.0)); break;
      case 24: out << "set sun-azimuth " << fixed(uniform(-180.0, 180.0)); break;
      case 25: out << "set turbidity " << fixed(uniform(2.0, 10.0)); break;
      case 26: out << "set env " << pick({"sky", "auto"}); break;
      case 27: out << "set sampler " << pick({"independent", "sobol"}); break;
      case 30: out << "set path-loop " << pick({"scalar", "batch"}); break;
      case 31: out << "set aperture " << (integer(0, 2) ? std::string("0") : fixed(uniform(0.0, 40.0))); break;
      case 32: out << "set focus-distance " << fixed(uniform(100.0, 2000.0)); break;
      case 0: out << "set nee " << pick({"on", "off"}); break;
      case 17: out << "set light-sampling " << pick({"bsdf", "nee", "mis"}); break;
      case 18: out << "set compare-left " << pick({"bsdf", "nee", "mis"}); break;
      case 19: out << "set compare-right " << pick({"bsdf", "nee", "mis"}); break;
      case 1: out << "set rr " << fixed(uniform(0.0, 0.9)); break;
      case 2: out << "set rr-start " << integer(0, 5); break;
      case 3: out << "set max-bounces " << integer(0, 12); break;
      case 4: out << "set filter " << pick({"box", "tent", "gaussian"}); break;
      case 5: out << "set seed " << integer(0, 1 << 20); break;
      case 6: out << "set threads " << integer(0, 3); break;
      case 7: out << "set env " << fixed(uniform(0, 2)) << "," << fixed(uniform(0, 2)) << "," << fixed(uniform(0, 2)); break;
      case 8: out << "set exposure " << fixed(uniform(-3.0, 3.0)); break;
      case 9: out << "set tonemap " << pick({"none", "reinhard", "aces"}); break;
      case 10: out << "set view " << pick({"beauty", "beauty", "error", "weight"}); break;
      case 11: out << "set scale " << fixed(uniform(0.25, 1.25)); break;
      case 12: out << "set preview " << pick({"on", "off"}); break;
      case 13: out << "set compare " << pick({"on", "off", "off"}); break;
      case 14: out << "set split " << fixed(uniform(0.0, 1.0)); break;
      case 15: out << "set fov " << fixed(uniform(15.0, 100.0)); break;
      case 16:  // a stop rule: the render finishes, then restarts with the next change
        if (integer(0, 1)) out << "set target-spp " << integer(1, 16);
        else out << "set forever on";
        break;
      default: out << "set " << pick({"panel", "overlay", "paused", "path-lengths"}) << " " << pick({"on", "off", "off"}); break;
    }
    out << "\n";
  };

  while (plan.frames < frames) {
    for (int n = integer(1, 3); n > 0; --n) {
      const int what = integer(0, 99);
      if (what < 30) {
        out << "orbit " << fixed(uniform(-60, 60)) << " " << fixed(uniform(-30, 30)) << "\n";
      } else if (what < 40) {
        const double step = uniform(-0.3, 0.3) - 0.3 * log_distance;
        log_distance += step;
        out << "dolly " << fixed(std::exp(step)) << "\n";
      } else if (what < 48) {
        out << "pan " << fixed(uniform(-0.2, 0.2)) << " " << fixed(uniform(-0.2, 0.2)) << "\n";
      } else if (what < 50) {
        out << "reset-camera\n";
        log_distance = 0.0;
      } else if (what < 85) {
        set_random();
      } else if (what < 91) {
        out << "resize " << integer(48, 176) << " " << integer(48, 144) << "\n";
      } else if (what < 93) {
        // A shortcut as the user presses it (not S/C/Ctrl+Q: files, clipboard, quit).
        out << "key " << pick({"N", "N", "B", "V", "T", "+", "-", "O", "Tab", "Space", "F", "R"}) << "\n";
      } else if (what < 96) {
        const std::string path = (dir / ("soak-" + std::to_string(shot++) + ".png")).string();
        out << "screenshot " << path << "\n";
        plan.screenshots.push_back(path);
        ++plan.frames;
      } else {
        out << pick({"pause", "resume", "resume"}) << "\n";
      }
    }
    const int wait = integer(0, 6);
    out << "wait-frames " << wait << "\n";
    plan.frames += wait + 1;
    if (plan.frames >= next_checkpoint) {
      const std::string path = (dir / ("state-" + std::to_string(plan.checkpoints.size()) + ".json")).string();
      out << "dump-state " << path << "\n";
      plan.checkpoints.push_back(path);
      next_checkpoint += checkpoint_every;
    }
  }
  // A known end: full-quality beauty view, a settled render, a last screenshot.
  plan.final_width = 160;
  plan.final_height = 120;
  out << "set panel off\nset paused off\nset view beauty\nset scale 1\nset compare off\nset exposure 0\n"
         "set tonemap none\nset env 0,0,0\nset max-bounces 8\nset nee on\nreset-camera\nresize "
      << plan.final_width << " " << plan.final_height << "\nwait-frames 30\nset target-spp " << final_spp
      << "\nwait-spp " << final_spp << "\n";
  const std::string last_shot = (dir / "soak-final.png").string();
  out << "screenshot " << last_shot << "\n";
  plan.screenshots.push_back(last_shot);
  const std::string last_state = (dir / ("state-" + std::to_string(plan.checkpoints.size()) + ".json")).string();
  out << "dump-state " << last_state << "\nquit\n";
  plan.checkpoints.push_back(last_state);
  plan.script = out.str();
  return plan;
}

TEST(GuiSoak, PlanIsSeededAndCoversEveryKindOfChange) {
  const fs::path d = "/nonexistent";
  const SoakPlan a = make_soak_plan(7, 2000, 4, d), b = make_soak_plan(7, 2000, 4, d), c = make_soak_plan(8, 2000, 4, d);
  EXPECT_EQ(a.script, b.script);
  EXPECT_NE(a.script, c.script);
  EXPECT_GE(a.frames, 2000);
  EXPECT_GE(a.checkpoints.size(), 10u);
  EXPECT_GE(a.screenshots.size(), 10u);
  for (const char* cmd : {"\norbit ", "\ndolly ", "\npan ", "\nreset-camera\n", "\nresize ", "\nscreenshot ",
                          "\npause\n", "\nresume\n", "\nwait-frames 0\n", "\nkey N\n", "\nkey B\n"})
    EXPECT_NE(a.script.find(cmd), std::string::npos) << cmd;
  // Every setting the viewer knows, but the camera vectors (orbit, pan and
  // reset-camera move those) and target-time (it would tie the run to time).
  for (const std::string& key : setting_keys()) {
    if (key == "eye" || key == "target" || key == "up" || key == "target-time") continue;
    EXPECT_NE(a.script.find("\nset " + key + " "), std::string::npos) << key;
  }
  // The viewer's own parser accepts it (every `set` value is checked there).
  EXPECT_NO_THROW(parse_script(a.script, "soak"));
}

TEST(GuiSoak, ThousandsOfFramesOfRandomChangesNoCrashNoLeakNoNonFiniteSample) {
  REQUIRE_XVFB();
  test::TempDir temp;
  const char* keep = std::getenv("PATHVIEW_SOAK_OUT");
  const fs::path out = keep && *keep ? fs::path(keep) : temp.path();
  fs::create_directories(out);
  const uint64_t seed = soak_seed();
  const int frames = test::quick_tests() ? 300 : 2400;
  const int final_spp = test::quick_tests() ? 4 : 16;
  const SoakPlan plan = make_soak_plan(seed, frames, final_spp, out);
  if (keep && *keep) std::ofstream(out / "script.txt") << plan.script;
  const auto r = test::run_viewer(temp, plan.script, 96, 96);
  ASSERT_EQ(r.status, 0) << "seed " << seed << "\n" << r.err;

  std::vector<nlohmann::json> states;
  for (const std::string& path : plan.checkpoints) {
    states.push_back(test::load_json(path));
    ASSERT_TRUE(states.back().is_object()) << path << "\n" << r.err;
  }
  const nlohmann::json& last = states.back();
  EXPECT_GE(last["frames"].get<int>(), plan.frames);
  EXPECT_EQ(last["last_error"].get<std::string>(), "") << r.err;
  // Every job shown in the run, and the current one, without a NaN or Inf.
  EXPECT_EQ(last["nonfinite_samples_total"].get<uint64_t>(), 0u);
  for (const nlohmann::json& s : states)
    for (const nlohmann::json& side : s["sides"]) EXPECT_EQ(side["nonfinite_samples"].get<uint64_t>(), 0u);
  // Many restarts really happened, and the end state is the settled render.
  EXPECT_GT(last["restarts"].get<int>(), frames / 20);
  EXPECT_EQ(last["viewport"][0].get<int>(), plan.final_width);
  EXPECT_EQ(last["viewport"][1].get<int>(), plan.final_height);
  EXPECT_TRUE(last["displayed_is_current"].get<bool>());
  EXPECT_GE(last["spp"].get<int>(), final_spp);
  EXPECT_EQ(last["screenshots"].size(), plan.screenshots.size());

  // Resident memory: the first checkpoint is after warm-up; later ones may
  // wander with the window size but must not climb with time.
  const long long warm = states.front()["rss_kib"].get<long long>();
  long long highest = warm;
  std::string trace;
  for (const nlohmann::json& s : states) {
    const long long rss = s["rss_kib"].get<long long>();
    highest = std::max(highest, rss);
    trace += std::to_string(rss / 1024) + " ";
  }
  std::printf("soak seed %llu: %d frames, %d restarts, %zu screenshots, RSS MiB after warm-up..end: %s\n",
              (unsigned long long)seed, last["frames"].get<int>(), last["restarts"].get<int>(),
              plan.screenshots.size(), trace.c_str());
  ASSERT_GT(warm, 0) << "no VmRSS in dump-state";
  if (!kSanitized) {
    EXPECT_LT(highest - warm, kRssGrowthBoundKib) << "RSS MiB over the soak: " << trace;
  }

  // Every screenshot is a whole PNG; the last is the Cornell box at the final size.
  for (const std::string& path : plan.screenshots) {
    const test::Rgb8Image img = test::load_png(path);
    EXPECT_GE(img.width, 1) << path;
    EXPECT_GE(img.height, 1) << path;
  }
  const test::Rgb8Image img = test::load_png(plan.screenshots.back());
  ASSERT_EQ(img.width, plan.final_width);
  ASSERT_EQ(img.height, plan.final_height);
  // The box fills the central square (the camera fits it to the height).
  const int x0 = (img.width - img.height) / 2, side = img.height;
  auto strip_mean = [&](double from, double to) {
    glm::dvec3 sum(0.0);
    int n = 0;
    for (int y = int(0.35 * side); y < int(0.65 * side); ++y)
      for (int x = x0 + int(from * side); x < x0 + int(to * side); ++x, ++n) sum += glm::dvec3(img.at(x, y));
    return sum / double(std::max(n, 1));
  };
  int brightest = 0;
  for (int y = 0; y < img.height / 4; ++y)
    for (int x = 0; x < img.width; ++x) brightest = std::max(brightest, img.at(x, y).x + img.at(x, y).y + img.at(x, y).z);
  EXPECT_GE(brightest, 3 * 240) << "the light";
  const glm::dvec3 left = strip_mean(0.05, 0.15), right = strip_mean(0.85, 0.95);
  EXPECT_GT(left.x, 2.0 * left.y) << "red wall " << left.x << "," << left.y << "," << left.z;
  EXPECT_GT(left.x, 40.0);
  EXPECT_GT(right.y, 1.25 * right.x) << "green wall " << right.x << "," << right.y << "," << right.z;
  EXPECT_GT(right.y, 40.0);
}

}  // namespace
}  // namespace pv
