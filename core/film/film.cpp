#include "film/film.h"

#include <stdexcept>
#include <utility>

namespace pv {

Film::Film(int width, int height) : width_(width), height_(height), pixels_(size_t(width) * size_t(height)) {}

Film::Film(int width, int height, std::vector<FilmPixel> pixels)
    : width_(width), height_(height), pixels_(std::move(pixels)) {
  if (pixels_.size() != size_t(width) * size_t(height)) throw std::invalid_argument("Film: pixel count is not width x height");
}

void Film::clear() { std::fill(pixels_.begin(), pixels_.end(), FilmPixel{}); }

vec4 Film::weighted_sum(int x, int y) const {
  const FilmPixel& p = pixel(x, y);
  return p.half[0].value() + p.half[1].value();
}

std::vector<vec4> Film::weighted_sums() const {
  std::vector<vec4> out(pixels_.size());
  for (size_t i = 0; i < pixels_.size(); ++i) out[i] = pixels_[i].half[0].value() + pixels_[i].half[1].value();
  return out;
}

vec3 Film::mean(int x, int y) const {
  const vec4 s = weighted_sum(x, y);
  return s.w > 0.0f ? vec3(s) / s.w : vec3(0.0f);
}

std::vector<vec3> Film::mean_image() const {
  std::vector<vec3> out(pixels_.size());
  for (int y = 0; y < height_; ++y)
    for (int x = 0; x < width_; ++x) out[size_t(y) * size_t(width_) + size_t(x)] = mean(x, y);
  return out;
}

vec3 Film::variance_of_mean(int x, int y) const {
  const vec4 s = weighted_sum(x, y);
  const vec4 m = pixel(x, y).moments.value();
  if (!(s.w > 0.0f) || !(m.w > 0.0f)) return vec3(0.0f);
  const vec3 mu = vec3(s) / s.w;
  const vec3 var = glm::max(vec3(m) / s.w - mu * mu, vec3(0.0f));
  const float n_eff = s.w * s.w / m.w;
  return n_eff > 1.0f ? var / (n_eff - 1.0f) : vec3(kInf);
}

vec3 Film::half_mean(int x, int y, int which) const {
  const vec4 s = pixel(x, y).half[which & 1].value();
  return s.w > 0.0f ? vec3(s) / s.w : vec3(0.0f);
}

}  // namespace pv
