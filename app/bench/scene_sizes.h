// Cost against scene size: the scene with a finely tessellated sphere added,
// from 1e3 to 1e7 triangles; generation, Embree build, memory and paths/s.
#pragma once

#include "renderer.h"

#include <string>
#include <vector>

namespace pv::bench {

// The scene plus one UV sphere of about `triangles` triangles, centred in the
// scene's bounds (a quarter of its smallest extent in radius), grey diffuse.
Scene make_sphere_scene(const Scene& base, uint64_t triangles);

// Parses "1e3,1e4,..." (integers or powers of ten); empty on bad input.
std::vector<uint64_t> parse_sizes(const std::string& list);

struct SceneSizeRequest {
  std::vector<uint64_t> triangles;
  RenderSettings settings;  // estimator, resolution, threads
  CameraSpec camera;
  int rounds = 3;
};

struct SceneSizeRow {
  uint64_t triangles = 0;      // total, including the base scene
  double generate_seconds = 0.0;  // make the mesh and validate it (make_scene): the "load"
  double build_seconds = 0.0;     // Embree BVH and light set (prepare_scene)
  double memory_bytes = 0.0;      // resident memory it added
  double paths_per_second = 0.0;
  double rays_per_second = 0.0;
  double ns_per_ray_thread = 0.0;  // threads / rays per second: the cost of one ray on one thread
};

std::vector<SceneSizeRow> measure_scene_sizes(const SceneSizeRequest& req, const Scene& base);

}  // namespace pv::bench
