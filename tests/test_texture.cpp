// Image textures: exact texel values at texel centres, bilinear blends
// between them, the sRGB decode, repeat and clamp wrapping, and the MTL
// texture statement (options before the name, quotes, backslashes).
#include "test_util.h"
#include "scene/texture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

namespace pv::test {
namespace {

// A 4 x 2 float texture whose texel (x, y) holds (x, y, x + 10 y, 1).
Texture grid_texture(bool clamp) {
  std::vector<vec4> v;
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x) v.push_back(vec4(float(x), float(y), float(x + 10 * y), 1.0f));
  return make_texture(4, 2, v, TextureEncoding::float32, clamp);
}

// (u, v) of the centre of texel (x, y): v up, rows top-down.
vec2 centre(const Texture& t, int x, int y) {
  return {(float(x) + 0.5f) / float(t.width), 1.0f - (float(y) + 0.5f) / float(t.height)};
}

TEST(Texture, TexelCentresAreExactAndBilinearBetween) {
  const Texture t = grid_texture(false);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x) EXPECT_EQ(eval_texture(t, centre(t, x, y)), texel(t, x, y)) << x << "," << y;
  // Halfway between texels (1, 0) and (2, 0): the mean; a quarter of the way
  // from (1, 0) to (1, 1): 0.75 / 0.25.
  const vec4 mid = eval_texture(t, 0.5f * (centre(t, 1, 0) + centre(t, 2, 0)));
  EXPECT_FLOAT_EQ(mid.x, 1.5f);
  EXPECT_FLOAT_EQ(mid.y, 0.0f);
  const vec2 q = centre(t, 1, 0) + 0.25f * (centre(t, 1, 1) - centre(t, 1, 0));
  EXPECT_FLOAT_EQ(eval_texture(t, q).z, 0.75f * 1.0f + 0.25f * 11.0f);
}

TEST(Texture, RepeatWrapsAndClampHoldsTheEdge) {
  const Texture repeat = grid_texture(false), clamp = grid_texture(true);
  // One period away is the same texel; between the last and the first
  // column, repeat blends the two edges while clamp keeps the edge texel.
  for (const vec2 shift : {vec2(1.0f, 0.0f), vec2(-3.0f, 2.0f), vec2(1000.0f, -1000.0f)})
    EXPECT_EQ(eval_texture(repeat, centre(repeat, 2, 1) + shift), texel(repeat, 2, 1));
  const vec2 seam(1.0f, centre(repeat, 0, 0).y);  // u = 1: between column 3 and column 0
  EXPECT_FLOAT_EQ(eval_texture(repeat, seam).x, 0.5f * (3.0f + 0.0f));
  EXPECT_FLOAT_EQ(eval_texture(clamp, seam).x, 3.0f);
  EXPECT_FLOAT_EQ(eval_texture(clamp, vec2(-5.0f, 7.0f)).x, 0.0f);  // the top-left texel
  EXPECT_FLOAT_EQ(eval_texture(clamp, vec2(-5.0f, 7.0f)).y, 0.0f);
  EXPECT_TRUE(is_finite(vec3(eval_texture(repeat, vec2(NAN, INFINITY)))));
}

TEST(Texture, SrgbDecodeMatchesTheStandardFormula) {
  // IEC 61966-2-1: linear below 0.04045, the 2.4 power above.
  for (int i = 0; i < 256; ++i) {
    const double c = i / 255.0;
    const double expected = c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
    EXPECT_NEAR(srgb_to_linear(float(c)), expected, 1e-6 * std::max(1.0, expected)) << i;
  }
  // Stored bytes decode through the same table; alpha stays linear.
  Texture t;
  t.width = t.height = 1;
  t.bytes = {128, 0, 255, 128};
  EXPECT_NEAR(texel(t, 0, 0).x, std::pow((128 / 255.0 + 0.055) / 1.055, 2.4), 1e-6);
  EXPECT_EQ(texel(t, 0, 0).y, 0.0f);
  EXPECT_EQ(texel(t, 0, 0).z, 1.0f);
  EXPECT_FLOAT_EQ(texel(t, 0, 0).w, 128.0f / 255.0f);
  t.encoding = TextureEncoding::linear8;
  EXPECT_FLOAT_EQ(texel(t, 0, 0).x, 128.0f / 255.0f);
  // make_texture encodes so that decoding gives the value back (to 8 bits).
  const Texture m = make_texture(1, 1, {vec4(0.2f, 0.5f, 0.9f, 0.5f)}, TextureEncoding::srgb8);
  EXPECT_NEAR(texel(m, 0, 0).x, 0.2f, 0.004f);
  EXPECT_NEAR(texel(m, 0, 0).z, 0.9f, 0.004f);
}

TEST(Texture, LoadsFilesAndRefusesBadOnesWithAReason) {
  TempDir dir;
  // A 2 x 1 binary PPM (stb_image reads PNM): red, blue.
  const std::string ppm = (dir.path() / "two.ppm").string();
  {
    std::ofstream f(ppm, std::ios::binary);
    f << "P6\n2 1\n255\n";
    const unsigned char px[] = {255, 0, 0, 0, 0, 255};
    f.write(reinterpret_cast<const char*>(px), sizeof px);
  }
  std::string error;
  const auto t = load_texture(ppm, TextureEncoding::srgb8, error);
  ASSERT_TRUE(t) << error;
  EXPECT_EQ(t->width, 2);
  EXPECT_EQ(t->height, 1);
  EXPECT_EQ(texel(*t, 0, 0), vec4(1.0f, 0.0f, 0.0f, 1.0f));
  EXPECT_EQ(texel(*t, 1, 0), vec4(0.0f, 0.0f, 1.0f, 1.0f));
  EXPECT_EQ(t->memory_bytes(), 2u * 4u);

  EXPECT_FALSE(load_texture((dir.path() / "missing.png").string(), TextureEncoding::srgb8, error));
  EXPECT_NE(error.find("cannot open"), std::string::npos) << error;
  EXPECT_FALSE(load_texture(dir.path().string(), TextureEncoding::srgb8, error));
  EXPECT_NE(error.find("folder"), std::string::npos) << error;
  EXPECT_FALSE(load_texture(dir.write("garbage.png", "\x89PNG\r\n\x1a\nnot really"), TextureEncoding::srgb8, error));
  EXPECT_NE(error.find("not a readable image"), std::string::npos) << error;
  // A header claiming 65536 x 65536 is refused before any decoding.
  EXPECT_FALSE(load_texture(dir.write("huge.ppm", "P6\n65536 65536\n255\n"), TextureEncoding::srgb8, error));
  EXPECT_NE(error.find("65536x65536"), std::string::npos) << error;
  EXPECT_FALSE(load_texture(dir.write("empty.ppm", "P6\n0 0\n255\n"), TextureEncoding::srgb8, error));
}

TEST(Texture, StatementOptionsQuotesAndBackslashes) {
  std::string error;
  auto s = parse_texture_statement(".\\wal67ar_small.jpg", error);
  ASSERT_TRUE(s) << error;
  EXPECT_EQ(s->name, "./wal67ar_small.jpg");
  s = parse_texture_statement("-s 2 3 1 -o 0.5 0.25 -clamp on -bm 0.3 -blendu off \"my bricks.png\"", error);
  ASSERT_TRUE(s) << error;
  EXPECT_EQ(s->name, "my bricks.png");
  EXPECT_EQ(s->scale, vec2(2.0f, 3.0f));
  EXPECT_EQ(s->offset, vec2(0.5f, 0.25f));
  EXPECT_TRUE(s->clamp);
  EXPECT_FLOAT_EQ(s->bump_multiplier, 0.3f);
  EXPECT_EQ(s->ignored_options, std::vector<std::string>{"-blendu"});
  s = parse_texture_statement("textures\\sub dir\\a b.tga  ", error);
  ASSERT_TRUE(s) << error;
  EXPECT_EQ(s->name, "textures/sub dir/a b.tga");
  s = parse_texture_statement("-s 4 tile.png", error);  // one number: both axes
  ASSERT_TRUE(s) << error;
  EXPECT_EQ(s->scale, vec2(4.0f));
  EXPECT_EQ(s->name, "tile.png");
  EXPECT_FALSE(parse_texture_statement("-clamp on", error));
  EXPECT_NE(error.find("no file name"), std::string::npos);
  EXPECT_FALSE(parse_texture_statement("-s x.png", error));
  EXPECT_NE(error.find("-s needs a number"), std::string::npos);
}

}  // namespace
}  // namespace pv::test
