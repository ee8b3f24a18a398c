// The estimator configurations the bench compares: named variations of the
// user's settings (NEE off/on, roulette probability, bounce limit).
#pragma once

#include "settings.h"

#include <optional>
#include <string>
#include <vector>

namespace pv::bench {

struct BenchConfig {
  std::string name;  // e.g. "nee-off"; aliases joined with " = " when settings coincide
  RenderSettings settings;
};

// Every name of the default --configs list, in order (--configs also takes
// the aliases nee-off = bsdf and nee-on = nee).
const std::vector<std::string>& config_names();
// The default --configs list: all of config_names().
std::string default_config_list();

// Resolves a comma-separated list of names against the base settings. Names
// whose settings coincide (e.g. nee-on and rr-0.25 with the defaults) are run
// once, under the joined name. Returns the error (naming the unknown config)
// in `error` and nothing on bad input.
std::optional<std::vector<BenchConfig>> resolve_configs(const std::string& list, const RenderSettings& base,
                                                        std::string& error);

// Bounce limit of the roulette-off configuration ("rr-0"), which needs one to
// terminate: deep enough that the missing energy is far below the noise.
inline constexpr int kNoRouletteBounces = 32;

}  // namespace pv::bench
