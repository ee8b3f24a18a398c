// The one settings struct: the command line fills it, the viewer edits a copy,
// the integrator takes it by const&. validate() is the single check.
#pragma once

#include "base/enum_names.h"
#include "base/math.h"

#include <cstdint>
#include <optional>
#include <string>

namespace pv {

enum class FilterType { box, tent, gaussian };
inline constexpr EnumName<FilterType> kFilterNames[] = {
    {FilterType::box, "box"}, {FilterType::tent, "tent"}, {FilterType::gaussian, "gaussian"}};
constexpr std::span<const EnumName<FilterType>> enum_names(FilterType) { return kFilterNames; }

// How a path finds light:
//   bsdf: only by BSDF-sampled rays that happen to hit an emitter (brute force);
//   nee:  a light sample (shadow ray) at every non-delta vertex, and emitters
//         hit by BSDF-sampled rays count only after a delta bounce;
//   mis:  both, weighted by the power heuristic (beta = 2; Veach 1997, ch. 9);
//   bdpt: bidirectional path tracing (core/integrator/bdpt.h): a camera and a
//         light subpath per sample, joined by every strategy with at least
//         two camera vertices, weighted by the power heuristic. It samples
//         emissive triangles only: with a map or the sky it renders as mis
//         (effective_light_sampling), and always through the scalar loop.
enum class LightSampling { bsdf, nee, mis, bdpt };
inline constexpr EnumName<LightSampling> kLightSamplingNames[] = {{LightSampling::bsdf, "bsdf"},
                                                                  {LightSampling::nee, "nee"},
                                                                  {LightSampling::mis, "mis"},
                                                                  {LightSampling::bdpt, "bdpt"}};
constexpr std::span<const EnumName<LightSampling>> enum_names(LightSampling) { return kLightSamplingNames; }
inline constexpr auto kAllLightSampling = enum_values<LightSampling>();

// Where a path's random numbers come from (core/sampling/sampler.h):
//   independent: PCG32 streams, one per pixel and sample;
//   sobol:       an Owen-scrambled Sobol sequence over each pixel's samples
//                (Burley 2020), a fixed dimension per decision and bounce.
enum class SamplerKind { independent, sobol };
inline constexpr EnumName<SamplerKind> kSamplerNames[] = {{SamplerKind::independent, "independent"},
                                                          {SamplerKind::sobol, "sobol"}};
constexpr std::span<const EnumName<SamplerKind>> enum_names(SamplerKind) { return kSamplerNames; }

// How the renderer steps a tile's paths (core/integrator/integrator.h):
//   scalar: one path at a time, a ray at a time;
//   batch:  all the tile's paths together, a bounce at a time, their rays
//           to Embree in packets (the default: faster on every bundled
//           scene). The same image, bit for bit.
enum class PathLoop { scalar, batch };
inline constexpr EnumName<PathLoop> kPathLoopNames[] = {{PathLoop::scalar, "scalar"}, {PathLoop::batch, "batch"}};
constexpr std::span<const EnumName<PathLoop>> enum_names(PathLoop) { return kPathLoopNames; }

// What rays that escape the scene see:
//   constant:  `environment` (black by default), found by BSDF sampling only;
//   map:       the latitude-longitude HDR image `env_map`, a light;
//   sky:       the analytic sun and sky, a light;
//   automatic: the sky when the scene has no emitter, else constant (what
//              the command line and the viewer start with).
enum class EnvironmentKind { constant, map, sky, automatic };
inline constexpr EnumName<EnvironmentKind> kEnvironmentNames[] = {{EnvironmentKind::constant, "constant"},
                                                                  {EnvironmentKind::map, "map"},
                                                                  {EnvironmentKind::sky, "sky"},
                                                                  {EnvironmentKind::automatic, "automatic"}};
constexpr std::span<const EnumName<EnvironmentKind>> enum_names(EnvironmentKind) { return kEnvironmentNames; }

struct RenderSettings {
  int width = 512;
  int height = 512;
  int spp = 64;               // samples (passes) per pixel for a finished render
  LightSampling light_sampling = LightSampling::mis;
  float rr_alpha = 0.25f;     // Russian-roulette termination probability, 0 = off
  int rr_start = 3;           // first bounce at which roulette is played
  int max_bounces = -1;       // 0 = emission only, 1 = direct only, -1 = unlimited (needs rr_alpha >= 0.01)
  // Only paths of min_bounces..max_bounces reflections contribute (the terms
  // T^K L_e .. T^N L_e of the Neumann series): an emitter or the environment
  // reached after k reflections, or a light sample taken at the vertex that
  // k - 1 reflections reached, is a path of length k. 0 = every path.
  int min_bounces = 0;
  FilterType filter = FilterType::box;
  SamplerKind sampler = SamplerKind::sobol;  // wins or ties at equal time on every bundled scene (docs/performance.md)
  PathLoop path_loop = PathLoop::batch;  // faster than scalar on every bundled scene (docs/performance.md)
  uint64_t seed = 0;
  int threads = 0;            // 0 = all hardware threads
  vec3 environment{0.0f};     // constant radiance seen by rays that miss (env_kind constant)
  EnvironmentKind env_kind = EnvironmentKind::constant;
  std::string env_map;        // lat-long .hdr / .exr / .pfm (env_kind map)
  float env_rotate = 0.0f;    // degrees about +y (map, sky)
  float env_scale = 1.0f;     // radiance multiplier (map, sky)
  float sun_elevation = 45.0f;  // degrees above the horizon, [0, 90] (sky)
  float sun_azimuth = 150.0f;   // degrees from -z towards +x (sky): behind a camera on +z, to its right
  float turbidity = 3.0f;       // haze, [2, 10] (sky)

  bool unlimited_bounces() const { return max_bounces < 0; }
  bool operator==(const RenderSettings&) const = default;
};

// Every bounce limit short of "unlimited" is at most this.
inline constexpr int kMaxBounceSetting = 1024;
inline constexpr int kMaxImageSide = 16384;
inline constexpr int kMaxThreadsSetting = 1024;
// A path never takes more bounces than this, even when unlimited. With the
// smallest allowed roulette probability (kMinUnlimitedRR) the chance of a path
// reaching it is below 1e-100, so the cap introduces no measurable bias; it
// only guarantees termination.
inline constexpr int kHardBounceCap = 1 << 16;
inline constexpr float kMinUnlimitedRR = 0.01f;

// Returns an error message naming the offending setting, or nothing if valid:
// every field in its row's range (render/setting_table.h), then what the
// rows cannot say alone (bounce limits in order, roulette for unlimited
// paths, the environment).
std::optional<std::string> validate(const RenderSettings& s);

}  // namespace pv
