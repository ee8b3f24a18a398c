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
                          "--rr", "--rr-start", "--max-bounces", "--filter", "--env", "--seed", "--threads", "--json"})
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
