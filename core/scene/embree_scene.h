// Loaded Scene -> Embree: one device, one scene of triangle geometry, and the
// two queries the integrator needs.
#pragma once

#include "base/enum_names.h"
#include "base/lane_isa.h"
#include "load/load_progress.h"
#include "base/ray.h"
#include "scene/scene.h"

#include <array>
#include <bit>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

typedef struct RTCDeviceTy* RTCDevice;
typedef struct RTCSceneTy* RTCScene;

namespace pv {

struct RayHit {
  float t;
  uint32_t prim;
  float u, v;  // Embree barycentrics: p = (1-u-v) p0 + u p1 + v p2
};

// Hits in structure-of-arrays form, as the batch loop keeps them: hit k is
// (t[k], prim[k], u[k], v[k]), and a miss has prim[k] == kMissed.
inline constexpr uint32_t kMissed = ~0u;
struct HitArrays {
  float* t;
  uint32_t* prim;
  float* u;
  float* v;
  bool hit(size_t k) const { return prim[k] != kMissed; }
  RayHit operator[](size_t k) const { return {t[k], prim[k], u[k], v[k]}; }
  std::optional<RayHit> get(size_t k) const { return hit(k) ? std::optional((*this)[k]) : std::nullopt; }
  void set(size_t k, const std::optional<RayHit>& h) const {
    prim[k] = h ? h->prim : kMissed;
    t[k] = h ? h->t : 0.0f;
    u[k] = h ? h->u : 0.0f;
    v[k] = h ? h->v : 0.0f;
  }
  HitArrays operator+(size_t first) const { return {t + first, prim + first, u + first, v + first}; }
};

// Rays in structure-of-arrays form (the batch loop's lanes): ray k leaves
// (o[0][k], o[1][k], o[2][k]) along (d[0][k], d[1][k], d[2][k]), up to tmax.
struct RayArrays {
  const float* o[3];
  const float* d[3];
  float tmax;
  Ray operator[](size_t k) const { return {vec3(o[0][k], o[1][k], o[2][k]), vec3(d[0][k], d[1][k], d[2][k]), tmax}; }
  RayArrays operator+(size_t first) const {
    return {{o[0] + first, o[1] + first, o[2] + first}, {d[0] + first, d[1] + first, d[2] + first}, tmax};
  }
};

// How a batch of rays goes to Embree (EmbreeScene::intersect_batch and
// occluded_batch): packets of 8 or 16 consecutive rays (rtcIntersect8 / 16,
// rtcOccluded8 / 16).
enum class RayBatchCall { packet8, packet16 };
inline constexpr EnumName<RayBatchCall> kRayBatchCallNames[] = {{RayBatchCall::packet8, "packet8"},
                                                                {RayBatchCall::packet16, "packet16"}};
constexpr std::span<const EnumName<RayBatchCall>> enum_names(RayBatchCall) { return kRayBatchCallNames; }

enum class BvhQuality { low, medium, high };
inline constexpr EnumName<BvhQuality> kBvhQualityNames[] = {
    {BvhQuality::low, "low"}, {BvhQuality::medium, "medium"}, {BvhQuality::high, "high"}};
constexpr std::span<const EnumName<BvhQuality>> enum_names(BvhQuality) { return kBvhQualityNames; }

// How Embree builds and traverses the scene.
struct EmbreeOptions {
  // RTC_SCENE_FLAG_ROBUST: watertight triangle tests, so a ray through an
  // edge or a vertex shared by two triangles hits one of them, and hit
  // distances stay within the error bounds the ray offsets assume. Unset:
  // decided from the scene by needs_robust_traversal().
  std::optional<bool> robust;
  // Embree's BVH build quality. high (RTC_BUILD_QUALITY_HIGH, spatial
  // splits) traces fastest; medium builds about 4x faster (a bumpy
  // 980 000-triangle grid: 0.30-0.44 s against 1.13-1.61 s here) and traces
  // about 5% slower. Unset: high; the viewer picks medium for large scenes,
  // where the build holds up the first image.
  std::optional<BvhQuality> quality;
  // Embree quads made of the loader's triangles (pair_triangles): Embree
  // then traverses about half the primitives and tests a quad's two halves
  // together; each hit is reported on the triangle it lies in, with that
  // triangle's barycentrics. Cornell box: 1.048x paths/s; Cornell box +
  // a 1e6-triangle UV sphere: 1.052x; a UV sphere's BVH built in
  // 0.54-0.63x the time. Unset: quads when at least half the triangles are
  // in pairs; true: quads however few pair up. Never in a scene with
  // cut-outs (the filter looks up the hit's triangle).
  std::optional<bool> quads;
};

// Quads from a triangle list: two consecutive triangles that share an edge,
// in the same winding, become one quad (the loader's triangulation of a quad
// face gives such pairs); any other triangle becomes a quad whose last
// vertex repeats its third, which Embree intersects as that triangle alone.
// Embree splits a quad (v0, v1, v2, v3) into the halves (v0, v1, v3) and
// (v2, v3, v1), the pair's shared edge v1-v3, and reports a hit's u, v over
// the whole quad (u along v0 -> v1, v along v0 -> v3).
struct QuadTriangles {
  uint32_t first;  // the triangle of the half (v0, v1, v3); first + 1 is (v2, v3, v1) when paired
  // Where each half's vertices start in its triangle: half h's vertex
  // (v0, v1, v3 or v2, v3, v1)[m] is vertex (rotation[h] + m) mod 3 of its triangle.
  uint8_t rotation[2];
  bool paired;
  uint8_t unused = 0;  // no padding: the packets' lanes read bytes 4-7 as one word
};
struct QuadMesh {
  std::vector<std::array<uint32_t, 4>> quads;  // Embree's index buffer (RTC_FORMAT_UINT4)
  std::vector<QuadTriangles> triangles;        // per quad
};
QuadMesh pair_triangles(const std::vector<uvec3>& triangles);
// The quads of pair_triangles(triangles) made of two triangles, counted
// without building them.
size_t count_triangle_pairs(const std::vector<uvec3>& triangles);

// A hit on quad q at Embree's (u, v), as the hit on its triangle. Both
// halves' weights are computed and one is selected by a bit mask: which half
// a ray hits is a coin toss, and as a branch (GCC keeps one for a float
// select) it was mispredicted half the time (Cornell box: the batch loop's
// intersect_batch 9% of the render's samples with the branch, 6% without;
// paths/s against triangles 1.014 -> 1.048).
inline RayHit triangle_hit(const QuadTriangles& q, float t, float u, float v) {
  const bool second = q.paired && u + v > 1.0f;
  const uint32_t m = 0u - uint32_t(second);
  const auto pick = [m](float if_second, float if_first) {
    return std::bit_cast<float>((std::bit_cast<uint32_t>(if_second) & m) | (std::bit_cast<uint32_t>(if_first) & ~m));
  };
  // The half's barycentric weights of its vertices (v0, v1, v3) or (v2, v3, v1).
  const float w[3] = {pick(u + v - 1.0f, 1.0f - u - v), pick(1.0f - u, u), pick(1.0f - v, v)};
  // The triangle's vertex j is the half's vertex (j - r) mod 3: its
  // barycentrics (of vertices 1 and 2) are (w1, w2), (w0, w1) or (w2, w0).
  constexpr uint8_t kU[3] = {1, 0, 2}, kV[3] = {2, 1, 0};
  const uint8_t r = q.rotation[second];
  return RayHit{t, q.first + uint32_t(second), w[kU[r]], w[kV[r]]};
}

// triangle_hit for n hits as Embree returns a packet's (lanes of geometry
// ID, quad, distance, u, v; a miss has RTC_INVALID_GEOMETRY_ID) into
// hits[0..n), in SIMD lanes for `isa`: additions and selects only, so the
// same bits. On the Cornell box triangle_hit, one hit at a time into an
// std::optional<RayHit>, took 2.4% of the render's samples; this 1.2%.
void quad_hits(const QuadTriangles* quads, const unsigned* geom, const unsigned* prim, const float* t, const float* u,
               const float* v, size_t n, const HitArrays& hits, LaneIsa isa);

// The build quality for a scene opened interactively, where the build holds
// up the first image: medium above kFastBuildTriangles (about 0.3 s of build
// saved per 250 000 triangles, tracing a few percent slower), else high.
inline constexpr size_t kFastBuildTriangles = 250000;
inline BvhQuality interactive_bvh_quality(size_t triangles) {
  return triangles > kFastBuildTriangles ? BvhQuality::medium : BvhQuality::high;
}

// Whether a scene needs Embree's robust mode. Without it Embree's faster
// test can let a ray aimed exactly at a shared edge slip through (measured:
// 2-3% of rays aimed at edge points, 5-14% at vertices of closed
// icospheres), but pathview never aims a ray at an edge: every ray has a
// random direction (jittered camera rays, sampled BSDF directions) or a
// random end point (light samples), and 0 of 2 million random rays escaped
// closed spheres of 80 to 20480 triangles
// (Stability.RandomRaysNeverSlipThroughClosedMeshes). What the fast test
// does break is its distance error on triangles only a few float steps
// across: a triangle 0.005 wide 2000 units from the origin (about 20 ulps)
// blocked 9 of 100 shadow rays to its light, in front of the offset origin
// (Stability.SpawnedRaysNeverRehitTheirTriangle). So robust mode is used
// when some triangle's longest edge is below 2^-12 of its largest
// coordinate (fewer than about 2048 ulps across); the Cornell box, its
// scaled and translated copies in the stability tests, and generated
// meshes up to 1e7 triangles are far above that. Robust mode costs about
// 1.16x the instructions of a whole Cornell box render (callgrind).
bool needs_robust_traversal(const Scene& scene);
inline constexpr float kRobustEdgeToCoordinate = 1.0f / 4096.0f;

class EmbreeScene {
 public:
  // Embree reads `scene`'s vertex and index arrays in place: the scene must
  // outlive this object and keep those arrays unchanged. `progress`, if
  // given, follows the BVH build (Embree's progress monitor).
  explicit EmbreeScene(const Scene& scene, EmbreeOptions options = {}, LoadProgress* progress = nullptr);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // Closest hit along the ray in (0, ray.tmax), via rtcIntersect1.
  std::optional<RayHit> intersect(const Ray& ray) const;
  // Whether anything blocks the ray in (0, ray.tmax), via rtcOccluded1.
  bool occluded(const Ray& ray) const;
  // Whether the ray hits anything, via rtcIntersect1 alone: the closest
  // hit is found but no RayHit is made of it (no quad's triangle chosen).
  // The bench's limit, Embree by itself.
  bool intersect_only(const Ray& ray) const;
  // The same for `count` rays at once, in `call`'s packets: hits[k] is
  // intersect(rays[k]), blocked[k] is occluded(rays[k]). `coherent`
  // tells Embree the rays are coherent (camera rays of adjacent pixels).
  void intersect_batch(const Ray* rays, size_t count, std::optional<RayHit>* hits, RayBatchCall call,
                       bool coherent = false) const;
  // The same into arrays (the batch loop's form, which packets fill without
  // a copy per hit).
  void intersect_batch(const Ray* rays, size_t count, const HitArrays& hits, RayBatchCall call,
                       bool coherent = false) const;
  void occluded_batch(const Ray* rays, size_t count, bool* blocked, RayBatchCall call) const;
  // The same from arrays (packets filled by a copy per field).
  void intersect_batch(const RayArrays& rays, size_t count, const HitArrays& hits, RayBatchCall call,
                       bool coherent = false) const;
  void occluded_batch(const RayArrays& rays, size_t count, bool* blocked, RayBatchCall call) const;
  // Rays per packet Embree traverses natively on this CPU: 16 with AVX-512
  // (RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED), else 8.
  int native_packet_width() const { return native_packet_width_; }
  // Whether Embree runs in robust mode (EmbreeOptions).
  bool robust() const { return robust_; }
  BvhQuality quality() const { return quality_; }
  // Whether Embree holds quads (EmbreeOptions::quads).
  bool quads() const { return !quads_.triangles.empty(); }

 private:
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::string error_;  // last message from Embree's error callback
  QuadMesh quads_;     // empty unless Embree holds quads
  RayHit hit_of(float t, uint32_t prim, float u, float v) const {
    return quads_.triangles.empty() ? RayHit{t, prim, u, v} : triangle_hit(quads_.triangles[prim], t, u, v);
  }
  // A packet's hits (Embree's lanes) as hits[0..n): triangle hits
  // (quad_hits) when Embree holds quads.
  template <class HitW>
  void packet_hits(const HitW& hit, const float* tfar, int n, const HitArrays& hits) const;
  // intersect_batch / occluded_batch for rays as Ray structs or as RayArrays.
  template <class Rays>
  void intersect_in_packets(const Rays& rays, size_t count, const HitArrays& hits, RayBatchCall call,
                            bool coherent) const;
  template <class Rays>
  void occluded_in_packets(const Rays& rays, size_t count, bool* blocked, RayBatchCall call) const;
  bool robust_ = true;
  int native_packet_width_ = 8;
  BvhQuality quality_ = BvhQuality::high;
};

// Denormals flushed to zero on this thread while it lives (Embree's
// recommendation: denormal arithmetic is slow and buys nothing here), then
// the thread's own mode back: a tile may run on the caller's thread (TBB's
// arena takes it in), whose later arithmetic must not change by rendering.
class FlushDenormalsScope {
 public:
  FlushDenormalsScope();
  ~FlushDenormalsScope();
  FlushDenormalsScope(const FlushDenormalsScope&) = delete;
  FlushDenormalsScope& operator=(const FlushDenormalsScope&) = delete;

 private:
  unsigned saved_csr_;
};

}  // namespace pv
