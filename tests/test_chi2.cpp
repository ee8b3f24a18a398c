// Every sample_* routine against its pdf_*: Pearson chi-square goodness of fit
// on a histogram of 10^6 samples, expected counts from integrating the pdf
// over each cell (Mitsuba's chi2.py, pbrt's bsdfs_test). Each test rejects at
// the Sidak-corrected level for a 1% family-wise rate over the suite's
// kChi2Tests tests; cells expecting fewer than 5 samples are pooled. Plus the
// deterministic layer: pdfs integrate to one, inverses map back.
#include "accuracy_util.h"
#include "materials/bsdf.h"
#include "film/filter.h"
#include "integrator/integrator.h"
#include "lights/lights.h"
#include "sampling/rng.h"
#include "sampling/sampling.h"
#include "test_util.h"

#include <gtest/gtest.h>

namespace pv::test {
namespace {

constexpr int kChi2Tests = 11;  // chi-square tests in this file
constexpr int kSamples = 1000000;

void expect_fits(const std::vector<double>& observed, const std::vector<double>& expected_density,
                 double pdf_integral = 1.0) {
  std::vector<double> expected(expected_density.size());
  for (size_t i = 0; i < expected.size(); ++i) expected[i] = expected_density[i] * kSamples;
  const Chi2Result r = chi2_test(observed, expected);
  const double level = sidak(kChi2FamilyAlpha, kChi2Tests);
  EXPECT_EQ(r.observed_outside, 0.0) << "samples where the pdf is zero";
  EXPECT_GT(r.dof, 20) << "too few cells for a meaningful test";
  EXPECT_GE(r.p_value, level) << "chi2 " << r.statistic << " dof " << r.dof;
  // The pdf integrates to one over the histogram's domain (to quadrature accuracy).
  EXPECT_NEAR(r.expected_total / kSamples, pdf_integral, 1e-3);
}

// A deliberately wrong pdf must be rejected: the test has power.
void expect_rejects(const std::vector<double>& observed, const std::vector<double>& wrong_density) {
  std::vector<double> expected(wrong_density.size());
  for (size_t i = 0; i < expected.size(); ++i) expected[i] = wrong_density[i] * kSamples;
  EXPECT_LT(chi2_test(observed, expected).p_value, 1e-6);
}

TEST(Chi2, CosineHemisphere) {
  const SphereBins bins{10, 20};
  std::vector<double> hist(size_t(bins.size()), 0.0);
  Rng rng(1, 0, 0);
  for (int i = 0; i < kSamples; ++i) hist[size_t(bins.index(sample_cosine_hemisphere(rng.next_2d())))] += 1.0;
  expect_fits(hist, integrate_sphere_pdf(bins, [](const vec3& w) { return pdf_cosine_hemisphere(w.z); }, 4));
  // Power: a uniform-hemisphere pdf is rejected.
  expect_rejects(hist, integrate_sphere_pdf(bins, [](const vec3& w) { return w.z > 0 ? 0.5 * kInvPi : 0.0; }, 4));
}

// The thin lens's points (Camera::ray): the concentric map against
// pdf_concentric_disk, binned in (r^2, phi), where a cell's probability is
// exactly its area, (r2^2 - r1^2) dphi / 2, times the density.
TEST(Chi2, ConcentricDisk) {
  constexpr int kRings = 12, kSectors = 24;
  std::vector<double> hist(kRings * kSectors, 0.0), expected(hist.size()), wrong(hist.size());
  const auto cell = [&](vec2 p) {
    const double r2 = std::min(double(glm::dot(p, p)), 1.0 - 1e-12);
    const double phi = std::atan2(double(p.y), double(p.x)) + kPi;  // [0, 2 pi]
    return size_t(int(r2 * kRings) * kSectors + std::min(int(phi / (2.0 * kPi) * kSectors), kSectors - 1));
  };
  Rng rng(9, 0, 0);
  int outside = 0;
  for (int i = 0; i < kSamples; ++i) {
    const vec2 p = sample_concentric_disk(rng.next_2d());
    outside += pdf_concentric_disk(p) == 0.0f;
    hist[cell(p)] += 1.0;
  }
  EXPECT_EQ(outside, 0);
  for (int ring = 0; ring < kRings; ++ring)
    for (int sector = 0; sector < kSectors; ++sector) {
      // The density at the cell's middle (it is constant), times its area.
      const double r2 = (ring + 0.5) / kRings, phi = (sector + 0.5) / kSectors * 2.0 * kPi - kPi;
      const vec2 mid(float(std::sqrt(r2) * std::cos(phi)), float(std::sqrt(r2) * std::sin(phi)));
      const double area = (1.0 / kRings) * (2.0 * kPi / kSectors) / 2.0;
      expected[size_t(ring * kSectors + sector)] = pdf_concentric_disk(mid) * area;
      // Power: points uniform in r (not r^2) are rejected.
      const double r_lo = std::sqrt(double(ring) / kRings), r_hi = std::sqrt(double(ring + 1) / kRings);
      wrong[size_t(ring * kSectors + sector)] = (r_hi - r_lo) / kSectors;
    }
  expect_fits(hist, expected);
  expect_rejects(hist, wrong);
}

TEST(Chi2, LambertianBsdfSampling) {
  // A tilted normal and outgoing direction, world-space histogram: tests the
  // local frame too (the integrator's Frame::from_normal of the geometric normal).
  const vec3 n = glm::normalize(vec3(0.3f, -0.5f, 0.8f)), wo = glm::normalize(vec3(-0.2f, 0.1f, 1.0f));
  const Frame frame = Frame::from_normal(n);
  const vec3 wo_local = frame.to_local(wo);
  const Material m = make_lambert(vec3(0.6f));
  const SphereBins bins{10, 20};
  std::vector<double> hist(size_t(bins.size()), 0.0);
  Rng rng(2, 0, 0);
  int consistent = 0;
  for (int i = 0; i < kSamples; ++i) {
    const auto s = sample_bsdf(m, wo_local, rng.next_float(), rng.next_2d());
    if (!s) continue;
    hist[size_t(bins.index(frame.to_world(s->wi)))] += 1.0;
    const vec3 f_cos_over_pdf = eval_bsdf(m, wo_local, s->wi) * (std::abs(s->wi.z) / s->pdf);
    consistent += std::abs(s->pdf - pdf_bsdf(m, wo_local, s->wi)) <= 1e-4f * s->pdf && !s->delta &&
                  glm::all(glm::lessThanEqual(glm::abs(s->weight - f_cos_over_pdf), vec3(1e-5f)));
  }
  EXPECT_GE(consistent, kSamples - 10) << "sample_bsdf's pdf and weight must match pdf_bsdf and eval_bsdf";
  expect_fits(hist, integrate_sphere_pdf(
                        bins, [&](const vec3& w) { return pdf_bsdf(m, wo_local, frame.to_local(w)); }, 8));
}

TEST(Chi2, UniformTriangle) {
  // (b1, b2) on an N x N grid over the unit square: cells below the diagonal
  // are inside the triangle, cells on it exactly half (the diagonal b1 + b2 = 1
  // bisects them); density 2.
  constexpr int N = 30;
  std::vector<double> hist(N * N, 0.0), expected(N * N, 0.0);
  Rng rng(3, 0, 0);
  for (int i = 0; i < kSamples; ++i) {
    const vec2 b = sample_uniform_triangle(rng.next_2d());
    hist[size_t(std::min(int(b.y * N), N - 1) * N + std::min(int(b.x * N), N - 1))] += 1.0;
  }
  for (int j = 0; j < N; ++j)
    for (int i = 0; i < N; ++i) expected[size_t(j * N + i)] = (i + j < N - 1 ? 2.0 : i + j == N - 1 ? 1.0 : 0.0) / (N * N);
  expect_fits(hist, expected);
  EXPECT_FLOAT_EQ(pdf_uniform_triangle(0.25f) * 0.25f, 1.0f);
}

TEST(Chi2, LightSelectionByPower) {
  // Weights with zeros and a wide range.
  const std::vector<float> w = {0.0f, 1.0f, 3.0f, 0.0f, 1e-3f, 7.5f, 2.0f, 0.5f, 0.0f, 12.0f, 4.0f, 0.25f,
                                6.0f, 1.5f, 9.0f, 0.75f, 3.5f, 2.5f, 5.0f, 8.0f, 0.1f, 1.1f, 2.2f, 3.3f, 4.4f};
  const AliasTable d(w);
  double total = 0.0;
  for (float x : w) total += x;
  std::vector<double> hist(w.size(), 0.0), expected(w.size()), remapped(50, 0.0);
  Rng rng(4, 0, 0);
  for (int i = 0; i < kSamples; ++i) {
    const auto s = d.sample(rng.next_float());
    hist[s.index] += 1.0;
    EXPECT_EQ(s.pmf, d.pmf(s.index));
    remapped[size_t(std::min(int(s.u_remapped * 50), 49))] += 1.0;
  }
  double pmf_sum = 0.0;
  for (size_t i = 0; i < w.size(); ++i) {
    expected[i] = w[i] / total;
    pmf_sum += d.pmf(i);
  }
  EXPECT_NEAR(pmf_sum, 1.0, 1e-6);
  expect_fits(hist, expected);
  // The leftover uniform is uniform, so it can be reused.
  expect_fits(remapped, std::vector<double>(50, 1.0 / 50));
  // make_light_set weighs triangles by area x luminance(Ke).
  const LambertScene lambert;
  const Scene scene = lambert.build(3);
  const LightSet lights = make_light_set(scene);
  ASSERT_EQ(lights.triangles.size(), 6u);
  for (size_t i = 0; i < lights.triangles.size(); ++i)
    EXPECT_NEAR(lights.selection.pmf(i), 1.0 / 6.0, 1e-6);  // equal strips
}

// Light sampling seen from a reference point: several emitters of different
// size, distance and orientation (one facing away). The histogram of sampled
// directions wi must follow pdf_light, the solid-angle pdf with the G term's
// r^2 / cos_light; the expected counts integrate pdf_light over each
// direction cell, found by casting a ray per quadrature point (adaptively
// refined along the lights' silhouettes).
TEST(Chi2, LightSamplingSolidAnglePdf) {
  std::vector<vec3> p;
  std::vector<uvec3> t;
  std::vector<uint32_t> mats;
  auto tri = [&](vec3 a, vec3 b, vec3 c, uint32_t mat) {
    const uint32_t base = uint32_t(p.size());
    p.insert(p.end(), {a, b, c});
    t.push_back({base, base + 1, base + 2});
    mats.push_back(mat);
  };
  // Reference point at the origin; lights around it, all facing it but the last.
  tri({-1, -1, 2}, {-1, 1, 2}, {1, 0, 1.5f}, 0);        // big, tilted, above
  tri({2, -0.5f, -0.5f}, {2, 0.5f, -0.5f}, {3, 0, 0.8f}, 1);  // to the side, oblique
  tri({-0.2f, -3, -0.2f}, {0.2f, -3, -0.2f}, {0, -3, 0.3f}, 0);  // small and far
  tri({-2, 2, 0}, {-2, 2, 1}, {-1, 2.5f, 0}, 1);        // grazing
  tri({0, 0, -2}, {1, 0, -2}, {0, 1, -2}, 0);           // normal +z: lit side away from ref
  Material a, b;
  a.ke = vec3(1.0f);
  b.ke = vec3(2.0f, 1.0f, 0.5f);
  const Scene scene = make_scene(p, t, mats, {a, b});
  const LightSet lights = make_light_set(scene);
  const EmbreeScene embree(scene);
  const vec3 ref(0.0f);

  const SphereBins bins{20, 40};
  std::vector<double> hist(size_t(bins.size()), 0.0);
  Rng rng(5, 0, 0);
  int produced = 0;
  for (int i = 0; i < kSamples; ++i) {
    const auto ls = sample_light(lights, ref, rng.next_float(), rng.next_2d());
    if (!ls) continue;
    ++produced;
    hist[size_t(bins.index(ls.wi))] += 1.0;
  }
  auto first_hit = [&](const vec3& w) { return embree.intersect(Ray{ref, w, kInf}); };
  const auto pdf = [&](const vec3& w) -> double {
    const auto h = first_hit(w);
    if (!h) return 0.0;
    return pdf_light(lights, ref, h->prim, surface_point(scene, *h).p);
  };
  const auto region = [&](const vec3& w) {
    const auto h = first_hit(w);
    return h ? int(h->prim) : -1;
  };
  std::vector<double> expected = integrate_sphere_pdf(bins, pdf, 2, region, 6);
  // Samples that fall behind a one-sided emitter are returned as nothing: the
  // histogram holds `produced` samples, whose expected total is the integral.
  double total = 0.0;
  for (double e : expected) total += e;
  EXPECT_NEAR(double(produced) / kSamples, total, 5.0 * std::sqrt(total * (1 - total) / kSamples) + 1e-3);
  expect_fits(hist, expected, total);
  // Power: a pdf missing the 1 / cos_light of the change of measure (same
  // total) is rejected.
  std::vector<double> wrong = integrate_sphere_pdf(bins, [&](const vec3& w) -> double {
    const auto h = first_hit(w);
    return h ? pdf(w) * std::abs(glm::dot(scene.normals[h->prim], w)) : 0.0;
  }, 2, region, 6);
  double wrong_total = 0.0;
  for (double e : wrong) wrong_total += e;
  for (double& e : wrong) e *= total / wrong_total;
  expect_rejects(hist, wrong);
}

TEST(Chi2, PixelFilters) {
  for (const FilterType f : {FilterType::box, FilterType::tent, FilterType::gaussian}) {
    SCOPED_TRACE(to_string(f));
    const float r = filter_radius(f);
    constexpr int N = 24;  // even, so 0 is a cell edge and the pdf is linear in each cell
    std::vector<double> hist(N * N, 0.0), expected(N * N, 0.0);
    Rng rng(6, uint64_t(f), 0);
    int weights_ok = 0;
    for (int i = 0; i < kSamples; ++i) {
      const FilterSample s = sample_filter(f, rng.next_2d());
      const int ix = std::clamp(int((s.offset.x + r) / (2 * r) * N), 0, N - 1);
      const int iy = std::clamp(int((s.offset.y + r) / (2 * r) * N), 0, N - 1);
      hist[size_t(iy * N + ix)] += 1.0;
      const float want = eval_filter(f, s.offset) / pdf_filter(f, s.offset);
      weights_ok += std::abs(s.weight - want) <= 1e-5f * want;
    }
    EXPECT_GE(weights_ok, kSamples - 10) << "weight must be eval_filter / pdf_filter";
    // Midpoint rule with 4 x 4 points per cell: exact for the box and the
    // tent's piecewise-bilinear pdf.
    const double h = 2.0 * r / N;
    for (int iy = 0; iy < N; ++iy)
      for (int ix = 0; ix < N; ++ix)
        for (int sy = 0; sy < 4; ++sy)
          for (int sx = 0; sx < 4; ++sx) {
            const vec2 o(float(-r + (ix + (sx + 0.5) / 4) * h), float(-r + (iy + (sy + 0.5) / 4) * h));
            expected[size_t(iy * N + ix)] += pdf_filter(f, o) * h * h / 16.0;
          }
    expect_fits(hist, expected);
  }
}

// ---- deterministic layer --------------------------------------------------------

TEST(Chi2, PdfsIntegrateToOne) {
  // Tent, 1D, by a fine midpoint rule.
  for (const float r : {0.5f, 1.0f, 1.5f}) {
    double sum = 0.0;
    const int n = 100000;
    for (int i = 0; i < n; ++i) sum += pdf_tent(-r + (i + 0.5f) * 2 * r / n, r) * 2 * r / n;
    EXPECT_NEAR(sum, 1.0, 1e-6) << "tent " << r;
  }
  // Cosine hemisphere over the sphere.
  const auto cosine = integrate_sphere_pdf({50, 50}, [](const vec3& w) { return pdf_cosine_hemisphere(w.z); }, 2);
  double sum = 0.0;
  for (double c : cosine) sum += c;
  EXPECT_NEAR(sum, 1.0, 1e-6);
  // The Gaussian filter's eval integrates to a positive constant, and the
  // ratio estimator needs no more than that.
  for (const FilterType f : {FilterType::box, FilterType::tent, FilterType::gaussian}) {
    const float r = filter_radius(f);
    double s = 0.0;
    const int n = 600;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        s += pdf_filter(f, vec2(-r + (i + 0.5f) * 2 * r / n, -r + (j + 0.5f) * 2 * r / n)) * (2 * r / n) * (2 * r / n);
    EXPECT_NEAR(s, 1.0, 1e-4) << to_string(f);
  }
}

TEST(Chi2, InversesMapBack) {
  int bad_disk = 0, bad_cos = 0;
  for (int j = 0; j < 200; ++j) {
    for (int i = 0; i < 200; ++i) {
      const vec2 u((i + 0.5f) / 200, (j + 0.5f) / 200);
      const vec2 back = invert_concentric_disk(sample_concentric_disk(u));
      bad_disk += glm::length(back - u) > 1e-5f;
      const vec2 back_cos = invert_cosine_hemisphere(sample_cosine_hemisphere(u));
      bad_cos += glm::length(back_cos - u) > 1e-4f;
    }
  }
  EXPECT_EQ(bad_disk, 0);
  EXPECT_EQ(bad_cos, 0);
  // The disk map preserves area: its Jacobian is pi (checked by the cosine
  // chi-square), and the centre maps to (0.5, 0.5).
  EXPECT_EQ(invert_concentric_disk(vec2(0.0f)), vec2(0.5f));
}

}  // namespace
}  // namespace pv::test
