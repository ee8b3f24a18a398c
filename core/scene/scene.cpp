#include "scene/scene.h"

#include "scene/bump.h"
#include "base/ray.h"

#include <algorithm>
#include <cmath>

namespace pv {

namespace {

// The kinds and lobes used by the materials that some triangle refers to.
MaterialFeatures material_features(const Scene& s) {
  std::vector<bool> used(s.materials.size(), false);
  for (uint32_t id : s.material_ids) used[id] = true;
  MaterialFeatures f;
  for (size_t i = 0; i < s.materials.size(); ++i) {
    if (!used[i]) continue;
    const Material& m = s.materials[i];
    if (m.kind != MaterialKind::lambert) f.only_lambert = false;
    if (m.maps.any()) f.textured = true;
    if (m.cut_out()) f.cut_outs = true;
    if (m.maps.bumped()) f.bumped = true;
  }
  return f;
}

}  // namespace

MaterialLanes make_material_lanes(const std::vector<Material>& materials) {
  MaterialLanes l;
  for (const Material& m : materials) {
    for (int axis = 0; axis < 3; ++axis) l.kd[axis].push_back(m.kd[axis]);
    l.emits.push_back(m.emissive() ? 1.0f : 0.0f);
  }
  return l;
}

float coverage_at(const Scene& scene, uint32_t tri, float u, float v) {
  const Material& m = scene.material_of(tri);
  float coverage = m.coverage;
  if (m.maps.alpha.present()) {
    const Texture& t = scene.textures[size_t(m.maps.alpha.texture)];
    const vec4 texel = eval_texture(t, m.maps.alpha.transform(uv_at(scene, tri, u, v)));
    coverage *= std::clamp(t.has_alpha ? texel.w : texel.x, 0.0f, 1.0f);
  }
  if (m.alpha_cutoff > 0.0f) return coverage >= m.alpha_cutoff ? 1.0f : 0.0f;
  return coverage;
}

Scene make_scene(std::vector<vec3> positions, std::vector<uvec3> triangles, std::vector<uint32_t> material_ids,
                 std::vector<Material> materials, std::string source, SceneAttributes attributes) {
  Scene s;
  s.source = source;
  if (materials.empty()) materials.push_back(Material{});
  if (material_ids.size() != triangles.size())
    throw SceneError(source + ": internal error: material id count does not match triangle count");
  for (Material& m : materials) {
    if (auto err = finalize_material(m)) throw SceneError(source + ": " + *err);
    for (const TextureMap* map : {&m.maps.kd, &m.maps.ks, &m.maps.alpha, &m.maps.normal, &m.maps.height,
                                  &m.maps.roughness, &m.maps.metallic})
      if (map->texture >= int32_t(attributes.textures.size()) || map->channel > 2)
        throw SceneError(source + ": material '" + m.name + "' refers to a missing texture or channel");
  }
  for (size_t i = 0; i < positions.size(); ++i) {
    if (!is_finite(positions[i]))
      throw SceneError(source + ": vertex " + std::to_string(i + 1) + " has a non-finite coordinate");
    if (max_component(glm::abs(positions[i])) > kMaxCoordinate)
      throw SceneError(source + ": vertex " + std::to_string(i + 1) + " is beyond the supported range of +-1e18");
  }

  const auto n_vertices = static_cast<uint64_t>(positions.size());
  size_t degenerate = 0;
  // Shading attributes: unit normals (a degenerate or non-finite one is
  // marked unusable) and corner indices checked against their arrays.
  const bool has_normals = !attributes.normal_corners.empty(), has_uvs = !attributes.uv_corners.empty();
  if ((has_normals && attributes.normal_corners.size() != triangles.size()) ||
      (has_uvs && attributes.uv_corners.size() != triangles.size()))
    throw SceneError(source + ": internal error: attribute corner count does not match triangle count");
  std::vector<bool> normal_ok(attributes.normals.size());
  for (size_t i = 0; i < attributes.normals.size(); ++i) {
    const vec3 n = attributes.normals[i];
    const float len = glm::length(n);
    normal_ok[i] = is_finite(n) && len > 0.0f && std::isfinite(len);
    attributes.normals[i] = normal_ok[i] ? n / len : vec3(0.0f, 0.0f, 1.0f);
  }
  for (vec2& uv : attributes.uvs)
    if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) uv = vec2(0.0f);
  size_t flat_faces = 0;  // triangles whose vn could not be used
  // The kept triangles move down in their own arrays (kept <= t), so the
  // scene holds no second copy of them; the derived arrays are sized once.
  size_t kept = 0;
  s.normals.reserve(triangles.size());
  s.areas.reserve(triangles.size());
  s.error_bounds.reserve(triangles.size());
  for (size_t t = 0; t < triangles.size(); ++t) {
    const uvec3 tri = triangles[t];
    for (int k = 0; k < 3; ++k) {
      if (tri[k] >= n_vertices)
        throw SceneError(source + ": face " + std::to_string(t + 1) + " references vertex " +
                         std::to_string(uint64_t(tri[k]) + 1) + " but there are only " + std::to_string(n_vertices) +
                         " vertices");
    }
    if (material_ids[t] >= materials.size())
      throw SceneError(source + ": face " + std::to_string(t + 1) + " references a missing material");
    const vec3 p0 = positions[tri.x], p1 = positions[tri.y], p2 = positions[tri.z];
    // Cross product in double so needle triangles far from the origin keep an
    // accurate normal; a zero or non-finite area marks a degenerate triangle.
    const dvec3 c = glm::cross(dvec3(p1) - dvec3(p0), dvec3(p2) - dvec3(p0));
    const double len = glm::length(c);
    const float area = static_cast<float>(0.5 * len);
    if (!(len > 0.0) || !std::isfinite(len) || !(area > 0.0f) || !std::isfinite(area)) {
      ++degenerate;
      continue;
    }
    triangles[kept] = tri;
    material_ids[kept] = material_ids[t];
    const vec3 ng(c / len);
    if (has_normals) {
      // Usable when every corner has a finite, non-zero normal.
      const uvec3 corners = attributes.normal_corners[t];
      bool usable = corners.x != kNoAttribute;
      for (int k = 0; k < 3 && usable; ++k) usable = corners[k] < normal_ok.size() && normal_ok[corners[k]];
      if (!usable && corners.x != kNoAttribute) ++flat_faces;
      attributes.normal_corners[kept] = usable ? corners : uvec3(kNoAttribute);
    }
    if (has_uvs) {
      const uvec3 corners = attributes.uv_corners[t];
      bool usable = true;
      for (int k = 0; k < 3; ++k) usable = usable && corners[k] < attributes.uvs.size();
      attributes.uv_corners[kept] = usable ? corners : uvec3(kNoAttribute);
    }
    ++kept;
    s.normals.push_back(ng);
    s.areas.push_back(area);
    s.error_bounds.push_back(triangle_error_bound(p0, p1, p2));
    s.bounds.extend(p0);
    s.bounds.extend(p1);
    s.bounds.extend(p2);
  }
  triangles.resize(kept);
  material_ids.resize(kept);
  s.triangles = std::move(triangles);
  s.material_ids = std::move(material_ids);
  if (has_normals) {
    attributes.normal_corners.resize(kept);
    s.normal_corners = std::move(attributes.normal_corners);
  }
  if (has_uvs) {
    attributes.uv_corners.resize(kept);
    s.uv_corners = std::move(attributes.uv_corners);
  }
  if (degenerate > 0)
    s.warnings.push_back(source + ": dropped " + std::to_string(degenerate) + " degenerate (zero-area) triangle" +
                         (degenerate == 1 ? "" : "s"));
  if (s.triangles.empty()) throw SceneError(source + ": no triangles" + (degenerate ? " with non-zero area" : ""));
  if (flat_faces > 0)
    s.warnings.push_back(source + ": " + std::to_string(flat_faces) + " triangle" + (flat_faces == 1 ? "" : "s") +
                         " with degenerate or non-finite vn normals shaded flat");
  // Keep the attribute arrays only if some triangle uses them (else free them).
  if (std::all_of(s.normal_corners.begin(), s.normal_corners.end(), [](const uvec3& c) { return c.x == kNoAttribute; }))
    std::vector<uvec3>().swap(s.normal_corners);
  else
    s.shading_normals = std::move(attributes.normals);
  if (std::all_of(s.uv_corners.begin(), s.uv_corners.end(), [](const uvec3& c) { return c.x == kNoAttribute; }))
    std::vector<uvec3>().swap(s.uv_corners);
  else
    s.uvs = std::move(attributes.uvs);

  s.positions = std::move(positions);
  // Room for one more vertex: Embree reads the array in place with 16-byte
  // loads, 4 bytes past the last vertex (embree_scene.cpp).
  s.positions.reserve(s.positions.size() + 1);
  s.materials = std::move(materials);
  s.material_lanes = make_material_lanes(s.materials);
  s.textures = std::move(attributes.textures);
  s.features = material_features(s);
  if (s.features.bumped) {
    size_t unmapped = 0;  // normal- or bump-mapped triangles without a usable tangent frame
    for (uint32_t t = 0; t < s.triangles.size(); ++t)
      unmapped += s.material_of(t).maps.bumped() && !uv_tangents(s, t);
    if (unmapped > 0)
      s.warnings.push_back(source + ": " + std::to_string(unmapped) + " triangle" + (unmapped == 1 ? "" : "s") +
                           " with a normal or bump map but no vt, or degenerate vt: not perturbed");
  }
  return s;
}

}  // namespace pv
