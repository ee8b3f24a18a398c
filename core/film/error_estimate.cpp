#include "film/error_estimate.h"

#include <cmath>

namespace pv {

double estimate_relative_error(const Film& film) {
  double var_sum = 0.0, mean_sq_sum = 0.0;
  size_t used = 0;
  for (int y = 0; y < film.height(); ++y) {
    for (int x = 0; x < film.width(); ++x) {
      const FilmPixel& p = film.pixel(x, y);
      if (!(p.half[0].value().w > 0.0f) || !(p.half[1].value().w > 0.0f)) continue;
      const double a = luminance(film.half_mean(x, y, 0));
      const double b = luminance(film.half_mean(x, y, 1));
      const double m = luminance(film.mean(x, y));
      var_sum += 0.25 * (a - b) * (a - b);
      mean_sq_sum += m * m;
      ++used;
    }
  }
  if (used == 0 || !(mean_sq_sum > 0.0)) return -1.0;
  return std::sqrt(var_sum / mean_sq_sum);
}

}  // namespace pv
