#include "ui_panel.h"

#include "convergence_plot.h"
#include "path_length_chart.h"
#include "script.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <system_error>

namespace pv {

std::string format_seconds(double s) {
  char buf[64];
  if (s < 1.0) std::snprintf(buf, sizeof buf, "%.0f ms", s * 1000.0);
  else if (s < 60.0) std::snprintf(buf, sizeof buf, "%.2f s", s);
  else if (s < 3600.0) std::snprintf(buf, sizeof buf, "%d min %02d s", int(s / 60.0), int(std::fmod(s, 60.0)));
  else std::snprintf(buf, sizeof buf, "%d h %02d min", int(s / 3600.0), int(std::fmod(s / 60.0, 60.0)));
  return buf;
}

std::string format_count(double n) {
  char buf[64];
  if (n >= 1e9) std::snprintf(buf, sizeof buf, "%.2f G", n / 1e9);
  else if (n >= 1e6) std::snprintf(buf, sizeof buf, "%.2f M", n / 1e6);
  else if (n >= 1e3) std::snprintf(buf, sizeof buf, "%.1f k", n / 1e3);
  else std::snprintf(buf, sizeof buf, "%.0f", n);
  return buf;
}

std::string light_sampling_label(const SideFrame& s) {
  std::string label = to_string(s.light_sampling);
  if (s.light_sampling_active != s.light_sampling)
    label += std::string(" (no lights: ") + to_string(s.light_sampling_active) + ")";
  return label;
}

const char* light_sampling_help(LightSampling l) {
  switch (l) {
    case LightSampling::bsdf: return "bsdf: paths find light only by hitting it (no shadow rays). Brute force.";
    case LightSampling::nee:
      return "nee: a light sample (shadow ray) at every non-mirror bounce; emitters hit by chance count only "
             "after a mirror or glass bounce.";
    case LightSampling::mis:
      return "mis: both light samples and hits, weighted by the power heuristic. Robust on glossy and small lights.";
    case LightSampling::bdpt:
      return "bdpt: a camera and a light subpath per sample, joined in every way, weighted by the power heuristic. "
             "Emitters only (an environment light renders as mis); the scalar loop.";
  }
  return "";
}

PanelRange panel_range(const SettingSpec& row) {
  const SettingRange& r = row.range;
  double min = 0.0, max = 0.0;
  if (row.kind == SettingKind::real) {
    // The float nearest each end that the row accepts.
    constexpr float kBig = std::numeric_limits<float>::max();
    float lo = std::isfinite(r.min) ? float(r.min) : -kBig, hi = std::isfinite(r.max) ? float(r.max) : kBig;
    while (lo < hi && !in_range(row, lo)) lo = std::nextafter(lo, kBig);
    while (hi > lo && !in_range(row, hi)) hi = std::nextafter(hi, -kBig);
    min = lo;
    max = hi;
  } else {
    constexpr double kLowest = std::numeric_limits<int>::min(), kHighest = std::numeric_limits<int>::max();
    min = std::isfinite(r.min) ? std::ceil(r.min) + (r.min_open && std::ceil(r.min) == r.min ? 1 : 0) : kLowest;
    max = std::isfinite(r.max) ? std::floor(r.max) - (r.max_open && std::floor(r.max) == r.max ? 1 : 0) : kHighest;
  }
  const SettingRange slider = row.slider.value_or(r);
  return {std::max(slider.min, min), std::min(slider.max, max), min, max};
}

namespace {

constexpr unsigned kLeftColor = kCompareLeftColor;
constexpr unsigned kRightColor = kCompareRightColor;
static_assert(kLeftColor == IM_COL32(255, 140, 90, 255) && kRightColor == IM_COL32(110, 200, 255, 255));

void help_marker(const char* text) {
  ImGui::SameLine();
  ImGui::TextDisabled("(?)");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", text);
}

// The stats of one side as (name, value) rows.
std::vector<std::pair<const char*, std::string>> side_stats(const SideFrame& s) {
  const RenderStats& st = s.stats;
  const double secs = st.seconds;
  const uint64_t rays = st.extension_rays + st.shadow_rays;
  char err[48] = "(needs 2 spp)", relmse[48] = "-";
  if (s.error >= 0.0) std::snprintf(err, sizeof err, "%.3g %%", 100.0 * s.error);
  if (s.relmse >= 0.0) std::snprintf(relmse, sizeof relmse, "%.3g", s.relmse);
  // Error ~ time^slope (the plot's fit; -1/2 until it has one): halving it
  // takes 2^(-1/slope) the samples and time so far.
  std::string halve = "-";
  if (s.error > 0.0 && st.passes > 0) {
    double slope = fit_loglog_slope(s.convergence).value_or(-0.5);
    slope = std::clamp(slope, -2.0, -0.25);
    const double more = std::pow(2.0, -1.0 / slope) - 1.0;
    // More samples and time (narrow in the split view's columns).
    halve = std::string("+").append(format_count(more * double(st.passes))).append(" spp, ~");
    halve.append(format_seconds(more * secs));
  }
  return {
      {"sampling", light_sampling_label(s)},  // the first row (stats_table may skip it)
      {"spp", std::to_string(st.passes)},
      {"elapsed", format_seconds(secs)},
      {"per pass", st.passes ? format_seconds(secs / double(st.passes)) : "-"},
      {"paths/s", secs > 0 ? format_count(double(st.paths) / secs) : "-"},
      {"rays/s", secs > 0 ? format_count(double(rays) / secs) : "-"},
      {"non-finite", std::to_string(st.nonfinite)},
      {"rel. error", err},
      {"relMSE", relmse},
      {"to halve", halve},
  };
}

// One column per side (left, right when comparing), headed by its mode.
void stats_table(const SessionFrame& f) {
  const bool compare = f.sides.size() > 1;
  if (!ImGui::BeginTable("stats", int(f.sides.size()) + 1, ImGuiTableFlags_SizingStretchProp | ImGuiTableFlags_RowBg))
    return;
  ImGui::TableSetupColumn("", ImGuiTableColumnFlags_WidthFixed, 80.0f);
  std::vector<std::vector<std::pair<const char*, std::string>>> columns;
  for (const SideFrame& s : f.sides) {
    columns.push_back(side_stats(s));
    if (compare) ImGui::TableSetupColumn(to_string(s.light_sampling));
  }
  if (compare) ImGui::TableHeadersRow();
  // Split view: the headers name the modes; the row stays only for a fallback.
  bool fallback = false;
  for (const SideFrame& s : f.sides) fallback |= s.light_sampling_active != s.light_sampling;
  for (size_t row = compare && !fallback ? 1 : 0; row < columns[0].size(); ++row) {
    ImGui::TableNextRow();
    ImGui::TableSetColumnIndex(0);
    ImGui::TextUnformatted(columns[0][row].first);
    for (size_t c = 0; c < columns.size(); ++c) {
      ImGui::TableSetColumnIndex(int(c) + 1);
      const char* text = columns[c][row].second.c_str();
      if (compare) ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(c == 0 ? kLeftColor : kRightColor), "%s", text);
      else ImGui::TextUnformatted(text);
    }
  }
  ImGui::EndTable();
}

// A numeric row's slider; Ctrl+click typing reaches the row's whole range
// (panel_range). Returns true when changed.
bool slider_float(const SettingSpec& row, const char* label, float& v, const char* format,
                  ImGuiSliderFlags flags = 0) {
  const PanelRange r = panel_range(row);
  const bool changed = ImGui::SliderFloat(label, &v, float(r.slider_min), float(r.slider_max), format, flags);
  v = std::clamp(v, float(r.min), float(r.max));
  return changed;
}

bool slider_int(const SettingSpec& row, const char* label, int& v) {
  const PanelRange r = panel_range(row);
  const bool changed = ImGui::SliderInt(label, &v, int(r.slider_min), int(r.slider_max));
  v = std::clamp(v, int(r.min), int(r.max));
  return changed;
}

const SettingSpec& spec(SettingId id) { return setting_row(id).spec; }
const SettingSpec& spec(ViewSettingId id) { return view_setting_row(id).spec; }

// A combo of an enum's names (core/base/enum_names.h); true when changed.
template <NamedEnum E>
bool enum_combo(const char* label, E& value) {
  static const std::vector<std::string> names = enum_name_list<E>();
  constexpr auto values = enum_values<E>();
  int index = int(std::find(values.begin(), values.end(), value) - values.begin());
  const auto name_of = [](void* data, int i, const char** out) {
    *out = (*static_cast<const std::vector<std::string>*>(data))[size_t(i)].c_str();
    return true;
  };
  if (!ImGui::Combo(label, &index, name_of, const_cast<std::vector<std::string>*>(&names), int(names.size())))
    return false;
  value = values[size_t(index)];
  return true;
}

// A three-way switch (bsdf | nee | mis) under a label, each choice with its
// own tooltip; returns true when changed.
bool light_sampling_switch(const char* label, const char* id, LightSampling& mode) {
  ImGui::PushID(id);
  ImGui::TextUnformatted(label);
  help_marker("How a path finds light. Hover a choice for what it does; all converge to the same image.");
  int m = int(mode);
  bool changed = false;
  for (LightSampling l : kAllLightSampling) {
    if (l != kAllLightSampling[0]) ImGui::SameLine();
    changed |= ImGui::RadioButton(to_string(l), &m, int(l));
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", light_sampling_help(l));
  }
  mode = LightSampling(m);
  ImGui::PopID();
  return changed;
}

// The light-transport settings: edits go to `s`, returns true when changed.
bool transport_settings(RenderSettings& s, bool split_view) {
  bool changed = false;
  changed |= light_sampling_switch("Light sampling (N)", "##light", s.light_sampling);
  if (split_view) ImGui::TextDisabled("split view: the sides use the Compare modes");
  changed |= slider_float(spec(SettingId::rr), "RR probability", s.rr_alpha, "%.2f");
  help_marker("Russian roulette: a path stops with this probability, survivors are divided by 1 - p. 0 = off.");
  changed |= slider_int(spec(SettingId::rr_start), "RR start bounce", s.rr_start);
  bool unlimited = s.max_bounces < 0;
  if (ImGui::Checkbox("Unlimited bounces", &unlimited)) {
    s.max_bounces = unlimited ? -1 : std::max(8, s.min_bounces);
    changed = true;
  }
  // Only paths of K..N reflections contribute; K = N is one term T^K L_e.
  if (unlimited) {
    changed |= slider_int(spec(SettingId::min_bounces), "Min bounces ([ ])", s.min_bounces);
  } else {
    const PanelRange k = panel_range(spec(SettingId::min_bounces)), n = panel_range(spec(SettingId::max_bounces));
    int range[2] = {s.min_bounces, s.max_bounces};
    if (ImGui::SliderInt2("Bounces K..N ([ ])", range, int(k.slider_min), int(n.slider_max))) {
      range[0] = std::clamp(range[0], int(k.min), int(k.max));
      range[1] = std::clamp(range[1], int(n.min), int(n.max));
      // The end that moved drags the other along, so K <= N stays.
      if (range[0] != s.min_bounces) range[1] = std::max(range[1], range[0]);
      else range[0] = std::min(range[0], range[1]);
      s.min_bounces = std::max(range[0], int(k.min));
      s.max_bounces = range[1];
      changed = true;
    }
  }
  help_marker("Only paths with K..N reflections contribute (K = N: the term T^K L_e alone; [ and ] step it). "
              "A light sample at the vertex reached after k reflections is a path of k + 1.");
  changed |= enum_combo("Pixel filter", s.filter);
  changed |= enum_combo("Sampler", s.sampler);
  help_marker("independent: PCG32 numbers per pixel and sample; sobol: an Owen-scrambled Sobol sequence over each "
              "pixel's samples, a fixed dimension per decision (less noise per sample on smooth light).");
  changed |= enum_combo("Path loop", s.path_loop);
  help_marker("scalar: one path at a time; batch: a tile's paths together, a bounce at a time, their rays to "
              "Embree in packets (the default: faster). The same image bit for bit; only the speed differs.");
  const uint64_t seed_step = 1;  // any uint64_t, as the seed row takes
  changed |= ImGui::InputScalar("Seed", ImGuiDataType_U64, &s.seed, &seed_step);
  changed |= slider_int(spec(SettingId::threads), "Threads (0 = all)", s.threads);
  return changed;
}

// What rays that miss see: a constant, a map file, the sun and sky, or
// automatic (the sky when the scene has no emitter).
bool environment_settings(RenderSettings& s, PanelState& state) {
  bool changed = false;
  if (enum_combo("Environment", s.env_kind)) {
    if (s.env_kind == EnvironmentKind::map && s.env_map.empty()) s.env_kind = EnvironmentKind::automatic;
    changed = true;
  }
  help_marker("constant: one radiance, found by BSDF sampling. map: a latitude-longitude .hdr/.exr, "
              "importance-sampled as a light. sky: Preetham sun and sky. automatic: the sky if the scene has "
              "no emitter, else the constant (black by default). Script: set env r,g,b|FILE|sky|auto.");
  if (ImGui::InputTextWithHint("##envmap", "map.hdr / map.exr, Enter to load", &state.env_path,
                               ImGuiInputTextFlags_EnterReturnsTrue) &&
      !state.env_path.empty()) {
    s.env_kind = EnvironmentKind::map;
    s.env_map = state.env_path;
    changed = true;
  }
  switch (s.env_kind) {
    case EnvironmentKind::constant:
      changed |= ImGui::ColorEdit3("Radiance", &s.environment.x, ImGuiColorEditFlags_Float | ImGuiColorEditFlags_HDR);
      s.environment = glm::max(s.environment, vec3(0.0f));
      break;
    case EnvironmentKind::map:
      ImGui::TextDisabled("%s", s.env_map.c_str());
      changed |= slider_float(spec(SettingId::env_rotate), "Rotation", s.env_rotate, "%.0f deg");
      break;
    case EnvironmentKind::sky:
    case EnvironmentKind::automatic:
      changed |= slider_float(spec(SettingId::sun_elevation), "Sun elevation", s.sun_elevation, "%.1f deg");
      changed |= slider_float(spec(SettingId::sun_azimuth), "Sun azimuth", s.sun_azimuth, "%.0f deg");
      help_marker("Degrees from -z towards +x; 0 puts the sun behind what a camera looking down -z sees.");
      changed |= slider_float(spec(SettingId::turbidity), "Turbidity", s.turbidity, "%.1f");
      break;
  }
  if (s.env_kind != EnvironmentKind::constant)
    changed |= slider_float(spec(SettingId::env_scale), "Env scale", s.env_scale, "%.3f", ImGuiSliderFlags_Logarithmic);
  return changed;
}

// The split view: any two light-sampling modes, left and right of a divider.
void compare_controls(ViewParams& p) {
  ImGui::Checkbox("Split view (B)", &p.compare);
  help_marker("Two renders side by side, same camera, seed and settings but the light sampling. Each side has "
              "its own spp, time and error (overlay, stats, plot). Equal modes render the same image.");
  // Two columns: the labels on one row, the pickers on the next.
  const float half = (ImGui::GetContentRegionAvail().x - ImGui::GetStyle().ItemSpacing.x) * 0.5f;
  const float second = ImGui::GetCursorPosX() + half + ImGui::GetStyle().ItemSpacing.x;
  ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(kLeftColor), "Left");
  ImGui::SameLine(second);
  ImGui::TextColored(ImGui::ColorConvertU32ToFloat4(kRightColor), "Right");
  auto picker = [&](const char* id, LightSampling& mode) {
    ImGui::SetNextItemWidth(half);
    enum_combo(id, mode);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", light_sampling_help(mode));
  };
  picker("##left", p.compare_left);
  ImGui::SameLine(second);
  picker("##right", p.compare_right);
  if (p.compare) slider_float(spec(ViewSettingId::split), "Divider", p.split, "%.2f");
}

// The bundled scenes (assets/*/*.obj): a click opens one.
void scene_list(const PanelInfo& info, PanelState& state, PanelActions& a) {
  if (!info.bundled || info.bundled->empty()) {
    ImGui::TextDisabled("no bundled scenes found (assets/*/*.obj)");
    return;
  }
  for (const BundledScene& b : *info.bundled) {
    std::error_code ec;
    const bool current = b.path == info.scene || std::filesystem::equivalent(b.path, info.scene, ec);
    if (ImGui::Selectable(b.name.c_str(), current) && !current && !info.loading) {
      a.open_path = b.path;
      state.open_path = b.path;
    }
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", b.path.c_str());
  }
}

void progress_controls(ViewParams& p, PanelActions& a, const PanelInfo& info) {
  if (ImGui::Button(p.paused ? "Resume (Space)" : "Pause (Space)")) p.paused = !p.paused;
  ImGui::SameLine();
  if (ImGui::Button("Restart")) a.restart = true;
  ImGui::SameLine();
  ImGui::TextDisabled("%s", to_string(info.state));
  int kind = int(p.stop.kind);
  ImGui::RadioButton("Forever", &kind, 0);
  ImGui::SameLine();
  ImGui::RadioButton("Stop at spp", &kind, 1);
  ImGui::SameLine();
  ImGui::RadioButton("Stop at time", &kind, 2);
  p.stop.kind = StopRule::Kind(kind);
  if (p.stop.kind == StopRule::Kind::at_spp) {
    const PanelRange r = panel_range(spec(ViewSettingId::target_spp));
    ImGui::InputInt("Target spp", &p.stop.target_spp, 16, 256);
    p.stop.target_spp = std::clamp(p.stop.target_spp, int(r.min), int(r.max));
  } else if (p.stop.kind == StopRule::Kind::at_time) {
    const PanelRange r = panel_range(spec(ViewSettingId::target_time));
    ImGui::InputDouble("Target seconds", &p.stop.target_seconds, 1.0, 10.0, "%.1f");
    p.stop.target_seconds = std::clamp(p.stop.target_seconds, r.min, r.max);
  }
}

void display_controls(ViewParams& p) {
  slider_float(spec(ViewSettingId::exposure), "Exposure (+/-)", p.display.exposure, "%.2f stops");
  enum_combo("Tonemap", p.display.tonemap);
  help_marker("none: clamp to [0, 1]; reinhard: x / (1 + x); aces: the ACES filmic curve (Hill's fit).");
  enum_combo("View (V)", p.view);
  help_marker("beauty: the image; error: the relative standard error per pixel; weight: the samples per pixel.");
  if (p.view == ViewMode::relative_error) {
    ImGui::TextDisabled("relMSE, log: 1e-6 purple .. 100 yellow (rel. error 0.1%% .. 1000%%)");
    ImGui::TextDisabled("its mean is the stats' relMSE; black: a half has no sample yet");
  }
  // In percent on screen; the row's range is the fraction's.
  const PanelRange scale = panel_range(spec(ViewSettingId::scale));
  float scale_percent = p.resolution_scale * 100.0f;
  if (ImGui::SliderFloat("Resolution", &scale_percent, float(scale.slider_min) * 100.0f,
                         float(scale.slider_max) * 100.0f, "%.0f %%"))
    p.resolution_scale = std::clamp(scale_percent / 100.0f, float(scale.min), float(scale.max));
  ImGui::Checkbox("Low-res preview while moving", &p.preview_while_moving);
  ImGui::Checkbox("Overlay (O)", &p.show_overlay);
}

// The charts of the first side's count, and which paths it covers: those of
// the passes since the chart opened, or every path of the image when it was
// open as the render started.
void path_length_section(const SessionFrame& f, SessionState state, PanelActions& a) {
  const SideFrame& s = f.sides[0];
  if (f.sides.size() > 1) ImGui::TextDisabled("left side (%s)", to_string(s.light_sampling));
  if (!s.path_lengths || s.path_lengths->alive[0] == 0) {
    if (state == SessionState::rendering) {
      ImGui::TextDisabled("counting the paths of the passes from now on...");
      return;
    }
    ImGui::TextWrapped("Paths are counted by length only while this chart is open; the render was %s before it "
                       "opened.", to_string(state));
    if (ImGui::Button("Restart and count")) a.restart = true;
    return;
  }
  const uint64_t counted = s.path_lengths->alive[0];
  const uint64_t passes = s.stats.passes - s.path_lengths_from.passes;
  ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
  if (s.path_lengths_from.paths == 0)
    ImGui::TextWrapped("over all %s paths (%llu spp)", format_count(double(counted)).c_str(),
                       (unsigned long long)passes);
  else
    ImGui::TextWrapped("over %s paths: the %llu spp since opened", format_count(double(counted)).c_str(),
                       (unsigned long long)passes);
  ImGui::PopStyleColor();
  draw_path_length_charts(*s.path_lengths, 110.0f);
}

}  // namespace

PanelActions draw_ui_panel(ViewParams& params, PanelState& state, const PanelInfo& info, float window_width,
                           float window_height) {
  PanelActions a;
  ImGui::SetNextWindowPos(ImVec2(window_width - kPanelWidth, 0.0f), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(kPanelWidth, window_height), ImGuiCond_Always);
  ImGui::Begin("pathview", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_NoSavedSettings);
  ImGui::PushItemWidth(-140.0f);

  ImGui::TextWrapped("%s%s", info.scene.c_str(), info.loading ? "  (loading...)" : "");
  ImGui::TextDisabled("%d x %d render, %.0f fps UI%s", params.settings.width, params.settings.height, info.ui_fps,
                      info.frame && info.frame->preview ? ", preview" : "");
  if (ImGui::Button("Screenshot (S)")) a.screenshot = true;
  ImGui::SameLine();
  if (ImGui::Button("Copy render cmd (C)")) a.copy_command = true;
  if (ImGui::Button("Frame (F)")) a.frame_scene = true;
  ImGui::SameLine();
  if (ImGui::Button("Reset camera (R)")) a.reset_camera = true;
  ImGui::SameLine();
  ImGui::TextDisabled("Tab: hide");
  // No file dialog: type a path (or drop a scene file onto the window).
  const bool enter = ImGui::InputTextWithHint("##open", "path/to/scene.obj or .gltf/.glb (or drop one here)", &state.open_path,
                                              ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::SameLine();
  if ((ImGui::Button("Open") || enter) && !state.open_path.empty()) a.open_path = state.open_path;
  if (ImGui::CollapsingHeader("Scenes", ImGuiTreeNodeFlags_DefaultOpen)) scene_list(info, state, a);

  const SessionFrame* f = info.frame;
  if (ImGui::CollapsingHeader("Stats", ImGuiTreeNodeFlags_DefaultOpen)) {
    if (!f || f->sides.empty()) ImGui::TextDisabled("no samples yet");
    else stats_table(*f);
  }

  // Closed by default: paths are counted by length only while it is open.
  ImGui::SetNextItemOpen(params.show_path_lengths, ImGuiCond_Always);
  params.show_path_lengths = ImGui::CollapsingHeader("Energy by path length");
  if (params.show_path_lengths) {
    if (!f || f->sides.empty()) ImGui::TextDisabled("no samples yet");
    else path_length_section(*f, info.state, a);
  }

  if (ImGui::CollapsingHeader("Convergence", ImGuiTreeNodeFlags_DefaultOpen)) {
    ImGui::TextDisabled("rel. error vs time, log-log (half buffers)");
    std::vector<PlotSeries> series;
    if (f) {
      if (f->sides.size() == 1) series.push_back({&f->sides[0].convergence, "error", IM_COL32(120, 230, 140, 255)});
      else {
        series.push_back({&f->sides[0].convergence, to_string(f->sides[0].light_sampling), kLeftColor});
        series.push_back({&f->sides[1].convergence, to_string(f->sides[1].light_sampling), kRightColor});
      }
    }
    if (series.empty()) ImGui::TextDisabled("no samples yet");
    else draw_convergence_plot(series, 150.0f);
  }

  if (ImGui::CollapsingHeader("Compare", ImGuiTreeNodeFlags_DefaultOpen)) compare_controls(params);

  if (ImGui::CollapsingHeader("Light transport", ImGuiTreeNodeFlags_DefaultOpen)) {
    RenderSettings edited = params.settings;
    // Both groups are drawn every frame, so both calls run before the test.
    const bool transport_edited = transport_settings(edited, params.compare);
    const bool environment_edited = environment_settings(edited, state);
    if (transport_edited || environment_edited) {
      if (auto err = validate(edited)) ImGui::TextColored(ImVec4(1, 0.4f, 0.3f, 1), "%s", err->c_str());
      else params.settings = edited;
    }
    if (params.settings.unlimited_bounces() && params.settings.rr_alpha < kMinUnlimitedRR)
      ImGui::TextColored(ImVec4(1, 0.4f, 0.3f, 1), "Unlimited bounces need RR >= %.2f", kMinUnlimitedRR);
  }

  if (ImGui::CollapsingHeader("Progress", ImGuiTreeNodeFlags_DefaultOpen)) progress_controls(params, a, info);

  if (ImGui::CollapsingHeader("Display", ImGuiTreeNodeFlags_DefaultOpen)) display_controls(params);

  if (ImGui::CollapsingHeader("Camera")) {
    slider_float(spec(SettingId::fov), "Field of view", params.camera.fov_y_deg, "%.1f deg");
    CameraSpec& c = params.camera;
    slider_float(spec(SettingId::aperture), "Aperture", c.aperture, "%.3g", ImGuiSliderFlags_Logarithmic);
    help_marker("The lens radius in scene units: 0 is a pinhole, everything sharp.");
    float focus = focus_distance_of(c);
    if (slider_float(spec(SettingId::focus_distance), "Focus distance", focus, "%.4g", ImGuiSliderFlags_Logarithmic))
      c.focus_distance = focus;
    help_marker("Along the view axis to the plane in focus; until set, the target's distance. Ctrl+click on the "
                "image focuses on the surface under the cursor.");
    ImGui::Text("eye    %.3g, %.3g, %.3g", params.camera.eye.x, params.camera.eye.y, params.camera.eye.z);
    ImGui::Text("target %.3g, %.3g, %.3g", params.camera.target.x, params.camera.target.y, params.camera.target.z);
    ImGui::TextDisabled("L-drag orbit, R-drag/wheel dolly, M-drag/Shift+L pan, Ctrl+click focus");
  }

  if (ImGui::CollapsingHeader("Log", ImGuiTreeNodeFlags_DefaultOpen) && info.log) {
    ImGui::BeginChild("log", ImVec2(0, 140.0f), true);
    for (const LogLine& l : *info.log) {
      if (l.error) ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1, 0.45f, 0.35f, 1));
      ImGui::TextWrapped("%s", l.text.c_str());
      if (l.error) ImGui::PopStyleColor();
    }
    if (ImGui::GetScrollY() >= ImGui::GetScrollMaxY() - 1.0f) ImGui::SetScrollHereY(1.0f);
    ImGui::EndChild();
  }
  ImGui::PopItemWidth();
  ImGui::End();
  return a;
}

}  // namespace pv
