// Smooth shading (OBJ vn): the interpolated normals change the look, never
// the energy. A sphere with its exact vertex normals in a constant
// environment (the white furnace) still shows rho * L; a low-poly one has no
// black facets and no light leaks; the loader reads vn/vt per corner and
// shades a face flat when its normals are unusable.
#include "accuracy_util.h"
#include "integrator/integrator.h"
#include "load/load_obj.h"
#include "test_util.h"

#include <gtest/gtest.h>

namespace pv::test {
namespace {

// An icosphere with its exact normals at the vertices (smooth shading).
Scene smooth_sphere(int subdivisions, float rho) {
  std::vector<vec3> positions;
  std::vector<uvec3> triangles;
  std::vector<uint32_t> mats;
  append_icosphere(positions, triangles, mats, vec3(0.0f), 1.0f, subdivisions, 0);
  SceneAttributes attributes;
  attributes.normals = positions;  // unit sphere at the origin: the normal is the position
  attributes.normal_corners = triangles;
  return make_scene(positions, triangles, mats, {make_lambert(vec3(rho))}, "<smooth sphere>", attributes);
}

const CameraSpec kFurnaceCamera{vec3(0.0f, 0.0f, 4.0f), vec3(0.0f), vec3(0.0f, 1.0f, 0.0f), 12.0f};

// Every pixel of the furnace shows rho L (image mean within k sigma, as the
// Analytic suite checks), in every light-sampling mode.
TEST(ShadingNormals, SmoothSphereInTheWhiteFurnaceShowsRhoTimesL) {
  const vec3 env(0.5f, 1.0f, 2.0f);
  for (const int subdivisions : {3, 1}) {
    for (const float rho : {1.0f, 0.6f}) {
      const auto scene = prepare_scene(smooth_sphere(subdivisions, rho));
      ASSERT_TRUE(scene->scene.has_shading_normals());
      for (const LightSampling mode : kAllLightSampling) {
        RenderSettings s = small_settings(16, quick_tests() ? 64 : 256, 5);
        s.light_sampling = mode;
        s.environment = env;
        const RenderResult r = render(scene, s, kFurnaceCamera);
        EXPECT_EQ(r.stats.nonfinite, 0u);
        const Deviation d = deviation(r.film, [&](int, int) { return rho * env; });
        EXPECT_LE(std::abs(d.difference), kSigma * d.std_error + 2e-5 * d.mean_expected)
            << "subdivisions " << subdivisions << " rho " << rho << " " << to_string(mode) << ": mean "
            << d.mean_value << " expected " << d.mean_expected << " (std error " << d.std_error << ")";
        EXPECT_LT(kSigma * d.std_error, 0.01 * d.mean_expected) << "too noisy to see a 1% loss";
      }
    }
  }
}

// Low-poly (80 faces, normals up to 21 degrees off the facets): in the
// furnace every path that hits the sphere reflects once and escapes, so
// every pixel is rho L exactly; a black facet (wo below the shading
// hemisphere) or lost energy (a direction below the surface) would show in
// single pixels. From inside the closed sphere nothing may be seen.
TEST(ShadingNormals, LowPolySphereHasNoBlackFacetsAndNoLeaks) {
  const vec3 env(0.5f, 1.0f, 2.0f);
  const float rho = 0.8f;
  const auto scene = prepare_scene(smooth_sphere(1, rho));
  for (const LightSampling mode : kAllLightSampling) {
    RenderSettings s = small_settings(32, 16, 9);
    s.light_sampling = mode;
    s.environment = env;
    s.max_bounces = 8;
    s.rr_alpha = 0.0f;
    const CameraSpec grazing{vec3(0.0f, 0.3f, 3.0f), vec3(0.0f), vec3(0.0f, 1.0f, 0.0f), 45.0f};
    const CameraSpec inside{vec3(0.1f, -0.2f, 0.05f), vec3(1.0f, 0.3f, 0.2f), vec3(0.0f, 1.0f, 0.0f), 100.0f};
    const FurnaceBounds f = furnace_bounds(scene, rho, s, grazing, inside);
    EXPECT_EQ(f.nonfinite, 0u);
    EXPECT_GT(f.object_pixels, 200) << "the sphere must cover a good part of the image";
    EXPECT_EQ(f.off, 0) << to_string(mode) << ": pixels darker than rho L or brighter than L";
    EXPECT_EQ(f.brightest_inside, 0.0f) << to_string(mode) << ": light leaked through the smooth-shaded surface";
  }
}

TEST(ShadingNormals, LoaderReadsNormalsAndUvsPerCornerAndShadesBadFacesFlat) {
  TempDir dir;
  const Scene s = load_obj(dir.write("n.obj",
                                     "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n"
                                     "vn 0 0 2\nvn 0.1 0 1\nvn 0 0 0\nvn nan 0 1\n"
                                     "vt 0 0\nvt 1 0\nvt 0 1\n"
                                     "f 1/1/1 2/2/2 3/3/1\n"  // smooth, with uvs
                                     "f 2//3 4//1 3//1\n"     // a zero normal: flat
                                     "f 1 2 4\n"))           // no vn at all: flat
  ;
  ASSERT_EQ(s.triangles.size(), 3u);
  ASSERT_TRUE(s.has_shading_normals());
  EXPECT_EQ(s.normal_corners[0], uvec3(0, 1, 0));
  EXPECT_EQ(s.shading_normals[0], vec3(0, 0, 1));  // normalised
  EXPECT_NEAR(glm::length(s.shading_normals[1]), 1.0f, 1e-6f);
  EXPECT_EQ(s.normal_corners[1].x, kNoAttribute);
  EXPECT_EQ(s.normal_corners[2].x, kNoAttribute);
  ASSERT_TRUE(s.has_uvs());
  EXPECT_EQ(s.uv_corners[0], uvec3(0, 1, 2));
  EXPECT_EQ(s.uv_corners[1].x, kNoAttribute);
  EXPECT_EQ(s.uvs[1], vec2(1.0f, 0.0f));
  int flat_warnings = 0;
  for (const std::string& w : s.warnings) flat_warnings += w.find("1 triangle with degenerate or non-finite vn") != std::string::npos;
  EXPECT_EQ(flat_warnings, 1);
  // The shading normal at a hit interpolates the corners, on ng's side.
  const vec3 n = shading_normal(s, RayHit{1.0f, 0, 0.5f, 0.0f}, s.normals[0]);
  EXPECT_NEAR(n.x, glm::normalize(vec3(0, 0, 1) + glm::normalize(vec3(0.1f, 0, 1))).x, 1e-6f);  // unit corners, blended
  EXPECT_NEAR(glm::length(n), 1.0f, 1e-6f);
  EXPECT_EQ(shading_normal(s, RayHit{1.0f, 2, 0.2f, 0.2f}, s.normals[2]), s.normals[2]);
  EXPECT_EQ(surface_uv(s, RayHit{1.0f, 0, 0.25f, 0.5f}), vec2(0.25f, 0.5f));

  // A file without vn/vt keeps no attribute arrays (and so the fast path).
  const Scene plain = load_obj(dir.write("p.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
  EXPECT_FALSE(plain.has_shading_normals());
  EXPECT_FALSE(plain.has_uvs());
}

}  // namespace
}  // namespace pv::test
