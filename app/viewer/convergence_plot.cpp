#include "convergence_plot.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pv {

std::optional<double> fit_loglog_slope(const std::vector<ConvergencePoint>& points) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (size_t i = points.size() / 4; i < points.size(); ++i) {
    const ConvergencePoint& p = points[i];
    if (!(p.seconds > 0.0) || !(p.error > 0.0)) continue;
    const double x = std::log(p.seconds), y = std::log(p.error);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    ++n;
  }
  if (n < 4) return std::nullopt;
  const double denom = n * sxx - sx * sx;
  if (!(std::abs(denom) > 1e-12)) return std::nullopt;
  return (n * sxy - sx * sy) / denom;
}

namespace {

// Decade-aligned log10 range that covers [lo, hi].
void decade_range(double lo, double hi, double& out_lo, double& out_hi) {
  out_lo = std::floor(std::log10(lo));
  out_hi = std::ceil(std::log10(hi));
  if (out_hi <= out_lo) out_hi = out_lo + 1.0;
}

}  // namespace

void draw_convergence_plot(const std::vector<PlotSeries>& series, float height) {
  double t_lo = 1e300, t_hi = 0, e_lo = 1e300, e_hi = 0;
  for (const PlotSeries& s : series)
    for (const ConvergencePoint& p : *s.points) {
      if (!(p.seconds > 0.0) || !(p.error > 0.0)) continue;
      t_lo = std::min(t_lo, p.seconds);
      t_hi = std::max(t_hi, p.seconds);
      e_lo = std::min(e_lo, p.error);
      e_hi = std::max(e_hi, p.error);
    }

  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const float width = std::max(ImGui::GetContentRegionAvail().x, 50.0f);
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const float left = 34.0f, bottom = 16.0f;  // room for the axis labels
  const ImVec2 p0(origin.x + left, origin.y + 4.0f), p1(origin.x + width - 4.0f, origin.y + height - bottom);
  dl->AddRectFilled(p0, p1, IM_COL32(20, 20, 24, 255));
  dl->AddRect(p0, p1, IM_COL32(90, 90, 100, 255));
  ImGui::Dummy(ImVec2(width, height));
  if (t_hi <= 0.0) {
    dl->AddText(ImVec2(p0.x + 8, p0.y + 8), IM_COL32(160, 160, 160, 255), "waiting for samples...");
    return;
  }

  double lx0, lx1, ly0, ly1;
  decade_range(t_lo, t_hi, lx0, lx1);
  decade_range(e_lo, e_hi, ly0, ly1);
  auto to_screen = [&](double t, double e) {
    const double u = (std::log10(t) - lx0) / (lx1 - lx0), v = (std::log10(e) - ly0) / (ly1 - ly0);
    return ImVec2(p0.x + float(u) * (p1.x - p0.x), p1.y - float(v) * (p1.y - p0.y));
  };

  // Decade grid and labels.
  char label[32];
  for (double d = lx0; d <= lx1 + 1e-9; d += 1.0) {
    const ImVec2 a = to_screen(std::pow(10.0, d), std::pow(10.0, ly0));
    dl->AddLine(ImVec2(a.x, p0.y), ImVec2(a.x, p1.y), IM_COL32(60, 60, 70, 255));
    std::snprintf(label, sizeof label, "%gs", std::pow(10.0, d));
    const float w = ImGui::CalcTextSize(label).x;
    dl->AddText(ImVec2(std::clamp(a.x - 0.5f * w, origin.x, p1.x - w), p1.y + 1.0f), IM_COL32(150, 150, 150, 255),
                label);
  }
  for (double d = ly0; d <= ly1 + 1e-9; d += 1.0) {
    const ImVec2 a = to_screen(std::pow(10.0, lx0), std::pow(10.0, d));
    dl->AddLine(ImVec2(p0.x, a.y), ImVec2(p1.x, a.y), IM_COL32(60, 60, 70, 255));
    std::snprintf(label, sizeof label, "%g", std::pow(10.0, d));
    dl->AddText(ImVec2(origin.x, a.y - 7.0f), IM_COL32(150, 150, 150, 255), label);
  }

  dl->PushClipRect(p0, p1, true);
  // Slope -1/2 guide through the first curve's last point.
  const ConvergencePoint& anchor = series.front().points->empty() ? ConvergencePoint{t_hi, e_hi}
                                                                   : series.front().points->back();
  auto guide = [&](double t) { return anchor.error * std::sqrt(anchor.seconds / t); };
  const double g0 = std::pow(10.0, lx0), g1 = std::pow(10.0, lx1);
  dl->AddLine(to_screen(g0, guide(g0)), to_screen(g1, guide(g1)), IM_COL32(200, 200, 200, 90), 1.0f);

  for (const PlotSeries& s : series) {
    std::vector<ImVec2> pts;
    for (const ConvergencePoint& p : *s.points)
      if (p.seconds > 0.0 && p.error > 0.0) pts.push_back(to_screen(p.seconds, p.error));
    if (pts.size() >= 2) dl->AddPolyline(pts.data(), int(pts.size()), s.color, 0, 2.0f);
    else if (pts.size() == 1) dl->AddCircleFilled(pts[0], 2.5f, s.color);
  }
  dl->PopClipRect();

  // Legend with the fitted slopes.
  float y = p0.y + 4.0f;
  for (const PlotSeries& s : series) {
    const auto slope = fit_loglog_slope(*s.points);
    if (slope) std::snprintf(label, sizeof label, "%s slope %.2f", s.label.c_str(), *slope);
    else std::snprintf(label, sizeof label, "%s", s.label.c_str());
    const ImVec2 size = ImGui::CalcTextSize(label);
    dl->AddText(ImVec2(p1.x - size.x - 6.0f, y), s.color, label);
    y += size.y + 1.0f;
  }
  dl->AddText(ImVec2(p0.x + 6.0f, p1.y - 16.0f), IM_COL32(170, 170, 170, 160), "- - slope -1/2");
}

}  // namespace pv
