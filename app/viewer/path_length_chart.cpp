#include "path_length_chart.h"

#include "report.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace pv {

namespace {

constexpr unsigned kAliveColor = IM_COL32(150, 150, 160, 255);
constexpr unsigned kRouletteColor = IM_COL32(255, 170, 60, 255);
constexpr unsigned kEscapedColor = IM_COL32(90, 170, 255, 255);
constexpr unsigned kAbsorbedColor = IM_COL32(230, 80, 70, 255);
constexpr unsigned kCappedColor = IM_COL32(200, 120, 255, 255);
constexpr unsigned kShareColor = IM_COL32(90, 220, 200, 255);
constexpr unsigned kFitColor = IM_COL32(255, 255, 255, 200);
constexpr unsigned kLabelColor = IM_COL32(150, 150, 150, 255);

// A bar chart frame over the 33 length bins with a log10 value axis of whole
// decades [lo, hi]; to_y maps a value (> 0) to the screen.
struct LogBars {
  ImDrawList* dl;
  ImVec2 p0, p1;
  double lo, hi;
  float bin_width() const { return (p1.x - p0.x) / float(kPathLengthBins); }
  float x(int bin) const { return p0.x + bin_width() * float(bin); }
  float to_y(double v) const {
    const double t = (std::log10(std::max(v, std::pow(10.0, lo))) - lo) / (hi - lo);
    return p1.y - float(std::clamp(t, 0.0, 1.0)) * (p1.y - p0.y);
  }
  void bar(int bin, float from, float to, double value, unsigned color) const {
    if (!(value > 0.0)) return;
    const float w = bin_width();
    dl->AddRectFilled(ImVec2(x(bin) + from * w, to_y(value)), ImVec2(x(bin) + to * w, p1.y), color);
  }
};

LogBars begin_chart(double lo, double hi, float height) {
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const float width = std::max(ImGui::GetContentRegionAvail().x, 80.0f);
  const float left = 34.0f, bottom = 16.0f;  // room for the axis labels
  LogBars c{ImGui::GetWindowDrawList(), ImVec2(origin.x + left, origin.y + 4.0f),
            ImVec2(origin.x + width - 4.0f, origin.y + height - bottom), lo, hi};
  ImGui::Dummy(ImVec2(width, height));
  c.dl->AddRectFilled(c.p0, c.p1, IM_COL32(20, 20, 24, 255));
  char label[32];
  // A label every decade, or every other one when they would crowd.
  const int label_step = (c.p1.y - c.p0.y) / float(hi - lo) < 16.0f ? 2 : 1;
  for (int d = int(hi); d >= int(lo); --d) {
    const float y = c.to_y(std::pow(10.0, d));
    c.dl->AddLine(ImVec2(c.p0.x, y), ImVec2(c.p1.x, y), IM_COL32(60, 60, 70, 255));
    if ((int(hi) - d) % label_step) continue;
    std::snprintf(label, sizeof label, "1e%d", d);
    c.dl->AddText(ImVec2(origin.x, y - 7.0f), kLabelColor, label);
  }
  for (int k = 0; k < kPathLengthBins; k += 8) {
    std::snprintf(label, sizeof label, k == kPathLengthBins - 1 ? "%d+" : "%d", k);
    const float w = ImGui::CalcTextSize(label).x;
    c.dl->AddText(ImVec2(std::min(c.x(k) + 1.0f, c.p1.x - w), c.p1.y + 1.0f), kLabelColor, label);
  }
  c.dl->AddRect(c.p0, c.p1, IM_COL32(90, 90, 100, 255));
  return c;
}

void legend(const char* text, unsigned color) {
  ImGui::SameLine();
  ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(color), "%s", text);
}

}  // namespace

void draw_path_length_charts(const PathLengthStats& p, float height) {
  // Each length's share of the image, log scale, with the geometric fit.
  const std::vector<double> share = path_length_shares(p);
  double smallest = 1.0;
  for (const double s : share)
    if (s > 0.0) smallest = std::min(smallest, s);
  const auto fit = fit_geometric_falloff(p);
  if (fit) ImGui::Text("share of the image by length; fit rho = %.3f", fit->rho);
  else ImGui::TextUnformatted("share of the image by length; no fit yet");
  const LogBars energy = begin_chart(std::clamp(std::floor(std::log10(smallest)), -8.0, -1.0), 0.0, height);
  for (int k = 0; k < kPathLengthBins; ++k) energy.bar(k, 0.15f, 0.85f, share[size_t(k)], kShareColor);
  if (fit) {
    std::vector<ImVec2> line;
    for (int k = 1; k < kPathLengthBins - 1; ++k)
      line.push_back(ImVec2(energy.x(k) + 0.5f * energy.bin_width(), energy.to_y(fit->scale * std::pow(fit->rho, k))));
    energy.dl->PushClipRect(energy.p0, energy.p1, true);
    energy.dl->AddPolyline(line.data(), int(line.size()), kFitColor, 0, 1.5f);
    energy.dl->PopClipRect();
  }

  // Where paths end: alive (wide, grey) and, inside it, those that end there.
  ImGui::TextUnformatted("paths by length:");
  legend("alive", kAliveColor);
  legend("roulette", kRouletteColor);
  legend("escaped", kEscapedColor);
  ImGui::TextUnformatted("  ");
  legend("absorbed", kAbsorbedColor);
  legend("bounce cap", kCappedColor);
  const double paths = double(p.alive[0]);
  const double lo = paths > 0.0 ? std::max(-std::ceil(std::log10(paths)), -9.0) : -6.0;
  const LogBars ends = begin_chart(lo, 0.0, height);
  if (!(paths > 0.0)) return;
  for (int k = 0; k < kPathLengthBins; ++k) {
    const size_t i = size_t(k);
    ends.bar(k, 0.05f, 0.95f, double(p.alive[i]) / paths, kAliveColor);
    ends.bar(k, 0.12f, 0.33f, double(p.roulette[i]) / paths, kRouletteColor);
    ends.bar(k, 0.33f, 0.54f, double(p.escaped[i]) / paths, kEscapedColor);
    ends.bar(k, 0.54f, 0.75f, double(p.absorbed[i]) / paths, kAbsorbedColor);
    ends.bar(k, 0.75f, 0.92f, double(p.capped[i]) / paths, kCappedColor);
  }
}

}  // namespace pv
