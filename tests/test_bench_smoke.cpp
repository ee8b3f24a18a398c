// A seconds-long smoke of `pathview bench` (the real benchmark is the command,
// never a timed test), its bad-input errors, and the ray-recording hook.
#include "bench/bench_report.h"
#include "bench/configs.h"
#include "bench/convergence.h"
#include "bench/scene_sizes.h"
#include "bench/throughput.h"
#include "film/image_io.h"
#include "load/load_obj.h"
#include "materials/microfacet.h"
#include "base/ray.h"
#include "render/renderer.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace pv::test {
namespace {

const std::string kCornell = std::string(PATHVIEW_ASSETS_DIR) + "/cornell-box/cornell-box.obj";

std::string bench(const std::string& args) { return pathview_exe() + " bench " + args; }

// A small room: a floor, a one-sided light above it (unless `with_light` is
// false), a mirror wall (illum 3) and a smooth glass cube (illum 7).
std::string write_delta_scene(const TempDir& dir, const std::string& name, bool with_light) {
  dir.write(name + ".mtl",
            "newmtl floor\nKd 0.7 0.7 0.7\n"
            "newmtl light\nKd 0 0 0\nKe 10 10 10\n"
            "newmtl glass\nillum 7\nNi 1.5\n"
            "newmtl mirror\nillum 3\nKs 0.9 0.9 0.9\n");
  std::string obj = "mtllib " + name + ".mtl\n"
                    "v -2 0 -2\nv 2 0 -2\nv 2 0 2\nv -2 0 2\n"                    // 1-4 floor, facing up
                    "v -0.5 3 -0.5\nv 0.5 3 -0.5\nv 0.5 3 0.5\nv -0.5 3 0.5\n"  // 5-8 light, facing down
                    "v -2 0 -1.9\nv 2 0 -1.9\nv 2 3 -1.9\nv -2 3 -1.9\n"        // 9-12 mirror wall
                    "v -0.5 0.01 -0.5\nv 0.5 0.01 -0.5\nv 0.5 1 -0.5\nv -0.5 1 -0.5\n"  // 13-20 glass cube
                    "v -0.5 0.01 0.5\nv 0.5 0.01 0.5\nv 0.5 1 0.5\nv -0.5 1 0.5\n"
                    "usemtl floor\nf 1 4 3\nf 1 3 2\n";
  if (with_light) obj += "usemtl light\nf 5 6 7\nf 5 7 8\n";
  obj += "usemtl mirror\nf 9 10 11\nf 9 11 12\n"
         "usemtl glass\nf 13 16 15\nf 13 15 14\nf 17 18 19\nf 17 19 20\nf 13 17 20\nf 13 20 16\n"
         "f 14 15 19\nf 14 19 18\nf 16 20 19\nf 16 19 15\nf 13 14 18\nf 13 18 17\n";
  return dir.write(name + ".obj", obj);
}

// convergence.csv's last row per configuration: config -> cells.
std::map<std::string, std::vector<std::string>> last_rows(const std::string& csv) {
  std::map<std::string, std::vector<std::string>> rows;
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);  // header
  while (std::getline(lines, line)) {
    std::vector<std::string> cells;
    std::istringstream in(line);
    for (std::string cell; std::getline(in, cell, ',');) cells.push_back(cell);
    if (!cells.empty()) rows[cells[0]] = cells;
  }
  return rows;
}
constexpr size_t kShadowRaysColumn = 9, kRelMseColumn = 11;

TEST(BenchSmoke, QuickRunWritesCsvSummaryAndTables) {
  TempDir dir;
  const auto out = dir.path() / "out";
  const CommandResult r = run_command(bench(kCornell + " --quick --width 32 --height 32 --out " + out.string()));
  ASSERT_EQ(r.status, 0) << r.err;

  const std::string csv = slurp(out / "convergence.csv");
  std::istringstream lines(csv);
  std::string header;
  std::getline(lines, header);
  EXPECT_EQ(header, "config,light_sampling,rr_alpha,rr_start,max_bounces,spp,seconds,paths,extension_rays,shadow_rays,rmse,relmse,mae");
  // Every configuration appears; those equal to the defaults are merged under one name.
  for (const std::string name : {"\"bsdf\"", "\"nee\"", "\"mis = rr-0.25 = bounces-inf\"", "\"rr-0\"", "\"rr-0.5\"",
                                  "\"rr-0.75\"", "\"bounces-2\"", "\"bounces-5\""})
    EXPECT_NE(csv.find("\n" + name + ","), std::string::npos) << name;
  size_t rows = 0;
  for (std::string line; std::getline(lines, line);) {
    ++rows;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 12) << line;
  }
  EXPECT_GE(rows, 8u);

  const std::string summary = slurp(out / "summary.md");
  for (const char* section : {"## Run time against error: cornell-box (32x32", "## Throughput against its limit",
                              "## Cost against scene size", "integrator / Embree rays/s", "thread scaling",
                              "divide by bsdf (brute force", "| vs bsdf |", "| scene | config | spp in ",
                              "| cornell-box | bsdf | ", "| cornell-box | nee | ",
                              "| cornell-box | rr-0 (32 bounces) | "})
    EXPECT_NE(summary.find(section), std::string::npos) << section;
  EXPECT_TRUE(std::filesystem::exists(out / "reference.exr"));
  EXPECT_TRUE(std::filesystem::exists(out / "throughput.csv"));
  {
    // Both replays of the recorded rays ran: one ray at a time, and in the
    // batch loop's own calls; every rate is a positive number.
    std::istringstream t(slurp(out / "throughput.csv"));
    std::string header, values;
    std::getline(t, header);
    std::getline(t, values);
    std::map<std::string, double> row;
    std::istringstream names(header), numbers(values);
    for (std::string name, number; std::getline(names, name, ',') && std::getline(numbers, number, ',');)
      row[name] = std::stod(number);
    for (const char* key : {"paths_per_second", "embree_rays_per_second", "ratio_to_embree",
                            "embree_batched_rays_per_second", "ratio_to_embree_batched"})
      EXPECT_GT(row[key], 0.0) << key << "\n" << header << "\n" << values;
    EXPECT_NE(summary.find("integrator / Embree in those calls"), std::string::npos);
  }
  // The columns from before the file with materials keep their names and places.
  const std::string sizes = slurp(out / "scene_sizes.csv");
  EXPECT_EQ(sizes.rfind("triangles,generate_seconds,build_seconds,memory_bytes,paths_per_second,rays_per_second,"
                        "ns_per_ray_thread,obj_bytes,obj_chunks,obj_read_seconds,obj_parse_seconds,"
                        "obj_materials_seconds,obj_make_scene_seconds,obj_build_seconds,obj_load_peak_bytes,"
                        "obj_peak_bytes,obj_resident_bytes,",
                        0),
            0u)
      << sizes;
  // The plot is written, or the summary says why not.
  EXPECT_TRUE(std::filesystem::exists(out / "convergence.png") || summary.find("skipped") != std::string::npos);
}

TEST(BenchSmoke, BadInputExitsWithStatusTwo) {
  TempDir dir;
  const std::string out = (dir.path() / "out").string();
  const std::string quick = " --quick --width 32 --height 32 --parts convergence";

  const CommandResult missing = run_command(bench((dir.path() / "nope.obj").string() + quick + " --out " + out));
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("no such file"), std::string::npos) << missing.err;

  const CommandResult config = run_command(bench(kCornell + quick + " --configs nee-on,bogus --out " + out));
  EXPECT_EQ(config.status, 2);
  EXPECT_NE(config.err.find("unknown config 'bogus'"), std::string::npos) << config.err;
  const CommandResult variant = run_command(bench(kCornell + quick + " --configs nee,bsdf:bogus --out " + out));
  EXPECT_EQ(variant.status, 2);
  EXPECT_NE(variant.err.find("unknown config 'bsdf:bogus': 'bogus' is not a variant"), std::string::npos)
      << variant.err;
  const CommandResult mode = run_command(bench(kCornell + quick + " --configs bogus:rr-0.5 --out " + out));
  EXPECT_EQ(mode.status, 2);
  EXPECT_NE(mode.err.find("unknown config 'bogus:rr-0.5': 'bogus' is not a light-sampling mode"), std::string::npos)
      << mode.err;

  const std::string file = dir.write("a-file", "x");
  const CommandResult unwritable = run_command(bench(kCornell + quick + " --out " + file + "/sub"));
  EXPECT_EQ(unwritable.status, 2);
  EXPECT_NE(unwritable.err.find("cannot create output folder"), std::string::npos) << unwritable.err;

  const std::string ref = (dir.path() / "small.pfm").string();
  write_image(ref, Image{8, 8, std::vector<vec3>(64, vec3(0.5f))});
  const CommandResult size = run_command(bench(kCornell + quick + " --reference " + ref + " --out " + out));
  EXPECT_EQ(size.status, 2);
  EXPECT_NE(size.err.find("reference is 8x8"), std::string::npos) << size.err;
}

TEST(BenchSmoke, RecordingRaysKeepsTheImageBitIdentical) {
  RenderSettings s;
  s.width = 24;
  s.height = 20;
  const auto scene = prepare_scene(load_obj(kCornell));
  const CameraSpec camera = *scene->scene.camera;
  Renderer plain(scene, s, camera), recording(scene, s, camera);
  recording.set_ray_recording(true);
  for (int pass = 0; pass < 3; ++pass) {
    plain.render_pass();
    const RenderStats st = recording.render_pass();
    uint64_t extension = 0, shadow = 0;
    for (const RayRecord& tile : recording.recorded_rays())
      for (const RecordedRay& r : tile) (r.shadow ? shadow : extension) += 1;
    EXPECT_EQ(extension, st.extension_rays);
    EXPECT_EQ(shadow, st.shadow_rays);
  }
  EXPECT_EQ(plain.film().weighted_sums(), recording.film().weighted_sums());
}

// The packet replay casts the record's runs from arrays of their own, split
// before its clock starts: it must cast exactly the rays the single-ray
// replay casts, so both find the same hits and blocked shadow rays.
TEST(BenchSmoke, BothReplaysCastTheSameRays) {
  RenderSettings s;
  s.width = 40;
  s.height = 36;  // partly filled tiles and packets too
  const auto scene = prepare_scene(load_obj(kCornell));
  Renderer recording(scene, s, *scene->scene.camera);
  recording.set_ray_recording(true);
  for (int pass = 0; pass < 2; ++pass) {
    const RenderStats st = recording.render_pass();
    const bench::ReplayResult single = bench::replay_recorded_rays(recording);
    const bench::ReplayResult packets = bench::replay_recorded_rays(recording, true);
    EXPECT_EQ(packets.hits, single.hits);
    // In the open box most rays hit something, and some escape.
    EXPECT_GT(single.hits, st.extension_rays / 2);
    EXPECT_LT(single.hits, st.extension_rays + st.shadow_rays);
    EXPECT_GT(single.seconds, 0.0);
    EXPECT_GT(packets.seconds, 0.0);
  }
}

TEST(BenchSmoke, ConfigsMergeAliasesAndErrorsVanishOnTheReference) {
  std::string error;
  const auto configs = bench::resolve_configs("nee-off,bsdf,mis,rr-0.25,bounces-2,nee-on", RenderSettings{}, error);
  ASSERT_TRUE(configs) << error;
  ASSERT_EQ(configs->size(), 4u);
  EXPECT_EQ((*configs)[0].name, "nee-off = bsdf");
  EXPECT_EQ((*configs)[1].name, "mis = rr-0.25");
  EXPECT_EQ((*configs)[3].name, "nee-on");
  EXPECT_EQ((*configs)[3].settings.light_sampling, LightSampling::nee);
  EXPECT_FALSE(bench::resolve_configs("nee-on,,", RenderSettings{}, error) == std::nullopt);

  const std::vector<vec3> a{vec3(1.0f), vec3(0.0f)}, b{vec3(1.0f), vec3(0.1f)};
  EXPECT_EQ(bench::image_errors(a, a).relmse, 0.0);
  const bench::ImageErrors e = bench::image_errors(b, a);
  EXPECT_NEAR(e.mae, 0.05, 1e-6);
  // Gray: luminance 0.1 against 0, the other pixel exact.
  EXPECT_NEAR(e.relmse, 0.5 * 0.01 / kRelMseEpsilon, 1e-6);
}

TEST(BenchSmoke, ModeVariantNamesResolveAndMerge) {
  std::string error;
  const auto c = bench::resolve_configs("nee:rr-0.5,bsdf:bounces-5,mis:rr-0,rr-0,mis:rr-0.25,mis,nee:bounces-inf,nee",
                                        RenderSettings{}, error);
  ASSERT_TRUE(c) << error;
  ASSERT_EQ(c->size(), 5u);
  EXPECT_EQ((*c)[0].name, "nee:rr-0.5");
  EXPECT_EQ((*c)[0].settings.light_sampling, LightSampling::nee);
  EXPECT_EQ((*c)[0].settings.rr_alpha, 0.5f);
  EXPECT_EQ((*c)[0].settings.max_bounces, -1);
  EXPECT_EQ((*c)[1].name, "bsdf:bounces-5");
  EXPECT_EQ((*c)[1].settings.light_sampling, LightSampling::bsdf);
  EXPECT_EQ((*c)[1].settings.max_bounces, 5);
  EXPECT_EQ((*c)[1].settings.rr_alpha, 0.25f);
  // Plain variants take the base mode (mis by default).
  EXPECT_EQ((*c)[2].name, "mis:rr-0 = rr-0");
  EXPECT_EQ((*c)[2].settings.rr_alpha, 0.0f);
  EXPECT_EQ((*c)[2].settings.max_bounces, bench::kNoRouletteBounces);
  EXPECT_EQ((*c)[3].name, "mis:rr-0.25 = mis");
  EXPECT_EQ((*c)[4].name, "nee:bounces-inf = nee");

  // Another base mode: plain variants follow it.
  RenderSettings nee_base;
  nee_base.light_sampling = LightSampling::nee;
  const auto n = bench::resolve_configs("rr-0.5,nee:rr-0.5,mis:rr-0.5", nee_base, error);
  ASSERT_TRUE(n) << error;
  ASSERT_EQ(n->size(), 2u);
  EXPECT_EQ((*n)[0].name, "rr-0.5 = nee:rr-0.5");
  EXPECT_EQ((*n)[1].settings.light_sampling, LightSampling::mis);

  // Presets: every mode with every variant; a name listed twice runs once under its name.
  const auto all = bench::resolve_configs("all-modes", RenderSettings{}, error);
  ASSERT_TRUE(all) << error;
  EXPECT_EQ(all->size(), 3u * (bench::variant_names().size() - 1));  // X:rr-0.25 = X:bounces-inf = X
  EXPECT_EQ((*all)[0].name, "bsdf = bsdf:rr-0.25 = bsdf:bounces-inf");
  EXPECT_EQ((*all)[3].name, "bsdf:rr-0");
  const auto twice = bench::resolve_configs("default,modes,bsdf", RenderSettings{}, error);
  ASSERT_TRUE(twice) << error;
  EXPECT_EQ(twice->size(), 8u);
  EXPECT_EQ((*twice)[0].name, "bsdf");
  EXPECT_EQ((*twice)[2].name, "mis = rr-0.25 = bounces-inf");

  // Without emitters nee and mis run as bsdf, so they merge with it.
  const auto dark = bench::resolve_configs("bsdf,nee,mis,nee:rr-0.5,bsdf:rr-0.5", RenderSettings{}, error, false);
  ASSERT_TRUE(dark) << error;
  ASSERT_EQ(dark->size(), 2u);
  EXPECT_EQ((*dark)[0].name, "bsdf = nee = mis");
  EXPECT_EQ((*dark)[1].name, "nee:rr-0.5 = bsdf:rr-0.5");
  EXPECT_EQ((*dark)[1].settings.light_sampling, LightSampling::bsdf);

  for (const char* bad : {"bsdf:bogus", "bogus:rr-0.5", "nee:mis", "nee-on:rr-0.5", "nee:", ":rr-0.5", "rr-0.5:nee"}) {
    error.clear();
    EXPECT_EQ(bench::resolve_configs(std::string("nee,") + bad, RenderSettings{}, error), std::nullopt) << bad;
    EXPECT_NE(error.find(std::string("unknown config '") + bad + "'"), std::string::npos) << error;
  }
}

// NAME@SAMPLER picks the sampler; the samplers preset is every mode with
// each; a sampler is part of the estimator, so mis@sobol never merges with mis.
TEST(BenchSmoke, ConfigsChooseTheSampler) {
  std::string error;
  // Sobol is the default: plain mis is mis@sobol.
  const auto c = bench::resolve_configs("mis,mis@independent,nee:rr-0.5@independent,mis@sobol", RenderSettings{}, error);
  ASSERT_TRUE(c) << error;
  ASSERT_EQ(c->size(), 3u);
  EXPECT_EQ((*c)[0].name, "mis = mis@sobol");
  EXPECT_EQ((*c)[0].settings.sampler, SamplerKind::sobol);
  EXPECT_EQ((*c)[1].name, "mis@independent");
  EXPECT_EQ((*c)[1].settings.sampler, SamplerKind::independent);
  EXPECT_EQ((*c)[2].settings.sampler, SamplerKind::independent);
  EXPECT_EQ((*c)[2].settings.light_sampling, LightSampling::nee);
  EXPECT_EQ((*c)[2].settings.rr_alpha, 0.5f);
  const auto all = bench::resolve_configs("samplers", RenderSettings{}, error);
  ASSERT_TRUE(all) << error;
  EXPECT_EQ(all->size(), 6u);
  EXPECT_EQ(bench::resolve_configs("mis@halton", RenderSettings{}, error), std::nullopt);
  EXPECT_NE(error.find("'halton' is not a sampler"), std::string::npos) << error;
}

// Synthetic runs: each reaches `relmse` at 1 s (two checkpoints on a 1/t line).
bench::ConvergenceRun synthetic_run(const bench::BenchConfig& c, double relmse) {
  bench::ConvergenceRun run{c, {}};
  for (double t : {0.5, 1.0}) {
    bench::Checkpoint p;
    p.spp = uint64_t(100 * t);
    p.seconds = t;
    p.errors.relmse = relmse / t;
    run.checkpoints.push_back(p);
  }
  return run;
}

TEST(BenchSmoke, BaselineIsPlainBsdfNotTheFirstBsdf) {
  std::string error;
  const auto c = bench::resolve_configs("bsdf:bounces-2,nee,bsdf", RenderSettings{}, error);
  ASSERT_TRUE(c && c->size() == 3u) << error;
  bench::BenchResults r;
  r.label = "synthetic";
  r.convergence = {synthetic_run((*c)[0], 0.5), synthetic_run((*c)[1], 0.01), synthetic_run((*c)[2], 0.2)};
  ASSERT_EQ(bench::baseline(r), &r.convergence[2]);
  // Efficiency vs bsdf at equal time = bsdf's relMSE / the run's.
  const std::string table = bench::efficiency_table(r);
  EXPECT_NE(table.find("| scene | config | spp in 1 s | relMSE at 1 s | efficiency vs bsdf |"), std::string::npos)
      << table;
  EXPECT_NE(table.find("| synthetic | bsdf:bounces-2 | 100 | 0.5 | 0.4 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| synthetic | nee | 100 | 0.01 | 20 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| synthetic | bsdf | 100 | 0.2 | 1 |"), std::string::npos) << table;
  EXPECT_NE(bench::convergence_table(r).find("| vs bsdf |"), std::string::npos);

  // Without any bsdf run the first run is the baseline, and the header names it.
  r.convergence.erase(r.convergence.begin() + 2);
  r.convergence.erase(r.convergence.begin());
  EXPECT_NE(bench::efficiency_table(r).find("efficiency vs nee |"), std::string::npos);
}

TEST(BenchSmoke, QuickRunOnGlassAndMirror) {
  TempDir dir;
  const std::string obj = write_delta_scene(dir, "delta", true);
  // The scene is what it claims: smooth glass and a perfect mirror.
  const Scene scene = load_obj(obj);
  const auto has_smooth = [&](MaterialKind kind) {
    return std::any_of(scene.materials.begin(), scene.materials.end(),
                       [&](const Material& m) { return m.kind == kind && effectively_smooth(m.alpha); });
  };
  EXPECT_TRUE(has_smooth(MaterialKind::dielectric));
  EXPECT_TRUE(has_smooth(MaterialKind::conductor));

  const auto out = dir.path() / "out";
  const CommandResult r = run_command(bench(obj + " --quick --width 32 --height 32 --out " + out.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto rows = last_rows(slurp(out / "convergence.csv"));
  for (const char* name : {"\"bsdf\"", "\"nee\"", "\"mis = rr-0.25 = bounces-inf\"", "\"bounces-5\""}) {
    ASSERT_TRUE(rows.count(name)) << name;
    const double relmse = std::stod(rows.at(name)[kRelMseColumn]);
    EXPECT_TRUE(relmse > 0.0 && std::isfinite(relmse)) << name << " " << relmse;
  }
  // bsdf casts no shadow rays; nee and mis do (the floor is diffuse).
  EXPECT_EQ(rows.at("\"bsdf\"")[kShadowRaysColumn], "0");
  EXPECT_NE(rows.at("\"nee\"")[kShadowRaysColumn], "0");
  const std::string summary = slurp(out / "summary.md");
  EXPECT_NE(summary.find("| delta | mis = rr-0.25 = bounces-inf | "), std::string::npos) << summary;
  EXPECT_NE(summary.find("thread scaling"), std::string::npos);
  EXPECT_EQ(summary.find("nan |"), std::string::npos) << summary;  // printf of a NaN in a table cell
  EXPECT_EQ(summary.find("no emitters"), std::string::npos);
}

TEST(BenchSmoke, QuickRunWithoutEmittersMergesTheModes) {
  TempDir dir;
  const std::string obj = write_delta_scene(dir, "dark", false);
  const auto out = dir.path() / "out";
  const CommandResult r = run_command(bench(obj + " --quick --width 32 --height 32 --parts convergence --env 1,1,1 "
                                                  "--label 'dark room' --out " + out.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto rows = last_rows(slurp(out / "convergence.csv"));
  ASSERT_TRUE(rows.count("\"bsdf = nee = mis = rr-0.25 = bounces-inf\"")) << slurp(out / "convergence.csv");
  for (const auto& [name, cells] : rows) {
    EXPECT_EQ(cells[1], "bsdf") << name;
    EXPECT_EQ(cells[kShadowRaysColumn], "0") << name;
  }
  const std::string summary = slurp(out / "summary.md");
  EXPECT_NE(summary.find("## Run time against error: dark room (32x32"), std::string::npos) << summary;
  EXPECT_NE(summary.find("The scene has no emitters"), std::string::npos);
  EXPECT_NE(summary.find("| dark room | rr-0.5 | "), std::string::npos) << summary;
}

// Without emitters but under the sky (the default `auto` environment), the
// sky is the light: nee and mis sample it and stay apart from bsdf.
TEST(BenchSmoke, SkyIsALightForTheModes) {
  TempDir dir;
  const std::string obj = write_delta_scene(dir, "open", false);
  const auto out = dir.path() / "out";
  const CommandResult r = run_command(bench(obj + " --quick --width 32 --height 32 --parts convergence --configs modes "
                                                  "--out " + out.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto rows = last_rows(slurp(out / "convergence.csv"));
  ASSERT_TRUE(rows.count("\"bsdf\"")) << slurp(out / "convergence.csv");
  ASSERT_TRUE(rows.count("\"nee\"")) << slurp(out / "convergence.csv");
  EXPECT_EQ(rows.at("\"bsdf\"")[kShadowRaysColumn], "0");
  EXPECT_NE(rows.at("\"nee\"")[kShadowRaysColumn], "0") << "the sky is light-sampled";
  EXPECT_EQ(slurp(out / "summary.md").find("no emitters"), std::string::npos);
}

// A CSV file's rows by its header's names.
std::vector<std::map<std::string, std::string>> csv_rows(const std::string& text) {
  std::istringstream lines(text);
  std::string header;
  std::getline(lines, header);
  std::vector<std::string> names;
  std::istringstream h(header);
  for (std::string name; std::getline(h, name, ',');) names.push_back(name);
  std::vector<std::map<std::string, std::string>> rows;
  for (std::string line; std::getline(lines, line);) {
    std::istringstream in(line);
    std::map<std::string, std::string> row;
    size_t i = 0;
    for (std::string cell; std::getline(in, cell, ',') && i < names.size(); ++i) row[names[i]] = cell;
    rows.push_back(row);
  }
  return rows;
}

// --baseline the very build under test: both builds' rows are there, and in
// each round their renders (same exe, same seed, same spp) are bit-identical,
// so their relMSE is the same number; the seed changes from round to round.
// The sizes part opens each size's triangles as two OBJ files: v and f lines
// only, and the same with an MTL file whose materials change every
// kUsemtlEvery triangles. Both load every triangle; the second its materials.
// The sizes part times the loading of files it writes; a file it could not
// write in full (a full disk) must stop it with the reason, never be timed
// as a shorter file. /dev/full takes the open and fails every write; an MTL
// path that is a folder cannot be opened.
TEST(BenchSmoke, WriteObjFailsOnAFullDiskAndAnUnwritableMtl) {
  const Scene scene = load_obj(kCornell);
  {
    TempDir dir;
    const auto path = dir.path() / "scene.obj";
    bench::write_obj(path, scene, 5);
    const Scene back = load_obj(path.string());
    EXPECT_EQ(back.triangles, scene.triangles);
    EXPECT_EQ(back.positions.size(), scene.positions.size());
    EXPECT_EQ(back.materials.size(), size_t(bench::kUsemtlMaterials));
  }
  if (std::filesystem::exists("/dev/full")) {
    try {
      bench::write_obj("/dev/full", scene, 0);
      ADD_FAILURE() << "writing to /dev/full did not throw";
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find("/dev/full: cannot write"), std::string::npos) << e.what();
    }
  }
  TempDir dir;
  std::filesystem::create_directory(dir.path() / "scene.mtl");
  try {
    bench::write_obj(dir.path() / "scene.obj", scene, 5);
    ADD_FAILURE() << "an MTL path that is a folder did not throw";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("scene.mtl: cannot write"), std::string::npos) << e.what();
  }
}

TEST(BenchSmoke, SizesPartLoadsTheFileWithMaterialsToo) {
  TempDir dir;
  const auto out = dir.path() / "out";
  const CommandResult r = run_command(
      bench(kCornell + " --parts sizes --scene-sizes 1e3,2e4 --sizes-size 16 --rounds 1 --out " + out.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string csv = slurp(out / "scene_sizes.csv");
  const auto rows = csv_rows(csv);
  ASSERT_EQ(rows.size(), 2u) << csv;
  const std::string summary = slurp(out / "summary.md");
  for (const auto& row : rows) {
    SCOPED_TRACE(row.at("triangles"));
    const uint64_t triangles = std::stoull(row.at("triangles"));
    EXPECT_EQ(std::stoull(row.at("obj_triangles")), triangles);
    EXPECT_EQ(std::stoull(row.at("usemtl_obj_triangles")), triangles);
    EXPECT_EQ(row.at("obj_materials"), "1") << "the default material";
    EXPECT_EQ(row.at("obj_material_changes"), "0");
    EXPECT_EQ(std::stoull(row.at("usemtl_obj_materials")), uint64_t(bench::kUsemtlMaterials));
    // A usemtl line before triangle 0, kUsemtlEvery, 2 kUsemtlEvery, ..., each naming the next material.
    EXPECT_EQ(std::stoull(row.at("usemtl_obj_material_changes")), (triangles - 1) / bench::kUsemtlEvery);
    EXPECT_GT(std::stod(row.at("usemtl_obj_bytes")), std::stod(row.at("obj_bytes")));
    for (const std::string prefix : {"obj_", "usemtl_obj_"}) {
      double load = 0.0;
      for (const char* phase : {"read_seconds", "parse_seconds", "materials_seconds", "make_scene_seconds"}) {
        const double seconds = std::stod(row.at(prefix + phase));
        EXPECT_TRUE(std::isfinite(seconds) && seconds >= 0.0) << prefix << phase << " " << seconds;
        load += seconds;
      }
      const double build = std::stod(row.at(prefix + "build_seconds"));
      EXPECT_TRUE(std::isfinite(load) && load > 0.0) << prefix << " load " << load;
      EXPECT_TRUE(std::isfinite(build) && build > 0.0) << prefix << " build " << build;
      EXPECT_GE(std::stoull(row.at(prefix + "chunks")), 1u) << prefix;
    }
    // The integrator against Embree alone on the same rays: with one round,
    // the ratio is the two rates' quotient (to the CSV's 9 digits).
    const double rays = std::stod(row.at("rays_per_second")), embree = std::stod(row.at("embree_rays_per_second"));
    const double ratio = std::stod(row.at("ratio_to_embree"));
    EXPECT_TRUE(std::isfinite(embree) && embree > 0.0) << embree;
    EXPECT_TRUE(std::isfinite(ratio) && ratio > 0.0) << ratio;
    EXPECT_NEAR(ratio, rays / embree, 1e-6 * ratio);
    char ratio_cell[32];
    std::snprintf(ratio_cell, sizeof ratio_cell, " | %.3f |\n", ratio);
    const size_t size_row = summary.find("\n| " + row.at("triangles") + " | ");
    ASSERT_NE(size_row, std::string::npos) << summary;
    const std::string line = summary.substr(size_row + 1, summary.find('\n', size_row + 1) - size_row);
    EXPECT_NE(line.find(ratio_cell), std::string::npos) << ratio_cell << " not at the end of " << line;
    const std::string usemtl_cells = " | usemtl | " + std::to_string(bench::kUsemtlMaterials) + " | ";
    for (const std::string& file : {std::string(" | v, f | 1 | "), usemtl_cells})
      EXPECT_NE(summary.find("\n| " + row.at("triangles") + file), std::string::npos) << file << "\n" << summary;
  }
  EXPECT_GE(std::stoull(rows[1].at("usemtl_obj_material_changes")), uint64_t(bench::kUsemtlMaterials - 1))
      << "the larger file uses every material";
}

// The throughput.csv row by its header's names, as numbers.
std::map<std::string, double> throughput_row(const std::filesystem::path& csv) {
  const auto rows = csv_rows(slurp(csv));
  std::map<std::string, double> row;
  if (rows.size() != 1) ADD_FAILURE() << csv.string() << " has " << rows.size() << " rows, not one";
  else
    for (const auto& [name, cell] : rows.front()) row[name] = std::stod(cell);
  return row;
}

// A --quick run of every part on a textured scene: each part ran (the sizes
// part on the scene with its textures), and summary.md shows the
// integrator / Embree ratio of throughput.csv in the scene's own row.
void expect_quick_run_on_textured_scene(const std::string& obj, const std::string& label,
                                        const std::filesystem::path& out) {
  const CommandResult r = run_command(bench(obj + " --quick --width 32 --height 32 --out " + out.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_TRUE(std::filesystem::exists(out / "summary.md"));
  const std::string summary = slurp(out / "summary.md");
  EXPECT_EQ(summary.find("Parts that failed"), std::string::npos) << summary;
  for (const std::string& section : {"## Run time against error: " + label, "## Throughput against its limit: " + label,
                                     std::string("## Cost against scene size"),
                                     std::string("| scene | size | rays/s | Embree alone rays/s | integrator / Embree |")})
    EXPECT_NE(summary.find(section), std::string::npos) << section << "\n" << summary;
  const auto throughput = throughput_row(out / "throughput.csv");
  const double ratio = throughput.count("ratio_to_embree") ? throughput.at("ratio_to_embree") : 0.0;
  EXPECT_TRUE(std::isfinite(ratio) && ratio > 0.0) << ratio;
  char cell[32];
  std::snprintf(cell, sizeof cell, " | %.3f | ", ratio);
  const size_t row = summary.find("\n| " + label + " | 32x32 | ");
  ASSERT_NE(row, std::string::npos) << summary;
  EXPECT_NE(summary.substr(row, summary.find('\n', row + 1) - row).find(cell), std::string::npos)
      << cell << " not in the scene's row\n" << summary;
  const auto sizes = csv_rows(slurp(out / "scene_sizes.csv"));
  ASSERT_GE(sizes.size(), 1u);
  EXPECT_GT(std::stod(sizes.front().at("ratio_to_embree")), 0.0);
}

TEST(BenchSmoke, QuickRunOnTheTexturedGarden) {
  TempDir dir;
  expect_quick_run_on_textured_scene(std::string(PATHVIEW_ASSETS_DIR) + "/textured-garden/textured-garden.obj",
                                     "textured-garden", dir.path() / "out");
}

// As another tool exports a model: the MTL file in a folder beside the OBJ's,
// its maps in folders below it, named with backslashes.
TEST(BenchSmoke, QuickRunOnTexturesInSubfoldersNamedWithBackslashes) {
  TempDir dir;
  const auto root = dir.path() / "export";
  std::filesystem::create_directories(root / "model");
  std::filesystem::create_directories(root / "materials" / "textures" / "floor");
  const std::vector<glm::u8vec3> texels = {{200, 40, 40}, {40, 200, 40}, {40, 40, 200}, {200, 200, 40}};
  write_ppm((root / "materials" / "textures" / "skin.ppm").string(), 2, 2, texels);
  write_ppm((root / "materials" / "textures" / "floor" / "tiles.ppm").string(), 2, 2, texels);
  std::ofstream(root / "materials" / "scene.mtl") << "newmtl Skin\nKd 0.5 0.5 0.5\nmap_Kd textures\\skin.ppm\n"
                                                    "newmtl Floor\nKd 0.5 0.5 0.5\nmap_Kd .\\textures\\floor\\tiles.ppm\n"
                                                    "newmtl Light\nKd 0 0 0\nKe 8 8 8\n";
  const std::string obj = (root / "model" / "scene.obj").string();
  std::ofstream(obj) << "mtllib ../materials/scene.mtl\n"
                        "v -2 0 -2\nv 2 0 -2\nv 2 0 2\nv -2 0 2\n"              // floor, facing up
                        "v -1 0 0\nv 1 0 0\nv 1 1.5 0\nv -1 1.5 0\n"            // a standing quad
                        "v -0.5 3 -0.5\nv 0.5 3 -0.5\nv 0.5 3 0.5\nv -0.5 3 0.5\n"  // light, facing down
                        "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                        "usemtl Floor\nf 1/1 4/4 3/3\nf 1/1 3/3 2/2\n"
                        "usemtl Skin\nf 5/1 6/2 7/3\nf 5/1 7/3 8/4\n"
                        "usemtl Light\nf 9 10 11\nf 9 11 12\n";
  // The loader finds both maps (else the bench would run on constant colours).
  const Scene scene = load_obj(obj);
  EXPECT_EQ(scene.textures.size(), 2u);
  EXPECT_TRUE(scene.warnings.empty()) << scene.warnings.front();
  expect_quick_run_on_textured_scene(obj, "scene", dir.path() / "out");
}

// The sizes part's scene keeps the textures, texture coordinates and smooth
// normals the scene's materials and triangles refer to; the sphere has none.
TEST(BenchSmoke, SphereSceneKeepsTheScenesTextures) {
  const Scene base = load_obj(std::string(PATHVIEW_ASSETS_DIR) + "/textured-garden/textured-garden.obj");
  const Scene s = bench::make_sphere_scene(base, base.triangles.size() + 2000);
  EXPECT_EQ(s.textures.size(), base.textures.size());
  EXPECT_EQ(s.materials.size(), base.materials.size() + 1);
  ASSERT_TRUE(s.has_uvs() && s.has_shading_normals());
  ASSERT_GT(s.triangles.size(), base.triangles.size() + 1000);
  for (size_t t = 0; t < base.triangles.size(); ++t) {
    EXPECT_EQ(s.uv_corners[t], base.uv_corners[t]) << t;
    EXPECT_EQ(s.normal_corners[t], base.normal_corners[t]) << t;
  }
  EXPECT_EQ(s.uv_corners.back(), uvec3(kNoAttribute));
  EXPECT_EQ(s.normal_corners.back(), uvec3(kNoAttribute));
  EXPECT_EQ(s.material_of(uint32_t(s.triangles.size() - 1)).name, "bench-sphere");
}

// A part that fails as it runs (here the sizes part: its OBJ files go to a
// temp folder that does not exist) is reported, and the others' results are
// kept: summary.md and throughput.csv are written, the exit status is not 0.
TEST(BenchSmoke, AFailingPartKeepsTheOthersSummary) {
  TempDir dir;
  const auto out = dir.path() / "out";
  const std::string missing = (dir.path() / "no-such-folder").string();
  const CommandResult r = run_command("TMPDIR=" + missing + " " +
                                      bench(kCornell + " --quick --width 16 --height 16 --parts throughput,sizes --out " +
                                            out.string()));
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("pathview bench: sizes failed: cannot create a temporary folder"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("pathview bench: failed: sizes (summary.md holds the parts that ran)"), std::string::npos)
      << r.err;
  ASSERT_TRUE(std::filesystem::exists(out / "summary.md")) << r.err;
  const std::string summary = slurp(out / "summary.md");
  EXPECT_NE(summary.find("## Parts that failed"), std::string::npos) << summary;
  EXPECT_NE(summary.find("| sizes | cannot create a temporary folder"), std::string::npos) << summary;
  EXPECT_NE(summary.find("## Throughput against its limit: cornell-box"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\n| cornell-box | 32x32 | "), std::string::npos) << summary;
  EXPECT_EQ(summary.find("## Cost against scene size"), std::string::npos) << summary;
  EXPECT_GT(throughput_row(out / "throughput.csv")["ratio_to_embree"], 0.0);
  EXPECT_FALSE(std::filesystem::exists(out / "scene_sizes.csv"));
}

// The reference the bench renders cannot be written (its path is a folder):
// the parts measured against it do not run and say why, the others do.
TEST(BenchSmoke, AFailedReferenceStopsOnlyThePartsThatNeedIt) {
  TempDir dir;
  const auto out = dir.path() / "out";
  std::filesystem::create_directories(out / "reference.exr");
  const CommandResult r = run_command(
      bench(kCornell + " --quick --width 16 --height 16 --parts convergence,throughput --out " + out.string()));
  EXPECT_NE(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("pathview bench: reference failed: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("pathview bench: convergence failed: not run: it needs the reference, which failed"),
            std::string::npos)
      << r.err;
  const std::string summary = slurp(out / "summary.md");
  EXPECT_NE(summary.find("| reference | "), std::string::npos) << summary;
  EXPECT_NE(summary.find("| convergence | not run: it needs the reference"), std::string::npos) << summary;
  EXPECT_EQ(summary.find("## Run time against error"), std::string::npos) << summary;
  EXPECT_NE(summary.find("## Throughput against its limit"), std::string::npos) << summary;
}

TEST(BenchSmoke, ItselfAsBaselineRendersTheSameImage) {
  TempDir dir;
  const auto out = dir.path() / "out";
  const CommandResult r = run_command(bench(kCornell + " --parts baseline --baseline " + pathview_exe() +
                                            " --quick --rounds 2 --width 24 --height 24 --out " + out.string()));
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string csv = slurp(out / "baseline.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "build,round,paths_per_second,rays_per_second,ratio_to_embree,one_thread_paths_per_second,spp,seconds,"
            "relmse,efficiency");
  const auto rows = csv_rows(csv);
  ASSERT_EQ(rows.size(), 4u) << csv;
  std::map<std::string, std::map<std::string, std::string>> by_round_and_build;
  for (const auto& row : rows) {
    for (const char* key : {"paths_per_second", "rays_per_second", "ratio_to_embree", "one_thread_paths_per_second",
                            "seconds", "relmse", "efficiency"}) {
      const double v = std::stod(row.at(key));
      EXPECT_TRUE(std::isfinite(v) && v > 0.0) << key << " " << row.at(key) << "\n" << csv;
    }
    EXPECT_EQ(row.at("spp"), rows[0].at("spp"));
    by_round_and_build[row.at("round") + " " + row.at("build")] = row;
  }
  for (const char* round : {"0", "1"}) {
    const std::string self = std::string(round) + " this", base = std::string(round) + " baseline";
    ASSERT_TRUE(by_round_and_build.count(self) && by_round_and_build.count(base)) << csv;
    EXPECT_EQ(by_round_and_build[self].at("relmse"), by_round_and_build[base].at("relmse")) << csv;
  }
  EXPECT_NE(by_round_and_build["0 this"].at("relmse"), by_round_and_build["1 this"].at("relmse"))
      << "each round renders with its own seed\n" << csv;

  const std::string summary = slurp(out / "summary.md");
  for (const char* text : {"## Against the baseline build", "against the baseline `", "in 2 interleaved rounds",
                           "| measure | this build | baseline | this / baseline |", "| paths/s | ",
                           "| integrator / Embree rays/s | ", "| paths/s, 1 thread | ", "| relMSE | ",
                           "| efficiency 1/(relMSE x s) | ",
                           "except the baseline part's (both builds as child processes, alternating which goes first)"})
    EXPECT_NE(summary.find(text), std::string::npos) << text << "\n" << summary;
  // Equal images: relMSE's ratio is exactly 1 in every round.
  EXPECT_NE(summary.find("| relMSE | "), std::string::npos);
  const std::string rel_row = summary.substr(summary.find("| relMSE | "));
  EXPECT_NE(rel_row.substr(0, rel_row.find('\n')).find("| 1.000 |"), std::string::npos) << rel_row;
}

TEST(BenchSmoke, BadBaselineExitsWithStatusTwo) {
  TempDir dir;
  const std::string out = (dir.path() / "out").string();
  const std::string quick = " --quick --width 16 --height 16 --out " + out;

  const CommandResult missing = run_command(bench(kCornell + " --parts baseline" + quick));
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("--parts baseline needs --baseline EXE"), std::string::npos) << missing.err;

  const CommandResult nothing = run_command(bench(kCornell + " --baseline /no/such/exe" + quick));
  EXPECT_EQ(nothing.status, 2);
  EXPECT_NE(nothing.err.find("--baseline /no/such/exe: no such file"), std::string::npos) << nothing.err;
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::path(out) / "summary.md")) << "stopped before any part ran";

  // An older build that lacks an option: its one-line error is quoted. The
  // script sits in a folder with spaces (the builds are run without a shell).
  const std::filesystem::path folder = dir.path() / "old build";
  std::filesystem::create_directories(folder);
  const std::string script = (folder / "old pathview").string();
  std::ofstream(script) << "#!/bin/sh\n"
                           "if [ \"$1 $2\" = \"bench --help\" ]; then echo usage; exit 0; fi\n"
                           "echo 'error: unknown option --path-loop' >&2\n"
                           "echo 'Run with --help for more information.' >&2\n"
                           "exit 2\n";
  std::filesystem::permissions(script, std::filesystem::perms::owner_all);
  const CommandResult old = run_command(bench(kCornell + " --baseline '" + script + "'" + quick));
  EXPECT_EQ(old.status, 2);
  EXPECT_NE(old.err.find("the baseline " + script + ": `render` exited with status 2: error: unknown option --path-loop\n"),
            std::string::npos)
      << old.err;
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::path(out) / "summary.md")) << "stopped before any part ran";
}

}  // namespace
}  // namespace pv::test
