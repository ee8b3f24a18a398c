// The convergence plot: estimated relative error against render time on
// log-log axes, one curve per side, with a slope -1/2 guide (Monte Carlo
// error falls as 1/sqrt(time) at a fixed cost per sample).
#pragma once

#include "render_session.h"

#include <optional>
#include <string>
#include <vector>

namespace pv {

// Least-squares slope of log(error) against log(seconds), skipping the first
// quarter of the points (the estimate is poor at a few samples). Nothing with
// fewer than four usable points.
std::optional<double> fit_loglog_slope(const std::vector<ConvergencePoint>& points);

struct PlotSeries {
  const std::vector<ConvergencePoint>* points = nullptr;
  std::string label;
  unsigned color = 0xffffffffu;  // ImGui packed ABGR
};

// Draws into the current ImGui window (width = available width).
void draw_convergence_plot(const std::vector<PlotSeries>& series, float height);

}  // namespace pv
