// The estimator configurations the bench compares: named variations of the
// user's settings. A name is a light-sampling mode (bsdf, nee, mis), a variant
// (rr-0.5, bounces-5, ...: roulette probability or bounce limit, in the base
// mode), or MODE:VARIANT (nee:rr-0.5), each optionally with @SAMPLER
// (mis@sobol); presets expand to lists of names.
#pragma once

#include "render/settings.h"

#include <optional>
#include <string>
#include <vector>

namespace pv::bench {

struct BenchConfig {
  std::string name;  // e.g. "nee:rr-0.5"; aliases joined with " = " when settings coincide
  RenderSettings settings;
};

// The names of the default --configs list, in order: the three modes, then
// every variant in the base mode.
const std::vector<std::string>& config_names();
// The default --configs list: all of config_names().
std::string default_config_list();
// The variants (the part after "MODE:"), in order.
const std::vector<std::string>& variant_names();
// What --help and error messages say about the accepted names and presets.
std::string config_help();

// Resolves a comma-separated list of names and presets against the base
// settings. Names whose settings coincide (e.g. mis and rr-0.25 with the
// defaults) are run once, under the joined name. Without emitters nee and mis
// have nothing to sample and run as bsdf (as the renderer would), so they
// merge with it. Returns the error (naming the bad config) in `error` and
// nothing on bad input.
std::optional<std::vector<BenchConfig>> resolve_configs(const std::string& list, const RenderSettings& base,
                                                        std::string& error, bool scene_has_lights = true);

// Bounce limit of the roulette-off variant ("rr-0"), which needs one to
// terminate: deep enough that the missing energy is far below the noise.
inline constexpr int kNoRouletteBounces = 32;

}  // namespace pv::bench
