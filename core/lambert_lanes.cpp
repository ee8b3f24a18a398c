// Compiled with -ffp-contract=off (core/CMakeLists.txt): the AVX versions
// must not fuse a multiply and an add that the scalar loop, built for
// baseline x86-64, rounds twice; and -fno-trapping-math, so that GCC may
// compute both sides of a branch in every lane and select.
#include "lambert_lanes.h"

#include "path_vertex.h"

#include <type_traits>

namespace pv::path {

namespace {
// The loop for one mode, a constant in it: GCC would not vectorise a select
// on a loop-invariant flag.
template <LightSampling kMode, bool kChoose>
[[gnu::always_inline]] inline void light_lanes(const LightSet& lights, float pdf_scale, size_t count,
                                               LambertLanes& lanes) {
  // The records read as floats by int index: GCC gathers a lane's fields
  // only so (not through glm's vector unions, nor by pointer arithmetic).
  static_assert(sizeof(LightTriangle) == 17 * sizeof(float) && std::is_standard_layout_v<LightTriangle>);
  const float* records = reinterpret_cast<const float*>(lights.records.data());
  const auto record = [&](uint32_t index) {
    const int i = int(index) * 17;
    const auto v = [&](int at) { return vec3(records[i + at], records[i + at + 1], records[i + at + 2]); };
    return LightTriangle{v(0), v(3), v(6), v(9), v(12), records[i + 15], records[i + 16]};
  };
  uint32_t* light = lanes.light();
  const float* us = lanes[LambertLanes::us];
  int32_t* ok = lanes.light_ok();
  const float *px = lanes[LambertLanes::px], *py = lanes[LambertLanes::py], *pz = lanes[LambertLanes::pz];
  const float *nx = lanes[LambertLanes::nx], *ny = lanes[LambertLanes::ny], *nz = lanes[LambertLanes::nz];
  const float *kdx = lanes[LambertLanes::kdx], *kdy = lanes[LambertLanes::kdy], *kdz = lanes[LambertLanes::kdz];
  const float *ulx = lanes[LambertLanes::ulx], *uly = lanes[LambertLanes::uly];
  float *cx = lanes[LambertLanes::cx], *cy = lanes[LambertLanes::cy], *cz = lanes[LambertLanes::cz];
  float *lx = lanes[LambertLanes::lx], *ly = lanes[LambertLanes::ly], *lz = lanes[LambertLanes::lz];
#pragma GCC ivdep
  for (size_t k = 0; k < count; ++k) {
    // choose_light, with the single emitter's case outside the loop
    light[k] = kChoose ? uint32_t(lights.selection.sample_index(us[k])) : 0u;
    const LightTriangle l = record(light[k]);
    const LightPoint q = sample_light_point(l, vec3(px[k], py[k], pz[k]), vec2(ulx[k], uly[k]));
    const VertexEval e = LambertVertex(vec3(kdx[k], kdy[k], kdz[k]), vec3(nx[k], ny[k], nz[k])).eval(q.wi);
    const vec3 c = light_contribution(kMode, e, l.radiance, q.pdf * pdf_scale);
    ok[k] = q.pdf > 0.0f && e.f_cos != vec3(0.0f);
    cx[k] = c.x;
    cy[k] = c.y;
    cz[k] = c.z;
    lx[k] = q.p.x;
    ly[k] = q.p.y;
    lz[k] = q.p.z;
  }
}

[[gnu::always_inline]] inline void light_lanes(const LightSet& lights, LightSampling mode, float pdf_scale,
                                               size_t count, LambertLanes& lanes) {
  const bool choose = lights.records.size() > 1;
  if (mode == LightSampling::mis) {
    if (choose) light_lanes<LightSampling::mis, true>(lights, pdf_scale, count, lanes);
    else light_lanes<LightSampling::mis, false>(lights, pdf_scale, count, lanes);
  } else {
    if (choose) light_lanes<LightSampling::nee, true>(lights, pdf_scale, count, lanes);
    else light_lanes<LightSampling::nee, false>(lights, pdf_scale, count, lanes);
  }
}

[[gnu::always_inline]] inline void direction_lanes(size_t count, LambertLanes& lanes) {
  const float *nx = lanes[LambertLanes::nx], *ny = lanes[LambertLanes::ny], *nz = lanes[LambertLanes::nz];
  const float *udx = lanes[LambertLanes::udx], *udy = lanes[LambertLanes::udy];
  float *wx = lanes[LambertLanes::wx], *wy = lanes[LambertLanes::wy], *wz = lanes[LambertLanes::wz];
  float* pdf = lanes[LambertLanes::pdf];
#pragma GCC ivdep
  for (size_t k = 0; k < count; ++k) {
    float p;
    const vec3 wi = LambertVertex(vec3(0.0f), vec3(nx[k], ny[k], nz[k])).sample_direction(vec2(udx[k], udy[k]), p);
    wx[k] = wi.x;
    wy[k] = wi.y;
    wz[k] = wi.z;
    pdf[k] = p;
  }
}

// The loops built for each instruction set (GCC vectorises them for its
// widest vectors), chosen by the caller: a test runs each one this machine
// has against the scalar functions.
[[gnu::target("arch=x86-64-v4")]] void lights_v4(const LightSet& lights, LightSampling mode, float pdf_scale,
                                                 size_t count, LambertLanes& lanes) {
  light_lanes(lights, mode, pdf_scale, count, lanes);
}
[[gnu::target("arch=x86-64-v3")]] void lights_v3(const LightSet& lights, LightSampling mode, float pdf_scale,
                                                 size_t count, LambertLanes& lanes) {
  light_lanes(lights, mode, pdf_scale, count, lanes);
}
void lights_v1(const LightSet& lights, LightSampling mode, float pdf_scale, size_t count, LambertLanes& lanes) {
  light_lanes(lights, mode, pdf_scale, count, lanes);
}
[[gnu::target("arch=x86-64-v4")]] void directions_v4(size_t count, LambertLanes& lanes) {
  direction_lanes(count, lanes);
}
[[gnu::target("arch=x86-64-v3")]] void directions_v3(size_t count, LambertLanes& lanes) {
  direction_lanes(count, lanes);
}
void directions_v1(size_t count, LambertLanes& lanes) { direction_lanes(count, lanes); }

}  // namespace

LaneIsa best_lane_isa() {
  static const LaneIsa best = __builtin_cpu_supports("x86-64-v4")   ? LaneIsa::x86_64_v4
                              : __builtin_cpu_supports("x86-64-v3") ? LaneIsa::x86_64_v3
                                                                    : LaneIsa::x86_64;
  return best;
}

void sample_lights_in_lanes(const LightSet& lights, LightSampling mode, float pdf_scale, size_t count,
                            LambertLanes& lanes, LaneIsa isa) {
  switch (isa) {
    case LaneIsa::x86_64_v4: return lights_v4(lights, mode, pdf_scale, count, lanes);
    case LaneIsa::x86_64_v3: return lights_v3(lights, mode, pdf_scale, count, lanes);
    case LaneIsa::x86_64: return lights_v1(lights, mode, pdf_scale, count, lanes);
  }
}

void sample_directions_in_lanes(size_t count, LambertLanes& lanes, LaneIsa isa) {
  switch (isa) {
    case LaneIsa::x86_64_v4: return directions_v4(count, lanes);
    case LaneIsa::x86_64_v3: return directions_v3(count, lanes);
    case LaneIsa::x86_64: return directions_v1(count, lanes);
  }
}

}  // namespace pv::path
