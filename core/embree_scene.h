// Loaded Scene -> Embree: one device, one scene of triangle geometry, and the
// two queries the integrator needs.
#pragma once

#include "load_progress.h"
#include "ray.h"
#include "scene.h"

#include <cstdint>
#include <optional>
#include <string>

typedef struct RTCDeviceTy* RTCDevice;
typedef struct RTCSceneTy* RTCScene;

namespace pv {

struct RayHit {
  float t;
  uint32_t prim;
  float u, v;  // Embree barycentrics: p = (1-u-v) p0 + u p1 + v p2
};

// How a batch of rays goes to Embree (EmbreeScene::intersect_batch and
// occluded_batch): one rtcIntersect1 / rtcOccluded1 per ray; a stream
// (rtcIntersect1M / rtcOccluded1M) marked incoherent or coherent; or packets
// of 8 or 16 consecutive rays (rtcIntersect8 / 16).
enum class RayBatchCall { single, stream_incoherent, stream_coherent, packet8, packet16 };
const char* to_string(RayBatchCall c);
std::optional<RayBatchCall> parse_ray_batch_call(const std::string& s);

enum class BvhQuality { low, medium, high };
const char* to_string(BvhQuality q);
std::optional<BvhQuality> parse_bvh_quality(const std::string& s);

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
};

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
  // The same for `count` rays at once, by `call`: hits[k] is intersect(rays[k]),
  // blocked[k] is occluded(rays[k]), whichever call traced them. `coherent`
  // tells Embree the rays are coherent (camera rays of adjacent pixels).
  void intersect_batch(const Ray* rays, size_t count, std::optional<RayHit>* hits, RayBatchCall call,
                       bool coherent = false) const;
  void occluded_batch(const Ray* rays, size_t count, bool* blocked, RayBatchCall call) const;
  // Rays per packet Embree traverses natively on this CPU: 16 with AVX-512
  // (RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED), else 8.
  int native_packet_width() const { return native_packet_width_; }
  // Whether Embree runs in robust mode (EmbreeOptions).
  bool robust() const { return robust_; }
  BvhQuality quality() const { return quality_; }

 private:
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::string error_;  // last message from Embree's error callback
  bool robust_ = true;
  int native_packet_width_ = 8;
  BvhQuality quality_ = BvhQuality::high;
};

// Flush denormals to zero for this thread (Embree's recommendation: denormal
// arithmetic is slow and buys nothing here). Call on every render thread.
void set_flush_denormals();

}  // namespace pv
