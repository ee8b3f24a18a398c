#include "film/film_io.h"

#include <tinyexr.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <stdexcept>

namespace pv {

namespace {

using glm::dvec4;

constexpr const char* kVersionAttribute = "pathview.film_version";
constexpr const char* kMetadataAttribute = "pathview.metadata";

// The float channels of the film, in one fixed order: which Kahan sum, sum or
// compensation, which component.
struct FloatChannel {
  std::string name;
  int sum;        // 0, 1: half[sum]; 2: moments
  bool compensation;
  int component;  // 0..3 = R, G, B, W
};

std::vector<FloatChannel> film_channels() {
  static const char* const kSums[] = {"half0", "half1", "moments"};
  static const char* const kComponents[] = {"R", "G", "B", "W"};
  std::vector<FloatChannel> out;
  for (int s = 0; s < 3; ++s)
    for (int part = 0; part < 2; ++part)
      for (int c = 0; c < 4; ++c)
        out.push_back({std::string("pv.") + kSums[s] + (part ? ".c." : ".sum.") + kComponents[c], s, part == 1, c});
  return out;
}

constexpr const char* kCountChannel = "pv.count";

KahanSum4& kahan(FilmPixel& p, int sum) { return sum < 2 ? p.half[sum] : p.moments; }
const KahanSum4& kahan(const FilmPixel& p, int sum) { return sum < 2 ? p.half[sum] : p.moments; }

// One plane of the file: a name, a pixel type and its data.
struct Plane {
  Plane(std::string n, int t, size_t pixels) : name(std::move(n)), type(t) {
    if (type == TINYEXR_PIXELTYPE_UINT) uints.resize(pixels);
    else floats.resize(pixels);
  }
  std::string name;
  int type;
  std::vector<float> floats;
  std::vector<uint32_t> uints;
  unsigned char* data() {
    return type == TINYEXR_PIXELTYPE_UINT ? reinterpret_cast<unsigned char*>(uints.data())
                                          : reinterpret_cast<unsigned char*>(floats.data());
  }
};

std::string take_error(const char* err) {
  const std::string why = err ? err : "unknown error";
  if (err) FreeEXRErrorMessage(err);
  return why;
}

// EXRHeader / EXRImage freed on every path out.
struct HeaderGuard {
  EXRHeader* h;
  ~HeaderGuard() { FreeEXRHeader(h); }
};
struct ImageGuard {
  EXRImage* i;
  ~ImageGuard() { FreeEXRImage(i); }
};

}  // namespace

void write_partial_film(const std::string& path, const Film& film, const std::string& metadata) {
  const size_t n = film.pixels().size();
  std::vector<Plane> planes;
  // The mean image first, as R, G, B.
  const std::vector<vec3> mean = film.mean_image();
  for (int c = 0; c < 3; ++c) {
    Plane p(std::string(1, "RGB"[c]), TINYEXR_PIXELTYPE_FLOAT, n);
    for (size_t i = 0; i < n; ++i) p.floats[i] = mean[i][c];
    planes.push_back(std::move(p));
  }
  for (const FloatChannel& ch : film_channels()) {
    Plane p(ch.name, TINYEXR_PIXELTYPE_FLOAT, n);
    for (size_t i = 0; i < n; ++i) {
      const KahanSum4& k = kahan(film.pixels()[i], ch.sum);
      p.floats[i] = (ch.compensation ? k.c : k.sum)[ch.component];
    }
    planes.push_back(std::move(p));
  }
  Plane count(kCountChannel, TINYEXR_PIXELTYPE_UINT, n);
  for (size_t i = 0; i < n; ++i) count.uints[i] = film.pixels()[i].count;
  planes.push_back(std::move(count));
  // OpenEXR lists channels sorted by name.
  std::sort(planes.begin(), planes.end(), [](const Plane& a, const Plane& b) { return a.name < b.name; });

  std::vector<EXRChannelInfo> channels(planes.size());
  std::vector<int> types(planes.size());
  std::vector<unsigned char*> data(planes.size());
  for (size_t c = 0; c < planes.size(); ++c) {
    std::memset(&channels[c], 0, sizeof(EXRChannelInfo));
    std::strncpy(channels[c].name, planes[c].name.c_str(), sizeof(channels[c].name) - 1);
    types[c] = planes[c].type;
    data[c] = planes[c].data();
  }
  int32_t version = kPartialFilmVersion;
  EXRAttribute attributes[2];
  std::memset(attributes, 0, sizeof(attributes));
  std::strcpy(attributes[0].name, kVersionAttribute);
  std::strcpy(attributes[0].type, "int");
  attributes[0].value = reinterpret_cast<unsigned char*>(&version);
  attributes[0].size = sizeof(version);
  std::strcpy(attributes[1].name, kMetadataAttribute);
  std::strcpy(attributes[1].type, "string");
  attributes[1].value = reinterpret_cast<unsigned char*>(const_cast<char*>(metadata.data()));
  attributes[1].size = int(metadata.size());

  EXRHeader header;
  InitEXRHeader(&header);
  EXRImage image;
  InitEXRImage(&image);
  image.images = data.data();
  image.width = film.width();
  image.height = film.height();
  image.num_channels = int(planes.size());
  header.num_channels = int(planes.size());
  header.channels = channels.data();
  header.pixel_types = types.data();
  header.requested_pixel_types = types.data();
  header.compression_type = TINYEXR_COMPRESSIONTYPE_ZIP;
  header.num_custom_attributes = 2;
  header.custom_attributes = attributes;
  unsigned char* mem = nullptr;
  const char* err = nullptr;
  const size_t size = SaveEXRImageToMemory(&image, &header, &mem, &err);
  if (size == 0) throw ImageError(path + ": cannot encode the partial film: " + take_error(err));
  std::unique_ptr<unsigned char, decltype(&std::free)> owned(mem, &std::free);
  write_file_atomic(path, mem, size);
}

PartialFilm read_partial_film(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw ImageError(path + ": cannot open: " + std::strerror(errno));
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXRVersion version;
  if (ParseEXRVersionFromMemory(&version, bytes.data(), bytes.size()) != TINYEXR_SUCCESS)
    throw ImageError(path + ": not an OpenEXR file, so not a partial film");
  if (version.multipart || version.tiled || version.non_image)
    throw ImageError(path + ": a tiled, deep or multi-part EXR, not a partial film");
  EXRHeader header;
  InitEXRHeader(&header);
  const HeaderGuard header_guard{&header};
  const char* err = nullptr;
  if (ParseEXRHeaderFromMemory(&header, &version, bytes.data(), bytes.size(), &err) != TINYEXR_SUCCESS)
    throw ImageError(path + ": cannot read the EXR header (truncated?): " + take_error(err));

  std::optional<int> film_version;
  std::optional<std::string> metadata;
  for (int i = 0; i < header.num_custom_attributes; ++i) {
    const EXRAttribute& a = header.custom_attributes[i];
    if (std::strcmp(a.name, kVersionAttribute) == 0 && std::strcmp(a.type, "int") == 0 && a.size == 4) {
      int32_t v = 0;
      std::memcpy(&v, a.value, 4);
      film_version = v;
    }
    if (std::strcmp(a.name, kMetadataAttribute) == 0 && std::strcmp(a.type, "string") == 0)
      metadata = std::string(reinterpret_cast<const char*>(a.value), size_t(std::max(a.size, 0)));
  }
  if (!film_version || !metadata)
    throw ImageError(path + ": a plain EXR image, not a partial film (render it with --shard K/M)");
  if (*film_version != kPartialFilmVersion)
    throw ImageError(path + ": partial film format version " + std::to_string(*film_version) + ", this pathview reads " +
                     std::to_string(kPartialFilmVersion));

  EXRImage image;
  InitEXRImage(&image);
  // On a failed decode tinyexr calls FreeEXRImage itself (without clearing
  // the pointers: freeing again would be a double free), which frees the
  // channel buffers only up to image.num_channels, and tinyexr 1.0.1 sets
  // that only after a successful decode: set it first, or a file cut in its
  // pixel data leaks every channel (LeakSanitizer, ShardsCli.PartsOfAnother...).
  image.num_channels = header.num_channels;
  if (LoadEXRImageFromMemory(&image, &header, bytes.data(), bytes.size(), &err) != TINYEXR_SUCCESS)
    throw ImageError(path + ": cannot read the pixels (truncated?): " + take_error(err));
  const ImageGuard image_guard{&image};
  const auto find = [&](const std::string& name, int type) -> const unsigned char* {
    for (int c = 0; c < header.num_channels; ++c)
      if (name == header.channels[c].name) {
        if (header.pixel_types[c] != type) throw ImageError(path + ": channel " + name + " has the wrong pixel type");
        return image.images[c];
      }
    throw ImageError(path + ": channel " + name + " is missing");
  };
  const int w = image.width, h = image.height;
  if (w <= 0 || h <= 0 || !image.images) throw ImageError(path + ": an empty image, not a partial film");
  const size_t n = size_t(w) * size_t(h);
  std::vector<FilmPixel> pixels(n);
  for (const FloatChannel& ch : film_channels()) {
    const float* plane = reinterpret_cast<const float*>(find(ch.name, TINYEXR_PIXELTYPE_FLOAT));
    for (size_t i = 0; i < n; ++i) {
      KahanSum4& k = kahan(pixels[i], ch.sum);
      (ch.compensation ? k.c : k.sum)[ch.component] = plane[i];
    }
  }
  const uint32_t* counts = reinterpret_cast<const uint32_t*>(find(kCountChannel, TINYEXR_PIXELTYPE_UINT));
  for (size_t i = 0; i < n; ++i) pixels[i].count = counts[i];
  return PartialFilm{Film(w, h, std::move(pixels)), std::move(*metadata)};
}

Film merge_films(const std::vector<const Film*>& films) {
  if (films.empty()) throw std::invalid_argument("merge_films: no film");
  if (films.size() == 1) return *films.front();
  const int w = films.front()->width(), h = films.front()->height();
  for (const Film* f : films)
    if (f->width() != w || f->height() != h) throw std::invalid_argument("merge_films: films of different sizes");
  std::vector<FilmPixel> merged(size_t(w) * size_t(h));
  for (size_t i = 0; i < merged.size(); ++i) {
    dvec4 total[3] = {dvec4(0.0), dvec4(0.0), dvec4(0.0)};
    for (const Film* f : films) {
      const FilmPixel& p = f->pixels()[i];
      for (int s = 0; s < 3; ++s) total[s] += dvec4(kahan(p, s).sum) - dvec4(kahan(p, s).c);
      merged[i].count += p.count;
    }
    for (int s = 0; s < 3; ++s) kahan(merged[i], s).sum = vec4(total[s]);
  }
  return Film(w, h, std::move(merged));
}

}  // namespace pv
