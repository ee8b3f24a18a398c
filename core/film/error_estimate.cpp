#include "film/error_estimate.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace pv {

double relmse_against(const std::vector<vec3>& image, const std::vector<vec3>& reference) {
  if (image.empty() || image.size() != reference.size()) return 0.0;
  double sum = 0.0;
  for (size_t i = 0; i < image.size(); ++i) {
    const double x = luminance(image[i]), r = luminance(reference[i]);
    sum += relmse_term((x - r) * (x - r), r);
  }
  return sum / double(image.size());
}

namespace {

// The median of 9 values (Paeth's exchange network, 19 exchanges).
float median9(std::array<float, 9> p) {
  auto sort2 = [&](int a, int b) {
    if (p[size_t(a)] > p[size_t(b)]) std::swap(p[size_t(a)], p[size_t(b)]);
  };
  sort2(1, 2), sort2(4, 5), sort2(7, 8), sort2(0, 1), sort2(3, 4), sort2(6, 7), sort2(1, 2), sort2(4, 5), sort2(7, 8);
  sort2(0, 3), sort2(5, 8), sort2(4, 7), sort2(3, 6), sort2(1, 4), sort2(2, 5), sort2(4, 7), sort2(4, 2), sort2(6, 4);
  sort2(4, 2);
  return p[4];
}

}  // namespace

std::vector<float> relmse_map(const Film& film) {
  const int w = film.width(), h = film.height();
  std::vector<float> mean(size_t(w) * size_t(h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) mean[size_t(y) * size_t(w) + size_t(x)] = luminance(film.mean(x, y));
  std::vector<float> map(mean.size(), -1.0f);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t i = size_t(y) * size_t(w) + size_t(x);
      const FilmPixel& p = film.pixel(x, y);
      const double wa = p.half[0].value().w, wb = p.half[1].value().w;
      if (!(wa > 0.0) || !(wb > 0.0)) continue;
      const double a = luminance(film.half_mean(x, y, 0)), b = luminance(film.half_mean(x, y, 1));
      const double variance = (a - b) * (a - b) * (wa * wb / ((wa + wb) * (wa + wb)));
      // The 3x3 neighbourhood, the image's edge repeated.
      std::array<float, 9> around;
      float brightest_neighbour = -kInf;
      for (int k = 0; k < 9; ++k) {
        const int nx = std::clamp(x + k % 3 - 1, 0, w - 1), ny = std::clamp(y + k / 3 - 1, 0, h - 1);
        around[size_t(k)] = mean[size_t(ny) * size_t(w) + size_t(nx)];
        if (k != 4 && (nx != x || ny != y)) brightest_neighbour = std::max(brightest_neighbour, around[size_t(k)]);
      }
      double d = mean[i];
      if (d > brightest_neighbour) d = std::clamp(double(median9(around)), std::min(a, b), d);
      map[i] = float(relmse_term(variance, d));
    }
  }
  return map;
}

ErrorEstimate error_from_map(const std::vector<float>& map) {
  ErrorEstimate e;
  double sum = 0.0;
  for (const float v : map) {
    if (v < 0.0f) continue;
    sum += v;
    ++e.pixels;
  }
  if (e.pixels == 0) return e;
  e.relmse = sum / double(e.pixels);
  e.relative_error = std::sqrt(e.relmse);
  return e;
}

ErrorEstimate estimate_error(const Film& film) { return error_from_map(relmse_map(film)); }

}  // namespace pv
