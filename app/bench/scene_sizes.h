// Cost against scene size: the scene with a finely tessellated sphere added,
// from 1e3 to 1e7 triangles; generation, Embree build, memory and paths/s.
#pragma once

#include "load_obj.h"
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
  bool obj_load = true;  // also write each scene as an OBJ file and time opening it
};

struct SceneSizeRow {
  uint64_t triangles = 0;      // total, including the base scene
  double generate_seconds = 0.0;  // make the mesh and validate it (make_scene): the "load"
  double build_seconds = 0.0;     // Embree BVH and light set (prepare_scene)
  double memory_bytes = 0.0;      // resident memory it added
  double paths_per_second = 0.0;
  double rays_per_second = 0.0;
  double ns_per_ray_thread = 0.0;  // threads / rays per second: the cost of one ray on one thread
  // The same triangles written as an OBJ and opened as a user's file is: load_obj then prepare_scene.
  double obj_bytes = 0.0;
  LoadTimes obj_load;              // seconds per phase
  double obj_build_seconds = 0.0;  // Embree BVH and light set of the loaded scene
  double obj_load_peak_bytes = 0.0;  // peak resident memory added by load_obj alone (before the BVH)
  double obj_peak_bytes = 0.0;     // peak resident memory added while loading and building
  double obj_resident_bytes = 0.0;  // resident memory the loaded, built scene holds
};

std::vector<SceneSizeRow> measure_scene_sizes(const SceneSizeRequest& req, const Scene& base);

}  // namespace pv::bench
