#include "film/image_io.h"

#include <stb_image_write.h>
#include <tinyexr.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <fcntl.h>
#include <unistd.h>

namespace pv {
namespace fs = std::filesystem;

ImageFormat image_format_of(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (ext == ".exr") return ImageFormat::exr;
  if (ext == ".pfm") return ImageFormat::pfm;
  if (ext == ".png") return ImageFormat::png;
  throw ImageError(path + ": unknown image format '" + ext + "' (use .exr, .pfm or .png)");
}

void write_file_atomic(const std::string& path, const void* data, size_t size) {
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::random_device rd;
  const std::string tmp =
      (dir / ("." + target.filename().string() + ".tmp-" + std::to_string(getpid()) + "-" + std::to_string(rd())))
          .string();
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw ImageError(path + ": cannot write: " + std::strerror(errno));
  const char* p = static_cast<const char*>(data);
  size_t left = size;
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw ImageError(path + ": write failed: " + std::strerror(err));
    }
    p += n;
    left -= size_t(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw ImageError(path + ": write failed: " + std::strerror(err));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw ImageError(path + ": cannot move into place: " + std::strerror(err));
  }
}

void write_exr(const std::string& path, const Image& img) {
  // tinyexr wants one plane per channel, stored B, G, R (alphabetical).
  const size_t n = img.pixels.size();
  std::vector<float> planes[3];
  for (auto& p : planes) p.resize(n);
  for (size_t i = 0; i < n; ++i) {
    planes[0][i] = img.pixels[i].z;
    planes[1][i] = img.pixels[i].y;
    planes[2][i] = img.pixels[i].x;
  }
  EXRHeader header;
  InitEXRHeader(&header);
  EXRImage image;
  InitEXRImage(&image);
  float* ptrs[3] = {planes[0].data(), planes[1].data(), planes[2].data()};
  image.images = reinterpret_cast<unsigned char**>(ptrs);
  image.width = img.width;
  image.height = img.height;
  image.num_channels = 3;
  EXRChannelInfo channels[3];
  std::memset(channels, 0, sizeof(channels));
  std::strcpy(channels[0].name, "B");
  std::strcpy(channels[1].name, "G");
  std::strcpy(channels[2].name, "R");
  int pixel_types[3] = {TINYEXR_PIXELTYPE_FLOAT, TINYEXR_PIXELTYPE_FLOAT, TINYEXR_PIXELTYPE_FLOAT};
  header.num_channels = 3;
  header.channels = channels;
  header.pixel_types = pixel_types;
  header.requested_pixel_types = pixel_types;
  header.compression_type = TINYEXR_COMPRESSIONTYPE_ZIP;
  unsigned char* mem = nullptr;
  const char* err = nullptr;
  const size_t size = SaveEXRImageToMemory(&image, &header, &mem, &err);
  if (size == 0) {
    const std::string why = err ? err : "unknown error";
    if (err) FreeEXRErrorMessage(err);
    throw ImageError(path + ": cannot encode EXR: " + why);
  }
  try {
    write_file_atomic(path, mem, size);
  } catch (...) {
    std::free(mem);
    throw;
  }
  std::free(mem);
}

void write_pfm(const std::string& path, const Image& img) {
  // PFM: "PF" header, negative scale = little endian, rows bottom to top.
  std::ostringstream out;
  out << "PF\n" << img.width << " " << img.height << "\n-1.0\n";
  std::string bytes = out.str();
  const size_t header = bytes.size();
  bytes.resize(header + img.pixels.size() * 3 * sizeof(float));
  char* dst = bytes.data() + header;
  for (int y = img.height - 1; y >= 0; --y) {
    for (int x = 0; x < img.width; ++x) {
      std::memcpy(dst, &img.at(x, y), 3 * sizeof(float));
      dst += 3 * sizeof(float);
    }
  }
  write_file_atomic(path, bytes.data(), bytes.size());
}

void write_png(const std::string& path, const Image& img, const DisplaySettings& display) {
  std::vector<uint8_t> rgb(img.pixels.size() * 3);
  for (size_t i = 0; i < img.pixels.size(); ++i) {
    const glm::u8vec3 c = to_display_srgb8(img.pixels[i], display);
    rgb[3 * i] = c.x;
    rgb[3 * i + 1] = c.y;
    rgb[3 * i + 2] = c.z;
  }
  std::vector<uint8_t> encoded;
  auto sink = [](void* ctx, void* data, int size) {
    auto* v = static_cast<std::vector<uint8_t>*>(ctx);
    v->insert(v->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
  };
  if (!stbi_write_png_to_func(sink, &encoded, img.width, img.height, 3, rgb.data(), img.width * 3))
    throw ImageError(path + ": cannot encode PNG");
  write_file_atomic(path, encoded.data(), encoded.size());
}

void write_image(const std::string& path, const Image& image, const DisplaySettings& display) {
  switch (image_format_of(path)) {
    case ImageFormat::exr: return write_exr(path, image);
    case ImageFormat::pfm: return write_pfm(path, image);
    case ImageFormat::png: return write_png(path, image, display);
  }
}

Image read_exr(const std::string& path) {
  float* rgba = nullptr;
  int w = 0, h = 0;
  const char* err = nullptr;
  if (LoadEXR(&rgba, &w, &h, path.c_str(), &err) != TINYEXR_SUCCESS) {
    const std::string why = err ? err : "unknown error";
    if (err) FreeEXRErrorMessage(err);
    throw ImageError(path + ": cannot read EXR: " + why);
  }
  Image img{w, h, std::vector<vec3>(size_t(w) * size_t(h))};
  for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = vec3(rgba[4 * i], rgba[4 * i + 1], rgba[4 * i + 2]);
  std::free(rgba);
  return img;
}

Image read_pfm(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw ImageError(path + ": cannot open: " + std::strerror(errno));
  std::string magic;
  int w = 0, h = 0;
  float scale = 0.0f;
  f >> magic >> w >> h >> scale;
  f.get();  // the single whitespace byte before the raster
  constexpr int kMaxSide = 1 << 16;
  if (!f || magic != "PF" || w <= 0 || h <= 0 || w > kMaxSide || h > kMaxSide || scale == 0.0f)
    throw ImageError(path + ": not a colour PFM file");
  const bool big_endian = scale > 0.0f;
  Image img{w, h, std::vector<vec3>(size_t(w) * size_t(h))};
  for (int y = h - 1; y >= 0; --y) {
    for (int x = 0; x < w; ++x) {
      unsigned char raw[12];
      if (!f.read(reinterpret_cast<char*>(raw), 12)) throw ImageError(path + ": truncated PFM raster");
      if (big_endian)
        for (int c = 0; c < 3; ++c) std::reverse(raw + 4 * c, raw + 4 * c + 4);
      std::memcpy(&img.at(x, y), raw, 12);
    }
  }
  return img;
}

Image read_image(const std::string& path) {
  switch (image_format_of(path)) {
    case ImageFormat::exr: return read_exr(path);
    case ImageFormat::pfm: return read_pfm(path);
    case ImageFormat::png: throw ImageError(path + ": PNG is display-referred; read an .exr or .pfm instead");
  }
  throw ImageError(path + ": unknown format");
}

}  // namespace pv
