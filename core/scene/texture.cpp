#include "scene/texture.h"

#include <stb_image.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>

namespace pv {

float srgb_to_linear(float v) {
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

namespace {

// Byte -> linear value, per encoding.
const std::array<float, 256>& srgb_table() {
  static const std::array<float, 256> t = [] {
    std::array<float, 256> a{};
    for (int i = 0; i < 256; ++i) a[size_t(i)] = srgb_to_linear(float(i) / 255.0f);
    return a;
  }();
  return t;
}

int wrap(int i, int n, bool clamp) {
  if (clamp) return std::clamp(i, 0, n - 1);
  const int r = i % n;
  return r < 0 ? r + n : r;
}

}  // namespace

vec4 texel(const Texture& t, int x, int y) {
  const size_t i = size_t(y) * size_t(t.width) + size_t(x);
  if (t.encoding == TextureEncoding::float32) return t.floats[i];
  const uint8_t* b = &t.bytes[4 * i];
  if (t.encoding == TextureEncoding::linear8) return vec4(b[0], b[1], b[2], b[3]) * (1.0f / 255.0f);
  if (t.encoding == TextureEncoding::snorm8)
    return glm::max(vec4(-1.0f), (vec4(b[0], b[1], b[2], b[3]) - 128.0f) * (1.0f / 127.0f));
  const auto& lut = srgb_table();
  return {lut[b[0]], lut[b[1]], lut[b[2]], float(b[3]) * (1.0f / 255.0f)};  // alpha is linear
}

bool Texture::grey() const {
  if (encoding == TextureEncoding::float32) {
    for (const vec4& v : floats)
      if (v.x != v.y || v.x != v.z) return false;
    return true;
  }
  for (size_t i = 0; i + 3 < bytes.size(); i += 4)
    if (bytes[i] != bytes[i + 1] || bytes[i] != bytes[i + 2]) return false;
  return true;
}

vec4 eval_texture(const Texture& t, vec2 uv) {
  if (t.width <= 0 || t.height <= 0) return vec4(0.0f);
  if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) uv = vec2(0.0f);
  // Image rows run top-down, v up: flip; shift by half a texel to centres.
  float x = uv.x * float(t.width) - 0.5f;
  float y = (1.0f - uv.y) * float(t.height) - 0.5f;
  if (t.clamp) {
    x = std::clamp(x, -0.5f, float(t.width) - 0.5f);
    y = std::clamp(y, -0.5f, float(t.height) - 0.5f);
  } else {
    // Keep coordinates small so the floor below stays exact for huge u, v.
    x -= float(t.width) * std::floor(x / float(t.width));
    y -= float(t.height) * std::floor(y / float(t.height));
  }
  const float fx = std::floor(x), fy = std::floor(y);
  const float ax = x - fx, ay = y - fy;
  const int x0 = int(fx), y0 = int(fy);
  const int xa = wrap(x0, t.width, t.clamp), xb = wrap(x0 + 1, t.width, t.clamp);
  const int ya = wrap(y0, t.height, t.clamp), yb = wrap(y0 + 1, t.height, t.clamp);
  // As a + w (b - a): equal texels give exactly their value (a flat height
  // map has no slope anywhere, not one of rounding).
  const vec4 t00 = texel(t, xa, ya), t10 = texel(t, xb, ya), t01 = texel(t, xa, yb), t11 = texel(t, xb, yb);
  const vec4 top = t00 + ax * (t10 - t00), bottom = t01 + ax * (t11 - t01);
  return top + ay * (bottom - top);
}

Texture make_texture(int width, int height, const std::vector<vec4>& rgba, TextureEncoding encoding, bool clamp) {
  Texture t;
  t.width = width;
  t.height = height;
  t.encoding = encoding;
  t.clamp = clamp;
  t.path = "<memory>";
  if (encoding == TextureEncoding::float32) {
    t.floats = rgba;
    return t;
  }
  t.bytes.resize(rgba.size() * 4);
  for (size_t i = 0; i < rgba.size(); ++i) {
    for (int c = 0; c < 4; ++c) {
      float v = std::clamp(rgba[i][c], 0.0f, 1.0f);
      // Channels are encoded so that decoding returns the given value.
      if (encoding == TextureEncoding::snorm8) {
        t.bytes[4 * i + size_t(c)] = uint8_t(std::lround(std::clamp(rgba[i][c], -1.0f, 1.0f) * 127.0f + 128.0f));
        continue;
      }
      if (encoding == TextureEncoding::srgb8 && c < 3)
        v = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
      t.bytes[4 * i + size_t(c)] = uint8_t(std::lround(v * 255.0f));
    }
  }
  return t;
}

namespace {

// stb_image's reason for the last failure, or "unknown" where it gives none.
std::string stb_reason() {
  const char* reason = stbi_failure_reason();
  return reason && *reason ? reason : "unknown";
}

// The size a PNG's IHDR claims, read from its first 24 bytes. stb_image
// refuses an empty or overlarge PNG in its header check and then reports the
// last other format it tried ("unknown image type"); this names the size.
std::optional<std::pair<uint64_t, uint64_t>> png_header_size(const unsigned char* b, size_t n) {
  if (n < 24 || std::memcmp(b, "\x89PNG\r\n\x1a\n", 8) != 0 || std::memcmp(b + 12, "IHDR", 4) != 0)
    return std::nullopt;
  auto be32 = [&](int at) { return uint64_t(b[at]) << 24 | uint64_t(b[at + 1]) << 16 | uint64_t(b[at + 2]) << 8 | b[at + 3]; };
  return std::make_pair(be32(16), be32(20));
}

std::string size_refusal(uint64_t w, uint64_t h) {
  return "image is " + std::to_string(w) + "x" + std::to_string(h) + " (at most " + std::to_string(kMaxTexturePixels) +
         " pixels)";
}

// An image file open for stb_image.
struct FileImage {
  FILE* f;
  std::optional<std::pair<uint64_t, uint64_t>> png_size() const {
    unsigned char b[24];
    const size_t n = std::fread(b, 1, sizeof b, f);
    std::rewind(f);
    return png_header_size(b, n);
  }
  bool info(int* w, int* h, int* c) const { return stbi_info_from_file(f, w, h, c); }
  bool is_hdr() const { return stbi_is_hdr_from_file(f); }
  float* loadf(int* w, int* h, int* c) const { return stbi_loadf_from_file(f, w, h, c, 4); }
  unsigned char* load(int* w, int* h, int* c) const { return stbi_load_from_file(f, w, h, c, 4); }
};

// An image held in memory (at most INT_MAX bytes: decode_texture checks).
struct MemoryImage {
  const unsigned char* data;
  int size;
  std::optional<std::pair<uint64_t, uint64_t>> png_size() const { return png_header_size(data, size_t(size)); }
  bool info(int* w, int* h, int* c) const { return stbi_info_from_memory(data, size, w, h, c); }
  bool is_hdr() const { return stbi_is_hdr_from_memory(data, size); }
  float* loadf(int* w, int* h, int* c) const { return stbi_loadf_from_memory(data, size, w, h, c, 4); }
  unsigned char* load(int* w, int* h, int* c) const { return stbi_load_from_memory(data, size, w, h, c, 4); }
};

// The one decoder: the header checked first (empty or too large is refused
// before decoding), then the texels, as floats for HDR images.
template <class Image>
std::optional<Texture> decode(const Image& image, const std::string& path, TextureEncoding encoding, std::string& error) {
  int w = 0, h = 0, channels = 0;
  if (const auto png = image.png_size(); png && (png->first == 0 || png->second == 0 ||
                                                 png->first * png->second > kMaxTexturePixels)) {
    error = size_refusal(png->first, png->second);
    return std::nullopt;
  }
  if (!image.info(&w, &h, &channels)) {
    error = "not a readable image (" + stb_reason() + ")";
    return std::nullopt;
  }
  if (w <= 0 || h <= 0 || uint64_t(w) * uint64_t(h) > kMaxTexturePixels) {
    error = size_refusal(uint64_t(std::max(w, 0)), uint64_t(std::max(h, 0)));
    return std::nullopt;
  }
  Texture t;
  t.encoding = encoding;
  t.path = path;
  if (image.is_hdr() || encoding == TextureEncoding::float32) {
    float* data = image.loadf(&w, &h, &channels);
    if (!data) {
      error = "cannot decode (" + stb_reason() + ")";
      return std::nullopt;
    }
    t.encoding = TextureEncoding::float32;
    t.floats.resize(size_t(w) * size_t(h));
    for (size_t i = 0; i < t.floats.size(); ++i) {
      vec4 v(data[4 * i], data[4 * i + 1], data[4 * i + 2], data[4 * i + 3]);
      for (int c = 0; c < 4; ++c) v[c] = std::isfinite(v[c]) ? std::max(v[c], 0.0f) : 0.0f;
      if (encoding == TextureEncoding::snorm8) v = glm::clamp(2.0f * v - 1.0f, -1.0f, 1.0f);
      t.floats[i] = v;
    }
    stbi_image_free(data);
  } else {
    unsigned char* data = image.load(&w, &h, &channels);
    if (!data) {
      error = "cannot decode (" + stb_reason() + ")";
      return std::nullopt;
    }
    t.bytes.assign(data, data + size_t(w) * size_t(h) * 4);
    stbi_image_free(data);
  }
  t.width = w;
  t.height = h;
  t.has_alpha = channels == 2 || channels == 4;
  return t;
}

}  // namespace

std::optional<Texture> load_texture(const std::string& path, TextureEncoding encoding, std::string& error) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    error = "is a folder, not an image";
    return std::nullopt;
  }
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) {
    error = std::string("cannot open: ") + std::strerror(errno);
    return std::nullopt;
  }
  auto t = decode(FileImage{f}, path, encoding, error);
  std::fclose(f);
  return t;
}

std::optional<Texture> decode_texture(std::span<const uint8_t> bytes, const std::string& name, TextureEncoding encoding,
                                      std::string& error) {
  if (bytes.empty() || bytes.size() > size_t(std::numeric_limits<int>::max())) {
    error = bytes.empty() ? "no image data" : "image data over 2 GiB";
    return std::nullopt;
  }
  return decode(MemoryImage{bytes.data(), int(bytes.size())}, name, encoding, error);
}

std::optional<TextureStatement> parse_texture_statement(const std::string& value, std::string& error) {
  TextureStatement s;
  // Split into words; the options come first, the name is the rest.
  size_t pos = 0;
  auto skip_space = [&] { while (pos < value.size() && (value[pos] == ' ' || value[pos] == '\t')) ++pos; };
  auto word = [&] {
    skip_space();
    const size_t start = pos;
    while (pos < value.size() && value[pos] != ' ' && value[pos] != '\t') ++pos;
    return value.substr(start, pos - start);
  };
  auto number = [&](float& out) {
    const size_t save = pos;
    const std::string w = word();
    char* end = nullptr;
    const float v = std::strtof(w.c_str(), &end);
    if (w.empty() || end != w.c_str() + w.size() || !std::isfinite(v)) {
      pos = save;
      return false;
    }
    out = v;
    return true;
  };
  // Options and how many numbers (at most) each takes; on/off options take a word.
  struct Option { const char* name; int numbers; bool on_off; };
  static const Option kOptions[] = {{"-s", 3, false},      {"-o", 3, false},      {"-t", 3, false},
                                    {"-bm", 1, false},     {"-mm", 2, false},     {"-boost", 1, false},
                                    {"-texres", 1, false}, {"-clamp", 0, true},   {"-blendu", 0, true},
                                    {"-blendv", 0, true},  {"-cc", 0, true},      {"-imfchan", 0, true},
                                    {"-type", 0, true}};
  for (;;) {
    skip_space();
    if (pos >= value.size() || value[pos] != '-') break;
    const size_t save = pos;
    const std::string opt = word();
    const Option* o = nullptr;
    for (const Option& k : kOptions)
      if (opt == k.name) o = &k;
    if (!o) {  // not an option: a name that starts with '-'
      pos = save;
      break;
    }
    if (o->on_off) {
      const std::string arg = word();
      if (arg.empty()) {
        error = opt + " needs a value";
        return std::nullopt;
      }
      if (opt == "-clamp") s.clamp = arg == "on";
      else s.ignored_options.push_back(opt);
      continue;
    }
    float v[3] = {0.0f, 0.0f, 0.0f};
    int n = 0;
    while (n < o->numbers && number(v[n])) ++n;
    if (n == 0) {
      error = opt + " needs a number";
      return std::nullopt;
    }
    if (opt == "-s") s.scale = vec2(v[0], n > 1 ? v[1] : v[0]);
    else if (opt == "-o") s.offset = vec2(v[0], n > 1 ? v[1] : 0.0f);
    else if (opt == "-bm") s.bump_multiplier = v[0];
    else s.ignored_options.push_back(opt);
  }
  skip_space();
  std::string name = value.substr(pos);
  while (!name.empty() && (name.back() == ' ' || name.back() == '\t' || name.back() == '\r')) name.pop_back();
  if (name.size() >= 2 && ((name.front() == '"' && name.back() == '"') || (name.front() == '\'' && name.back() == '\'')))
    name = name.substr(1, name.size() - 2);
  std::replace(name.begin(), name.end(), '\\', '/');
  if (name.empty()) {
    error = "no file name";
    return std::nullopt;
  }
  s.name = name;
  return s;
}

std::optional<std::string> find_texture_file(const std::string& folder, const std::string& name, bool& case_folded) {
  namespace fs = std::filesystem;
  case_folded = false;
  const fs::path given(name);
  const fs::path full = given.is_absolute() ? given : fs::path(folder) / given;
  std::error_code ec;
  if (fs::exists(full, ec)) return full.lexically_normal().string();
  // Component by component from the first one that exists.
  auto lower = [](std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  fs::path at = given.is_absolute() ? given.root_path() : fs::path(folder.empty() ? "." : folder);
  for (const fs::path& part : given.relative_path()) {
    const std::string p = part.string();
    if (p == "." || p == "..") {
      at /= part;
      continue;
    }
    std::optional<fs::path> match;
    if (fs::exists(at / part, ec)) {
      match = at / part;
    } else {
      for (fs::directory_iterator it(at, ec), end; !ec && it != end; it.increment(ec))
        if (lower(it->path().filename().string()) == lower(p)) {
          match = it->path();
          break;
        }
    }
    if (!match) return std::nullopt;
    at = *match;
  }
  case_folded = true;
  return at.lexically_normal().string();
}

}  // namespace pv
