// The batch loop's lane kernel for all-Lambertian scenes (internal to
// core/): a step's light samples and BSDF samples computed for all of its
// shaded paths at once, in SIMD lanes, by the very functions the scalar loop
// calls one path at a time (sample_light_point, LambertVertex::eval and
// sample_direction, light_contribution): the same float operations per
// lane, so the same bits. Per path, a chain of sqrt and divisions waited on
// itself; across paths they run side by side.
#pragma once

#include "settings.h"
#include "lights.h"

#include <cstdint>
#include <memory>

namespace pv::path {

// Structure of arrays, one slot per shaded path of a step.
class LambertLanes {
 public:
  enum Field : size_t {
    // in: the hit point, the normal on wo's side, kd, the light choice's,
    // the light point's and the direction's numbers
    px, py, pz, nx, ny, nz, kdx, kdy, kdz, us, ulx, uly, udx, udy,
    // out: the light sample's contribution and point; the next direction
    // and its pdf (0: none)
    cx, cy, cz, lx, ly, lz, wx, wy, wz, pdf,
    kFields
  };
  explicit LambertLanes(size_t capacity)
      : capacity_(capacity), data_(std::make_unique<float[]>(capacity * kFields)),
        light_(std::make_unique<uint32_t[]>(capacity)), light_ok_(std::make_unique<int32_t[]>(capacity)) {}
  float* operator[](Field f) { return data_.get() + f * capacity_; }
  const float* operator[](Field f) const { return data_.get() + f * capacity_; }
  uint32_t* light() { return light_.get(); }        // out: the light record chosen
  int32_t* light_ok() { return light_ok_.get(); }   // out: the sample reaches a lobe and has a density
  const uint32_t* light() const { return light_.get(); }
  const int32_t* light_ok() const { return light_ok_.get(); }

 private:
  size_t capacity_;
  std::unique_ptr<float[]> data_;
  std::unique_ptr<uint32_t[]> light_;
  std::unique_ptr<int32_t[]> light_ok_;
};

// The instruction sets the kernel is built for (GCC's x86-64 levels:
// SSE2; AVX2 and FMA; AVX-512), and the best this machine runs.
enum class LaneIsa { x86_64, x86_64_v3, x86_64_v4 };
LaneIsa best_lane_isa();

// Light samples of slots [0, count): the light chosen (choose_light),
// light_ok, the contribution (per unit throughput, the light's pdf scaled by
// pdf_scale as sample_direct scales it) and the light point.
void sample_lights_in_lanes(const LightSet& lights, LightSampling mode, float pdf_scale, size_t count,
                            LambertLanes& lanes, LaneIsa isa);
// Cosine-weighted directions of slots [0, count), and their pdfs.
void sample_directions_in_lanes(size_t count, LambertLanes& lanes, LaneIsa isa);

}  // namespace pv::path
