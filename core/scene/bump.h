// Normal and height (bump) maps: the shading normal at a hit perturbed in
// the tangent frame of the triangle's texture parametrisation.
//
// Tangent frame: dp/du and dp/dv of the triangle from its positions and vt
// (one frame per triangle, pbrt-v4's Triangle::InteractionFromIntersection),
// made orthogonal to the shading normal ns (Gram-Schmidt). Normal maps
// follow the OpenGL convention: red is +u (the tangent), green is +v (the
// bitangent, on dp/dv's side, so mirrored uvs stay right), blue is ns.
// Height maps displace the surface by bump * height (scene units) along ns;
// the normal is that of the displaced surface, from central differences one
// texel apart of the bilinear height (pbrt-v4's BumpMap, without the dn/du
// term and without ray differentials).
#pragma once

#include "scene/scene.h"

#include <optional>

namespace pv {

struct UvTangents {
  vec3 dpdu, dpdv;  // world units per unit of u and of v
};
// Nothing where the triangle has no vt or its uvs are degenerate (collinear
// to float precision) or give no usable tangents.
std::optional<UvTangents> uv_tangents(const Scene& scene, uint32_t tri);

// The shading normal ns (unit, on ng's side) at barycentrics (u, v) of
// triangle `tri`, perturbed by the material's normal or height map. The
// result is unit and on ng's side: a perturbed normal below the geometric
// surface is mirrored in its plane; ns itself comes back where the triangle
// has no usable tangents, the map is flat there (bit for bit), or the result
// is not finite or lies in the geometric plane.
vec3 bumped_normal(const Scene& scene, uint32_t tri, float u, float v, const Material& m, const vec3& ng,
                   const vec3& ns);

}  // namespace pv
