// A seconds-long smoke of `pathview bench` (the real benchmark is the command,
// never a timed test), its bad-input errors, and the ray-recording hook.
#include "bench/configs.h"
#include "bench/convergence.h"
#include "image_io.h"
#include "load_obj.h"
#include "ray.h"
#include "renderer.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace pv::test {
namespace {

const std::string kCornell = std::string(PATHVIEW_ASSETS_DIR) + "/cornell-box/cornell-box.obj";

std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string bench(const std::string& args) { return pathview_exe() + " bench " + args; }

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
  for (const char* section : {"## Run time against error", "## Throughput against its limit",
                              "## Cost against scene size", "integrator / Embree rays/s", "thread scaling"})
    EXPECT_NE(summary.find(section), std::string::npos) << section;
  EXPECT_TRUE(std::filesystem::exists(out / "reference.exr"));
  EXPECT_TRUE(std::filesystem::exists(out / "throughput.csv"));
  EXPECT_TRUE(std::filesystem::exists(out / "scene_sizes.csv"));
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
  EXPECT_NEAR(e.relmse, 0.5 * 0.01 / bench::kRelMseEpsilon, 1e-6);
}

}  // namespace
}  // namespace pv::test
