// The bounce range (min_bounces..max_bounces) and the energy-by-path-length
// table. Path length k = the number of reflections (the Neumann series' L_k,
// the term T^k L_e): an emitter or the environment reached after k reflections,
// or a light sample at the vertex reached after k - 1 of them.
#include "accuracy_util.h"
#include "test_util.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>

namespace pv::test {
namespace {

constexpr int kSize = 24;
constexpr int kTerms = 8;  // single terms 0..7, then the tail 8..unlimited

const std::shared_ptr<const PreparedScene>& cornell() {
  static const auto scene = prepare_scene(cornell_scene());
  return scene;
}

RenderSettings term_settings(LightSampling mode, int min_bounces, int max_bounces, int spp, uint64_t seed) {
  RenderSettings s = small_settings(kSize, spp, seed);
  s.light_sampling = mode;
  s.min_bounces = min_bounces;
  s.max_bounces = max_bounces;
  return s;
}

// Renders with the table counted.
struct TableRender {
  Film film;
  RenderStats stats;
  PathLengthStats lengths;
};
TableRender render_with_table(const RenderSettings& s) {
  Renderer r(cornell(), s, cornell_camera());
  r.set_path_length_stats(true);
  for (int i = 0; i < s.spp; ++i) r.render_pass();
  return {r.film(), r.stats(), r.path_length_stats()};
}

std::vector<Film> term_films(LightSampling mode, int spp, uint64_t seed, uint64_t seed_step) {
  std::vector<Film> terms;
  for (int k = 0; k <= kTerms; ++k) {
    const RenderResult r = render(cornell(), term_settings(mode, k, k < kTerms ? k : -1, spp, seed + seed_step * uint64_t(k)),
                                  cornell_camera());
    EXPECT_EQ(r.stats.nonfinite, 0u);
    terms.push_back(r.film);
  }
  return terms;
}

// The terms T^0 L_e .. T^7 L_e and the tail (8 and more reflections), each
// from its own seed, add up to the full image in expectation: per 4 x 4
// block and channel, (sum of the terms' block means - the full image's) /
// root of the summed variances is standard normal; the Sidak-corrected
// level over all blocks fails a right renderer with probability 1%. Blocks
// where the full image or the sum is noisier than 10% relative are skipped
// (at most 10% of them). The image means must agree within kSigma standard
// errors, and the test must see a 10% error (full image scaled by 1.1).
void expect_terms_add_up(LightSampling mode) {
  // Brute force finds the small light rarely: six times the samples.
  const int spp = mode == LightSampling::bsdf ? 3072 : 512;
  const std::vector<Film> terms = term_films(mode, spp, 1000 + 100 * uint64_t(mode), 1);
  const RenderResult full = render(cornell(), term_settings(mode, 0, -1, 2 * spp, 7 + uint64_t(mode)), cornell_camera());
  ASSERT_EQ(full.stats.nonfinite, 0u);

  constexpr int bin = 4, blocks = kSize / bin;
  const double level = sidak(0.01, 3 * blocks * blocks);
  struct Tally {
    int tested = 0, skipped = 0, rejected = 0;
    double diff = 0.0, var = 0.0, max_abs_z = 0.0;
    std::string worst;
  };
  auto z_test = [&](double scale_full) {
    Tally t;
    for (int by = 0; by < blocks; ++by)
      for (int bx = 0; bx < blocks; ++bx)
        for (int c = 0; c < 3; ++c) {
          double sum = 0.0, sum_var = 0.0, ref = 0.0, ref_var = 0.0;
          for (int y = by * bin; y < (by + 1) * bin; ++y)
            for (int x = bx * bin; x < (bx + 1) * bin; ++x) {
              for (const Film& f : terms) {
                sum += f.mean(x, y)[c];
                sum_var += f.variance_of_mean(x, y)[c];
              }
              ref += scale_full * full.film.mean(x, y)[c];
              ref_var += scale_full * scale_full * full.film.variance_of_mean(x, y)[c];
            }
          t.diff += sum - ref;
          t.var += sum_var + ref_var;
          if (!(sum > 0.0 && ref > 0.0) || std::sqrt(sum_var) > 0.1 * sum || std::sqrt(ref_var) > 0.1 * ref) {
            ++t.skipped;
            continue;
          }
          ++t.tested;
          const double z = (sum - ref) / std::sqrt(sum_var + ref_var);
          if (std::abs(z) > t.max_abs_z) {
            t.max_abs_z = std::abs(z);
            t.worst = "block " + std::to_string(bx) + "," + std::to_string(by) + " channel " + std::to_string(c) +
                      ": terms " + std::to_string(sum) + " +- " + std::to_string(std::sqrt(sum_var)) + ", full " +
                      std::to_string(ref) + " +- " + std::to_string(std::sqrt(ref_var));
          }
          if (normal_two_sided_p(z) < level) ++t.rejected;
        }
    return t;
  };
  const Tally same = z_test(1.0);
  std::printf("%s: %d blocks tested, %d skipped, largest |z| %.2f\n", to_string(mode), same.tested, same.skipped,
              same.max_abs_z);
  EXPECT_GT(same.tested, 0);
  EXPECT_EQ(same.rejected, 0) << "of " << same.tested << " blocks; largest |z| " << same.max_abs_z << " at "
                              << same.worst;
  EXPECT_LE(same.skipped, 3 * blocks * blocks / 10);
  EXPECT_LT(std::abs(same.diff), kSigma * std::sqrt(same.var)) << "image sums differ";
  const Tally scaled = z_test(1.1);
  EXPECT_GT(scaled.rejected, 0) << "the test cannot see a 10% error";
}

TEST(PathLengths, SingleTermsAddUpToTheFullImageBsdf) { expect_terms_add_up(LightSampling::bsdf); }
TEST(PathLengths, SingleTermsAddUpToTheFullImageNee) { expect_terms_add_up(LightSampling::nee); }
TEST(PathLengths, SingleTermsAddUpToTheFullImageMis) { expect_terms_add_up(LightSampling::mis); }
TEST(PathLengths, SingleTermsAddUpToTheFullImageBdpt) { expect_terms_add_up(LightSampling::bdpt); }

// A path draws the same random numbers whatever min_bounces is (a light
// sample below it draws and drops its numbers), so with one seed the terms
// split every sample of the full image: their films add up to its film to
// float rounding, in every mode.
TEST(PathLengths, SingleTermsPartitionEverySample) {
  for (const LightSampling mode : kAllLightSampling) {
    SCOPED_TRACE(to_string(mode));
    const std::vector<Film> terms = term_films(mode, 16, 5, 0);
    const RenderResult full = render(cornell(), term_settings(mode, 0, -1, 16, 5), cornell_camera());
    int off = 0;
    double full_total = 0.0;
    for (int y = 0; y < kSize; ++y)
      for (int x = 0; x < kSize; ++x) {
        vec3 sum(0.0f);
        for (const Film& f : terms) sum += vec3(f.weighted_sum(x, y));
        const vec3 ref = vec3(full.film.weighted_sum(x, y));
        full_total += double(ref.x + ref.y + ref.z);
        for (int c = 0; c < 3; ++c)
          if (std::abs(sum[c] - ref[c]) > 1e-5f * ref[c] + 1e-7f) ++off;
      }
    EXPECT_EQ(off, 0) << "pixel channels where the terms do not add up to the full sample sums";
    EXPECT_GT(full_total, 0.0);
    // The terms are not all the same image: the direct term differs from the first indirect one.
    EXPECT_NE(terms[1].weighted_sums(), terms[2].weighted_sums());
  }
}

// min_bounces 0 is the plain render: the film does not depend on whether the
// table is counted, nor on the thread count; the table does not depend on
// the threads either (per-tile sums added in tile order).
TEST(PathLengths, TableChangesNoImageAndIsDeterministic) {
  for (const LightSampling mode : kAllLightSampling) {
    SCOPED_TRACE(to_string(mode));
    RenderSettings s = term_settings(mode, 0, -1, 8, 3);
    s.width = 40;  // tiles of 32: partial tiles at the edges
    const RenderResult plain = render(cornell(), s, cornell_camera());
    const TableRender two = render_with_table(s);
    s.threads = 1;
    const TableRender one = render_with_table(s);
    EXPECT_EQ(plain.film.weighted_sums(), two.film.weighted_sums());
    EXPECT_EQ(one.film.weighted_sums(), two.film.weighted_sums());
    EXPECT_TRUE(one.lengths == two.lengths) << "the table depends on the thread count";
    EXPECT_EQ(plain.stats.shadow_rays, two.stats.shadow_rays);
  }
}

// The viewer counts only while its chart is open: switched on between
// passes, the table counts exactly the paths of the passes from then on
// (every path alive at 0, the film's sums of those passes), and switching
// it leaves the image bit for bit as a render that never counts (both path
// loops). Switching it on again starts afresh.
TEST(PathLengths, TableSwitchedBetweenPassesCountsFromThenAndChangesNoImage) {
  for (const PathLoop loop : {PathLoop::scalar, PathLoop::batch}) {
    SCOPED_TRACE(to_string(loop));
    RenderSettings s = term_settings(LightSampling::mis, 0, -1, 9, 5);
    s.width = 40;
    s.path_loop = loop;
    const RenderResult plain = render(cornell(), s, cornell_camera());
    Renderer r(cornell(), s, cornell_camera());
    const uint64_t pass_paths = uint64_t(s.width) * uint64_t(s.height);
    for (int i = 0; i < 2; ++i) r.render_pass();
    r.set_path_length_stats(true);
    EXPECT_EQ(r.path_length_stats_from().passes, 2u);
    EXPECT_EQ(r.path_length_stats_from().paths, 2 * pass_paths);
    for (int i = 0; i < 3; ++i) r.render_pass();
    EXPECT_EQ(r.path_length_stats().alive[0], 3 * pass_paths);
    EXPECT_EQ(r.path_length_stats().alive[0], r.stats().paths - r.path_length_stats_from().paths);
    r.set_path_length_stats(false);
    r.render_pass();
    EXPECT_EQ(r.path_length_stats().alive[0], 3 * pass_paths) << "off: no more counting";
    r.set_path_length_stats(true);
    r.set_path_length_stats(true);  // already on: the count goes on
    EXPECT_EQ(r.path_length_stats_from().passes, 6u);
    EXPECT_EQ(r.path_length_stats().alive[0], 0u) << "on again: a fresh count";
    for (int i = 0; i < 3; ++i) r.render_pass();
    ASSERT_EQ(r.stats().passes, uint64_t(s.spp));
    EXPECT_EQ(r.path_length_stats().alive[0], 3 * pass_paths);
    EXPECT_EQ(plain.film.weighted_sums(), r.film().weighted_sums());

    // The whole count of those three passes: the same table as a renderer
    // that counts only them, and their share of the film's luminance.
    Renderer whole(cornell(), s, cornell_camera());
    whole.set_path_length_stats(true);
    for (int i = 0; i < 6; ++i) whole.render_pass();
    const Film six = whole.film();
    whole.set_path_length_stats(false);
    whole.set_path_length_stats(true);
    for (int i = 0; i < 3; ++i) whole.render_pass();
    EXPECT_TRUE(whole.path_length_stats() == r.path_length_stats());
    double added = 0.0, table = 0.0;
    for (size_t p = 0; p < six.weighted_sums().size(); ++p)
      added += double(luminance(vec3(whole.film().weighted_sums()[p]))) - double(luminance(vec3(six.weighted_sums()[p])));
    for (const double l : r.path_length_stats().luminance) table += l;
    EXPECT_NEAR(table, added, 1e-4 * added);
    r.reset();
    EXPECT_EQ(r.path_length_stats_from().paths, 0u);
  }
}

// What the table's luminance is comparable with: the film's sums of w L
// (weighted by the filter, summed over all samples), not its means; with a
// Gaussian filter the weights differ from 1, so a table summing unweighted
// luminance would miss. Counts: every path is alive at 0, and each length's
// paths either end there (escaped, absorbed, bounce cap, roulette) or are
// alive at the next; roulette plays from rr_start on, stopping a fraction
// alpha of the paths that reach it.
TEST(PathLengths, TableSumsMatchTheFilmAndCountsAreConsistent) {
  for (const LightSampling mode : kAllLightSampling) {
    SCOPED_TRACE(to_string(mode));
    RenderSettings s = term_settings(mode, 0, -1, 64, 21);
    s.filter = FilterType::gaussian;
    const TableRender r = render_with_table(s);
    const PathLengthStats& t = r.lengths;
    double film_luminance = 0.0, table_luminance = 0.0;
    for (const vec4& w : r.film.weighted_sums()) film_luminance += double(luminance(vec3(w)));
    for (const double l : t.luminance) table_luminance += l;
    EXPECT_NEAR(table_luminance, film_luminance, 1e-5 * film_luminance);
    // The light seen directly, direct light, and each further bounce carry energy.
    for (int k = 0; k < 6; ++k) EXPECT_GT(t.luminance[size_t(k)], 0.0) << k;

    EXPECT_EQ(t.alive[0], r.stats.paths);
    for (size_t k = 0; k < size_t(kPathLengthBins); ++k) {
      const uint64_t ended = t.escaped[k] + t.absorbed[k] + t.capped[k] + t.roulette[k];
      ASSERT_LE(ended, t.alive[k]) << k;
      if (k + 1 < size_t(kPathLengthBins)) EXPECT_EQ(t.alive[k + 1], t.alive[k] - ended) << k;
      else EXPECT_EQ(t.alive[k], ended) << "the last bin counts each longer path once";
      if (k < size_t(s.rr_start)) {
        EXPECT_EQ(t.roulette[k], 0u) << k;
      } else if (t.alive[k] > 1000) {
        // Binomial: of the n paths that sampled a continuation, alpha n stop.
        const double n = double(t.alive[k] - t.escaped[k] - t.absorbed[k] - t.capped[k]);
        const double expected = s.rr_alpha * n, sd = std::sqrt(n * s.rr_alpha * (1.0 - s.rr_alpha));
        EXPECT_NEAR(double(t.roulette[k]), expected, kSigma * sd) << k;
      }
      EXPECT_EQ(t.capped[k], 0u) << "unlimited bounces never reach the cap";
    }
    EXPECT_GT(t.escaped[0], 0u) << "the camera sees out of the box's open side";
  }
}

// With light sampling alone (nee), the ray that leaves the last vertex for
// the bounce cap could find only light that the light samples count, so it
// is not traced: no extension ray of that length, and every path alive there
// ends at the cap. MIS weighs what such a ray finds, and a constant
// environment of some colour is added where it escapes: there it is traced
// (some escape through the box's open side at the cap). Both path loops.
TEST(PathLengths, NeeTracesNoRayToTheCapThatCanAddNothing) {
  struct Case {
    LightSampling mode;
    vec3 environment;
    bool traced;
  };
  for (const PathLoop loop : {PathLoop::batch, PathLoop::scalar})
    for (const Case c : {Case{LightSampling::nee, vec3(0.0f), false}, Case{LightSampling::mis, vec3(0.0f), true},
                         Case{LightSampling::nee, vec3(0.2f), true}}) {
      SCOPED_TRACE(std::string(to_string(c.mode)) + (c.environment.x > 0.0f ? " environment " : " ") +
                   to_string(loop));
      RenderSettings s;
      s.width = 24;
      s.height = 20;
      s.spp = 4;
      s.max_bounces = 3;
      s.rr_alpha = 0.0f;
      s.light_sampling = c.mode;
      s.environment = c.environment;
      s.path_loop = loop;
      const TableRender r = render_with_table(s);
      const PathLengthStats& t = r.lengths;
      const uint64_t below_cap = t.alive[0] + t.alive[1] + t.alive[2];
      EXPECT_GT(t.alive[3], 500u);
      EXPECT_EQ(t.alive[4], 0u);
      EXPECT_EQ(r.stats.extension_rays, c.traced ? below_cap + t.alive[3] : below_cap);
      EXPECT_EQ(t.capped[3] + t.escaped[3], t.alive[3]);
      if (c.traced) EXPECT_GT(t.escaped[3], 0u);
      else EXPECT_EQ(t.escaped[3], 0u);
    }
}

// A bounce range K..N: no light from outside it, and the paths alive at N
// all end there at the cap.
TEST(PathLengths, TableOfARangeHoldsOnlyItsLengths) {
  const TableRender r = render_with_table(term_settings(LightSampling::mis, 2, 4, 16, 9));
  const PathLengthStats& t = r.lengths;
  for (size_t k = 0; k < size_t(kPathLengthBins); ++k) {
    if (k >= 2 && k <= 4) EXPECT_GT(t.luminance[k], 0.0) << k;
    else EXPECT_EQ(t.luminance[k], 0.0) << k;
  }
  EXPECT_EQ(t.capped[4], t.alive[4] - t.escaped[4]) << "at the cap, every path that hits a surface ends";
  EXPECT_EQ(t.alive[5], 0u);
}

TEST(PathLengths, SettingsCheckTheRange) {
  RenderSettings s;
  s.max_bounces = 3;
  s.min_bounces = 3;
  EXPECT_FALSE(validate(s));
  s.min_bounces = 4;
  ASSERT_TRUE(validate(s));
  EXPECT_NE(validate(s)->find("min-bounces (4) must be at most max-bounces (3)"), std::string::npos) << *validate(s);
  s.max_bounces = -1;
  EXPECT_FALSE(validate(s));
  s.min_bounces = -1;
  EXPECT_TRUE(validate(s));
}

// The command line: --min-bounces beside --max-bounces, readable range
// errors (exit 2, before rendering), and render --json with the table.
TEST(PathLengths, CommandLineRangeAndJsonTable) {
  const std::string scene = std::string(PATHVIEW_ASSETS_DIR) + "/cornell-box/cornell-box.obj";
  TempDir dir;
  const std::string base = pathview_exe() + " render " + scene + " --width 16 --height 16 --spp 4 --out " +
                           (dir.path() / "x.png").string();
  const CommandResult inverted = run_command(base + " --min-bounces 5 --max-bounces 3");
  EXPECT_EQ(inverted.status, 2);
  EXPECT_NE(inverted.err.find("min-bounces (5) must be at most max-bounces (3)"), std::string::npos) << inverted.err;
  const CommandResult negative = run_command(base + " --min-bounces -2");
  EXPECT_EQ(negative.status, 2);
  EXPECT_NE(negative.err.find("--min-bounces: must be between 0 and 1024, got -2"), std::string::npos) << negative.err;

  const CommandResult r = run_command(base + " --min-bounces 1 --max-bounces 2 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["settings"]["min_bounces"], 1);
  const auto& lengths = j["path_lengths"]["lengths"];
  ASSERT_EQ(lengths.size(), size_t(kPathLengthBins));
  EXPECT_EQ(lengths[0]["alive"].get<uint64_t>(), j["paths"].get<uint64_t>());
  EXPECT_EQ(lengths[0]["share"].get<double>(), 0.0) << "the light seen directly is below the range";
  EXPECT_NEAR(lengths[1]["share"].get<double>() + lengths[2]["share"].get<double>(), 1.0, 1e-12);
  EXPECT_TRUE(lengths[32]["longer"].get<bool>());
  // Without --json nothing is counted (and nothing printed).
  const CommandResult plain = run_command(base);
  EXPECT_EQ(plain.status, 0);
  EXPECT_EQ(plain.out.find("path_lengths"), std::string::npos);
}

}  // namespace
}  // namespace pv::test
