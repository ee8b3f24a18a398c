// Image textures: decoded once at load time, looked up with bilinear
// filtering and repeat (or clamp) wrapping. Colour maps are stored as sRGB
// bytes and decoded to linear at lookup through a table; data maps (alpha,
// roughness, heights) are linear bytes, normal maps signed bytes; HDR
// images are linear floats.
#pragma once

#include "base/math.h"

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace pv {

// How a file's values are read.
enum class TextureEncoding : uint8_t {
  srgb8,    // colour: 8-bit sRGB, decoded to linear
  linear8,  // data: 8-bit, value / 255
  snorm8,   // normal maps: 8-bit, (value - 128) / 127 clamped to [-1, 1], so the flat 128 is exactly 0
  float32,  // HDR: linear floats as stored
};

struct Texture {
  int width = 0, height = 0;
  TextureEncoding encoding = TextureEncoding::srgb8;
  bool clamp = false;           // MTL -clamp on: coordinates clamp to [0, 1] instead of repeating
  bool has_alpha = true;        // the file had an alpha channel (else alpha is 1)
  std::vector<uint8_t> bytes;   // RGBA, row-major from the top row (8-bit encodings)
  std::vector<vec4> floats;     // RGBA (float32)
  std::string path;             // the file it came from

  // Whether every texel has R = G = B (a grey or single-channel image).
  bool grey() const;
  // Bytes of texel storage, for the README's memory figure and the loader's limits.
  size_t memory_bytes() const { return bytes.size() + floats.size() * sizeof(vec4); }
};

// The sRGB transfer function's inverse (IEC 61966-2-1).
float srgb_to_linear(float v);

// A texel as linear RGBA, (x, y) already wrapped into the image.
vec4 texel(const Texture& t, int x, int y);

// Bilinear lookup at (u, v): u to the right, v up (OBJ's convention: v = 0 is
// the image's bottom row). Texel centres sit at ((i + 0.5) / width, ...).
vec4 eval_texture(const Texture& t, vec2 uv);

// A texture made from linear RGBA values (tests, generated maps).
Texture make_texture(int width, int height, const std::vector<vec4>& rgba, TextureEncoding encoding,
                     bool clamp = false);

// Reads an image file (PNG, JPEG, TGA, BMP, HDR, ... through stb_image).
// Returns the texture, or the reason it cannot be used in `error`. An HDR
// file read as snorm8 keeps floats, mapped from [0, 1] to [-1, 1] (2 v - 1).
// Images over kMaxTexturePixels are refused before decoding.
inline constexpr uint64_t kMaxTexturePixels = uint64_t(1) << 28;  // 16384 x 16384
std::optional<Texture> load_texture(const std::string& path, TextureEncoding encoding, std::string& error);
// The same decoder and checks over an image file's bytes held in memory (a
// glTF's embedded image); `name` becomes the texture's path.
std::optional<Texture> decode_texture(std::span<const uint8_t> bytes, const std::string& name, TextureEncoding encoding,
                                      std::string& error);

// An MTL texture statement's value, "map_Kd [-options] name": the options the
// renderer honours, and the file name as written (quotes removed,
// backslashes turned into slashes).
struct TextureStatement {
  std::string name;
  vec2 scale{1.0f}, offset{0.0f};  // -s, -o (u, v)
  bool clamp = false;              // -clamp on
  float bump_multiplier = 1.0f;    // -bm
  std::vector<std::string> ignored_options;  // recognised but not rendered (e.g. -blendu, -mm)
};
// Nothing when no name is left after the options; `error` says why.
std::optional<TextureStatement> parse_texture_statement(const std::string& value, std::string& error);

// The file a texture name refers to: relative names are relative to
// `folder`, absolute ones are used as given. When the exact name does not
// exist, each path component is matched case-insensitively (files written on
// Windows name "Tex.JPG" as "tex.jpg"); `case_folded` then says so. Nothing
// when no file matches.
std::optional<std::string> find_texture_file(const std::string& folder, const std::string& name, bool& case_folded);

}  // namespace pv
