// Film -> image files. Linear HDR as OpenEXR (tinyexr) or PFM; display-referred
// sRGB PNG (stb) through the same tonemap the viewer uses. Every write goes to
// a temporary file in the target folder and is renamed into place, so a failed
// write never leaves a truncated file or destroys an existing one.
#pragma once

#include "base/math.h"
#include "film/tonemap.h"

#include <stdexcept>
#include <string>
#include <vector>

namespace pv {

// Linear RGB image, row-major, row 0 at the top.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<vec3> pixels;
  vec3& at(int x, int y) { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
  const vec3& at(int x, int y) const { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
};

class ImageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class ImageFormat { exr, pfm, png };

// By extension (case-insensitive): .exr, .pfm, .png. Throws ImageError otherwise.
ImageFormat image_format_of(const std::string& path);

// Writes by extension; throws ImageError with the path and the reason.
void write_image(const std::string& path, const Image& image, const DisplaySettings& display = {});
void write_exr(const std::string& path, const Image& image);
void write_pfm(const std::string& path, const Image& image);
void write_png(const std::string& path, const Image& image, const DisplaySettings& display);

// Readers for the linear formats (references, tests).
Image read_image(const std::string& path);
Image read_exr(const std::string& path);
Image read_pfm(const std::string& path);

// Writes bytes to path atomically (temporary file + rename). Throws ImageError.
void write_file_atomic(const std::string& path, const void* data, size_t size);

}  // namespace pv
