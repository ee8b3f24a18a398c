// What a render did, for the one-line summary and --json (and the viewer's
// screenshot sidecar): settings, camera, work counters, rates, error estimate.
#pragma once

#include "renderer.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace pv {

struct RenderReport {
  std::string scene;
  RenderSettings settings;
  CameraSpec camera;
  RenderStats stats;
  LightSampling light_sampling_active = LightSampling::mis;  // bsdf when the scene has no emitter
  double estimated_relative_error = -1.0;  // from the half-buffers; < 0 if unknown
  std::vector<std::string> outputs;
  std::vector<std::string> warnings;
};

RenderReport make_report(const Renderer& r, const std::string& scene, const std::vector<std::string>& outputs,
                         const std::vector<std::string>& warnings);

nlohmann::json to_json(const RenderSettings& s);
nlohmann::json to_json(const CameraSpec& c);
nlohmann::json to_json(const RenderReport& r);
std::string summary_line(const RenderReport& r);

}  // namespace pv
