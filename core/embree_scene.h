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

class EmbreeScene {
 public:
  // Embree reads `scene`'s vertex and index arrays in place: the scene must
  // outlive this object and keep those arrays unchanged.
  explicit EmbreeScene(const Scene& scene);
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
