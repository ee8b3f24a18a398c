#include "scene/bump.h"

#include <cmath>

namespace pv {

std::optional<UvTangents> uv_tangents(const Scene& scene, uint32_t tri) {
  if (!scene.has_uvs()) return std::nullopt;
  const uvec3 c = scene.uv_corners[tri];
  if (c.x == kNoAttribute) return std::nullopt;
  const uvec3 idx = scene.triangles[tri];
  // In double: the products of float uv differences are exact there, so the
  // determinant's cancellation is measured, not made.
  const glm::dvec2 duv02 = glm::dvec2(scene.uvs[c.x]) - glm::dvec2(scene.uvs[c.z]);
  const glm::dvec2 duv12 = glm::dvec2(scene.uvs[c.y]) - glm::dvec2(scene.uvs[c.z]);
  const dvec3 dp02 = dvec3(scene.positions[idx.x]) - dvec3(scene.positions[idx.z]);
  const dvec3 dp12 = dvec3(scene.positions[idx.y]) - dvec3(scene.positions[idx.z]);
  const double det = duv02.x * duv12.y - duv02.y * duv12.x;
  const double scale = std::abs(duv02.x * duv12.y) + std::abs(duv02.y * duv12.x);
  if (!(std::abs(det) > 1e-6 * scale)) return std::nullopt;  // collinear uvs, to float precision
  const vec3 dpdu((duv12.y * dp02 - duv02.y * dp12) / det), dpdv((duv02.x * dp12 - duv12.x * dp02) / det);
  const float cross = glm::length(glm::cross(dpdu, dpdv));
  if (!is_finite(dpdu) || !is_finite(dpdv) || !(cross > 0.0f) || !std::isfinite(cross)) return std::nullopt;
  return UvTangents{dpdu, dpdv};
}

vec3 bumped_normal(const Scene& scene, uint32_t tri, float u, float v, const Material& m, const vec3& ng,
                   const vec3& ns) {
  const auto tangents = uv_tangents(scene, tri);
  if (!tangents) return ns;
  // The tangents in the shading plane.
  const vec3 dpdu = tangents->dpdu - glm::dot(tangents->dpdu, ns) * ns;
  const vec3 dpdv = tangents->dpdv - glm::dot(tangents->dpdv, ns) * ns;
  const vec2 uv = uv_at(scene, tri, u, v);
  vec3 n;
  if (m.maps.normal.present()) {
    const TextureMap& map = m.maps.normal;
    const vec3 local(eval_texture(scene.textures[size_t(map.texture)], map.transform(uv)));
    const float x = map.bump * local.x, y = map.bump * local.y;
    if (x == 0.0f && y == 0.0f && local.z > 0.0f) return ns;
    const float t_length = glm::length(dpdu);
    if (!(t_length > 0.0f)) return ns;  // dp/du along ns: no tangent plane direction
    const vec3 t = dpdu / t_length;
    const vec3 b = glm::cross(ns, t) * (glm::dot(glm::cross(ns, t), dpdv) < 0.0f ? -1.0f : 1.0f);
    n = x * t + y * b + local.z * ns;
  } else {
    // The displaced surface p + h ns, h = bump * height(s, t), has tangents
    // dp/du + dh/du ns and dp/dv + dh/dv ns (dn/du neglected).
    const TextureMap& map = m.maps.height;
    const Texture& texture = scene.textures[size_t(map.texture)];
    const vec2 st = map.transform(uv);
    const vec2 step(1.0f / float(texture.width), 1.0f / float(texture.height));
    auto height = [&](const vec2& at) { return map.bump * eval_texture(texture, at).x; };
    const float dh_ds = (height(st + vec2(step.x, 0.0f)) - height(st - vec2(step.x, 0.0f))) / (2.0f * step.x);
    const float dh_dt = (height(st + vec2(0.0f, step.y)) - height(st - vec2(0.0f, step.y))) / (2.0f * step.y);
    const float dh_du = dh_ds * map.scale.x, dh_dv = dh_dt * map.scale.y;  // st = uv * scale + offset
    if (dh_du == 0.0f && dh_dv == 0.0f) return ns;
    n = glm::cross(dpdu + dh_du * ns, dpdv + dh_dv * ns);
    if (glm::dot(n, ns) < 0.0f) n = -n;  // the cross product's sign follows the uv orientation
  }
  const float length = glm::length(n);
  if (!(length > 0.0f) || !std::isfinite(length)) return ns;
  n /= length;
  // Below the geometric surface (a hostile texel, or a tilt beyond a smooth
  // normal's own): mirrored back, as the vertex folds directions.
  const float c = glm::dot(n, ng);
  if (c < 0.0f) n -= 2.0f * c * ng;
  if (!(glm::dot(n, ng) > 0.0f)) return ns;
  return n;
}

}  // namespace pv
