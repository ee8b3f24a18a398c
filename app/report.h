// What a render did, for the one-line summary and --json (and the viewer's
// screenshot sidecar): settings, camera, work counters, rates, error estimate.
#pragma once

#include "film/error_estimate.h"
#include "render/renderer.h"
#include "render/stop_rule.h"
#include "render/setting_table.h"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace pv {

struct RenderReport {
  std::string scene;
  RenderSettings settings;
  CameraSpec camera;
  RenderStats stats;
  LightSampling light_sampling_active = LightSampling::mis;  // bsdf when the scene has no emitter
  PathLoop path_loop_active = PathLoop::batch;  // scalar for bdpt (Renderer::path_loop)
  bool robust_traversal = false;  // Embree's robust mode, as decided for this scene
  bool quads = false;             // whether Embree holds quads (EmbreeOptions::quads)
  BvhQuality bvh_quality = BvhQuality::high;
  ErrorEstimate error;  // from the half-buffers (estimate_error); unknown before 2 spp
  std::optional<StopCriteria> stop;      // `render`'s stop rule
  std::optional<StopReason> stopped_by;  // the rule that ended it
  std::optional<PathLengthStats> path_lengths;  // when the renderer counted them
  std::vector<std::string> outputs;
  std::vector<std::string> warnings;
};

RenderReport make_report(const Renderer& r, const std::string& scene, const std::vector<std::string>& outputs,
                         const std::vector<std::string>& warnings);

// The geometric fall-off share_k ~ c rho^k of the image's energy by path
// length: a least-squares line through log share over the lengths 1..31
// that carry light (length 0 is the emitters seen directly, off the trend),
// each weighted by the paths alive there (the log of a mean of n paths has
// variance ~ 1/n). Lengths 1..31 with no light are skipped; fewer than two
// points give no fit.
struct GeometricFit {
  double rho = 0.0;    // the ratio of successive terms
  double scale = 0.0;  // c
  int points = 0;
};
std::optional<GeometricFit> fit_geometric_falloff(const PathLengthStats& p);

// Each length's share of the summed luminance (0 when there is none).
std::vector<double> path_length_shares(const PathLengthStats& p);

nlohmann::json to_json(const PathLengthStats& p);
// One entry per setting row with a JSON name (setting_table.h), and the
// environment's kind and map.
nlohmann::json to_json(const RenderSettings& s);
// The settings to_json wrote; what the object lacks keeps its default.
// Throws nlohmann::json::exception on a value of the wrong type and
// std::runtime_error on an unknown name.
RenderSettings settings_from_json(const nlohmann::json& j);
nlohmann::json to_json(const CameraSpec& c);
nlohmann::json to_json(const RenderReport& r);
std::string summary_line(const RenderReport& r);

}  // namespace pv
