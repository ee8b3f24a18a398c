// Statistics and rendering helpers shared by the accuracy suite (chi-square
// goodness of fit, k-sigma comparisons, per-pixel Z-tests, small renders).
#pragma once

#include "render/renderer.h"
#include "scene/scene.h"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace pv::test {

// ---- distributions --------------------------------------------------------

// P(X >= x) for X ~ chi-square with `dof` degrees of freedom.
double chi2_survival(double x, double dof);
// Two-sided p-value of a standard normal score z.
double normal_two_sided_p(double z);

// Pearson's chi-square test of observed counts against expected counts, with
// cells of expected count below `min_expected` pooled together (Mitsuba's
// chi2.py does the same) so the chi-square approximation holds.
struct Chi2Result {
  double statistic = 0.0;
  int dof = 0;
  double p_value = 0.0;
  double expected_total = 0.0;  // sum of the expected counts
  double observed_outside = 0.0;  // samples that fell in cells with zero expectation
};
Chi2Result chi2_test(const std::vector<double>& observed, const std::vector<double>& expected,
                     double min_expected = 5.0);

// Significance of each of the chi-square tests in the suite: 1% overall,
// Sidak-corrected for the number of tests.
inline constexpr double kChi2FamilyAlpha = 0.01;
double sidak(double family_alpha, int tests);

// ---- directions on the sphere ---------------------------------------------

// Bins over the sphere by (cos theta, phi), equal in solid angle:
// cell (i, j) covers cos theta in [-1 + 2i/nc, -1 + 2(i+1)/nc), phi in [2 pi j/np, ...).
struct SphereBins {
  int n_cos = 0, n_phi = 0;
  int index(const vec3& w) const;
  int size() const { return n_cos * n_phi; }
  // Unit direction at (cos theta, phi).
  static vec3 direction(double cos_theta, double phi);
};

// Integral of a solid-angle density over each cell of `bins`, by a `sub` x `sub`
// midpoint rule in (cos theta, phi) (exact for densities linear in cos theta);
// where `refine_edge` is set, sub-cells whose corners disagree on which
// "region" they see (region() returns an id) are refined `refine_levels` times
// more, so a discontinuous density (a light's silhouette) is integrated well.
std::vector<double> integrate_sphere_pdf(const SphereBins& bins, const std::function<double(const vec3&)>& pdf,
                                         int sub, const std::function<int(const vec3&)>& region = nullptr,
                                         int refine_levels = 0);

// Bins over the sphere that resolve peaked lobes (narrow GGX reflection and
// refraction). Each hemisphere (z >= 0 and z < 0) has its own grid, centred on
// its own axis: a direction at angle theta from the axis, t = tan(theta / 2),
// goes to the cell (x, phi) with x = (t^2 / (t^2 + s^2) + t^2 / (t^2 + 1)) / 2,
// n_x equal steps in x and n_phi in phi about the axis. For GGX, t is about
// the microfacet slope, so with s ~ alpha half the cells resolve the lobe and
// half the rest of the sphere (s = 1: cells equal in solid angle). The grid's
// cells are cut by its hemisphere: together the two grids partition the sphere.
struct LobeBins {
  struct Grid {
    vec3 axis{0.0f, 0.0f, 1.0f};
    double scale = 1.0;
  };
  Grid upper, lower{{0.0f, 0.0f, -1.0f}, 1.0};
  int n_x = 32, n_phi = 32;
  int index(const vec3& w) const;
  int size() const { return 2 * n_x * n_phi; }
};

// Integral of f over each cell of `bins`: `sub` x `sub` sub-cells per cell,
// each by an adaptive 2 x 2-point Gauss-Legendre rule in (x, phi) (fourth
// order: peaked lobes need it): a sub-cell is split in four, up to
// `refine_levels` times, while its halves' sum differs from its own estimate
// by more than `tolerance` or its nodes and corners disagree on the
// hemisphere or on whether f is zero (the edge of a lobe's support).
std::vector<double> integrate_lobe_bins(const LobeBins& bins, const std::function<double(const vec3&)>& f, int sub,
                                        int refine_levels = 8, double tolerance = 1e-8);

// ---- renders ----------------------------------------------------------------

struct RenderResult {
  Film film;
  RenderStats stats;
};
// Default settings for a small square test render on 2 threads.
RenderSettings small_settings(int size, int spp, uint64_t seed);

// Renders settings.spp passes.
RenderResult render(const std::shared_ptr<const PreparedScene>& scene, const RenderSettings& settings,
                    const CameraSpec& camera);

// A Lambert surface under constant light `env`, seen so that every path
// reflects once and escapes: each sample is albedo * env. Renders `size`^2
// pixels (seed 3; 128 spp, 32 when quick) and compares each pixel channel
// with the albedo over its footprint (`albedo` of the camera ray's
// direction, by an n x n midpoint rule) times env, within 5 standard errors
// plus `relative` of the value plus `absolute`.
struct AlbedoRender {
  RenderResult result;
  int checked = 0, rejected = 0;
  double worst = 0.0;  // the largest |difference| / tolerance
};
AlbedoRender render_albedo(const std::shared_ptr<const PreparedScene>& scene, const CameraSpec& camera, int size,
                           const vec3& env, int n, double relative, double absolute,
                           const std::function<vec3(const vec3& direction)>& albedo);

// The Cornell box of assets/ (the light lowered 0.1 mm) or, with
// coplanar_light, the original measured data with the light in the ceiling's plane.
Scene cornell_scene(bool coplanar_light = false);
CameraSpec cornell_camera();

// Applies p -> scale * p + offset to a scene's positions (re-validated) and its camera.
Scene transform_scene(const Scene& s, float scale, const vec3& offset);
CameraSpec transform_camera(const CameraSpec& c, float scale, const vec3& offset);

// Mean over all pixels and channels of (film.mean - expected), and its
// standard error from the spread of the per-pixel differences (pixels are
// independent).  expected(x, y) gives the analytic pixel value.
struct Deviation {
  double mean_value = 0.0;     // average pixel value (all channels)
  double mean_expected = 0.0;  // average expected value
  double difference = 0.0;     // mean_value - mean_expected
  double std_error = 0.0;
};
Deviation deviation(const Film& film, const std::function<vec3(int, int)>& expected);

// Per-pixel, per-channel Z-tests of two independent images using each
// pixel's variance of the mean (Mitsuba's test_renders): a pixel channel is
// rejected when its two-sided p-value is below the Sidak-corrected level
// for `family_alpha` over all pixel channels. Pixel channels where either
// image's relative standard error exceeds `max_relative_error` are skipped:
// there only a handful of samples carry the value (a dim pixel lit through a
// rare path), the mean is far from normal and its variance estimate is
// biased low, so a Z-score means nothing. With bin > 1 the test runs on
// bin x bin blocks of pixels (block mean = mean of its independent pixel
// means, variance = sum of variances / bin^4): coarser, but with bin^2 times
// the samples behind each value.
struct ZTestResult {
  int tests = 0;
  int skipped = 0;
  int rejected = 0;
  double level = 0.0;     // per-test significance
  double max_abs_z = 0.0;
};
ZTestResult z_test_images(const Film& a, const Film& b, double family_alpha = 0.01, float scale_b = 1.0f,
                          double max_relative_error = 0.1, int bin = 1);

// k of every k-sigma bound in the suite. About 200 comparisons are made;
// Bonferroni at a 1% family-wise rate needs a two-sided level of 5e-5 each,
// z = 4.06. Seeds are fixed, so a result is reproducible; k only makes it
// unlikely that a correct renderer fails for an unlucky seed.
inline constexpr double kSigma = 4.0;

// A closed, convex object of albedo rho (Lambertian, however its normals are
// shaded) in the white furnace (settings.environment = L, no emitter): a
// render from `outside`, where every path that hits the object reflects
// once with weight rho exactly and escapes, so each pixel channel lies in
// [rho, 1] L (`off` counts those that do not, with 1e-5 relative slack);
// and one from `inside` (unlimited bounces, roulette 0.5), where no light
// can arrive: its brightest pixel channel must be 0.
struct FurnaceBounds {
  int object_pixels = 0;  // pixels not exactly L
  int off = 0;
  float brightest_inside = 0.0f;
  uint32_t nonfinite = 0;
};
FurnaceBounds furnace_bounds(const std::shared_ptr<const PreparedScene>& scene, float rho, RenderSettings settings,
                             const CameraSpec& outside, const CameraSpec& inside);

// Mean over the image and channels of a - scale_b * b, with its standard
// error from the per-pixel variances (independent pixels and renders).
struct MeanDifference {
  double difference = 0.0, std_error = 0.0, mean_a = 0.0;
};
MeanDifference mean_difference(const Film& a, const Film& b, float scale_b = 1.0f);

// Asserts (gtest) that two independent renders estimate the same image: no
// pixel (bin x bin block) channel rejected by z_test_images, at most 10%
// skipped as too noisy, image means within kSigma standard errors; and that
// the test has power: b scaled by 1.1 must be rejected somewhere, and kSigma
// standard errors of the mean must be below `mean_resolution` of it.
void expect_images_agree(const Film& a, const Film& b, int bin, double mean_resolution = 0.03);

// The same for two renders of a scene that is mostly dark with a few very
// bright, very noisy spots (Veach's lights and highlights): per-pixel tests
// would skip most pixels as too noisy, so the test runs on 4 x 4 blocks with
// a looser noise cut, plus the image mean; its power is checked with b
// scaled by 1.25. Blocks whose relative standard error exceeds
// max_relative_error are left out (at most two thirds of them).
void expect_dark_images_agree(const Film& a, const Film& b, double max_relative_error);

// A Lambertian plane z = 0 (albedo rho, [-extent, extent]^2) under a black
// square emitter of radiance le, side 2 half, at height h, facing down; with
// `needles` > 0 both are cut into that many strips (needle triangles).
struct LambertScene {
  vec3 le{4.0f, 2.0f, 1.0f}, rho{0.8f, 0.5f, 0.25f};
  float h = 1.0f, half = 0.5f, extent = 20.0f;
  dvec3 normal{0.0, 0.0, 1.0};  // the plane's shading normal, for the expected images (a normal-mapped plane)
  Scene build(int needles = 0) const;
  // E / Le at p on the plane, by Lambert's polygon formula:
  //   E = Le/2 * sum_i angle(r_i, r_i+1) * (n . normalize(r_i x r_i+1)),  r_i = v_i - p.
  double irradiance_factor(const dvec3& p) const;
  // Expected pixel values (rho E / pi) for a box filter: E averaged over each
  // pixel's footprint on the plane by a 16 x 16 midpoint rule (E is smooth
  // there, so this is accurate to ~1e-5 relative). Row-major.
  std::vector<vec3> expected_image(const CameraSpec& camera, int width, int height) const;
};
// Looks down at the plane near the emitter from below the emitter's height,
// so the camera never sees the emitter itself.
inline CameraSpec lambert_camera() { return {vec3(0.0f, -1.5f, 0.8f), vec3(0.0f), vec3(0.0f, 0.0f, 1.0f), 30.0f}; }
double polygon_irradiance_factor(const std::vector<dvec3>& vertices, const dvec3& p, const dvec3& n);

}  // namespace pv::test
