// The thin-lens camera (Camera::ray): a pinhole bit for bit without an
// aperture; with one, points on the plane in focus image to one film point
// whatever the lens sample, and other points spread over the circle of
// confusion; the focus found under a pixel (surface_depth).
#include "load/load_obj.h"
#include "render/renderer.h"
#include "sampling/rng.h"
#include "sampling/sampling.h"
#include "scene/camera.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>

namespace pv {
namespace {

constexpr int kWidth = 320, kHeight = 240;
const std::string kCornell = std::string(PATHVIEW_ASSETS_DIR) + "/cornell-box/cornell-box.obj";

CameraSpec lens_spec(float aperture, std::optional<float> focus) {
  CameraSpec c{{1.0f, 2.0f, 10.0f}, {0.5f, 1.5f, 0.0f}, {0.0f, 1.0f, 0.0f}, 35.0f};
  c.aperture = aperture;
  c.focus_distance = focus;
  return c;
}

// The pinhole's projection of a world point to film pixels (the inverse of
// Camera::direction), in the camera's frame as Camera builds it.
struct Projection {
  vec3 eye, forward, right, up;
  float half_h, half_w;
  explicit Projection(const CameraSpec& c)
      : eye(c.eye),
        forward(glm::normalize(c.target - c.eye)),
        right(glm::normalize(glm::cross(forward, c.up))),
        up(glm::cross(right, forward)),
        half_h(std::tan(glm::radians(c.fov_y_deg) * 0.5f)),
        half_w(half_h * float(kWidth) / float(kHeight)) {}
  vec2 film(const vec3& p) const {
    const vec3 q = p - eye;
    const double depth = glm::dot(q, forward);
    const double sx = glm::dot(q, right) / depth, sy = glm::dot(q, up) / depth;
    return {float((sx / half_w + 1.0) * 0.5 * kWidth), float((1.0 - sy / half_h) * 0.5 * kHeight)};
  }
  float depth(const vec3& p) const { return glm::dot(p - eye, forward); }
};

// How far point q lies from the ray's line.
float distance_to_ray(const Ray& r, const vec3& q) { return glm::length(glm::cross(q - r.o, r.d)); }

TEST(ThinLens, NoApertureGivesThePinholeRaysBitForBit) {
  Rng rng(11, 0, 3);
  int checked = 0;
  for (const std::optional<float> focus : {std::optional<float>(), std::optional<float>(3.0f)}) {
    const Camera camera(lens_spec(0.0f, focus), kWidth, kHeight);
    EXPECT_FALSE(camera.has_lens());
    for (int k = 0; k < 10000; ++k) {
      const float x = rng.next_float() * kWidth, y = rng.next_float() * kHeight;
      const Ray r = camera.ray(x, y, rng.next_2d());
      const vec3 d = camera.direction(x, y);
      for (int i = 0; i < 3; ++i) {
        ASSERT_EQ(std::bit_cast<uint32_t>(r.o[i]), std::bit_cast<uint32_t>(camera.origin()[i]));
        ASSERT_EQ(std::bit_cast<uint32_t>(r.d[i]), std::bit_cast<uint32_t>(d[i]));
      }
      EXPECT_EQ(r.tmax, kInf);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 20000);
}

// The ray of every lens sample through film point x passes through the
// pinhole ray's point on the plane in focus, which images back to x: a
// point at the focus distance is sharp. Lens points lie on the lens disc,
// in the plane through the eye across the view axis.
TEST(ThinLens, PointAtTheFocusDistanceImagesWithinAPixel) {
  for (const auto& [aperture, focus] : {std::pair{0.25f, std::optional<float>(7.0f)},
                                        std::pair{1.5f, std::optional<float>()}}) {
    const CameraSpec spec = lens_spec(aperture, focus);
    const Camera camera(spec, kWidth, kHeight);
    const Projection proj(spec);
    const float d_focus = focus_distance_of(spec);
    ASSERT_TRUE(camera.has_lens());
    if (!focus) {
      EXPECT_FLOAT_EQ(d_focus, glm::length(spec.target - spec.eye));
    }
    Rng rng(12, 0, 5);
    float worst_pixels = 0.0f, worst_lens = 0.0f;
    for (int k = 0; k < 2000; ++k) {
      const vec2 film(rng.next_float() * kWidth, rng.next_float() * kHeight);
      const vec3 d = camera.direction(film.x, film.y);
      const vec3 on_plane = camera.origin() + d * (d_focus / glm::dot(d, camera.forward()));
      for (int j = 0; j < 16; ++j) {
        const Ray r = camera.ray(film.x, film.y, rng.next_2d());
        const vec3 lens = r.o - spec.eye;
        worst_lens = std::max(worst_lens, std::abs(glm::dot(lens, camera.forward())));
        EXPECT_LE(glm::length(lens), aperture * (1.0f + 1e-5f));
        // Where the ray crosses the plane in focus, imaged by the pinhole.
        const vec3 crossing = r.o + r.d * ((d_focus - proj.depth(r.o)) / glm::dot(r.d, camera.forward()));
        worst_pixels = std::max(worst_pixels, glm::length(proj.film(crossing) - film));
        EXPECT_LE(distance_to_ray(r, on_plane), 1e-4f * d_focus);
      }
    }
    EXPECT_LT(worst_pixels, 0.01f) << "a point in focus spreads over " << worst_pixels << " pixels";
    EXPECT_LT(worst_lens, 1e-5f * aperture) << "lens points off the lens plane";
  }
}

// A point at depth z, off the plane in focus at D, is seen through lens
// point L at the film point whose pinhole ray meets the plane in focus at
// L + (Q - L) D / z: as L sweeps the lens's rim (radius R) these film
// points sweep a circle about Q's pinhole image, of radius (similar
// triangles) R |z - D| / z in the plane in focus, which is
// R |z - D| / z * H / (2 D tan(fov / 2)) pixels for an image H pixels high.
// Measured here from the rays: each one is checked to pass through Q.
TEST(ThinLens, BlurDiscIsTheCircleOfConfusion) {
  const float aperture = 0.4f, focus = 8.0f;
  const CameraSpec spec = lens_spec(aperture, focus);
  const Camera camera(spec, kWidth, kHeight);
  const Projection proj(spec);
  for (const float z : {3.0f, 6.0f, 12.0f, 40.0f}) {
    // Q at depth z, off the axis.
    const vec3 q = spec.eye + z * proj.forward + 0.3f * z * proj.right - 0.1f * z * proj.up;
    const vec2 centre = proj.film(q);
    const double expected = aperture * std::abs(z - focus) / z * kHeight / (2.0 * focus * proj.half_h);
    double min_r = INFINITY, max_r = 0.0, sum_r2 = 0.0;
    constexpr int kRim = 400, kSide = 64;
    for (int k = 0; k < kRim + kSide * kSide; ++k) {
      // The square's four edges map to the lens's rim; then a grid over the lens.
      const float t = float(k % (kRim / 4)) / (kRim / 4), top = 0x1.fffffep-1f;
      const vec2 rim[4] = {{t, 0.0f}, {top, t}, {1.0f - t, top}, {0.0f, 1.0f - t}};
      const vec2 u = k < kRim ? rim[k / (kRim / 4)]
                              : vec2((float((k - kRim) % kSide) + 0.5f) / kSide, (float((k - kRim) / kSide) + 0.5f) / kSide);
      const vec3 lens = camera.ray(0.0f, 0.0f, u).o;  // the lens point depends on u alone
      const vec3 seen = lens + (q - lens) * (focus / proj.depth(q + spec.eye - lens));
      const vec2 film = proj.film(seen);
      const Ray r = camera.ray(film.x, film.y, u);
      EXPECT_LE(distance_to_ray(r, q), 1e-4f * z) << "z " << z << " k " << k;
      const double radius = glm::length(film - centre);
      if (k < kRim) {
        min_r = std::min(min_r, radius);
        max_r = std::max(max_r, radius);
      } else {
        sum_r2 += radius * radius;
      }
    }
    // The rim is the circle; the disc inside is filled uniformly (its mean
    // squared radius is r^2 / 2; the grid's midpoint rule is within 1%).
    EXPECT_NEAR(min_r, expected, 2e-3 * expected + 1e-3) << "z " << z;
    EXPECT_NEAR(max_r, expected, 2e-3 * expected + 1e-3) << "z " << z;
    EXPECT_NEAR(sum_r2 / (kSide * kSide), 0.5 * expected * expected, 0.01 * expected * expected) << "z " << z;
  }
}

// The lens's pair: the concentric map fills the unit disc with density
// 1 / pi and nothing outside (its chi-square is in test_chi2.cpp).
TEST(ThinLens, LensPdfIsUniformOverTheUnitDisc) {
  EXPECT_FLOAT_EQ(pdf_concentric_disk(vec2(0.0f)), kInvPi);
  EXPECT_FLOAT_EQ(pdf_concentric_disk(vec2(0.6f, -0.8f)), kInvPi);
  EXPECT_EQ(pdf_concentric_disk(vec2(0.8f, 0.61f)), 0.0f);
  // Integrates to one over [-1, 1]^2 (midpoint rule).
  constexpr int n = 2000;
  double sum = 0.0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      sum += pdf_concentric_disk(vec2(-1.0f + (i + 0.5f) * 2.0f / n, -1.0f + (j + 0.5f) * 2.0f / n));
  EXPECT_NEAR(sum * (2.0 / n) * (2.0 / n), 1.0, 1e-4);
}

TEST(ThinLens, ValidateRefusesBadLenses) {
  EXPECT_EQ(validate(lens_spec(0.0f, std::nullopt)), std::nullopt);
  EXPECT_EQ(validate(lens_spec(2.0f, 1e-3f)), std::nullopt);
  EXPECT_EQ(*validate(lens_spec(-0.5f, std::nullopt)), "aperture must be at least 0, got -0.5");
  EXPECT_EQ(*validate(lens_spec(1.0f, 0.0f)), "focus distance must be greater than 0, got 0");
  EXPECT_EQ(*validate(lens_spec(1.0f, -2.0f)), "focus distance must be greater than 0, got -2");
  EXPECT_EQ(*validate(lens_spec(NAN, std::nullopt)), "camera has a non-finite value");
  EXPECT_EQ(*validate(lens_spec(1.0f, INFINITY)), "camera has a non-finite value");
}

// The Cornell box's camera looks down +z at the back wall (z = 559.2) from
// z = -800: wherever the wall shows, it is 1359.2 away along the view axis
// (a plane across the axis has one depth). The floor (y = 0) seen 0.3125
// below the axis per unit of depth from 273 above it is 873.6 deep.
TEST(ThinLens, SurfaceDepthIsTheHitsDistanceAlongTheViewAxis) {
  const auto scene = prepare_scene(load_obj(kCornell));
  const CameraSpec spec = load_camera_json(camera_sidecar_path(kCornell));
  const Camera camera(spec, 64, 64);
  for (const vec2 wall : {vec2(32.0f, 16.0f), vec2(40.0f, 20.0f)}) {
    const auto depth = surface_depth(*scene->embree, camera, wall.x, wall.y);
    ASSERT_TRUE(depth.has_value()) << wall.x << "," << wall.y;
    EXPECT_NEAR(*depth, 1359.2f, 0.05f) << wall.x << "," << wall.y;
  }
  const auto floor = surface_depth(*scene->embree, camera, 60.0f, 60.0f);
  ASSERT_TRUE(floor.has_value());
  EXPECT_NEAR(*floor, 873.6f, 0.05f);
  // The hit's distance times the cosine to the axis.
  const vec3 d = camera.direction(60.0f, 60.0f);
  const auto hit = scene->embree->intersect(Ray{camera.origin(), d, kInf});
  ASSERT_TRUE(hit.has_value());
  EXPECT_FLOAT_EQ(*floor, hit->t * glm::dot(d, camera.forward()));
  // Looking away from the box: nothing to focus on.
  CameraSpec away = spec;
  away.target = spec.eye - (spec.target - spec.eye);
  EXPECT_EQ(surface_depth(*scene->embree, Camera(away, 64, 64), 32.0f, 32.0f), std::nullopt);
}

}  // namespace
}  // namespace pv
