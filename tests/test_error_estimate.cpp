// The error measure (core/film/error_estimate.h) and the stop rules
// (core/render/stop_rule.h, `pathview render --target-error / --time`):
//   - the per-pixel formula on films made by hand;
//   - the reference-free estimate against the same measure taken against a
//     long render, on every bundled scene, both samplers, 16 to 256 spp;
//   - a large visible emitter changes the estimate no more than a black
//     panel in its place does;
//   - the stop rules: the first pass at or below the target, after the
//     pass that crosses the time, every output written, the same image for
//     any thread count.
#include "accuracy_util.h"
#include "film/error_estimate.h"
#include "film/image_io.h"
#include "lights/environment.h"
#include "load/load_obj.h"
#include "render/stop_rule.h"
#include "test_util.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

namespace pv::test {
namespace {

// ---- the formula on hand-made films ----------------------------------------

// A pixel whose even samples average `a` and odd samples `b` (grey), with
// half weights wa, wb.
FilmPixel pixel_of(float a, float b, float wa = 1.0f, float wb = 1.0f) {
  FilmPixel p;
  if (wa > 0.0f) p.half[0].add(vec4(wa * vec3(a), wa));
  if (wb > 0.0f) p.half[1].add(vec4(wb * vec3(b), wb));
  p.count = (wa > 0.0f) + (wb > 0.0f);
  return p;
}

// 3 x 3 pixels: `centre` in the middle, `around` elsewhere.
Film film_of(const FilmPixel& centre, const FilmPixel& around) {
  std::vector<FilmPixel> px(9, around);
  px[4] = centre;
  return Film(3, 3, px);
}

TEST(ErrorEstimate, TermOfAPixelIsItsHalvesVarianceOverItsMeanSquared) {
  // Neighbours brighter than the centre: the centre's own mean is the denominator.
  const Film f = film_of(pixel_of(1.2f, 0.8f), pixel_of(2.0f, 2.0f));
  const std::vector<float> map = relmse_map(f);
  EXPECT_NEAR(map[4], 0.25 * 0.4 * 0.4 / (1.0 + kRelMseEpsilon), 1e-6);
  EXPECT_EQ(map[0], 0.0f);  // equal halves: no noise seen
  // Unequal halves: v = (a - b)^2 wa wb / (wa + wb)^2, the mean weighted.
  const Film g = film_of(pixel_of(1.2f, 0.8f, 3.0f, 1.0f), pixel_of(2.0f, 2.0f));
  const double m = (3.0 * 1.2 + 0.8) / 4.0;
  EXPECT_NEAR(relmse_map(g)[4], 0.16 * 3.0 / 16.0 / (m * m + kRelMseEpsilon), 1e-6);
  // Dark: the epsilon takes over, an absolute error against 0.1.
  const Film dark = film_of(pixel_of(0.002f, 0.0f), pixel_of(1.0f, 1.0f));
  EXPECT_NEAR(relmse_map(dark)[4], 0.25 * 0.002 * 0.002 / (0.001 * 0.001 + kRelMseEpsilon), 1e-9);
  // No pixel counts for more than the cap.
  const Film wild = film_of(pixel_of(50.0f, 0.0f), pixel_of(0.0f, 0.0f));
  EXPECT_EQ(relmse_map(wild)[4], float(kRelMseCap));
  EXPECT_EQ(relmse_term(1e6, 0.0), kRelMseCap);
}

TEST(ErrorEstimate, TheNumberIsTheMapsMeanOverThePixelsWithBothHalves) {
  std::vector<FilmPixel> px = {pixel_of(1.2f, 0.8f), pixel_of(0.5f, 0.5f), pixel_of(1.0f, 0.0f, 1.0f, 0.0f)};
  const Film f(3, 1, px);
  const std::vector<float> map = relmse_map(f);
  EXPECT_LT(map[2], 0.0f);  // one half empty: undefined
  const ErrorEstimate e = error_from_map(map);
  EXPECT_EQ(e.pixels, 2u);
  EXPECT_NEAR(e.relmse, (double(map[0]) + map[1]) / 2.0, 1e-12);
  EXPECT_NEAR(e.relative_error, std::sqrt(e.relmse), 1e-12);
  EXPECT_EQ(estimate_error(f).relmse, e.relmse);
  const Film empty(2, 2, std::vector<FilmPixel>(4, pixel_of(1.0f, 0.0f, 1.0f, 0.0f)));
  EXPECT_FALSE(estimate_error(empty).known());
  EXPECT_LT(estimate_error(empty).relative_error, 0.0);
}

TEST(ErrorEstimate, AFireflyIsMeasuredAgainstItsNeighbourhoodAndAnEdgeAgainstItself) {
  // A rare bright sample in one half over a base of 0.1 like its neighbours':
  // its own mean (1.05) would make the term (A - B)^2 / 4 / m^2 ~ 0.8; the
  // neighbourhood's median (0.1) measures it as the firefly it is.
  const Film firefly = film_of(pixel_of(2.0f, 0.1f), pixel_of(0.1f, 0.1f));
  const double v = 0.25 * 1.9 * 1.9;
  EXPECT_NEAR(relmse_map(firefly)[4], v / (0.1 * 0.1 + kRelMseEpsilon), 1e-3 * v / 0.02);
  // The median never goes below the dimmer half.
  const Film dim_neighbours = film_of(pixel_of(2.0f, 0.1f), pixel_of(0.01f, 0.01f));
  EXPECT_NEAR(relmse_map(dim_neighbours)[4], v / (0.1 * 0.1 + kRelMseEpsilon), 1e-3 * v / 0.02);
  // With a brighter neighbour (an emitter's edge) the pixel's own mean stands.
  std::vector<FilmPixel> px(9, pixel_of(0.1f, 0.1f));
  px[4] = pixel_of(2.0f, 0.1f);
  px[5] = pixel_of(12.0f, 12.0f);
  const double m = 1.05;
  EXPECT_NEAR(relmse_map(Film(3, 3, px))[4], v / (m * m + kRelMseEpsilon), 1e-5);
}

TEST(ErrorEstimate, AgainstAReferenceIsTheSameTermOnLuminance) {
  const std::vector<vec3> ref = {vec3(0.0f), vec3(1.0f), vec3(0.2f, 0.4f, 0.1f)};
  const std::vector<vec3> img = {vec3(0.1f), vec3(1.5f), vec3(0.2f, 0.4f, 0.1f)};
  const double expected = (relmse_term(0.01, 0.0) + relmse_term(0.25, 1.0) + 0.0) / 3.0;
  EXPECT_NEAR(relmse_against(img, ref), expected, 1e-6);
  EXPECT_EQ(relmse_against(img, {}), 0.0);
}

// ---- against the truth, bundled scenes -------------------------------------

struct Loaded {
  std::shared_ptr<const PreparedScene> scene;
  CameraSpec camera;
};
Loaded load_bundled(const std::string& name) {
  const std::string path = std::string(PATHVIEW_ASSETS_DIR) + "/" + name + "/" + name + ".obj";
  return {prepare_scene(load_obj(path)), load_camera_json(camera_sidecar_path(path))};
}

// As `pathview render` sets them: the sky where the scene has no emitter.
RenderSettings scene_settings(int size, int spp, uint64_t seed, SamplerKind sampler) {
  RenderSettings s = small_settings(size, spp, seed);
  s.sampler = sampler;
  s.env_kind = EnvironmentKind::automatic;
  return s;
}

// Sums over pixels (and renders) of the estimate's terms and of the same
// terms against a reference: relmse_term((x - r)^2 - v_r, r), with the
// reference's own variance v_r (its half-buffer estimate) taken off, as
// E[(x - r)^2] = var(x) + var(r).
struct Pooled {
  double estimate = 0.0, truth = 0.0, reference_share = 0.0;
  size_t pixels = 0;
  // The energy-weighted figure sqrt(sum v / sum mean^2), which the emitter's
  // pixels dominate, for contrast.
  double energy_variance = 0.0, energy_mean_sq = 0.0;
  double energy_weighted() const { return std::sqrt(energy_variance / energy_mean_sq); }
  double ratio() const { return std::sqrt(estimate / truth); }
  void add(const Film& image, const Film& reference) {
    const std::vector<float> map = relmse_map(image);
    double ref_part = 0.0;
    for (int y = 0; y < image.height(); ++y)
      for (int x = 0; x < image.width(); ++x) {
        const size_t i = size_t(y) * size_t(image.width()) + size_t(x);
        if (map[i] < 0.0f) continue;
        const double m = luminance(image.mean(x, y)), r = luminance(reference.mean(x, y));
        const double ra = luminance(reference.half_mean(x, y, 0)), rb = luminance(reference.half_mean(x, y, 1));
        const double vr = 0.25 * (ra - rb) * (ra - rb);
        const double a = luminance(image.half_mean(x, y, 0)), b = luminance(image.half_mean(x, y, 1));
        energy_variance += 0.25 * (a - b) * (a - b);
        energy_mean_sq += m * m;
        estimate += map[i];
        truth += relmse_term((m - r) * (m - r) - vr, r);
        ref_part += relmse_term(vr, r);
        ++pixels;
      }
    reference_share = std::max(reference_share, ref_part / (truth + ref_part));
  }
};

class BundledScene : public ::testing::TestWithParam<const char*> {};

// The estimate over the truth, pooled over a few renders (both are sums over
// pixels dominated, at low spp, by a few noisy pixels: an emitter's edge, a
// caustic's fireflies), lies in [0.8, 1.25] on every bundled scene, for both
// samplers, at 16, 64 and 256 spp. The reference: 4096 spp of the Sobol
// sampler at the same size and another seed; its own share of the measured
// error is taken off (printed, at most a few percent at 256 spp).
TEST_P(BundledScene, EstimateAgreesWithTheErrorAgainstALongRender) {
  const std::string name = GetParam();
  const Loaded l = load_bundled(name);
  const bool quick = quick_tests();
  // (Smaller images are not a quicker version of this: the share of pixels
  // on an emitter's edge or a sub-pixel light grows, and with it the error
  // of the estimate, to 0.6 and 1.6-1.9 at 32 x 32.)
  const int size = 64, ref_spp = quick ? 1024 : 4096, renders = quick ? 2 : 4;
  const Film reference = render(l.scene, scene_settings(size, ref_spp, 1000, SamplerKind::sobol), l.camera).film;
  for (const SamplerKind sampler : {SamplerKind::independent, SamplerKind::sobol}) {
    for (const int spp : quick ? std::vector<int>{16, 64} : std::vector<int>{16, 64, 256}) {
      Pooled p;
      for (int k = 0; k < renders; ++k)
        p.add(render(l.scene, scene_settings(size, spp, 1 + uint64_t(k), sampler), l.camera).film, reference);
      std::printf("%-16s %-11s %3d spp: relative error %.4f (true %.4f), estimate / true %.3f, reference's share %.3f\n",
                  name.c_str(), to_string(sampler), spp, std::sqrt(p.estimate / double(p.pixels)),
                  std::sqrt(p.truth / double(p.pixels)), p.ratio(), p.reference_share);
      EXPECT_GE(p.ratio(), 0.8) << name << ", " << to_string(sampler) << ", " << spp << " spp";
      EXPECT_LE(p.ratio(), 1.25) << name << ", " << to_string(sampler) << ", " << spp << " spp";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(ErrorEstimate, BundledScene,
                         ::testing::Values("cornell-box", "cornell-caustics", "env-spheres", "textured-garden",
                                           "veach-mis"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

// ---- a large emitter in view -------------------------------------------------

// An alcove of white walls open towards the camera, lit by a constant
// environment through its opening; a panel covers the middle of the opening
// (a quarter of the image), its front to the camera. As an emitter (front
// only) it lights nothing the camera sees through the opening, so the walls'
// noise is the same as with a black panel there: the estimates must agree.
// The camera frames the opening's plane as [-1, 1]^2, so the panel's edges
// lie on pixel edges: no pixel is part panel, part wall (whose noise, the
// emitter's coverage, would be the emitter's own).
std::shared_ptr<const PreparedScene> alcove(bool emitter) {
  std::vector<vec3> p;
  std::vector<uvec3> t;
  std::vector<uint32_t> m;
  // Walls facing inwards, z from 0 (back) to 2 (the opening).
  append_quad(p, t, m, {-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, 0);  // back, normal +z
  append_quad(p, t, m, {-1, -1, 0}, {-1, -1, 2}, {1, -1, 2}, {1, -1, 0}, 0);  // floor, +y
  append_quad(p, t, m, {-1, 1, 0}, {1, 1, 0}, {1, 1, 2}, {-1, 1, 2}, 0);      // ceiling, -y
  append_quad(p, t, m, {-1, -1, 0}, {-1, 1, 0}, {-1, 1, 2}, {-1, -1, 2}, 0);  // left, +x
  append_quad(p, t, m, {1, -1, 0}, {1, -1, 2}, {1, 1, 2}, {1, 1, 0}, 0);      // right, -x
  // A box on the floor, for shadows.
  append_quad(p, t, m, {-0.6f, -1, 0.6f}, {-0.6f, -0.4f, 0.6f}, {0.0f, -0.4f, 0.6f}, {0.0f, -1, 0.6f}, 0);
  append_quad(p, t, m, {-0.6f, -0.4f, 0.2f}, {0.0f, -0.4f, 0.2f}, {0.0f, -0.4f, 0.6f}, {-0.6f, -0.4f, 0.6f}, 0);
  // The panel at the opening, normal +z (towards the camera).
  append_quad(p, t, m, {-0.5f, -0.5f, 2.0f}, {0.5f, -0.5f, 2.0f}, {0.5f, 0.5f, 2.0f}, {-0.5f, 0.5f, 2.0f}, 1);
  const Material wall = make_lambert(vec3(0.7f));
  const Material panel = make_lambert(vec3(0.0f), emitter ? vec3(20.0f) : vec3(0.0f));
  return prepare_scene(make_scene(p, t, m, {wall, panel}));
}
const CameraSpec kAlcoveCamera{vec3(0.0f, 0.0f, 6.0f), vec3(0.0f, 0.0f, 0.0f), vec3(0.0f, 1.0f, 0.0f),
                               float(2.0 * std::atan(0.25) * 180.0 / kPi)};

RenderSettings alcove_settings(int size, int spp, uint64_t seed, SamplerKind sampler) {
  RenderSettings s = small_settings(size, spp, seed);
  s.sampler = sampler;
  s.env_kind = EnvironmentKind::constant;
  s.environment = vec3(1.0f);
  return s;
}

TEST(ErrorEstimate, ALargeVisibleEmitterChangesNothingABlackPanelWouldNot) {
  const int size = quick_tests() ? 32 : 48, ref_spp = quick_tests() ? 1024 : 4096;
  const auto lit = alcove(true), black = alcove(false);
  ASSERT_FALSE(lit->lights.empty());
  const Film ref_lit = render(lit, alcove_settings(size, ref_spp, 1000, SamplerKind::sobol), kAlcoveCamera).film;
  const Film ref_black = render(black, alcove_settings(size, ref_spp, 1000, SamplerKind::sobol), kAlcoveCamera).film;
  // The panel really is the brightest thing in view, by far.
  EXPECT_GT(luminance(ref_lit.mean(size / 2, size / 2)), 10.0f * luminance(ref_lit.mean(size / 8, size / 2)));
  for (const SamplerKind sampler : {SamplerKind::independent, SamplerKind::sobol}) {
    for (const int spp : {16, 64, 256}) {
      Pooled a, b;
      for (int k = 0; k < 2; ++k) {
        a.add(render(lit, alcove_settings(size, spp, 1 + uint64_t(k), sampler), kAlcoveCamera).film, ref_lit);
        b.add(render(black, alcove_settings(size, spp, 1 + uint64_t(k), sampler), kAlcoveCamera).film, ref_black);
      }
      const double lit_error = std::sqrt(a.estimate / double(a.pixels)), black_error = std::sqrt(b.estimate / double(b.pixels));
      std::printf("alcove %-11s %3d spp: emitter %.4f (estimate / true %.3f), black panel %.4f (%.3f), ratio %.3f; "
                  "energy-weighted %.4f and %.4f\n",
                  to_string(sampler), spp, lit_error, a.ratio(), black_error, b.ratio(), lit_error / black_error,
                  a.energy_weighted(), b.energy_weighted());
      EXPECT_GE(lit_error / black_error, 0.8) << to_string(sampler) << ", " << spp << " spp";
      EXPECT_LE(lit_error / black_error, 1.25) << to_string(sampler) << ", " << spp << " spp";
      // (A figure weighted by energy would mostly measure the emitter.)
      EXPECT_LT(a.energy_weighted(), 0.5 * b.energy_weighted());
      for (const Pooled* q : {&a, &b}) {
        EXPECT_GE(q->ratio(), 0.8) << to_string(sampler) << ", " << spp << " spp";
        EXPECT_LE(q->ratio(), 1.25) << to_string(sampler) << ", " << spp << " spp";
      }
    }
  }
}

// ---- stop rules -------------------------------------------------------------

TEST(StopRule, TheFirstRuleMetStopsAndProgressFollowsTheNearestGoal) {
  const StopCriteria spp_only{64, 0.0, 0.0};
  EXPECT_EQ(stop_reason(spp_only, 63, 100.0, 0.001), std::nullopt);
  EXPECT_EQ(stop_reason(spp_only, 64, 0.0, -1.0), StopReason::spp);
  const StopCriteria error{1000, 0.02, 0.0};
  EXPECT_EQ(stop_reason(error, 1, 0.0, -1.0), std::nullopt);  // unknown below 2 spp
  EXPECT_EQ(stop_reason(error, 10, 0.0, 0.0201), std::nullopt);
  EXPECT_EQ(stop_reason(error, 10, 0.0, 0.02), StopReason::target_error);
  EXPECT_EQ(stop_reason(error, 1000, 0.0, 0.01), StopReason::target_error);  // named first
  const StopCriteria time{1000, 0.0, 2.0};
  EXPECT_EQ(stop_reason(time, 5, 1.99, 0.5), std::nullopt);
  EXPECT_EQ(stop_reason(time, 5, 2.0, 0.5), StopReason::time);

  EXPECT_NEAR(stop_progress(spp_only, 16, 0.0, -1.0).fraction, 0.25, 1e-12);
  // Error 4% towards 2%: a quarter of the samples it needs, if it falls as 1/sqrt(spp).
  const StopProgress pe = stop_progress(error, 10, 0.0, 0.04);
  EXPECT_EQ(pe.goal, StopReason::target_error);
  EXPECT_NEAR(pe.fraction, 0.25, 1e-12);
  const StopProgress unknown = stop_progress(error, 1, 0.0, -1.0);
  EXPECT_EQ(unknown.goal, StopReason::target_error);
  EXPECT_EQ(unknown.fraction, 0.0);
  const StopProgress pt = stop_progress(time, 5, 1.5, 0.5);
  EXPECT_EQ(pt.goal, StopReason::time);
  EXPECT_NEAR(pt.fraction, 0.75, 1e-12);
}

std::string cornell() { return std::string(PATHVIEW_ASSETS_DIR) + "/cornell-box/cornell-box.obj"; }

struct Rendered {
  CommandResult run;
  nlohmann::json json;
};
Rendered render_cli(const std::string& args) {
  Rendered r{run_command(pathview_exe() + " render " + cornell() + " --width 32 --height 32 --seed 3 --json " + args),
             nullptr};
  if (r.run.status == 0) r.json = nlohmann::json::parse(r.run.out);
  return r;
}

TEST(StopRule, TargetErrorStopsAtTheFirstPassAtOrBelowIt) {
  TempDir dir;
  const auto p = [&](const std::string& n) { return (dir.path() / n).string(); };
  const Rendered a = render_cli("--target-error 10% --threads 2 --out " + p("a.pfm") + " --out " + p("a.png") +
                                " --out " + p("a.exr"));
  ASSERT_EQ(a.run.status, 0) << a.run.err;
  EXPECT_EQ(a.json.at("stopped_by"), "target_error");
  EXPECT_NEAR(a.json.at("stop").at("target_error").get<double>(), 0.1, 1e-12);
  EXPECT_TRUE(a.json.at("stop").at("max_spp").is_null());  // no --spp: no bound but the rule
  const int n = a.json.at("spp").get<int>();
  EXPECT_LE(a.json.at("relative_error").get<double>(), 0.1);
  ASSERT_GT(n, 2) << "a target reached too soon tests nothing";
  for (const char* out : {"a.pfm", "a.png", "a.exr"}) EXPECT_TRUE(std::filesystem::exists(p(out))) << out;
  EXPECT_NE(a.run.err.find("-> 10%"), std::string::npos) << "the progress bar shows the error goal\n" << a.run.err;
  // One pass fewer is above the target.
  const Rendered before = render_cli("--spp " + std::to_string(n - 1) + " --out " + p("b.pfm"));
  ASSERT_EQ(before.run.status, 0) << before.run.err;
  EXPECT_GT(before.json.at("relative_error").get<double>(), 0.1);
  // The same rule on one thread: the same pass, the same image.
  const Rendered one = render_cli("--target-error 0.1 --threads 1 --out " + p("c.pfm"));
  ASSERT_EQ(one.run.status, 0) << one.run.err;
  EXPECT_EQ(one.json.at("spp").get<int>(), n);
  EXPECT_EQ(slurp(p("c.pfm")), slurp(p("a.pfm")));
  // --spp stays the upper bound.
  const Rendered bounded = render_cli("--target-error 0.0001 --spp 5 --out " + p("d.pfm"));
  ASSERT_EQ(bounded.run.status, 0) << bounded.run.err;
  EXPECT_EQ(bounded.json.at("stopped_by"), "spp");
  EXPECT_EQ(bounded.json.at("spp").get<int>(), 5);
  EXPECT_EQ(bounded.json.at("stop").at("max_spp").get<int>(), 5);
}

TEST(StopRule, TimeStopsAfterThePassThatCrossesItBetweenPasses) {
  TempDir dir;
  const auto p = [&](const std::string& n) { return (dir.path() / n).string(); };
  const Rendered t = render_cli("--time 0.2 --out " + p("t.pfm") + " --out " + p("t.png"));
  ASSERT_EQ(t.run.status, 0) << t.run.err;
  EXPECT_EQ(t.json.at("stopped_by"), "time");
  EXPECT_GE(t.json.at("seconds").get<double>(), 0.2);
  for (const char* out : {"t.pfm", "t.png"}) EXPECT_TRUE(std::filesystem::exists(p(out))) << out;
  // Stopped between passes: the image of that many whole passes.
  const int n = t.json.at("spp").get<int>();
  const Rendered same = render_cli("--spp " + std::to_string(n) + " --threads 1 --out " + p("s.pfm"));
  ASSERT_EQ(same.run.status, 0) << same.run.err;
  EXPECT_EQ(slurp(p("s.pfm")), slurp(p("t.pfm")));
  // A time rule with a reachable --spp stops at the spp.
  const Rendered spp = render_cli("--time 1000 --spp 3 --out " + p("u.pfm"));
  ASSERT_EQ(spp.run.status, 0) << spp.run.err;
  EXPECT_EQ(spp.json.at("stopped_by"), "spp");
  EXPECT_EQ(spp.json.at("spp").get<int>(), 3);
}

TEST(StopRule, BadGoalsExitWithStatusTwo) {
  TempDir dir;
  const std::string out = " --out " + (dir.path() / "x.png").string();
  for (const auto& [args, expect] : std::vector<std::pair<std::string, std::string>>{
           {"--target-error 0", "--target-error"},
           {"--target-error -5%", "--target-error"},
           {"--target-error lots", "not a number"},
           {"--time 0", "must be between"},
           {"--target-error 0.1 --shard 0/2", "a shard does not see"}}) {
    const Rendered r = render_cli(args + out);
    EXPECT_EQ(r.run.status, 2) << args << "\n" << r.run.err;
    EXPECT_NE(r.run.err.find(expect), std::string::npos) << args << "\n" << r.run.err;
  }
}

}  // namespace
}  // namespace pv::test
