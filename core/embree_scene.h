// Loaded Scene -> Embree: one device, one scene of triangle geometry, and the
// two queries the integrator needs.
#pragma once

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

inline constexpr int kPacketSize = 8;

// How Embree builds and traverses the scene.
struct EmbreeOptions {
  // RTC_SCENE_FLAG_ROBUST: watertight triangle tests, so a ray through an
  // edge or a vertex shared by two triangles hits one of them. Off: Embree's
  // faster test can let a ray aimed exactly at a shared edge slip through
  // (measured: 2-3% of rays aimed at edge points, 5-14% at vertices, of
  // closed icospheres). pathview never aims a ray at an edge: every ray has
  // a random direction (jittered camera rays, sampled BSDF directions) or a
  // random end point (light samples), so the chance to fall in that band,
  // about one float ulp wide, is of the order of 1e-7 per edge crossed
  // (0 of 2 million random rays escaped closed spheres of 80 to 20480
  // triangles; Stability.RandomRaysNeverSlipThroughClosedMeshes). Robust
  // mode cost 1.16x the instructions of the whole render (callgrind,
  // Cornell box), so it is off; tests that aim rays at edges turn it on.
  bool robust = false;
};

class EmbreeScene {
 public:
  // Embree reads `scene`'s vertex and index arrays in place: the scene must
  // outlive this object and keep those arrays unchanged.
  explicit EmbreeScene(const Scene& scene, EmbreeOptions options = {});
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // Closest hit along the ray in (0, ray.tmax), via rtcIntersect1.
  std::optional<RayHit> intersect(const Ray& ray) const;
  // Closest hits of up to kPacketSize coherent rays (camera rays of adjacent
  // pixels) at once, via rtcIntersect8: Embree traverses the packet together.
  void intersect_packet(const Ray* rays, int count, std::optional<RayHit>* hits) const;
  // Whether anything blocks the ray in (0, ray.tmax), via rtcOccluded1.
  bool occluded(const Ray& ray) const;

 private:
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::string error_;  // last message from Embree's error callback
};

// Flush denormals to zero for this thread (Embree's recommendation: denormal
// arithmetic is slow and buys nothing here). Call on every render thread.
void set_flush_denormals();

}  // namespace pv
