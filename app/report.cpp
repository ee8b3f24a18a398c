#include "report.h"

#include "progress.h"

#include "load/camera_json.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <type_traits>

namespace pv {

RenderReport make_report(const Renderer& r, const std::string& scene, const std::vector<std::string>& outputs,
                         const std::vector<std::string>& warnings) {
  RenderReport rep;
  rep.scene = scene;
  rep.settings = r.settings();
  rep.camera = r.camera();
  rep.stats = r.stats();
  rep.light_sampling_active = r.light_sampling();
  rep.path_loop_active = r.path_loop();
  rep.robust_traversal = r.scene().embree->robust();
  rep.quads = r.scene().embree->quads();
  rep.bvh_quality = r.scene().embree->quality();
  rep.error = estimate_error(r.film());
  if (r.collects_path_length_stats()) rep.path_lengths = r.path_length_stats();
  rep.outputs = outputs;
  rep.warnings = warnings;
  return rep;
}

std::vector<double> path_length_shares(const PathLengthStats& p) {
  double total = 0.0;
  for (const double l : p.luminance) total += l;
  std::vector<double> share(p.luminance.size(), 0.0);
  if (total > 0.0)
    for (size_t k = 0; k < share.size(); ++k) share[k] = p.luminance[k] / total;
  return share;
}

std::optional<GeometricFit> fit_geometric_falloff(const PathLengthStats& p) {
  const std::vector<double> share = path_length_shares(p);
  double sw = 0.0, sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
  int points = 0;
  for (int k = 1; k < kPathLengthBins - 1; ++k) {
    if (!(share[size_t(k)] > 0.0)) continue;
    const double w = double(p.alive[size_t(k)]), y = std::log(share[size_t(k)]);
    sw += w;
    sx += w * k;
    sy += w * y;
    sxx += w * k * k;
    sxy += w * k * y;
    ++points;
  }
  const double det = sw * sxx - sx * sx;
  if (points < 2 || !(det > 0.0)) return std::nullopt;
  const double slope = (sw * sxy - sx * sy) / det, intercept = (sy - slope * sx) / sw;
  return GeometricFit{std::exp(slope), std::exp(intercept), points};
}

nlohmann::json to_json(const PathLengthStats& p) {
  const std::vector<double> share = path_length_shares(p);
  nlohmann::json lengths = nlohmann::json::array();
  for (size_t k = 0; k < size_t(kPathLengthBins); ++k)
    lengths.push_back({{"length", int(k)},
                       {"longer", k + 1 == size_t(kPathLengthBins)},
                       {"luminance", p.luminance[k]},
                       {"share", share[k]},
                       {"alive", p.alive[k]},
                       {"escaped", p.escaped[k]},
                       {"absorbed", p.absorbed[k]},
                       {"capped", p.capped[k]},
                       {"roulette", p.roulette[k]}});
  nlohmann::json j = {{"lengths", lengths}};
  if (const auto fit = fit_geometric_falloff(p)) j["fit"] = {{"rho", fit->rho}, {"scale", fit->scale}, {"points", fit->points}};
  else j["fit"] = nullptr;
  return j;
}

namespace {

// The environment's row holds the constant radiance; its kind and map file
// go beside it.
constexpr const char* kEnvKindJson = "env_kind";
constexpr const char* kEnvMapJson = "env_map";

bool in_settings_json(const SettingRow& row) {
  return !row.spec.json.empty() && !std::holds_alternative<std::monostate>(row.field);
}

nlohmann::json json_value(const SettingValue& value) {
  return std::visit(
      [](const auto& v) -> nlohmann::json {
        if constexpr (std::is_same_v<std::decay_t<decltype(v)>, vec3>) return {v.x, v.y, v.z};
        else return v;
      },
      value);
}

}  // namespace

nlohmann::json to_json(const RenderSettings& s) {
  nlohmann::json j = nlohmann::json::object();
  for (const SettingRow& row : setting_rows())
    if (in_settings_json(row)) j[row.spec.json] = json_value(get_setting(row, s));
  j[setting_row(SettingId::env).spec.json] = json_value(s.environment);
  j[kEnvKindJson] = to_string(s.env_kind);
  j[kEnvMapJson] = s.env_map;
  return j;
}

RenderSettings settings_from_json(const nlohmann::json& j) {
  RenderSettings s;
  for (const SettingRow& row : setting_rows()) {
    if (!in_settings_json(row) || !j.contains(row.spec.json)) continue;
    const nlohmann::json& v = j.at(row.spec.json);
    if (std::holds_alternative<ChoiceField>(row.field)) {
      const SettingSpec& spec = row.spec;
      const std::string name = v.get<std::string>();
      if (std::find(spec.names.begin(), spec.names.end(), name) == spec.names.end())
        throw std::runtime_error("settings: " + spec.json + " '" + name + "' is not one of " + join_names(spec.names));
      set_setting(row, s, name);
    } else if (std::holds_alternative<int RenderSettings::*>(row.field)) {
      set_setting(row, s, v.get<int>());
    } else if (std::holds_alternative<float RenderSettings::*>(row.field)) {
      set_setting(row, s, v.get<float>());
    } else {
      set_setting(row, s, v.get<uint64_t>());
    }
  }
  if (const std::string env = setting_row(SettingId::env).spec.json; j.contains(env)) {
    const nlohmann::json& e = j.at(env);
    s.environment = vec3(e.at(0).get<float>(), e.at(1).get<float>(), e.at(2).get<float>());
  }
  if (j.contains(kEnvKindJson)) {
    const std::string kind = j.at(kEnvKindJson).get<std::string>();
    const auto k = parse_enum<EnvironmentKind>(kind);
    if (!k) throw std::runtime_error(std::string("settings: ") + kEnvKindJson + " '" + kind + "' is unknown");
    s.env_kind = *k;
  }
  if (j.contains(kEnvMapJson)) s.env_map = j.at(kEnvMapJson).get<std::string>();
  return s;
}

nlohmann::json to_json(const CameraSpec& c) { return camera_to_json(c); }

namespace {
double per_second(uint64_t n, double s) { return s > 0.0 ? double(n) / s : 0.0; }
}  // namespace

nlohmann::json to_json(const RenderReport& r) {
  const RenderStats& st = r.stats;
  const uint64_t rays = st.extension_rays + st.shadow_rays;
  nlohmann::json j = {{"scene", r.scene},
                      {"outputs", r.outputs},
                      {"settings", to_json(r.settings)},
                      {"camera", to_json(r.camera)},
                      {"light_sampling_active", to_string(r.light_sampling_active)},
                      {"path_loop_active", to_string(r.path_loop_active)},
                      {"robust_traversal", r.robust_traversal},
                      {"quads", r.quads},
                      {"bvh_quality", to_string(r.bvh_quality)},
                      {"spp", st.passes},
                      {"seconds", st.seconds},
                      {"paths", st.paths},
                      {"extension_rays", st.extension_rays},
                      {"shadow_rays", st.shadow_rays},
                      {"paths_per_second", per_second(st.paths, st.seconds)},
                      {"rays_per_second", per_second(rays, st.seconds)},
                      {"nonfinite_samples", st.nonfinite},
                      {"warnings", r.warnings}};
  j["relative_error"] = r.error.known() ? nlohmann::json(r.error.relative_error) : nlohmann::json(nullptr);
  j["relmse"] = r.error.known() ? nlohmann::json(r.error.relmse) : nlohmann::json(nullptr);
  if (r.stop) {
    auto goal = [](double v) { return v > 0.0 ? nlohmann::json(v) : nlohmann::json(nullptr); };
    j["stop"] = {{"max_spp", r.stop->max_spp}, {"target_error", goal(r.stop->target_error)}, {"time", goal(r.stop->seconds)}};
  }
  if (r.stopped_by) j["stopped_by"] = to_string(*r.stopped_by);
  if (r.path_lengths) j["path_lengths"] = to_json(*r.path_lengths);
  return j;
}

std::string summary_line(const RenderReport& r) {
  const RenderStats& st = r.stats;
  const uint64_t rays = st.extension_rays + st.shadow_rays;
  char err[96] = "n/a";
  if (r.error.known()) std::snprintf(err, sizeof err, "%.3g%%", 100.0 * r.error.relative_error);
  if (r.stopped_by && *r.stopped_by != StopReason::spp)
    std::snprintf(err + std::strlen(err), sizeof err - std::strlen(err), " (stopped by %s)",
                  *r.stopped_by == StopReason::time ? "time" : "target error");
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "rendered %dx%d, %llu spp in %s: %.3g Mpaths/s, %.3g Mrays/s (%.3g M extension + %.3g M shadow "
                "rays), rel. error %s, %llu non-finite samples, %zu warnings",
                r.settings.width, r.settings.height, (unsigned long long)st.passes, format_duration(st.seconds).c_str(),
                per_second(st.paths, st.seconds) * 1e-6, per_second(rays, st.seconds) * 1e-6,
                double(st.extension_rays) * 1e-6, double(st.shadow_rays) * 1e-6, err,
                (unsigned long long)st.nonfinite, r.warnings.size());
  return buf;
}

}  // namespace pv
