#include "configs.h"

#include <sstream>

namespace pv::bench {
namespace {

// A configuration as data: what it changes in the base settings.
struct ConfigSpec {
  const char* name;
  std::optional<LightSampling> light_sampling;  // unset: the base's
  std::optional<float> rr_alpha;  // unset: the base's (or 0.25 if the base has none and bounces are unlimited)
  std::optional<int> max_bounces;
  bool listed = true;  // in the default list (false: an alias kept for old command lines)
};

const std::vector<ConfigSpec>& table() {
  static const std::vector<ConfigSpec> t = {
      {"bsdf", LightSampling::bsdf, {}, {}},
      {"nee", LightSampling::nee, {}, {}},
      {"mis", LightSampling::mis, {}, {}},
      {"rr-0", {}, 0.0f, kNoRouletteBounces},
      {"rr-0.25", {}, 0.25f, -1},
      {"rr-0.5", {}, 0.5f, -1},
      {"rr-0.75", {}, 0.75f, -1},
      {"bounces-2", {}, {}, 2},
      {"bounces-5", {}, {}, 5},
      {"bounces-inf", {}, {}, -1},
      {"nee-off", LightSampling::bsdf, {}, {}, false},
      {"nee-on", LightSampling::nee, {}, {}, false},
  };
  return t;
}

RenderSettings apply(const ConfigSpec& c, RenderSettings s) {
  if (c.light_sampling) s.light_sampling = *c.light_sampling;
  if (c.max_bounces) s.max_bounces = *c.max_bounces;
  if (c.rr_alpha) s.rr_alpha = *c.rr_alpha;
  else if (s.unlimited_bounces() && s.rr_alpha < kMinUnlimitedRR) s.rr_alpha = 0.25f;
  return s;
}

bool same_estimator(const RenderSettings& a, const RenderSettings& b) {
  return a.light_sampling == b.light_sampling && a.rr_alpha == b.rr_alpha && a.rr_start == b.rr_start && a.max_bounces == b.max_bounces;
}

}  // namespace

const std::vector<std::string>& config_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const ConfigSpec& c : table())
      if (c.listed) n.push_back(c.name);
    return n;
  }();
  return names;
}

std::string default_config_list() {
  std::string list;
  for (const std::string& n : config_names()) list += (list.empty() ? "" : ",") + n;
  return list;
}

std::optional<std::vector<BenchConfig>> resolve_configs(const std::string& list, const RenderSettings& base,
                                                        std::string& error) {
  std::vector<BenchConfig> out;
  std::istringstream in(list);
  std::string name;
  while (std::getline(in, name, ',')) {
    if (name.empty()) continue;
    const ConfigSpec* spec = nullptr;
    for (const ConfigSpec& c : table())
      if (name == c.name) spec = &c;
    if (!spec) {
      error = "unknown config '" + name + "' (known: " + default_config_list() + ")";
      return std::nullopt;
    }
    const RenderSettings s = apply(*spec, base);
    if (auto why = validate(s)) {
      error = "config '" + name + "': " + *why;
      return std::nullopt;
    }
    bool merged = false;
    for (BenchConfig& c : out) {
      if (same_estimator(c.settings, s)) {
        c.name += " = " + name;
        merged = true;
        break;
      }
    }
    if (!merged) out.push_back({name, s});
  }
  if (out.empty()) {
    error = "--configs lists no configuration";
    return std::nullopt;
  }
  return out;
}

}  // namespace pv::bench
