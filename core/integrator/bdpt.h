// Bidirectional path tracing (Veach 1997, ch. 10; the structure of pbrt-v3's
// bdpt.cpp): per sample one camera subpath and one light subpath, joined by
// every strategy (s, t) with t >= 2 camera vertices (the camera counts as one):
//   s = 0:  the camera subpath hits an emitter;
//   s = 1:  a fresh light sample at a camera vertex (next-event estimation);
//   s >= 2: light vertex s - 1 joined to camera vertex t - 1 by a shadow ray.
// Light tracing (t = 1, splatting to the film) is not sampled, so the power
// heuristic runs over the strategies with t >= 2 only: their weights sum to
// one for every path, which keeps the estimator unbiased.
//
// A path of s light and t camera vertices has s + t - 2 reflections, the
// path tracer's path length, so min_bounces and max_bounces keep their
// meaning; the camera subpath plays Russian roulette as the path tracer's
// path does, and the light subpath by the same rule on its own reflections.
// Light subpaths start on emissive triangles only (an environment light is
// left to mis, effective_light_sampling). Internal to core/ but for tests.
#pragma once

#include "integrator/integrator.h"

#include <functional>
#include <optional>
#include <vector>

namespace pv {

// The densities of one full path x_0 (on an emitter) .. x_{n-1} (the
// camera), per unit area at each vertex: from_light[i] is the density with
// which a light subpath reaches x_i (x_0: the light point's), from_camera[i]
// the density with which a camera subpath reaches it. A vertex that
// scattered by a delta lobe is `delta`, and the densities through it are 0
// (pbrt's convention): no strategy can join a path there. The camera
// subpath's first two vertices are common to every strategy counted, so
// their densities are not read.
struct BdptPathDensities {
  std::vector<float> from_light, from_camera;
  std::vector<char> delta;
  int size() const { return int(from_light.size()); }
  float light(int i) const { return from_light[size_t(i)]; }
  float camera(int i) const { return from_camera[size_t(i)]; }
  bool is_delta(int i) const { return delta[size_t(i)] != 0; }
};

// The power-heuristic weight of strategy s (s light vertices, t = n - s) for
// a path of n vertices, by pbrt's ratio walk: the other strategies' path
// densities relative to this one's, vertex by vertex outwards from the
// join. Strategies with t < 2 are not counted, nor strategies that would
// join at a delta vertex. A 0 density (through a delta vertex) reads as 1
// in the ratios, so that the walk goes on past it (pbrt's remap0).
// Path: size(), light(i), camera(i), is_delta(i).
template <class Path>
float bdpt_mis_weight(const Path& path, int s) {
  const int n = path.size();
  const auto remap0 = [](float f) { return f != 0.0f ? double(f) : 1.0; };
  double sum = 1.0, r = 1.0;
  // Vertex i moves to the light subpath: strategy i + 1 joins x_i and x_{i+1}.
  for (int i = s; i <= n - 3; ++i) {
    r *= remap0(path.light(i)) / remap0(path.camera(i));
    if (!path.is_delta(i) && !path.is_delta(i + 1)) sum += r * r;
  }
  // Vertex i moves to the camera subpath: strategy i joins x_{i-1} and x_i
  // (strategy 0: the camera subpath reaches the emitter x_0 itself).
  r = 1.0;
  for (int i = s - 1; i >= 0; --i) {
    r *= remap0(path.camera(i)) / remap0(path.light(i));
    if (!path.is_delta(i) && (i == 0 || !path.is_delta(i - 1))) sum += r * r;
  }
  return float(1.0 / sum);
}

// What tests ask of the estimator: every strategy's path densities as it
// weighs them (on_strategy, with the strategy's s), and a deliberately wrong
// estimator, the weights of strategy s = scaled_strategy multiplied by
// weight_scale (the negative control of the agreement tests).
struct BdptHooks {
  std::function<void(const BdptPathDensities& path, int s)> on_strategy;
  int scaled_strategy = -1;
  float weight_scale = 1.0f;
};

// One sample: the camera ray `ray` (unit direction) and its closest hit, as
// trace_path takes them; the random numbers from `sampler` (sample_layout:
// the camera subpath takes the path tracer's dimensions, the light subpath
// its own). ctx.light_sampling is bdpt and ctx.environment null. With
// instruments, the rays are recorded, the camera subpath's events counted
// by length and each strategy's contribution by its path's length.
template <class Sampler>
PathSample trace_bdpt(const IntegratorContext& ctx, const Ray& ray, std::optional<RayHit> hit, Sampler& sampler,
                      const PathInstruments& instruments = {}, const BdptHooks* hooks = nullptr);

}  // namespace pv
