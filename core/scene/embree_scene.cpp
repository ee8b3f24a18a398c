#include "scene/embree_scene.h"

#include "base/enum_names.h"
#include "base/parallel.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include "sampling/rng.h"

#include <bit>
#include <cstring>
#include <string>
#include <type_traits>

namespace pv {
namespace {

void on_embree_error(void* user, RTCError code, const char* message) {
  auto* last = static_cast<std::string*>(user);
  if (last) *last = std::string("Embree error ") + std::to_string(int(code)) + ": " + (message ? message : "");
}

// Alpha cut-outs: Embree asks before it accepts a hit (closest-hit and
// occlusion queries alike, single rays and packets); a hit on a cut-out
// material is kept with probability coverage_at, decided by a hash of the
// ray and the triangle, so a query is repeatable and partial coverage is
// unbiased (a Bernoulli estimate of the transmittance, as pbrt-v4 does).
void cut_out_filter(const RTCFilterFunctionNArguments* args) {
  const auto* scene = static_cast<const Scene*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const uint32_t prim = RTCHitN_primID(args->hit, args->N, i);
    if (!scene->material_of(prim).cut_out()) continue;
    const float coverage = coverage_at(*scene, prim, RTCHitN_u(args->hit, args->N, i), RTCHitN_v(args->hit, args->N, i));
    if (coverage >= 1.0f) continue;
    uint64_t h = mix_bits(uint64_t(prim) + 0x9e3779b97f4a7c15ULL);
    for (float f : {RTCRayN_org_x(args->ray, args->N, i), RTCRayN_org_y(args->ray, args->N, i),
                    RTCRayN_org_z(args->ray, args->N, i), RTCRayN_dir_x(args->ray, args->N, i),
                    RTCRayN_dir_y(args->ray, args->N, i), RTCRayN_dir_z(args->ray, args->N, i)})
      h = mix_bits(h ^ std::bit_cast<uint32_t>(f));
    const float u = float(h >> 40) * 0x1p-24f;
    if (u >= coverage) args->valid[i] = 0;  // the ray passes here
  }
}

}  // namespace

namespace {
// Whether triangles i and i + 1 make a quad; if so, the quad and its halves.
bool pair_at(const std::vector<uvec3>& triangles, size_t i, std::array<uint32_t, 4>& quad, QuadTriangles& halves) {
  const auto distinct = [](const uvec3& t) { return t.x != t.y && t.y != t.z && t.z != t.x; };
  if (i + 1 >= triangles.size() || !distinct(triangles[i]) || !distinct(triangles[i + 1])) return false;
  const uvec3 t0 = triangles[i], t1 = triangles[i + 1];
  // t0 as (o0, p, q), o0 its vertex that t1 lacks; t1 must then be
  // (o1, q, p): the edge p-q shared, walked the other way.
  for (int r0 = 0; r0 < 3; ++r0) {
    const uint32_t o0 = t0[r0], p = t0[(r0 + 1) % 3], q = t0[(r0 + 2) % 3];
    if (o0 == t1.x || o0 == t1.y || o0 == t1.z) continue;
    for (int r1 = 0; r1 < 3; ++r1) {
      if (t1[(r1 + 1) % 3] != q || t1[(r1 + 2) % 3] != p) continue;
      quad = {o0, p, t1[r1], q};
      halves = {uint32_t(i), {uint8_t(r0), uint8_t(r1)}, true};
      return true;
    }
  }
  return false;
}
}  // namespace

size_t count_triangle_pairs(const std::vector<uvec3>& triangles) {
  size_t pairs = 0;
  std::array<uint32_t, 4> quad;
  QuadTriangles halves;
  for (size_t i = 0; i < triangles.size(); ++i)
    if (pair_at(triangles, i, quad, halves)) ++pairs, ++i;
  return pairs;
}

QuadMesh pair_triangles(const std::vector<uvec3>& triangles) {
  QuadMesh m;
  // As many quads as pairs when every triangle is in one (the case the
  // scene takes quads for); the vectors grow if fewer are.
  m.quads.reserve(triangles.size() / 2 + 1);
  m.triangles.reserve(triangles.size() / 2 + 1);
  std::array<uint32_t, 4> quad;
  QuadTriangles halves;
  for (size_t i = 0; i < triangles.size(); ++i) {
    if (pair_at(triangles, i, quad, halves)) {
      m.quads.push_back(quad);
      m.triangles.push_back(halves);
      ++i;
    } else {
      const uvec3 t = triangles[i];
      m.quads.push_back({t.x, t.y, t.z, t.z});
      m.triangles.push_back({uint32_t(i), {0, 0}, false});
    }
  }
  return m;
}

namespace {

// triangle_hit in SIMD lanes, each step a select, so GCC makes the loop
// vector code (the quads' records gathered). Misses read quad 0.
static_assert(sizeof(QuadTriangles) == 8 && std::is_standard_layout_v<QuadTriangles>);
[[gnu::always_inline]] inline void quad_hits_lanes(const QuadTriangles* quads, const unsigned* geom,
                                                   const unsigned* prim, const float* t, const float* u_in,
                                                   const float* v_in, size_t n, const HitArrays& hits) {
  // A record as two words, `first` and its other bytes (may_alias: read
  // through another type, as memcpy would, but in a form GCC gathers).
  typedef uint32_t __attribute__((__may_alias__)) Word;
  const auto* words = reinterpret_cast<const Word*>(quads);
PV_IVDEP
  for (size_t k = 0; k < n; ++k) {
    const uint32_t hit_mask = 0u - uint32_t(geom[k] != RTC_INVALID_GEOMETRY_ID);
    const uint32_t q = prim[k] & hit_mask;
    // info: rotation[0], rotation[1], paired, 0 (little-endian)
    const uint32_t first_triangle = words[2 * size_t(q)], info = words[2 * size_t(q) + 1];
    const float u = u_in[k], v = v_in[k];
    const bool second = ((info & 0xff0000u) != 0) & (u + v > 1.0f);
    const uint32_t r = second ? (info >> 8) & 0xffu : info & 0xffu;
    const float w0 = second ? u + v - 1.0f : 1.0f - u - v;
    const float w1 = second ? 1.0f - u : u;
    const float w2 = second ? 1.0f - v : v;
    // triangle_hit's kU, kV: (w1, w2), (w0, w1) or (w2, w0) by rotation
    hits.u[k] = r == 0 ? w1 : r == 1 ? w0 : w2;
    hits.v[k] = r == 0 ? w2 : r == 1 ? w1 : w0;
    hits.t[k] = t[k];
    hits.prim[k] = (first_triangle + uint32_t(second)) | ~hit_mask;  // kMissed for a miss
  }
}
[[gnu::target("arch=x86-64-v4")]] void quad_hits_v4(const QuadTriangles* q, const unsigned* g, const unsigned* p,
                                                    const float* t, const float* u, const float* v, size_t n,
                                                    const HitArrays& h) {
  quad_hits_lanes(q, g, p, t, u, v, n, h);
}
[[gnu::target("arch=x86-64-v3")]] void quad_hits_v3(const QuadTriangles* q, const unsigned* g, const unsigned* p,
                                                    const float* t, const float* u, const float* v, size_t n,
                                                    const HitArrays& h) {
  quad_hits_lanes(q, g, p, t, u, v, n, h);
}
void quad_hits_v1(const QuadTriangles* q, const unsigned* g, const unsigned* p, const float* t, const float* u,
                  const float* v, size_t n, const HitArrays& h) {
  quad_hits_lanes(q, g, p, t, u, v, n, h);
}

}  // namespace

void quad_hits(const QuadTriangles* quads, const unsigned* geom, const unsigned* prim, const float* t, const float* u,
               const float* v, size_t n, const HitArrays& hits, LaneIsa isa) {
  switch (isa) {
    case LaneIsa::x86_64_v4: return quad_hits_v4(quads, geom, prim, t, u, v, n, hits);
    case LaneIsa::x86_64_v3: return quad_hits_v3(quads, geom, prim, t, u, v, n, hits);
    case LaneIsa::x86_64: return quad_hits_v1(quads, geom, prim, t, u, v, n, hits);
  }
}

FlushDenormalsScope::FlushDenormalsScope() : saved_csr_(_mm_getcsr()) {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}
FlushDenormalsScope::~FlushDenormalsScope() { _mm_setcsr(saved_csr_); }

bool needs_robust_traversal(const Scene& scene) {
  for (const uvec3& t : scene.triangles) {
    const vec3 a = scene.positions[t.x], b = scene.positions[t.y], c = scene.positions[t.z];
    const float edge2 = std::max({glm::dot(b - a, b - a), glm::dot(c - b, c - b), glm::dot(a - c, a - c)});
    const vec3 m = glm::max(glm::max(glm::abs(a), glm::abs(b)), glm::abs(c));
    const float coord = std::max({m.x, m.y, m.z});
    const float limit = kRobustEdgeToCoordinate * coord;
    if (edge2 < limit * limit) return true;
  }
  return false;
}

namespace {
bool on_build_progress(void* user, double fraction) {
  static_cast<LoadProgress*>(user)->fraction.store(float(fraction), std::memory_order_relaxed);
  tsan_release(user);  // read and freed after rtcCommitScene returns
  return true;  // never cancels
}
}  // namespace

EmbreeScene::EmbreeScene(const Scene& scene, EmbreeOptions options, LoadProgress* progress) {
  device_ = rtcNewDevice(nullptr);
  if (!device_) throw SceneError("cannot create Embree device (error " + std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
  rtcSetDeviceErrorFunction(device_, on_embree_error, &error_);
  native_packet_width_ = rtcGetDeviceProperty(device_, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED) ? 16 : 8;

  scene_ = rtcNewScene(device_);
  // Robust mode: watertight edges, so no light leaks between adjacent triangles.
  robust_ = options.robust.value_or(needs_robust_traversal(scene));
  rtcSetSceneFlags(scene_, robust_ ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE);
  quality_ = options.quality.value_or(BvhQuality::high);
  const RTCBuildQuality quality = quality_ == BvhQuality::low      ? RTC_BUILD_QUALITY_LOW
                                  : quality_ == BvhQuality::medium ? RTC_BUILD_QUALITY_MEDIUM
                                                                   : RTC_BUILD_QUALITY_HIGH;
  rtcSetSceneBuildQuality(scene_, quality);

  // Quads where at least half the triangles are in pairs (EmbreeOptions::quads),
  // counted first so that a mesh of lone triangles allocates nothing.
  if (!scene.features.cut_outs &&
      (options.quads ? *options.quads : 4 * count_triangle_pairs(scene.triangles) >= scene.triangles.size()))
    quads_ = pair_triangles(scene.triangles);
  RTCGeometry geom = rtcNewGeometry(device_, quads() ? RTC_GEOMETRY_TYPE_QUAD : RTC_GEOMETRY_TYPE_TRIANGLE);
  // Embree reads the scene's own arrays rather than copies (about 18 of the
  // ~126 bytes a triangle costs). Vertices are read with 16-byte loads, so the
  // vertex array needs 4 readable bytes past its end: make_scene reserves one
  // more vertex; a Scene without that room (a copy) is copied into Embree.
  bool ok = true;
  if (scene.positions.capacity() > scene.positions.size()) {
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, scene.positions.data(), 0,
                               sizeof(vec3), scene.positions.size());
  } else if (auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
                 geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, sizeof(vec3), scene.positions.size()))) {
    std::memcpy(vertices, scene.positions.data(), scene.positions.size() * sizeof(vec3));
  } else {
    ok = false;
  }
  if (quads())
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT4, quads_.quads.data(), 0,
                               sizeof(quads_.quads[0]), quads_.quads.size());
  else
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, scene.triangles.data(), 0,
                               sizeof(uvec3), scene.triangles.size());
  if (!ok || !error_.empty()) {
    rtcReleaseGeometry(geom);
    const std::string why = error_;
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
    throw SceneError("cannot set up Embree buffers (" + why + ")");
  }
  // Only a scene with cut-outs pays for the filter (its prim is a triangle:
  // such a scene keeps triangles).
  if (scene.features.cut_outs) {
    rtcSetGeometryUserData(geom, const_cast<Scene*>(&scene));
    rtcSetGeometryIntersectFilterFunction(geom, cut_out_filter);
    rtcSetGeometryOccludedFilterFunction(geom, cut_out_filter);
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene_, geom);
  rtcReleaseGeometry(geom);
  if (progress) {
    progress->begin(LoadProgress::Stage::bvh);
    rtcSetSceneProgressMonitorFunction(scene_, on_build_progress, progress);
  }
  rtcCommitScene(scene_);
  if (progress) tsan_acquire(progress);  // the callbacks' writes, joined inside Embree
  if (!error_.empty()) {
    const std::string why = error_;
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
    throw SceneError("cannot build Embree scene: " + why);
  }
}

EmbreeScene::~EmbreeScene() {
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
}

namespace {

void set_ray(RTCRay& r, const Ray& ray) {
  r.org_x = ray.o.x;
  r.org_y = ray.o.y;
  r.org_z = ray.o.z;
  r.dir_x = ray.d.x;
  r.dir_y = ray.d.y;
  r.dir_z = ray.d.z;
  r.tnear = 0.0f;
  r.tfar = ray.tmax;
  r.time = 0.0f;
  r.mask = 0xffffffffu;
  r.id = 0;
  r.flags = 0;
}

// A packet of W rays (RTCRayHit8 / 16, RTCRay8 / 16). Embree reads but
// never writes tnear, time, mask, id and flags, so a call sets them once
// for all its packets; each packet then sets its lanes' origin, direction,
// tfar and validity (lanes past count off, holding the first lane's ray).
template <int W, class RayW>
void set_packet_constants(RayW& r) {
  for (int k = 0; k < W; ++k) {
    r.tnear[k] = 0.0f;
    r.time[k] = 0.0f;
    r.mask[k] = 0xffffffffu;
    r.id[k] = unsigned(k);
    r.flags[k] = 0;
  }
}
template <int W, class RayW>
void set_packet_rays(RayW& r, int* valid, const Ray* rays, int count) {
  for (int k = 0; k < W; ++k) {
    const bool on = k < count;
    const Ray& ray = rays[on ? k : 0];
    valid[k] = on ? -1 : 0;
    r.org_x[k] = ray.o.x;
    r.org_y[k] = ray.o.y;
    r.org_z[k] = ray.o.z;
    r.dir_x[k] = ray.d.x;
    r.dir_y[k] = ray.d.y;
    r.dir_z[k] = ray.d.z;
    r.tfar[k] = ray.tmax;
  }
}

// (From arrays: a copy per field; lanes past count hold the first ray.)
template <int W, class RayW>
void set_packet_rays(RayW& r, int* valid, const RayArrays& rays, int count) {
  float* const to[6] = {r.org_x, r.org_y, r.org_z, r.dir_x, r.dir_y, r.dir_z};
  const float* const from[6] = {rays.o[0], rays.o[1], rays.o[2], rays.d[0], rays.d[1], rays.d[2]};
  for (int f = 0; f < 6; ++f) {
    if (count == W) {
      std::memcpy(to[f], from[f], W * sizeof(float));  // (a fixed size: inlined, not a call)
    } else {
      for (int k = 0; k < W; ++k) to[f][k] = from[f][k < count ? k : 0];
    }
  }
  for (int k = 0; k < W; ++k) {
    valid[k] = k < count ? -1 : 0;
    r.tfar[k] = rays.tmax;
  }
}

template <int W, class RayHitW, class Rays, class Intersect, class PacketHits>
void intersect_packets(const Rays& rays, size_t count, const HitArrays& hits, Intersect&& intersect,
                       const PacketHits& packet_hits) {
  alignas(64) RayHitW rh;
  alignas(64) int valid[W];
  set_packet_constants<W>(rh.ray);
  for (size_t first = 0; first < count; first += W) {
    const int n = int(std::min(count - first, size_t(W)));
    set_packet_rays<W>(rh.ray, valid, rays + first, n);
    for (int k = 0; k < W; ++k) {
      rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
    }
    intersect(valid, rh);
    packet_hits(rh.hit, rh.ray.tfar, n, hits + first);
  }
}

template <int W, class RayW, class Rays, class Occluded>
void occluded_packets(const Rays& rays, size_t count, bool* blocked, Occluded&& occluded) {
  alignas(64) RayW r;
  alignas(64) int valid[W];
  set_packet_constants<W>(r);
  for (size_t first = 0; first < count; first += W) {
    const int n = int(std::min(count - first, size_t(W)));
    set_packet_rays<W>(r, valid, rays + first, n);
    occluded(valid, r);
    for (int k = 0; k < n; ++k) blocked[first + size_t(k)] = r.tfar[k] < 0.0f;
  }
}

}  // namespace

namespace {

// One rtcIntersect1 of a ray, Embree's hit as it gives it.
RTCRayHit intersect1(RTCScene scene, const Ray& ray) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  set_ray(rh.ray, ray);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene, &ctx, &rh);
  return rh;
}

}  // namespace

std::optional<RayHit> EmbreeScene::intersect(const Ray& ray) const {
  const RTCRayHit rh = intersect1(scene_, ray);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  return hit_of(rh.ray.tfar, rh.hit.primID, rh.hit.u, rh.hit.v);
}

bool EmbreeScene::intersect_only(const Ray& ray) const {
  return intersect1(scene_, ray).hit.geomID != RTC_INVALID_GEOMETRY_ID;
}

bool EmbreeScene::occluded(const Ray& ray) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r;
  set_ray(r, ray);
  rtcOccluded1(scene_, &ctx, &r);
  return r.tfar < 0.0f;  // Embree sets tfar to -inf on a hit
}

template <class HitW>
void EmbreeScene::packet_hits(const HitW& hit, const float* tfar, int n, const HitArrays& hits) const {
  if (quads())
    return quad_hits(quads_.triangles.data(), hit.geomID, hit.primID, tfar, hit.u, hit.v, size_t(n), hits,
                     best_lane_isa());
  for (int k = 0; k < n; ++k) {
    hits.prim[k] = hit.geomID[k] == RTC_INVALID_GEOMETRY_ID ? kMissed : hit.primID[k];
    hits.t[k] = tfar[k];
    hits.u[k] = hit.u[k];
    hits.v[k] = hit.v[k];
  }
}

void EmbreeScene::intersect_batch(const Ray* rays, size_t count, std::optional<RayHit>* hits, RayBatchCall call,
                                  bool coherent) const {
  constexpr size_t kChunk = 64;
  float t[kChunk], u[kChunk], v[kChunk];
  uint32_t prim[kChunk];
  const HitArrays arrays{t, prim, u, v};
  for (size_t first = 0; first < count; first += kChunk) {
    const size_t n = std::min(kChunk, count - first);
    intersect_batch(rays + first, n, arrays, call, coherent);
    for (size_t k = 0; k < n; ++k) hits[first + k] = arrays.get(k);
  }
}

template <class Rays>
void EmbreeScene::intersect_in_packets(const Rays& rays, size_t count, const HitArrays& hits, RayBatchCall call,
                                       bool coherent) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  if (coherent) ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  const auto packet_hits = [this](const auto& hit, const float* t, int n, const HitArrays& out) {
    this->packet_hits(hit, t, n, out);
  };
  if (call == RayBatchCall::packet8) {
    intersect_packets<8, RTCRayHit8>(
        rays, count, hits, [&](int* valid, RTCRayHit8& rh) { rtcIntersect8(valid, scene_, &ctx, &rh); }, packet_hits);
  } else {
    intersect_packets<16, RTCRayHit16>(
        rays, count, hits, [&](int* valid, RTCRayHit16& rh) { rtcIntersect16(valid, scene_, &ctx, &rh); },
        packet_hits);
  }
}

template <class Rays>
void EmbreeScene::occluded_in_packets(const Rays& rays, size_t count, bool* blocked, RayBatchCall call) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  if (call == RayBatchCall::packet8) {
    occluded_packets<8, RTCRay8>(rays, count, blocked,
                                 [&](int* valid, RTCRay8& r) { rtcOccluded8(valid, scene_, &ctx, &r); });
  } else {
    occluded_packets<16, RTCRay16>(rays, count, blocked,
                                   [&](int* valid, RTCRay16& r) { rtcOccluded16(valid, scene_, &ctx, &r); });
  }
}

void EmbreeScene::intersect_batch(const Ray* rays, size_t count, const HitArrays& hits, RayBatchCall call,
                                  bool coherent) const {
  intersect_in_packets(rays, count, hits, call, coherent);
}
void EmbreeScene::occluded_batch(const Ray* rays, size_t count, bool* blocked, RayBatchCall call) const {
  occluded_in_packets(rays, count, blocked, call);
}
void EmbreeScene::intersect_batch(const RayArrays& rays, size_t count, const HitArrays& hits, RayBatchCall call,
                                  bool coherent) const {
  intersect_in_packets(rays, count, hits, call, coherent);
}
void EmbreeScene::occluded_batch(const RayArrays& rays, size_t count, bool* blocked, RayBatchCall call) const {
  occluded_in_packets(rays, count, blocked, call);
}

}  // namespace pv
