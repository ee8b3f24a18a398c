// The project's one error measure, relMSE on luminance, and its estimate
// without a reference from the two half-buffers (even and odd samples) the
// Film keeps. The viewer's stats, overlay, heatmap and convergence plot, the
// render and merge summaries and the bench all use it.
#pragma once

#include "film/film.h"

#include <algorithm>
#include <vector>

namespace pv {

// relMSE_p = min(var_p / (mean_p^2 + eps), cap), on luminance, with
// eps = kRelMseEpsilon = 0.01 and cap = kRelMseCap = 100. The relative error
// of an image is sqrt(mean over pixels of relMSE_p).
// eps (as in Rousselle et al. 2011 and the denoising papers after them)
// keeps black pixels from dominating: below luminance sqrt(eps) = 0.1 the
// term turns into an absolute squared error. The cap (an error 10 times the
// pixel's scale) keeps one pixel from setting the image's figure alone (a
// firefly; a small emitter one half of the samples missed): no pixel adds
// more than cap / N to the mean of N.
inline constexpr double kRelMseEpsilon = 0.01;
inline constexpr double kRelMseCap = 100.0;
inline double relmse_term(double variance, double mean) {
  return std::min(variance / (mean * mean + kRelMseEpsilon), kRelMseCap);
}

// Against a reference (the bench): the mean over pixels of
// relmse_term((x_p - r_p)^2, r_p), x and r the luminance of image and
// reference. 0 for empty or mismatched images.
double relmse_against(const std::vector<vec3>& image, const std::vector<vec3>& reference);

// Without a reference, per pixel: relmse_term(v_p, d_p) with
//   v_p = (A_p - B_p)^2 wA wB / (wA + wB)^2, A, B the half means, wA, wB
//         their weights: an unbiased estimate of the variance of the pixel's
//         mean (= (A - B)^2 / 4 for equal halves), as the halves are
//         independent estimates for either sampler (the Sobol sampler
//         scrambles the even and the odd samples as two sequences);
//   d_p = the pixel's mean, except where it is brighter than all 8
//         neighbours: there the median of the 3x3 means, clamped to
//         [min(A, B), mean]. A rare bright sample (a caustic path, a sun
//         glint) lifts the pixel's own mean along with (A - B)^2 and would
//         cap the term near 1 (a firefly's error measured as 100%); the
//         neighbourhood's median is the mean without it. Elsewhere (an
//         emitter's edge, a texture) the neighbours are no guide and the
//         pixel's mean stands.
// < 0 where a half-buffer holds no sample yet. Row-major from the top row.
std::vector<float> relmse_map(const Film& film);

struct ErrorEstimate {
  double relmse = -1.0;          // mean of the map over the pixels where it is defined
  double relative_error = -1.0;  // sqrt(relmse)
  size_t pixels = 0;             // pixels where it is defined
  bool known() const { return relmse >= 0.0; }
};
// The mean of a relmse_map (the heatmap's mean is the number); unknown
// (negative) while no pixel has a sample in both halves.
ErrorEstimate error_from_map(const std::vector<float>& map);
ErrorEstimate estimate_error(const Film& film);

}  // namespace pv
