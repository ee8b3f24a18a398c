// The accumulation buffer. Per pixel it keeps, in compensated (Kahan) float
// sums so that millions of samples do not drift:
//   - two half-buffers of (sum w L, sum w): even and odd sample indices, whose
//     difference estimates the error without a reference;
//   - moments (sum w L^2, sum w^2) for a per-pixel variance estimate;
//   - the sample count.
#pragma once

#include "base/math.h"

#include <cstdint>
#include <vector>

namespace pv {

// A float sum with Kahan compensation: the running error is carried in `c`.
struct KahanSum4 {
  vec4 sum{0.0f};
  vec4 c{0.0f};
  void add(const vec4& x) {
    const vec4 y = x - c;
    const vec4 t = sum + y;
    c = (t - sum) - y;
    sum = t;
  }
  vec4 value() const { return sum - c; }
};

struct FilmPixel {
  KahanSum4 half[2];  // (sum w L, sum w) for even / odd sample indices
  KahanSum4 moments;  // (sum w L^2, sum w^2)
  uint32_t count = 0;
};

// Bytes a width x height Film allocates for its pixels: what a caller checks
// against the memory available before making one.
inline uint64_t film_bytes(int width, int height) {
  return uint64_t(width) * uint64_t(height) * sizeof(FilmPixel);
}

class Film {
 public:
  Film() = default;
  Film(int width, int height);
  // A film with these pixels (row-major from the top row): one read back
  // from a file, or a merge of several.
  Film(int width, int height, std::vector<FilmPixel> pixels);

  int width() const { return width_; }
  int height() const { return height_; }

  void clear();
  void add_sample(int x, int y, uint32_t sample_index, const vec3& radiance, float weight) {
    FilmPixel& p = pixels_[size_t(y) * size_t(width_) + size_t(x)];
    p.half[sample_index & 1u].add(vec4(weight * radiance, weight));
    p.moments.add(vec4(weight * radiance * radiance, weight * weight));
    ++p.count;
  }

  const FilmPixel& pixel(int x, int y) const { return pixels_[size_t(y) * size_t(width_) + size_t(x)]; }
  const std::vector<FilmPixel>& pixels() const { return pixels_; }

  // (sum w L, sum w) over all samples, row-major from the top row: what the
  // display shader divides.
  vec4 weighted_sum(int x, int y) const;
  std::vector<vec4> weighted_sums() const;

  // Weighted mean sum(w L) / sum(w); black where no sample landed.
  vec3 mean(int x, int y) const;
  std::vector<vec3> mean_image() const;

  // Estimated variance of the pixel mean (per channel): the weighted sample
  // variance divided by the effective sample count (sum w)^2 / sum w^2.
  vec3 variance_of_mean(int x, int y) const;

  // Mean of the even-index and of the odd-index samples of a pixel.
  vec3 half_mean(int x, int y, int which) const;

 private:
  int width_ = 0;
  int height_ = 0;
  std::vector<FilmPixel> pixels_;
};

}  // namespace pv
