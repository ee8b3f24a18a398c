// The batch loop's lane kernel for all-Lambertian scenes (internal to
// core/): a step's vertices, light samples, shadow rays and BSDF samples
// computed for all of its shaded paths at once, in SIMD lanes, by the very
// functions the scalar loop calls one path at a time (offset_ray_origin,
// sample_light_point, LambertVertex::eval and sample_direction,
// light_contribution, shadow_ray_direction): the same float operations per
// lane, so the same bits. Per path, a chain of sqrt and divisions waited on
// itself; across paths they run side by side.
#pragma once

#include "base/lane_isa.h"
#include "lights/lights.h"
#include "render/settings.h"

#include <cstdint>
#include <memory>

namespace pv::path {

// Float fields in structure-of-arrays form, one slot per path: field f of
// slot k at (*this)[f][k].
class LaneArrays {
 public:
  LaneArrays(size_t fields, size_t capacity)
      : capacity_(capacity), stride_(field_stride(capacity)),
        data_(std::make_unique_for_overwrite<float[]>(stride_ * fields)) {}
  size_t capacity() const { return capacity_; }
  float* operator[](size_t f) { return data_.get() + f * stride_; }
  const float* operator[](size_t f) const { return data_.get() + f * stride_; }
  vec3 get(size_t x, size_t k) const { return vec3((*this)[x][k], (*this)[x + 1][k], (*this)[x + 2][k]); }
  void set(size_t x, size_t k, const vec3& v) {
    (*this)[x][k] = v.x;
    (*this)[x + 1][k] = v.y;
    (*this)[x + 2][k] = v.z;
  }

 private:
  // Floats from one field to the next: the capacity rounded up to a 64-byte
  // line, plus one line. With a stride of a power of two (256 floats, 1 KB,
  // for a 16 x 16 tile; 4 KB for 32 x 32) a slot's fields share their low
  // address bits: they fall in the same few sets of the L1 cache and their
  // stores alias one another's loads (4K aliasing). An odd number of lines
  // spreads them over the sets.
  static size_t field_stride(size_t capacity) { return (capacity + 15) / 16 * 16 + 16; }
  size_t capacity_, stride_;
  std::unique_ptr<float[]> data_;
};

// The Lambert step's slots, one per shaded path of a step.
class LambertLanes : public LaneArrays {
 public:
  enum Field : size_t {
    // in: the hit point, its geometric normal and error bound, wo (world),
    // kd, the light choice's, the light point's and the direction's numbers
    px, py, pz, gx, gy, gz, err, wox, woy, woz, kdx, kdy, kdz, us, ulx, uly, udx, udy,
    // out: the normal on wo's side, the offset origin on wo's side (both
    // rays leave from it), the light sample's contribution and its shadow
    // ray's direction (tmax 1); the next direction and its pdf (0: none)
    nx, ny, nz, ox, oy, oz, cx, cy, cz, sx, sy, sz, wx, wy, wz, pdf,
    kFields
  };
  explicit LambertLanes(size_t capacity)
      : LaneArrays(kFields, capacity), light_(std::make_unique_for_overwrite<uint32_t[]>(capacity)),
        light_ok_(std::make_unique_for_overwrite<int32_t[]>(capacity)) {}
  uint32_t* light() { return light_.get(); }        // out: the light record chosen
  int32_t* light_ok() { return light_ok_.get(); }   // out: the sample reaches a lobe and has a density
  const int32_t* light_ok() const { return light_ok_.get(); }

 private:
  std::unique_ptr<uint32_t[]> light_;
  std::unique_ptr<int32_t[]> light_ok_;
};

// Slots [0, count): the vertex (the normal on wo's side, the offset
// origin), then, with lights (null: no light sample), the light sample (the
// light chosen by choose_light, light_ok, the contribution per unit
// throughput with the light's pdf scaled by pdf_scale as sample_direct
// scales it, the shadow ray of spawn_ray_to), then the cosine-weighted
// direction and its pdf.
void shade_lambert_lanes(const LightSet* lights, LightSampling mode, float pdf_scale, size_t count,
                         LambertLanes& lanes, LaneIsa isa);

}  // namespace pv::path
