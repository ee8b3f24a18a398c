// Compiled with -ffp-contract=off (core/CMakeLists.txt): the AVX versions
// must not fuse a multiply and an add that the scalar loop, built for
// baseline x86-64, rounds twice; and -fno-trapping-math, so that GCC may
// compute both sides of a branch in every lane and select.
#include "integrator/lambert_lanes.h"

#include "integrator/path_vertex.h"

#include <type_traits>

namespace pv::path {

namespace {

// Each loop reads its fields through plain pointers, one per field: GCC
// sees unit-stride arrays.
[[gnu::always_inline]] inline void put(float* x, float* y, float* z, size_t k, const vec3& v) {
  x[k] = v.x;
  y[k] = v.y;
  z[k] = v.z;
}

// The vertex: the normal on wo's side (LambertVertex::facing) and the offset
// origin on wo's side (offset_ray_origin).
[[gnu::always_inline]] inline void vertex_lanes(size_t count, LambertLanes& lanes) {
  const float *px = lanes[LambertLanes::px], *py = lanes[LambertLanes::py], *pz = lanes[LambertLanes::pz];
  const float *gx = lanes[LambertLanes::gx], *gy = lanes[LambertLanes::gy], *gz = lanes[LambertLanes::gz];
  const float *wox = lanes[LambertLanes::wox], *woy = lanes[LambertLanes::woy], *woz = lanes[LambertLanes::woz];
  const float* err = lanes[LambertLanes::err];
  float *nx = lanes[LambertLanes::nx], *ny = lanes[LambertLanes::ny], *nz = lanes[LambertLanes::nz];
  float *ox = lanes[LambertLanes::ox], *oy = lanes[LambertLanes::oy], *oz = lanes[LambertLanes::oz];
PV_IVDEP
  for (size_t k = 0; k < count; ++k) {
    const SurfacePoint sp{vec3(px[k], py[k], pz[k]), vec3(gx[k], gy[k], gz[k]), err[k]};
    const vec3 wo(wox[k], woy[k], woz[k]);
    const vec3 n = LambertVertex::facing(sp.ng, glm::dot(sp.ng, wo));
    const vec3 o = offset_ray_origin(sp, wo);
    put(nx, ny, nz, k, n);
    put(ox, oy, oz, k, o);
  }
}

// The light sample, for one mode, a constant in the loop: GCC would not
// vectorise a select on a loop-invariant flag.
// kRecords: 1 (one emitter: no choice to make),
// 2 (one quad's two triangles: each lane's record is a select between two
// loop constants, not a gather, which GCC makes of scalar loads for AMD
// CPUs) or 0 (three or more, gathered).
template <LightSampling kMode, int kRecords>
[[gnu::always_inline]] inline void light_lanes(const LightSet& lights, float pdf_scale, size_t count,
                                               LambertLanes& lanes) {
  constexpr bool kChoose = kRecords != 1;
  // The records read as floats by int index: GCC gathers a lane's fields
  // only so (not through glm's vector unions, nor by pointer arithmetic).
  static_assert(sizeof(LightTriangle) == 17 * sizeof(float) && std::is_standard_layout_v<LightTriangle>);
  const float* records = reinterpret_cast<const float*>(lights.records.data());
  const auto record = [&](uint32_t index) {
    const int i = int(index) * 17;  // (126 M emitters would be 8.5 GB of records)
    const auto v = [&](int at) { return vec3(records[i + at], records[i + at + 1], records[i + at + 2]); };
    return LightTriangle{v(0), v(3), v(6), v(9), v(12), records[i + 15], records[i + 16]};
  };
  LightTriangle r0{}, r1{};
  if constexpr (kRecords == 2) {
    r0 = lights.records[0];
    r1 = lights.records[1];
  }
  const auto pick = [&](uint32_t index) {
    const bool second = index != 0;
    const auto sel = [second](const vec3& a, const vec3& b) {
      return vec3(second ? b.x : a.x, second ? b.y : a.y, second ? b.z : a.z);
    };
    return LightTriangle{sel(r0.p0, r1.p0), sel(r0.p1, r1.p1), sel(r0.p2, r1.p2), sel(r0.n, r1.n),
                         sel(r0.radiance, r1.radiance), second ? r1.pdf_area : r0.pdf_area,
                         second ? r1.p_error : r0.p_error};
  };
  uint32_t* light = lanes.light();
  const float* us = lanes[LambertLanes::us];
  int32_t* ok = lanes.light_ok();
  const float *px = lanes[LambertLanes::px], *py = lanes[LambertLanes::py], *pz = lanes[LambertLanes::pz];
  const float *nx = lanes[LambertLanes::nx], *ny = lanes[LambertLanes::ny], *nz = lanes[LambertLanes::nz];
  const float *ox = lanes[LambertLanes::ox], *oy = lanes[LambertLanes::oy], *oz = lanes[LambertLanes::oz];
  const float *kdx = lanes[LambertLanes::kdx], *kdy = lanes[LambertLanes::kdy], *kdz = lanes[LambertLanes::kdz];
  const float *ulx = lanes[LambertLanes::ulx], *uly = lanes[LambertLanes::uly];
  float *cx = lanes[LambertLanes::cx], *cy = lanes[LambertLanes::cy], *cz = lanes[LambertLanes::cz];
  float *sx = lanes[LambertLanes::sx], *sy = lanes[LambertLanes::sy], *sz = lanes[LambertLanes::sz];
PV_IVDEP
  for (size_t k = 0; k < count; ++k) {
    // choose_light, with the single emitter's case outside the loop
    light[k] = kChoose ? uint32_t(lights.selection.sample_index(us[k])) : 0u;
    const LightTriangle l = kRecords == 2 ? pick(light[k]) : record(light[k]);
    const LightPoint q = sample_light_point(l, vec3(px[k], py[k], pz[k]), vec2(ulx[k], uly[k]));
    const VertexEval e = LambertVertex(vec3(kdx[k], kdy[k], kdz[k]), vec3(nx[k], ny[k], nz[k])).eval(q.wi);
    const vec3 c = light_contribution(kMode, e, l.radiance, q.pdf * pdf_scale);
    // (The light point rebuilt from its coordinates: copied whole, q stayed
    // in memory and the loop was not vectorised.)
    const vec3 d =
        shadow_ray_direction(vec3(ox[k], oy[k], oz[k]), SurfacePoint{vec3(q.p.x, q.p.y, q.p.z), l.n, l.p_error});
    ok[k] = q.pdf > 0.0f && e.f_cos != vec3(0.0f);
    put(cx, cy, cz, k, c);
    put(sx, sy, sz, k, d);
  }
}

[[gnu::always_inline]] inline void direction_lanes(size_t count, LambertLanes& lanes) {
  const float *nx = lanes[LambertLanes::nx], *ny = lanes[LambertLanes::ny], *nz = lanes[LambertLanes::nz];
  const float *udx = lanes[LambertLanes::udx], *udy = lanes[LambertLanes::udy];
  float *wx = lanes[LambertLanes::wx], *wy = lanes[LambertLanes::wy], *wz = lanes[LambertLanes::wz];
  float* pdf = lanes[LambertLanes::pdf];
PV_IVDEP
  for (size_t k = 0; k < count; ++k) {
    float p;
    const vec3 wi = LambertVertex(vec3(0.0f), vec3(nx[k], ny[k], nz[k])).sample_direction(vec2(udx[k], udy[k]), p);
    put(wx, wy, wz, k, wi);
    pdf[k] = p;
  }
}

[[gnu::always_inline]] inline void lambert_lanes(const LightSet* lights, LightSampling mode, float pdf_scale,
                                                 size_t count, LambertLanes& lanes) {
  vertex_lanes(count, lanes);
  if (lights) {
    const size_t n = lights->records.size();
    if (mode == LightSampling::mis) {
      if (n == 2) light_lanes<LightSampling::mis, 2>(*lights, pdf_scale, count, lanes);
      else if (n > 2) light_lanes<LightSampling::mis, 0>(*lights, pdf_scale, count, lanes);
      else light_lanes<LightSampling::mis, 1>(*lights, pdf_scale, count, lanes);
    } else {
      if (n == 2) light_lanes<LightSampling::nee, 2>(*lights, pdf_scale, count, lanes);
      else if (n > 2) light_lanes<LightSampling::nee, 0>(*lights, pdf_scale, count, lanes);
      else light_lanes<LightSampling::nee, 1>(*lights, pdf_scale, count, lanes);
    }
  }
  direction_lanes(count, lanes);
}

// The kernel built for each instruction set (GCC vectorises its loops for
// the widest vectors), chosen by the caller: a test runs each one this
// machine has against the scalar functions.
[[gnu::target("arch=x86-64-v4")]] void lambert_v4(const LightSet* lights, LightSampling mode, float pdf_scale,
                                                  size_t count, LambertLanes& lanes) {
  lambert_lanes(lights, mode, pdf_scale, count, lanes);
}
[[gnu::target("arch=x86-64-v3")]] void lambert_v3(const LightSet* lights, LightSampling mode, float pdf_scale,
                                                  size_t count, LambertLanes& lanes) {
  lambert_lanes(lights, mode, pdf_scale, count, lanes);
}
void lambert_v1(const LightSet* lights, LightSampling mode, float pdf_scale, size_t count, LambertLanes& lanes) {
  lambert_lanes(lights, mode, pdf_scale, count, lanes);
}

}  // namespace

void shade_lambert_lanes(const LightSet* lights, LightSampling mode, float pdf_scale, size_t count,
                         LambertLanes& lanes, LaneIsa isa) {
  switch (isa) {
    case LaneIsa::x86_64_v4: return lambert_v4(lights, mode, pdf_scale, count, lanes);
    case LaneIsa::x86_64_v3: return lambert_v3(lights, mode, pdf_scale, count, lanes);
    case LaneIsa::x86_64: return lambert_v1(lights, mode, pdf_scale, count, lanes);
  }
}

}  // namespace pv::path
