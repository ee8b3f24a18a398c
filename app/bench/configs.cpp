#include "configs.h"

#include <algorithm>
#include <sstream>

namespace pv::bench {
namespace {

// A variant as data: what it changes in the base settings besides the mode.
struct Variant {
  const char* name;
  std::optional<float> rr_alpha;  // unset: the base's (or 0.25 if the base has none and bounces are unlimited)
  std::optional<int> max_bounces;
};

const std::vector<Variant>& variants() {
  static const std::vector<Variant> v = {
      {"rr-0", 0.0f, kNoRouletteBounces}, {"rr-0.25", 0.25f, -1}, {"rr-0.5", 0.5f, -1}, {"rr-0.75", 0.75f, -1},
      {"bounces-2", {}, 2},               {"bounces-5", {}, 5},   {"bounces-inf", {}, -1},
  };
  return v;
}

// Names kept for old command lines: nee-off = bsdf, nee-on = nee.
struct Alias {
  const char* name;
  LightSampling mode;
};
constexpr Alias kAliases[] = {{"nee-off", LightSampling::bsdf}, {"nee-on", LightSampling::nee}};

// The presets compare the path tracer's three modes; bdpt is named on its
// own (its scalar loop would set the throughput rows apart).
std::vector<std::string> mode_names() { return {"bsdf", "nee", "mis"}; }

// Presets: a name that stands for a list.
std::optional<std::vector<std::string>> expand_preset(const std::string& name) {
  if (name == "default") return config_names();
  if (name == "modes") return mode_names();
  if (name == "samplers") {
    // Each mode with each sampler.
    std::vector<std::string> n;
    for (const std::string& m : mode_names())
      for (const std::string& k : enum_name_list<SamplerKind>()) n.push_back(m + "@" + k);
    return n;
  }
  if (name == "all-modes") {
    // Each variant in all three modes side by side, after the plain modes.
    std::vector<std::string> n = mode_names();
    for (const std::string& v : variant_names())
      for (const std::string& m : mode_names()) n.push_back(m + ":" + v);
    return n;
  }
  return std::nullopt;
}

const Variant* find_variant(const std::string& name) {
  for (const Variant& v : variants())
    if (name == v.name) return &v;
  return nullptr;
}

std::optional<LightSampling> find_mode(const std::string& name, bool allow_alias) {
  if (auto l = parse_enum<LightSampling>(name)) return l;
  if (allow_alias)
    for (const Alias& a : kAliases)
      if (name == a.name) return a.mode;
  return std::nullopt;
}

// One name, parsed: a mode and/or a variant (either may be absent, not
// both), and a sampler.
struct Parsed {
  std::optional<LightSampling> mode;  // unset: the base's
  const Variant* variant = nullptr;   // null: none
  std::optional<SamplerKind> sampler;  // unset: the base's
};

std::optional<Parsed> parse_estimator(const std::string& name, std::string& error);

// NAME@SAMPLER: the estimator NAME with that sampler.
std::optional<Parsed> parse_name(const std::string& name, std::string& error) {
  const auto at = name.find('@');
  if (at == std::string::npos) return parse_estimator(name, error);
  const auto sampler = parse_enum<SamplerKind>(name.substr(at + 1));
  if (!sampler) {
    error = "unknown config '" + name + "': '" + name.substr(at + 1) + "' is not a sampler (" +
            join_names(enum_name_list<SamplerKind>(), ", ") + ")";
    return std::nullopt;
  }
  auto p = parse_estimator(name.substr(0, at), error);
  if (p) p->sampler = sampler;
  return p;
}

std::optional<Parsed> parse_estimator(const std::string& name, std::string& error) {
  const auto colon = name.find(':');
  if (colon == std::string::npos) {
    if (auto m = find_mode(name, /*allow_alias=*/true)) return Parsed{m, nullptr, std::nullopt};
    if (const Variant* v = find_variant(name)) return Parsed{std::nullopt, v, std::nullopt};
    error = "unknown config '" + name + "' (expected " + config_help() + ")";
    return std::nullopt;
  }
  const std::string mode = name.substr(0, colon), variant = name.substr(colon + 1);
  const auto m = find_mode(mode, /*allow_alias=*/false);
  if (!m) {
    error = "unknown config '" + name + "': '" + mode + "' is not a light-sampling mode (modes: " +
            join_names(mode_names(), ",") + ")";
    return std::nullopt;
  }
  const Variant* v = find_variant(variant);
  if (!v) {
    error = "unknown config '" + name + "': '" + variant + "' is not a variant (variants: " + join_names(variant_names(), ",") +
            ")";
    return std::nullopt;
  }
  return Parsed{m, v, std::nullopt};
}

RenderSettings apply(const Parsed& p, RenderSettings s, bool scene_has_lights) {
  if (p.mode) s.light_sampling = *p.mode;
  if (p.sampler) s.sampler = *p.sampler;
  // Without emitters or an environment light there is nothing to sample: the renderer runs bsdf
  // (effective_light_sampling).
  if (!scene_has_lights) s.light_sampling = LightSampling::bsdf;
  if (p.variant && p.variant->max_bounces) s.max_bounces = *p.variant->max_bounces;
  if (p.variant && p.variant->rr_alpha) s.rr_alpha = *p.variant->rr_alpha;
  else if (s.unlimited_bounces() && s.rr_alpha < kMinUnlimitedRR) s.rr_alpha = 0.25f;
  return s;
}

bool same_estimator(const RenderSettings& a, const RenderSettings& b) {
  return a.light_sampling == b.light_sampling && a.rr_alpha == b.rr_alpha && a.rr_start == b.rr_start &&
         a.max_bounces == b.max_bounces && a.sampler == b.sampler;
}

}  // namespace

const std::vector<std::string>& config_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = mode_names();
    for (const std::string& v : variant_names()) n.push_back(v);
    return n;
  }();
  return names;
}

std::string default_config_list() { return join_names(config_names(), ","); }

const std::vector<std::string>& variant_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Variant& v : variants()) n.push_back(v.name);
    return n;
  }();
  return names;
}

std::string config_help() {
  // Run counts with the default settings, so the help cannot go stale.
  auto runs = [](const char* preset) {
    std::string error;
    const auto c = resolve_configs(preset, RenderSettings{}, error);
    return std::to_string(c ? c->size() : 0) + " runs";
  };
  return "a mode (" + join_names(mode_names(), ",") + "), a variant in the base mode (" + join_names(variant_names(), ",") +
         "), MODE:VARIANT (e.g. nee:rr-0.5), any of these with @" + join_names(enum_name_list<SamplerKind>(), " or @") +
         " (the sampler, e.g. mis@sobol), or a preset: default (" + runs("default") + " with the default settings), modes (" +
         runs("modes") + "), all-modes (every variant in every mode, " + runs("all-modes") +
         "), samplers (every mode with each sampler, " + runs("samplers") + ")";
}

std::optional<std::vector<BenchConfig>> resolve_configs(const std::string& list, const RenderSettings& base,
                                                        std::string& error, bool scene_has_lights) {
  std::vector<std::string> names;
  std::istringstream in(list);
  for (std::string name; std::getline(in, name, ',');) {
    if (name.empty()) continue;
    if (auto preset = expand_preset(name)) names.insert(names.end(), preset->begin(), preset->end());
    else names.push_back(name);
  }

  // Each distinct estimator with the names that ask for it.
  std::vector<std::pair<std::vector<std::string>, RenderSettings>> groups;
  for (const std::string& name : names) {
    const auto parsed = parse_name(name, error);
    if (!parsed) return std::nullopt;
    const RenderSettings s = apply(*parsed, base, scene_has_lights);
    if (auto why = validate(s)) {
      error = "config '" + name + "': " + *why;
      return std::nullopt;
    }
    auto group = std::find_if(groups.begin(), groups.end(), [&](const auto& g) { return same_estimator(g.second, s); });
    if (group == groups.end()) groups.push_back({{name}, s});
    else if (std::find(group->first.begin(), group->first.end(), name) == group->first.end())
      group->first.push_back(name);  // a name listed twice (e.g. by two presets) appears once
  }

  std::vector<BenchConfig> out;
  for (const auto& [group_names, s] : groups) {
    out.push_back({join_names(group_names, " = "), s});
  }
  if (out.empty()) {
    error = "--configs lists no configuration";
    return std::nullopt;
  }
  return out;
}

}  // namespace pv::bench
