// Pixel filters. Each pixel integrates its own filter footprint: a sample's
// offset from the pixel centre is drawn by sample_filter with density
// pdf_filter, and carries weight f/p = eval_filter / pdf_filter. The film keeps
// sum(w L) and sum(w); the pixel value is their ratio.
#pragma once

#include "sampling/sampling.h"
#include "render/settings.h"

namespace pv {

struct FilterSample {
  vec2 offset;   // from the pixel centre, in pixels
  float weight;  // eval_filter / pdf_filter
};

// Support half-width in pixels: box 0.5, tent 1, Gaussian 1.5.
float filter_radius(FilterType f);

// The filter's value (unnormalised): box 1, tent (1-|x|)(1-|y|), Gaussian
// (g(x)-g(r))(g(y)-g(r)) with sigma 0.5 px, shifted to reach 0 at the radius r.
float eval_filter(FilterType f, vec2 offset);

// Box and tent are sampled exactly (weight 1); the Gaussian is sampled with a
// tent of the same radius and weighted by the ratio, which stays bounded.
FilterSample sample_filter(FilterType f, vec2 u);
float pdf_filter(FilterType f, vec2 offset);

}  // namespace pv
