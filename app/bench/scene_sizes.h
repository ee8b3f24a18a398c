// Cost against scene size: the scene with a finely tessellated sphere added,
// from 1e3 to 1e7 triangles; generation, Embree build, memory, paths/s and
// the integrator against Embree alone, and opening the same triangles as OBJ
// files without and with materials.
#pragma once

#include "load/load_obj.h"
#include "render/renderer.h"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace pv::bench {

// The scene plus one UV sphere of about `triangles` triangles, centred in the
// scene's bounds (a quarter of its smallest extent in radius), grey diffuse.
// The scene keeps its textures, texture coordinates and smooth normals; the
// sphere has none of them.
Scene make_sphere_scene(const Scene& base, uint64_t triangles);

// Parses "1e3,1e4,..." (integers or powers of ten); empty on bad input.
std::vector<uint64_t> parse_sizes(const std::string& list);

// The OBJ file with materials: an mtllib line, and a usemtl line before every
// kUsemtlEvery triangles, cycling over kUsemtlMaterials Lambert materials of
// an MTL file beside it (a file that changes material all through, as
// exports do).
constexpr uint64_t kUsemtlEvery = 3000;
constexpr int kUsemtlMaterials = 4;

// Writes the scene's geometry as OBJ text: v and f lines and, when
// `usemtl_every` > 0, an mtllib line naming PATH's stem + ".mtl" (written
// beside it, kUsemtlMaterials Lambert materials) and a usemtl line before
// every `usemtl_every` triangles, cycling over those materials. Throws
// SceneError when a file cannot be opened or written in full.
void write_obj(const std::filesystem::path& path, const Scene& scene, uint64_t usemtl_every);

struct SceneSizeRequest {
  std::vector<uint64_t> triangles;
  RenderSettings settings;  // estimator, resolution, threads
  CameraSpec camera;
  int rounds = 3;
  bool obj_load = true;  // also write each scene as OBJ files (without and with materials) and time opening them
};

// One OBJ file of the triangles opened as a user's file is: load_obj then prepare_scene.
struct ObjLoadRow {
  double bytes = 0.0;
  LoadTimes load;              // seconds per phase
  double build_seconds = 0.0;  // Embree BVH and light set of the loaded scene
  double load_peak_bytes = 0.0;  // peak resident memory added by load_obj alone (before the BVH)
  double peak_bytes = 0.0;     // peak resident memory added while loading and building
  double resident_bytes = 0.0;  // resident memory the loaded, built scene holds
  // What was loaded: the triangles, the materials (the MTL file's, or the
  // default one) and how often the material changes from one triangle to the next.
  uint64_t triangles = 0;
  uint64_t materials = 0;
  uint64_t material_changes = 0;
};

struct SceneSizeRow {
  uint64_t triangles = 0;      // total, including the base scene
  double generate_seconds = 0.0;  // make the mesh and validate it (make_scene): the "load"
  double build_seconds = 0.0;     // Embree BVH and light set (prepare_scene)
  double memory_bytes = 0.0;      // resident memory it added
  double paths_per_second = 0.0;
  double rays_per_second = 0.0;
  double ns_per_ray_thread = 0.0;  // threads / rays per second: the cost of one ray on one thread
  // The same rays cast again through Embree alone, one at a time (as the
  // throughput part does), and the integrator's rays/s against that: how the
  // shading's share of a ray changes as its tracing grows dearer.
  double embree_rays_per_second = 0.0;
  double ratio_to_embree = 0.0;  // median over rounds of integrator / Embree rays/s
  ObjLoadRow obj;         // the same triangles as v and f lines, no materials
  ObjLoadRow obj_usemtl;  // and with mtllib and usemtl lines (kUsemtlEvery)
};

std::vector<SceneSizeRow> measure_scene_sizes(const SceneSizeRequest& req, const Scene& base);

}  // namespace pv::bench
