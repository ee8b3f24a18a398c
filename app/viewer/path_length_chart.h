// The energy-by-path-length charts (the Neumann series L = L_e + T L_e + T^2 L_e
// + ... made visible): each length's share of the image on a log scale with
// the fitted geometric fall-off c rho^k, and where paths end per length
// (alive, stopped by roulette, escaped, absorbed, at the bounce cap).
#pragma once

#include "integrator/integrator.h"

namespace pv {

// Both charts, one under the other, into the current ImGui window (width =
// available width, each `height` tall).
void draw_path_length_charts(const PathLengthStats& stats, float height);

}  // namespace pv
