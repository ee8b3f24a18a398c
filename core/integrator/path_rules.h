// The rules of a path, each written once as a scalar function of one path:
// which contributions count, what a light sample without light adds, the
// light sample's choice between the environment and the emitters, the order
// of a vertex's random numbers, Russian roulette, and which rays are traced.
// The scalar loop and the batch loops call them (path_vertex.h); the batch
// loop's lane passes (path_lanes_body.inc) mirror them, each mirror marked
// with the function's name and held to it bit for bit by
// tests/test_batch_loop.cpp. Internal to core/.
#pragma once

#include "integrator/integrator.h"

#include <algorithm>
#include <optional>

namespace pv::path {

// The settings the path loop reads at every bounce, read once.
struct PathLimits {
  LightSampling mode;
  int max_bounces, min_bounces;
  float rr_alpha;
  int rr_start;
  // Whether a ray that leaves a vertex by a non-delta BSDF sample for the
  // bounce cap can add nothing: with light sampling alone (nee), the emitter
  // it may hit is the light sample's to count, and so is the environment it
  // may escape to, unless that is a constant one of some colour (not light
  // sampled, always added). Such a ray is not traced (traces_next_ray).
  bool last_ray_adds_nothing;
  explicit PathLimits(const IntegratorContext& ctx)
      : mode(ctx.light_sampling),
        max_bounces(ctx.settings.unlimited_bounces() ? kHardBounceCap : ctx.settings.max_bounces),
        min_bounces(ctx.settings.min_bounces), rr_alpha(ctx.settings.rr_alpha), rr_start(ctx.settings.rr_start),
        last_ray_adds_nothing(mode == LightSampling::nee &&
                              (ctx.environment != nullptr || ctx.settings.environment == vec3(0.0f))) {}
};

// A path's state between bounces.
struct PathState {
  vec3 beta{1.0f};         // path throughput: product of f cos / pdf, and roulette weights
  float prev_pdf = 0.0f;   // solid-angle pdf of the BSDF sample that made the current ray
  bool prev_delta = true;  // the current ray came from the camera or a delta lobe
};

// Contributions of path length k (k reflections) count when k >=
// min_bounces (k <= max_bounces holds by the loop's end). The bsdf, nee and
// mis estimators of one length are weighted against each other, so a length
// range keeps them unbiased: the light sample at the vertex reached after k
// reflections and the emitter its BSDF sample hits are both paths of length
// k + 1.
[[gnu::always_inline]] inline bool length_counts(const PathLimits& lim, int k) { return k >= lim.min_bounces; }

// Emitters are one-sided: a hit seen from wo at cosine cos_o to the
// geometric normal receives emission when it is seen from the front.
// (hit_lanes mirrors it.)
[[gnu::always_inline]] inline bool emits_towards(const Material& m, float cos_o) {
  return cos_o > 0.0f && m.emissive();
}

// Emission that a BSDF-sampled ray finds (an emitter's front, or an
// environment that is light-sampled), emitted(), as the path adds it, or
// nothing. Light sampling at the previous vertex could have found the same
// point unless that vertex was a delta bounce (or the camera): then, and
// without light sampling, it counts whole; with nee not at all (the light
// sample counted it); with mis it is weighted by the power heuristic
// against the light sample's density of the same direction, pdf_light().
template <class Emitted, class PdfLight>
[[gnu::always_inline]] inline std::optional<vec3> found_emission(LightSampling mode, const PathState& st,
                                                                 Emitted&& emitted, PdfLight&& pdf_light) {
  if (st.prev_delta || mode == LightSampling::bsdf) return st.beta * emitted();
  if (mode == LightSampling::mis) return st.beta * emitted() * power_heuristic(st.prev_pdf, pdf_light());
  return std::nullopt;
}

// What a light sample adds when it brings no light (no shadow ray: no lobe
// reaches the light, or the sample has no density; or its shadow ray is
// blocked): beta * 0, so that a throughput that is not finite still makes
// the sample non-finite, to be counted and kept out of the film. For a
// finite beta it is +0, which leaves the estimate's bits as they are (the
// estimate starts at +0 and gains no negative terms), so a batch loop adds
// it only where zero_light_sample_matters (leave_lanes mirrors that).
[[gnu::always_inline]] inline vec3 zero_light_sample(const vec3& beta) { return beta * vec3(0.0f); }
[[gnu::always_inline]] inline bool zero_light_sample_matters(const vec3& beta) { return !is_finite(beta); }

// The light sample's source: the environment (a map or the sky) with
// probability ctx.p_environment (by power: environment_selection_probability),
// else the emitters, the leftover of u_select choosing within the source
// chosen. A light sample's density, and the one MIS weighs a found emitter
// or environment against, is the source's own times the chance of choosing
// it (environment_light_pdf, emitter_light_pdf).
struct LightSource {
  bool environment;
  float u;  // u_select, rescaled to [0, 1) within the source
};
[[gnu::always_inline]] inline LightSource choose_light_source(const IntegratorContext& ctx, float u_select) {
  if (!ctx.environment) return {false, u_select};
  const float p_env = ctx.p_environment;
  if (u_select < p_env) return {true, u_select / p_env};
  return {false, std::min((u_select - p_env) / (1.0f - p_env), 0x1.fffffep-1f)};
}
[[gnu::always_inline]] inline float emitter_choice_probability(const IntegratorContext& ctx) {
  return 1.0f - ctx.p_environment;
}
[[gnu::always_inline]] inline float environment_light_pdf(const IntegratorContext& ctx, float pdf) {
  return ctx.p_environment * pdf;
}
[[gnu::always_inline]] inline float emitter_light_pdf(const IntegratorContext& ctx, float pdf) {
  return emitter_choice_probability(ctx) * pdf;
}

// A vertex's random numbers, in the one order they are drawn (the
// independent sampler's numbers depend on it; the Sobol sampler's on their
// dimensions alone): the light sample's choice and point (with light
// sampling, at a vertex with a non-delta lobe), then the lobe's (where the
// vertex chooses among lobes) and the direction's. The light sample's are
// drawn whether or not it is taken (length_counts), so that the path's
// later vertices do not depend on min_bounces. (number_lanes mirrors it
// for the Lambert vertex and the Sobol sampler.)
struct VertexNumbers {
  float u_select = 0.0f;
  vec2 u_point{0.0f};
  float u_lobe = 0.0f;
  vec2 u_direction{0.0f};
};
template <class Sampler>
[[gnu::always_inline]] inline VertexNumbers draw_vertex_numbers(Sampler& sampler, bool light, bool chooses_lobe,
                                                                int bounce) {
  VertexNumbers u;
  if (light) {
    u.u_select = sampler.get_1d(sample_layout::light_choice(bounce));
    u.u_point = sampler.get_2d(sample_layout::light_point(bounce));
  }
  if (chooses_lobe) u.u_lobe = sampler.get_1d(sample_layout::bsdf_lobe(bounce));
  u.u_direction = sampler.get_2d(sample_layout::bsdf_direction(bounce));
  return u;
}

// Russian roulette, played after the first rr_start bounces when rr_alpha
// > 0: the path stops with probability alpha (its number below alpha), and
// the survivors' throughput is divided by 1 - alpha, so the estimate stays
// unbiased. (leave_lanes mirrors roulette_survives and roulette_beta.)
[[gnu::always_inline]] inline bool roulette_plays(const PathLimits& lim, int bounce) {
  return lim.rr_alpha > 0.0f && bounce >= lim.rr_start;
}
[[gnu::always_inline]] inline bool roulette_survives(float u, float alpha) { return !(u < alpha); }
[[gnu::always_inline]] inline vec3 roulette_beta(const vec3& beta, float alpha) { return beta / (1.0f - alpha); }

// Whether the ray that leaves a vertex after `bounce` reflections by a BSDF
// sample is traced: not the ray to the bounce cap that can add nothing
// (PathLimits::last_ray_adds_nothing), unless it leaves by a delta lobe.
[[gnu::always_inline]] inline bool traces_next_ray(const PathLimits& lim, bool delta, int bounce) {
  return !(lim.last_ray_adds_nothing && !delta && bounce + 1 >= lim.max_bounces);
}

}  // namespace pv::path
