// The loaded scene: triangles, their materials, and per-triangle data derived
// once at load time (normals, areas). Built by make_scene(), which is the one
// place geometry is validated, whether it comes from an OBJ file or a test.
#pragma once

#include "scene/camera.h"
#include "materials/material.h"
#include "scene/texture.h"
#include "base/math.h"

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace pv {

// A scene could not be loaded: the message names the file (and line if known).
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Largest supported vertex coordinate magnitude: squared distances across the
// scene must stay finite in float arithmetic (1e36 < 3.4e38).
inline constexpr float kMaxCoordinate = 1e18f;

// Per-corner shading attributes of a mesh, as an OBJ gives them (vn, vt):
// arrays of values, and per triangle the value index of each corner
// (kNoAttribute where a face has none). Empty when the file has none.
inline constexpr uint32_t kNoAttribute = 0xffffffffu;
struct SceneAttributes {
  std::vector<vec3> normals;        // vn, not yet normalised
  std::vector<uvec3> normal_corners;
  std::vector<vec2> uvs;            // vt (u right, v up)
  std::vector<uvec3> uv_corners;
  std::vector<Texture> textures;    // what the materials' TextureMap indices refer to
};

// The materials' diffuse reflectance and whether each emits, in
// structure-of-arrays form by material index: what the batch loop's lane
// passes look a hit's material up in (core/integrator/path_lanes.cpp).
struct MaterialLanes {
  std::vector<float> kd[3];  // Material::kd, by axis
  std::vector<float> emits;  // 1 where Material::emissive(), else 0
  size_t size() const { return emits.size(); }
};
MaterialLanes make_material_lanes(const std::vector<Material>& materials);

struct Scene {
  std::vector<vec3> positions;
  std::vector<uvec3> triangles;
  std::vector<uint32_t> material_ids;  // one per triangle
  std::vector<Material> materials;  // finalized (finalize_material)
  MaterialFeatures features;        // what the triangles' materials use
  MaterialLanes material_lanes;     // of `materials`, made with them by make_scene

  // Derived by make_scene, one entry per triangle.
  std::vector<vec3> normals;  // unit geometric normal, (p1-p0) x (p2-p0)
  std::vector<float> areas;
  std::vector<float> error_bounds;  // triangle_error_bound: how far rays leave the surface (ray.h)
  Bounds3 bounds;

  // Smooth shading, when the file has vn / vt (else empty): unit vertex
  // normals and, per triangle, each corner's index into them; kNoAttribute
  // for a flat-shaded triangle. A degenerate or non-finite corner normal
  // makes its triangle flat (counted in the warnings). The winding, not vn,
  // decides which side is outside (emitters, glass).
  std::vector<vec3> shading_normals;
  std::vector<uvec3> normal_corners;
  std::vector<vec2> uvs;
  std::vector<uvec3> uv_corners;
  std::vector<Texture> textures;  // shared by the materials that name the same file
  bool has_shading_normals() const { return !normal_corners.empty(); }
  bool has_uvs() const { return !uv_corners.empty(); }

  std::optional<CameraSpec> camera;   // the scene's own camera, if it has one
  std::vector<CameraSpec> cameras;    // a glTF's perspective cameras (`camera` is the first)
  std::vector<std::string> warnings;  // reported once each
  std::string source = "<memory>";

  const Material& material_of(uint32_t tri) const { return materials[material_ids[tri]]; }
};

// Texture coordinates at barycentrics (u, v) of triangle `tri` (Embree's:
// p = (1-u-v) p0 + u p1 + v p2); (0, 0) where the triangle has none.
inline vec2 uv_at(const Scene& scene, uint32_t tri, float u, float v) {
  if (!scene.has_uvs()) return vec2(0.0f);
  const uvec3 c = scene.uv_corners[tri];
  if (c.x == kNoAttribute) return vec2(0.0f);
  return (1.0f - u - v) * scene.uvs[c.x] + u * scene.uvs[c.y] + v * scene.uvs[c.z];
}

// The fraction of rays that stop at a point of a cut-out material: its
// coverage times its alpha map (the map's alpha channel, or its first
// channel if the image has no alpha); with an alpha cutoff, 0 or 1.
float coverage_at(const Scene& scene, uint32_t tri, float u, float v);

// Validates and finalises raw geometry: rejects out-of-range indices, non-finite
// positions and bad materials (finalize_material) with a SceneError; drops zero-area triangles with
// a warning; computes normals, areas and bounds. Throws if no triangle is left.
Scene make_scene(std::vector<vec3> positions, std::vector<uvec3> triangles, std::vector<uint32_t> material_ids,
                 std::vector<Material> materials, std::string source = "<memory>", SceneAttributes attributes = {});

}  // namespace pv
