// Error of a progressive image estimated without a reference, from the two
// half-buffers (even and odd samples) the Film keeps.
#pragma once

#include "film/film.h"

namespace pv {

// Relative RMS error of the image's pixel means, on luminance:
//   sqrt( sum_p var_p / sum_p mean_p^2 ),  var_p = (A_p - B_p)^2 / 4,
// where A, B are the half means. (A - B)^2 / 4 is an unbiased estimate of the
// variance of the full mean when both halves hold the same number of samples.
// Returns a negative value while fewer than two samples per pixel exist.
double estimate_relative_error(const Film& film);

}  // namespace pv
