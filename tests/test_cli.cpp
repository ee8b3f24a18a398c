// The command line as a user meets it: help, bad options (exit 2), outputs in
// every format, --json, and file formats read back.
#include "image_io.h"
#include "test_util.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>

namespace pv {
namespace {

using test::run_command;
using test::TempDir;

std::string cornell() { return std::string(PATHVIEW_ASSETS_DIR) + "/cornell-box/cornell-box.obj"; }
std::string exe() { return test::pathview_exe(); }

TEST(Cli, HelpDocumentsEveryRenderOption) {
  const auto top = run_command(exe() + " --help");
  EXPECT_EQ(top.status, 0);
  for (const char* word : {"render", "view", "bench"}) EXPECT_NE(top.out.find(word), std::string::npos) << word;
  const auto r = run_command(exe() + " render --help");
  EXPECT_EQ(r.status, 0);
  for (const char* opt : {"--out", "--width", "--height", "--spp", "--eye", "--target", "--up", "--fov", "--nee",
                          "--rr", "--rr-start", "--max-bounces", "--filter", "--env", "--env-rotate", "--env-scale", "--sun-elevation",
                          "--sun-azimuth", "--turbidity", "--seed", "--threads", "--json"})
    EXPECT_NE(r.out.find(opt), std::string::npos) << opt;
}

TEST(Cli, BadInputExitsWithStatusTwoAndOneClearLine) {
  TempDir dir;
  const std::string out = (dir.path() / "x.png").string();
  struct Case {
    std::string args, expect;
  };
  const std::vector<Case> cases = {
      {"render " + cornell() + " --out " + out + " --spp 0", "--spp"},
      {"render " + cornell() + " --out " + out + " --nee maybe", "--nee"},
      {"render " + cornell() + " --out " + out + " --filter sinc", "--filter"},
      {"render " + cornell() + " --out " + out + " --eye 1,2", "--eye"},
      {"render " + cornell() + " --out " + out + " --rr 1.5", "--rr"},
      {"render " + cornell() + " --out " + out + " --max-bounces -1 --rr 0", "unlimited"},
      {"render " + cornell() + " --out " + out + " --eye 278,273,279.6", "coincide"},
      {"render " + cornell() + " --out " + (dir.path() / "x.tiff").string(), "unknown image format"},
      {"render " + cornell(), "--out"},
      {"render /nonexistent.obj --out " + out, "no such file"},
      {"render " + cornell() + " --out " + out + " --bogus", "bogus"},
      {"frobnicate", "frobnicate"},
      {"render " + cornell() + " --out " + out + " --env 1,-1,0", "non-negative"},
      {"render " + cornell() + " --out " + out + " --env map.jpg", ".hdr/.exr/.pfm"},
      {"render " + cornell() + " --out " + out + " --env /no/such/map.exr", "'/no/such/map.exr': no such file"},
      {"render " + cornell() + " --out " + out + " --env sky --sun-elevation 95", "between 0 and 90"},
      {"render " + cornell() + " --out " + out + " --env sky --turbidity 1", "between 2 and 10"},
      {"render " + cornell() + " --out " + out + " --env-scale -1", "at least 0"},
      // Ranges in words, not as the limits of double in full.
      {"render " + cornell() + " --out " + out + " --spp -1", "--spp: must be at least 1, got -1"},
      {"render " + cornell() + " --out " + out + " --width 0", "--width: must be between 1 and 16384, got 0"},
      {"render " + cornell() + " --out " + out + " --threads x", "expected a number, got 'x'"},
  };
  for (const Case& c : cases) {
    const auto r = run_command(exe() + " " + c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << "\n" << r.err;
  }
}

TEST(Cli, RenderWritesEveryFormatAndJson) {
  TempDir dir;
  const auto p = [&](const char* n) { return (dir.path() / n).string(); };
  const auto r = run_command(exe() + " render " + cornell() + " --width 24 --height 16 --spp 2 --json --out " +
                             p("a.exr") + " --out " + p("a.pfm") + " --out " + p("a.png"));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("spp").get<int>(), 2);
  EXPECT_EQ(j.at("paths").get<int>(), 24 * 16 * 2);
  EXPECT_EQ(j.at("nonfinite_samples").get<int>(), 0);
  EXPECT_GT(j.at("rays_per_second").get<double>(), 0.0);
  EXPECT_GT(j.at("shadow_rays").get<int>(), 0);
  EXPECT_EQ(j.at("outputs").size(), 3u);
  EXPECT_TRUE(j.at("warnings").is_array());
  EXPECT_EQ(j.at("settings").at("width").get<int>(), 24);
  EXPECT_NE(r.err.find("spp"), std::string::npos) << "progress bar on stderr";

  const Image exr = read_image(p("a.exr"));
  const Image pfm = read_image(p("a.pfm"));
  ASSERT_EQ(exr.width, 24);
  ASSERT_EQ(exr.height, 16);
  ASSERT_EQ(pfm.pixels.size(), exr.pixels.size());
  for (size_t i = 0; i < exr.pixels.size(); ++i) ASSERT_EQ(exr.pixels[i], pfm.pixels[i]) << i;
  EXPECT_GT(std::filesystem::file_size(p("a.png")), 100u);

  const auto plain = run_command(exe() + " render " + cornell() + " --width 8 --height 8 --spp 1 --out " + p("b.exr"));
  ASSERT_EQ(plain.status, 0);
  EXPECT_TRUE(plain.out.empty());
  EXPECT_NE(plain.err.find("Mpaths/s"), std::string::npos);
  EXPECT_NE(plain.err.find("non-finite"), std::string::npos);
}

// A scene without emitters: the sky by default, with one notice; --env picks
// a map or black; the JSON names the environment.
TEST(Cli, EnvironmentDefaultsToTheSkyWithoutEmitters) {
  TempDir dir;
  const std::string obj = dir.write("quad.obj", "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nf 1 3 2\nf 1 4 3\n");
  const std::string common = " --width 16 --height 16 --spp 4 --eye 0,2,3 --target 0,0,0 --json --out ";
  const auto sky = run_command(exe() + " render " + obj + common + (dir.path() / "sky.exr").string());
  ASSERT_EQ(sky.status, 0) << sky.err;
  EXPECT_NE(sky.err.find("lit by the built-in sun and sky"), std::string::npos) << sky.err;
  EXPECT_EQ(sky.err.find("light sampling is skipped"), std::string::npos) << sky.err;
  const auto j = nlohmann::json::parse(sky.out);
  EXPECT_EQ(j.at("settings").at("env_kind").get<std::string>(), "automatic");
  EXPECT_GT(j.at("shadow_rays").get<int>(), 0) << "the sky is light-sampled";
  const Image lit = read_image((dir.path() / "sky.exr").string());
  double mean = 0.0;
  for (const vec3& p : lit.pixels) mean += luminance(p) / double(lit.pixels.size());
  EXPECT_GT(mean, 0.05);

  const auto black = run_command(exe() + " render " + obj + common + (dir.path() / "black.exr").string() + " --env 0,0,0");
  ASSERT_EQ(black.status, 0) << black.err;
  EXPECT_EQ(black.err.find("sun and sky"), std::string::npos) << "no notice when --env is given";
  for (const vec3& p : read_image((dir.path() / "black.exr").string()).pixels) ASSERT_EQ(p, vec3(0.0f));

  const std::string map = std::string(PATHVIEW_ASSETS_DIR) + "/env/kiara_1_dawn_512.exr";
  const auto mapped = run_command(exe() + " render " + obj + common + (dir.path() / "map.exr").string() + " --env " + map +
                                  " --env-rotate 45 --env-scale 2");
  ASSERT_EQ(mapped.status, 0) << mapped.err;
  const auto jm = nlohmann::json::parse(mapped.out);
  EXPECT_EQ(jm.at("settings").at("env_map").get<std::string>(), map);
  EXPECT_EQ(jm.at("settings").at("env_scale").get<float>(), 2.0f);
}

TEST(ImageIo, PfmRowsRunBottomToTop) {
  TempDir dir;
  Image img{2, 3, std::vector<vec3>(6)};
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 2; ++x) img.at(x, y) = vec3(float(y), float(x), 0.5f);
  const std::string path = (dir.path() / "g.pfm").string();
  write_pfm(path, img);
  std::ifstream f(path, std::ios::binary);
  std::string header;
  std::getline(f, header);
  EXPECT_EQ(header, "PF");
  std::getline(f, header);
  EXPECT_EQ(header, "2 3");
  std::getline(f, header);
  EXPECT_EQ(header, "-1.0");  // little endian
  float first[3];
  f.read(reinterpret_cast<char*>(first), sizeof first);
  EXPECT_EQ(first[0], 2.0f) << "the first stored row is the bottom row (y = 2)";
  const Image back = read_pfm(path);
  for (size_t i = 0; i < img.pixels.size(); ++i) EXPECT_EQ(back.pixels[i], img.pixels[i]);
}

TEST(ImageIo, FailedWriteLeavesTheOldFile) {
  TempDir dir;
  const std::string path = (dir.path() / "keep.exr").string();
  Image img{1, 1, {vec3(1.0f)}};
  write_exr(path, img);
  EXPECT_THROW(write_exr((dir.path() / "missing-dir" / "x.exr").string(), img), ImageError);
  EXPECT_THROW(write_image((dir.path() / "x.bmp").string(), img), ImageError);
  EXPECT_EQ(read_exr(path).pixels[0], vec3(1.0f));
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << "no temporary left behind";
}

}  // namespace
}  // namespace pv
