// Sample shards (render --shard K/M), partial films and `pathview merge`:
// the merge of all shards is the single render to a stated bound (film_io.h),
// any order of the parts gives the same bits, parts of other renders are
// refused by name, and GNU parallel and the Slurm script drive it.
#include "film/error_estimate.h"
#include "film/film_io.h"
#include "film/image_io.h"
#include "load/load_obj.h"
#include "render/renderer.h"
#include "render/shard.h"
#include "test_util.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace pv {
namespace {

namespace fs = std::filesystem;
using test::run_command;
using test::TempDir;

std::string cornell() { return std::string(PATHVIEW_ASSETS_DIR) + "/cornell-box/cornell-box.obj"; }
std::string exe() { return test::pathview_exe(); }

// The stated bounds (core/film/film_io.h): a merged Kahan sum against the single
// render's, and a pixel mean (two such sums added, then divided).
constexpr double kSumBound = 0x1p-21;
constexpr double kPixelBound = 0x1p-19;

double relative_difference(double a, double b) {
  const double scale = std::max(std::abs(a), std::abs(b));
  return scale > 0.0 ? std::abs(a - b) / scale : 0.0;
}

std::shared_ptr<const PreparedScene> cornell_scene() {
  static const auto scene = prepare_scene(load_obj(cornell()));
  return scene;
}

RenderSettings small_settings(int spp) {
  RenderSettings s;
  s.width = 32;
  s.height = 32;
  s.spp = spp;
  s.seed = 7;
  return s;
}

CameraSpec cornell_camera() { return *cornell_scene()->scene.camera; }

// The film of shard K/M of a render with these settings.
Film render_shard(const RenderSettings& s, const ShardSpec& shard) {
  Renderer r(cornell_scene(), s, cornell_camera());
  r.set_shard(shard);
  for (int p = 0; p < shard_passes(shard, s.spp); ++p) r.render_pass();
  return r.film();
}

// The largest relative difference over every Kahan sum of every pixel.
double max_sum_difference(const Film& a, const Film& b) {
  double worst = 0.0;
  for (size_t i = 0; i < a.pixels().size(); ++i) {
    const FilmPixel &p = a.pixels()[i], &q = b.pixels()[i];
    const vec4 pa[3] = {p.half[0].value(), p.half[1].value(), p.moments.value()};
    const vec4 qa[3] = {q.half[0].value(), q.half[1].value(), q.moments.value()};
    for (int s = 0; s < 3; ++s)
      for (int c = 0; c < 4; ++c) worst = std::max(worst, relative_difference(pa[s][c], qa[s][c]));
  }
  return worst;
}

double max_image_difference(const std::vector<vec3>& a, const std::vector<vec3>& b) {
  double worst = 0.0;
  for (size_t i = 0; i < a.size(); ++i)
    for (int c = 0; c < 3; ++c) worst = std::max(worst, relative_difference(a[i][c], b[i][c]));
  return worst;
}

// How far the mean of relmse_map (film/error_estimate.h) can move when every
// half mean and mean moves by at most eps relatively and every half's weight
// by at most eps_w. Per pixel, v = (a - b)^2 k moves by
// k (2 eps (a + b) |a - b| + eps^2 (a + b)^2), and by 4 eps_w v through
// k = wa wb / (wa + wb)^2; the denominator's d (a mean, or a median of
// means clamped between a half mean and the mean) by eps d. Where the
// pixel's mean is within 2 eps of its brightest neighbour's the rule may pick
// either d, and the term may be anything from v / (mean^2 + kRelMseEpsilon)
// to v / (min(a, b)^2 + kRelMseEpsilon); all capped at kRelMseCap. Each map
// value is also rounded to float.
double relmse_bound(const Film& film, const std::vector<float>& map, double eps, double eps_w) {
  const int w = film.width(), h = film.height();
  auto lum_mean = [&](int x, int y) { return double(luminance(film.mean(std::clamp(x, 0, w - 1), std::clamp(y, 0, h - 1)))); };
  double sum = 0.0;
  size_t n = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double t = map[size_t(y) * size_t(w) + size_t(x)];
      if (t < 0.0) continue;
      ++n;
      const FilmPixel& p = film.pixel(x, y);
      const double wa = p.half[0].value().w, wb = p.half[1].value().w, k = wa * wb / ((wa + wb) * (wa + wb));
      const double a = luminance(film.half_mean(x, y, 0)), b = luminance(film.half_mean(x, y, 1)), m = lum_mean(x, y);
      const double v = (a - b) * (a - b) * k;
      const double dv = (k * (2.0 * eps * (a + b) * std::abs(a - b) + eps * eps * (a + b) * (a + b))) * (1.0 + 5.0 * eps_w) +
                        4.5 * eps_w * v;
      double brightest = -1.0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = std::clamp(x + dx, 0, w - 1), ny = std::clamp(y + dy, 0, h - 1);
          if (nx != x || ny != y) brightest = std::max(brightest, lum_mean(nx, ny));
        }
      const double lo_half = std::min(a, b), de = 2.0 * eps + eps * eps;
      double lo = 0.0, hi = 0.0;
      if (std::abs(m - brightest) <= 2.0 * eps * std::max(m, brightest)) {
        lo = std::max(v - dv, 0.0) / (m * m * (1.0 + de) + kRelMseEpsilon);
        hi = (v + dv) / (lo_half * lo_half * (1.0 - de) + kRelMseEpsilon);
      } else {
        // The term's denominator, d^2 + kRelMseEpsilon.
        const double den = t > 0.0 ? v / t : lo_half * lo_half + kRelMseEpsilon;
        lo = std::max(v - dv, 0.0) / (den + de * (den - kRelMseEpsilon));
        hi = (v + dv) / (den - de * (den - kRelMseEpsilon));
      }
      // Both terms capped alike (relmse_term).
      lo = std::min(lo, kRelMseCap);
      hi = std::min(hi, kRelMseCap);
      sum += std::max(hi - t, t - lo) + 0x1p-23 * t;
    }
  return n ? sum / double(n) : 0.0;
}

TEST(Shards, ParseAndCountTheSamplesOfAShard) {
  const ShardParse ok = parse_shard("3/8");
  ASSERT_TRUE(ok.shard);
  EXPECT_EQ(ok.shard->index, 3u);
  EXPECT_EQ(ok.shard->count, 8u);
  EXPECT_EQ(shard_sample_index(*ok.shard, 2), 19u);
  for (const char* bad : {"8/8", "1/0", "x", "1/", "/2", "-1/4", "1/4/2", "1.5/4", "2/2000000"})
    EXPECT_FALSE(parse_shard(bad).shard) << bad;
  EXPECT_NE(parse_shard("8/8").error.find("below M"), std::string::npos);
  // 10 samples over 4 shards: indices 0,4,8 | 1,5,9 | 2,6 | 3,7.
  const int expected[] = {3, 3, 2, 2};
  for (uint32_t k = 0; k < 4; ++k) EXPECT_EQ(shard_passes({k, 4}, 10), expected[k]) << k;
  EXPECT_EQ(shard_passes({5, 8}, 4), 0);
  EXPECT_EQ(shard_passes({0, 1}, 10), 10);
}

TEST(Shards, MergeOfAllShardsIsTheSingleRender) {
  const RenderSettings s = small_settings(14);
  const Film single = render_shard(s, {});
  double worst_sum = 0.0, worst_pixel = 0.0;
  for (const uint32_t m : {1u, 2u, 3u, 7u}) {
    std::vector<Film> shards;
    for (uint32_t k = 0; k < m; ++k) shards.push_back(render_shard(s, {k, m}));
    std::vector<const Film*> order;
    for (const Film& f : shards) order.push_back(&f);
    const Film merged = merge_films(order);
    uint64_t differing = 0;
    for (size_t i = 0; i < single.pixels().size(); ++i) {
      const FilmPixel &p = single.pixels()[i], &q = merged.pixels()[i];
      ASSERT_EQ(p.count, q.count) << "M = " << m << ", pixel " << i;
      differing += std::memcmp(&p, &q, sizeof p) != 0;
    }
    // One shard is the render itself, bit for bit.
    if (m == 1) {
      EXPECT_EQ(differing, 0u);
    }
    const double sum_diff = max_sum_difference(single, merged);
    const double pixel_diff = max_image_difference(single.mean_image(), merged.mean_image());
    EXPECT_LE(sum_diff, kSumBound) << "M = " << m;
    EXPECT_LE(pixel_diff, kPixelBound) << "M = " << m;
    worst_sum = std::max(worst_sum, sum_diff);
    worst_pixel = std::max(worst_pixel, pixel_diff);
    std::printf("M = %u: max relative difference of the sums %.3g (%.2f x 2^-24), of the pixels %.3g\n", m, sum_diff,
                sum_diff * 0x1p24, pixel_diff);
  }
  // The shards must really have split the samples: different sums than one
  // shard alone would give.
  EXPECT_GT(max_sum_difference(single, render_shard(s, {0, 2})), 0.1);
  std::printf("worst over M = 1, 2, 3, 7: sums %.3g, pixels %.3g\n", worst_sum, worst_pixel);
}

TEST(Shards, MergedErrorEstimateIsTheSingleRenders) {
  const RenderSettings s = small_settings(12);
  const Film single = render_shard(s, {});
  std::vector<Film> shards;
  for (uint32_t k = 0; k < 3; ++k) shards.push_back(render_shard(s, {k, 3}));
  const Film merged = merge_films({&shards[0], &shards[1], &shards[2]});
  const std::vector<float> map = relmse_map(single);
  const double a = error_from_map(map).relmse, b = estimate_error(merged).relmse;
  ASSERT_GT(a, 0.0);
  const double bound = relmse_bound(single, map, kPixelBound, kSumBound);
  std::printf("relMSE estimate: single %.9g, merged %.9g, difference %.3g (bound %.3g)\n", a, b, std::abs(a - b), bound);
  EXPECT_LE(std::abs(a - b), bound);
}

TEST(Shards, PartialFilmRoundTripsEveryBit) {
  const RenderSettings s = small_settings(5);
  const Film film = render_shard(s, {1, 2});
  TempDir dir;
  const std::string path = (dir.path() / "part.exr").string();
  write_partial_film(path, film, R"({"hello": 1})");
  const PartialFilm back = read_partial_film(path);
  EXPECT_EQ(back.metadata, R"({"hello": 1})");
  ASSERT_EQ(back.film.width(), 32);
  ASSERT_EQ(back.film.height(), 32);
  EXPECT_EQ(std::memcmp(back.film.pixels().data(), film.pixels().data(), film.pixels().size() * sizeof(FilmPixel)), 0);
  // Any EXR reader sees the shard's image in R, G, B.
  EXPECT_EQ(read_exr(path).pixels, film.mean_image());
}

// ---- the command line ----

std::string render_args(int spp, const std::string& extra = "", int seed = 3, int width = 32) {
  return " render " + cornell() + " --width " + std::to_string(width) + " --height 32 --spp " + std::to_string(spp) +
         " --seed " + std::to_string(seed) + " " + extra;
}

// Renders shard K/M into dir/NAME and fails the test on a bad exit.
std::string render_part(const TempDir& dir, const std::string& name, int spp, const std::string& shard,
                        const std::string& extra = "", int seed = 3, int width = 32) {
  const std::string out = (dir.path() / name).string();
  const auto r = run_command(exe() + render_args(spp, extra, seed, width) + " --shard " + shard + " --out " + out);
  EXPECT_EQ(r.status, 0) << r.err;
  return out;
}

TEST(ShardsCli, MergeReproducesTheSingleRenderInAnyOrder) {
  TempDir dir;
  const auto p = [&](const char* n) { return (dir.path() / n).string(); };
  auto single = run_command(exe() + render_args(6) + " --out " + p("single.exr"));
  ASSERT_EQ(single.status, 0) << single.err;
  std::vector<std::string> parts;
  for (int k = 0; k < 3; ++k) parts.push_back(render_part(dir, "part-" + std::to_string(k) + ".exr", 6, std::to_string(k) + "/3"));
  // A shard's .pfm shows that shard's image: the partial film's R, G, B.
  const auto shard_image = run_command(exe() + render_args(6) + " --shard 1/3 --out " + p("part-1.pfm"));
  ASSERT_EQ(shard_image.status, 0) << shard_image.err;
  EXPECT_EQ(read_pfm(p("part-1.pfm")).pixels, read_exr(parts[1]).pixels);

  const auto a = run_command(exe() + " merge " + parts[2] + " " + parts[0] + " " + parts[1] + " --out " + p("a.exr") +
                             " --out " + p("a.png"));
  ASSERT_EQ(a.status, 0) << a.err;
  EXPECT_NE(a.err.find("6 spp"), std::string::npos) << a.err;
  EXPECT_NE(a.err.find("rel. error"), std::string::npos) << a.err;
  EXPECT_TRUE(fs::exists(p("a.png")));
  const auto b = run_command(exe() + " merge " + parts[0] + " " + parts[1] + " " + parts[2] + " --json --out " + p("b.exr"));
  ASSERT_EQ(b.status, 0) << b.err;
  const auto j = nlohmann::json::parse(b.out);
  EXPECT_EQ(j.at("spp").get<int>(), 6);
  EXPECT_EQ(j.at("paths").get<int>(), 32 * 32 * 6);
  EXPECT_EQ(j.at("shards").at("missing").size(), 0u);
  EXPECT_EQ(j.at("settings").at("seed").get<int>(), 3);
  EXPECT_GT(j.at("relative_error").get<double>(), 0.0);
  EXPECT_NEAR(j.at("relmse").get<double>(), std::pow(j.at("relative_error").get<double>(), 2), 1e-12);

  const Image merged_a = read_exr(p("a.exr")), merged_b = read_exr(p("b.exr")), one = read_exr(p("single.exr"));
  EXPECT_EQ(merged_a.pixels, merged_b.pixels);
  EXPECT_LE(max_image_difference(merged_a.pixels, one.pixels), kPixelBound);
}

TEST(ShardsCli, PartsOfAnotherRenderAreRefusedByName) {
  TempDir dir;
  const auto p = [&](const std::string& n) { return (dir.path() / n).string(); };
  const std::string part0 = render_part(dir, "part-0.exr", 4, "0/2");
  const std::string part1 = render_part(dir, "part-1.exr", 4, "1/2");
  // The same scene in another folder with one byte more in its OBJ.
  fs::copy(fs::path(cornell()).parent_path(), p("scene"));
  std::ofstream(p("scene/cornell-box.obj"), std::ios::app) << "# edited\n";
  const std::string other_scene = p("other-scene.exr");
  {
    const auto r = run_command(exe() + " render " + p("scene/cornell-box.obj") +
                               " --width 32 --height 32 --spp 4 --seed 3 --shard 1/2 --out " + other_scene);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  // A copy of shard 0, a truncated shard 1, and a plain image.
  fs::copy_file(part0, p("copy-0.exr"));
  {
    const std::string bytes = test::slurp(part1);
    std::ofstream(p("truncated.exr"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    // Cut in the last block of pixels: the offsets are whole, a chunk is not.
    std::ofstream(p("cut-short.exr"), std::ios::binary) << bytes.substr(0, bytes.size() - 64);
  }
  ASSERT_EQ(run_command(exe() + render_args(4) + " --out " + p("plain.exr")).status, 0);

  struct Case {
    std::string odd_part, expect;
  };
  const std::vector<Case> cases = {
      {render_part(dir, "seed.exr", 4, "1/2", "", /*seed=*/4), "setting 'seed' differs"},
      {render_part(dir, "size.exr", 4, "1/2", "", 3, /*width=*/24), "setting 'width' differs"},
      {render_part(dir, "rr.exr", 4, "1/2", "--rr 0.5"), "setting 'rr' differs"},
      {render_part(dir, "spp.exr", 6, "1/2"), "setting 'spp' differs"},
      {render_part(dir, "count.exr", 4, "1/3"), "the shard count M differs"},
      {render_part(dir, "camera.exr", 4, "1/2", "--fov 30"), "the camera differs"},
      {other_scene, "the scene (content hash of its files) differs"},
      {p("copy-0.exr"), "are both shard 0 of 2"},
      {p("truncated.exr"), "truncated"},
      {p("cut-short.exr"), "truncated"},
      {p("plain.exr"), "not a partial film"},
  };
  for (const Case& c : cases) {
    const auto r = run_command(exe() + " merge " + part0 + " " + c.odd_part + " --out " + p("merged.exr"));
    EXPECT_EQ(r.status, 2) << c.odd_part << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.odd_part << "\n" << r.err;
    EXPECT_NE(r.err.find(c.odd_part), std::string::npos) << "names the file: " << r.err;
    EXPECT_FALSE(fs::exists(p("merged.exr"))) << c.odd_part;
  }
  // Another thread count is the same render.
  const std::string threads = render_part(dir, "threads.exr", 4, "1/2", "--threads 1");
  EXPECT_EQ(run_command(exe() + " merge " + part0 + " " + threads + " --out " + p("merged.exr")).status, 0);

  const auto missing = run_command(exe() + " merge " + part0 + " --out " + p("merged.exr"));
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("missing shard 1 of 2"), std::string::npos) << missing.err;
  const auto onto_input = run_command(exe() + " merge " + part0 + " " + part1 + " --out " + part1);
  EXPECT_EQ(onto_input.status, 2);
  EXPECT_NE(onto_input.err.find("never overwrites its inputs"), std::string::npos) << onto_input.err;
  EXPECT_EQ(read_partial_film(part1).film.width(), 32);
}

TEST(ShardsCli, AllowMissingMergesTheOthersWithAWarning) {
  TempDir dir;
  const auto p = [&](const char* n) { return (dir.path() / n).string(); };
  const std::string part0 = render_part(dir, "part-0.exr", 9, "0/3");
  const std::string part2 = render_part(dir, "part-2.exr", 9, "2/3");
  const auto r = run_command(exe() + " merge " + part0 + " " + part2 + " --allow-missing --json --out " + p("m.exr"));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("warning: merged without shard 1 of 3"), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("spp").get<int>(), 6);
  EXPECT_EQ(j.at("shards").at("missing"), nlohmann::json::array({1}));
  // Correctly weighted: the mean of exactly those samples, pixel by pixel.
  const Film a = read_partial_film(part0).film, b = read_partial_film(part2).film;
  EXPECT_EQ(read_exr(p("m.exr")).pixels, merge_films({&a, &b}).mean_image());
}

TEST(ShardsCli, BadShardOptionsExitTwoWithAReason) {
  TempDir dir;
  const std::string out = (dir.path() / "x.exr").string();
  struct Case {
    std::string shard, expect;
  };
  for (const Case& c : {Case{"4/4", "below M"}, Case{"1/0", "between 1 and"}, Case{"x", "expected K/M"},
                        Case{"5/8", "K must be below --spp"}}) {
    const auto r = run_command(exe() + render_args(4) + " --shard " + c.shard + " --out " + out);
    EXPECT_EQ(r.status, 2) << c.shard;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.shard << "\n" << r.err;
    EXPECT_NE(r.err.find("--shard"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(out));
}

TEST(ShardsCli, GnuParallelShardsMergeIntoTheSingleRender) {
  if (run_command("command -v parallel").status != 0) GTEST_SKIP() << "GNU parallel is not installed (setup.sh installs it)";
  TempDir dir;
  const std::string d = dir.path().string();
  const auto single = run_command(exe() + render_args(8) + " --out " + d + "/single.exr");
  ASSERT_EQ(single.status, 0) << single.err;
  // The one-liner of docs/distributed.md.
  const auto shards = run_command("parallel --will-cite --halt now,fail=1 " + exe() + render_args(8) +
                                  " --threads 1 --shard {}/4 --out " + d + "/part-{}.exr ::: 0 1 2 3");
  ASSERT_EQ(shards.status, 0) << shards.err;
  const auto merged = run_command(exe() + " merge " + d + "/part-*.exr --out " + d + "/final.exr");
  ASSERT_EQ(merged.status, 0) << merged.err;
  EXPECT_LE(max_image_difference(read_exr(d + "/final.exr").pixels, read_exr(d + "/single.exr").pixels), kPixelBound);
}

// The recipe of docs/distributed.md for a bench reference from shards: the reference
// estimator's settings, a seed other than the bench's, merge, --reference.
TEST(ShardsCli, BenchTakesAReferenceMergedFromShards) {
  TempDir dir;
  const std::string d = dir.path().string();
  for (int k = 0; k < 2; ++k)
    render_part(dir, "ref-" + std::to_string(k) + ".exr", 8, std::to_string(k) + "/2", "--light-sampling mis --max-bounces -1");
  const auto merged = run_command(exe() + " merge " + d + "/ref-0.exr " + d + "/ref-1.exr --out " + d + "/reference.exr");
  ASSERT_EQ(merged.status, 0) << merged.err;
  const auto bench = run_command(exe() + " bench " + cornell() + " --quick --parts convergence --configs mis --width 32 " +
                                 "--height 32 --seed 0 --reference " + d + "/reference.exr --out " + d + "/bench");
  ASSERT_EQ(bench.status, 0) << bench.err;
  const std::string text = test::slurp(d + "/bench/summary.md");
  EXPECT_NE(text.find("Reference: `" + d + "/reference.exr`"), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(d + "/bench/convergence.csv"));
}

TEST(ShardsCli, SlurmScriptParsesAndItsTasksAndMergeRun) {
  const std::string script = std::string(PATHVIEW_TESTS_DIR) + "/../app/cluster/slurm-render.sh";
  const auto syntax = run_command("bash -n " + script);
  ASSERT_EQ(syntax.status, 0) << syntax.err;
  TempDir dir;
  const std::string d = dir.path().string();
  const std::string options = cornell() + " --width 16 --height 16 --spp 4 --seed 5";
  // Each array task's body, with what Slurm would set.
  for (int k = 0; k < 2; ++k) {
    const auto task = run_command("SLURM_ARRAY_TASK_ID=" + std::to_string(k) + " SLURM_ARRAY_TASK_COUNT=2 " +
                                  "SLURM_CPUS_PER_TASK=1 PATHVIEW=" + exe() + " bash " + script + " task " + d +
                                  "/out " + options);
    ASSERT_EQ(task.status, 0) << task.err;
  }
  const auto merge = run_command("PATHVIEW=" + exe() + " bash " + script + " merge " + d + "/out");
  ASSERT_EQ(merge.status, 0) << merge.err;
  ASSERT_TRUE(fs::exists(d + "/out/final.png"));
  const auto single = run_command(exe() + " render " + options + " --out " + d + "/single.exr");
  ASSERT_EQ(single.status, 0) << single.err;
  EXPECT_LE(max_image_difference(read_exr(d + "/out/final.exr").pixels, read_exr(d + "/single.exr").pixels), kPixelBound);

  // Submission, against a stand-in sbatch that logs its arguments.
  const std::string bin = d + "/bin";
  fs::create_directories(bin);
  std::ofstream(bin + "/sbatch") << "#!/bin/sh\necho \"$@\" >> " << d << "/sbatch.log\necho 4242\n";
  fs::permissions(bin + "/sbatch", fs::perms::owner_all);
  const auto submit = run_command("PATH=" + bin + ":$PATH SHARDS=8 bash " + script + " submit " + d + "/sub " + options);
  ASSERT_EQ(submit.status, 0) << submit.err;
  std::ifstream log(d + "/sbatch.log");
  std::string array_line, merge_line;
  std::getline(log, array_line);
  std::getline(log, merge_line);
  EXPECT_NE(array_line.find("--array=0-7"), std::string::npos) << array_line;
  EXPECT_NE(array_line.find(" task " + d + "/sub " + cornell()), std::string::npos) << array_line;
  EXPECT_NE(merge_line.find("--dependency=afterok:4242"), std::string::npos) << merge_line;
  EXPECT_NE(merge_line.find(" merge " + d + "/sub"), std::string::npos) << merge_line;
}

}  // namespace
}  // namespace pv
