// The BSDFs of bsdf.h (and the microfacet maths under them) in three layers:
//  - chi-square: every sample_* against its pdf_* (Pearson on a histogram of
//    10^6 samples, a quarter with PATHVIEW_TEST_QUICK; expected counts
//    integrate the pdf over each cell (integrate_lobe_bins); cells
//    expecting fewer than 5 are pooled; Sidak over the kChi2Tests tests of
//    this file at a 1% family-wise rate; a deliberately wrong pdf must give
//    p < 1e-6), plus per sample: its pdf is pdf_bsdf's, its weight is
//    eval_bsdf |cos| / pdf, delta flags where the lobe is a delta;
//  - deterministic: reciprocity, eval and pdf zero where sampling never goes;
//  - energy: the mean sampled weight (the directional albedo) matches a
//    quadrature of eval |cos| over the sphere, and no lobe reflects more than
//    arrives; and stability over grazing, extreme and degenerate parameters.
//
// Histograms use LobeBins: each hemisphere gets a grid centred on its lobe
// (the mirror direction on wo's side, the refracted direction on the other)
// whose cells shrink with the lobe's width, so even alpha 0.05 spreads over
// hundreds of cells.
#include "accuracy_util.h"
#include "materials/bsdf.h"
#include "sampling/rng.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>

namespace pv::test {
namespace {

// ---- configurations ---------------------------------------------------------------

// The chi-square tests of this file: each array entry below is one test.
constexpr std::array<float, 3> kAlphas = {0.05f, 0.3f, 1.0f};
// GGX visible normals and the rough conductor: cos theta_o, grazing and below included.
constexpr std::array<float, 4> kNormalCos = {1.0f, 0.5f, 0.05f, -0.5f};
constexpr std::array<float, 4> kConductorCos = {0.9f, 0.3f, 0.05f, -0.6f};
// Rough dielectric: (eta, cos theta_o); from inside (cos < 0), beyond the
// critical angle (1.5 at cos -0.3, 0.7 at cos 0.5: mostly total internal
// reflection) and an eta below 1.
struct DielectricCase {
  float eta, cos_o;
};
constexpr std::array<DielectricCase, 6> kDielectricCases = {
    {{1.5f, 0.8f}, {1.5f, 0.1f}, {1.5f, -0.8f}, {1.5f, -0.3f}, {0.7f, 0.9f}, {0.7f, 0.5f}}};
constexpr std::array<float, 2> kPlasticAlphas = {0.1f, 0.5f};
constexpr std::array<float, 3> kPlasticCos = {0.8f, 0.1f, -0.5f};
constexpr int kChi2Tests = int(kAlphas.size() * kNormalCos.size() + kAlphas.size() * kConductorCos.size() +
                               kAlphas.size() * kDielectricCases.size() +
                               kPlasticAlphas.size() * kPlasticCos.size() + kPlasticCos.size());

int chi2_samples() { return samples(1000000, 4); }

// A unit direction with the given cos theta (azimuth fixed, off the axes).
vec3 direction(float cos_theta, float phi = 0.7f) {
  const float s = std::sqrt(std::max(0.0f, 1.0f - cos_theta * cos_theta));
  return {s * std::cos(phi), s * std::sin(phi), cos_theta};
}
vec3 mirror(const vec3& w) { return {-w.x, -w.y, w.z}; }
bool unit(const vec3& w) { return std::abs(glm::length(w) - 1.0f) < 1e-4f; }

// Histogram cells for a material's lobes seen from wo: wo's hemisphere
// centred on the mirror direction (cells of about alpha in slope), the other
// on the refracted direction (its lobe is narrower by |1 - 1/eta'| / 2) or,
// where nothing refracts, on the pole.
LobeBins bins_for(const Material& m, const vec3& wo) {
  const double a = effectively_smooth(m.alpha) ? 1.0 : double(m.alpha);  // smooth: only a diffuse base is left
  const vec3 pole_other(0.0f, 0.0f, wo.z > 0.0f ? -1.0f : 1.0f);
  LobeBins::Grid own{mirror(wo), std::min(a, 1.0)}, other{pole_other, 1.0};
  if (m.kind == MaterialKind::dielectric) {
    if (const auto t = refract(wo, vec3(0.0f, 0.0f, 1.0f), m.eta))
      other = {t->wt, std::clamp(a * std::abs(1.0 - 1.0 / t->etap) / 2.0, 1e-4, 1.0)};
  }
  LobeBins bins;
  bins.upper = wo.z > 0.0f ? own : other;
  bins.lower = wo.z > 0.0f ? other : own;
  return bins;
}

// ---- the chi-square machinery ---------------------------------------------------------

using Sampler = std::function<std::optional<BsdfSample>(float u_lobe, vec2 u)>;
using Density = std::function<double(const vec3&)>;

// The p-values seen by one TEST, printed at its end for the record.
struct Chi2Summary {
  double min_p = 1.0, max_p = 0.0, max_wrong_p = 0.0;
  int min_dof = 1 << 30, tests = 0;
  ~Chi2Summary() {
    if (tests)
      std::cout << "[ chi2    ] " << tests << " tests: p in [" << min_p << ", " << max_p << "], dof >= " << min_dof
                << "; wrong pdfs: p <= " << max_wrong_p << "\n";
  }
};

struct Chi2Run {
  int produced = 0, delta = 0, failed = 0;  // non-delta samples, delta samples, no sample
  double integral = 0.0;                    // of the pdf over the sphere
};

// Samples N times: non-delta samples go to the histogram (so pdf is their
// density per attempt, integrating to the chance of a non-delta sample);
// delta samples and failures are counted. Checks the fit, that the pdf
// integrates to the fraction of non-delta samples, that every wrong pdf is
// rejected and that each sample passes `check` (its pdf and weight against
// pdf_bsdf and eval_bsdf).
Chi2Run expect_chi2_fit(Chi2Summary& summary, const std::string& what, const LobeBins& bins, const Sampler& sample,
                        const Density& pdf, const std::vector<Density>& wrong, uint64_t seed,
                        const std::function<bool(const BsdfSample&)>& check = nullptr) {
  SCOPED_TRACE(what);
  const int n = chi2_samples();
  std::vector<double> hist(size_t(bins.size()), 0.0);
  Chi2Run run;
  int bad = 0;
  Rng rng(seed, 0, 0);
  for (int i = 0; i < n; ++i) {
    const float u_lobe = rng.next_float();
    const vec2 u = rng.next_2d();
    const auto s = sample(u_lobe, u);
    if (!s) {
      ++run.failed;
      continue;
    }
    if (check && !check(*s)) ++bad;
    if (s->delta) {
      ++run.delta;
      continue;
    }
    ++run.produced;
    hist[size_t(bins.index(s->wi))] += 1.0;
  }
  EXPECT_LE(bad, n / 100000) << "samples whose pdf, weight or flags disagree with pdf_bsdf / eval_bsdf";

  // The wrong pdfs need no accuracy, only to be far off.
  auto expected_counts = [&](const Density& d, double tolerance = 1e-8) {
    std::vector<double> e = integrate_lobe_bins(bins, d, 1, 8, tolerance);
    for (double& x : e) x *= n;
    return e;
  };
  const std::vector<double> expected = expected_counts(pdf);
  const Chi2Result r = chi2_test(hist, expected);
  run.integral = r.expected_total / n;
  const double level = sidak(kChi2FamilyAlpha, kChi2Tests);
  EXPECT_EQ(r.observed_outside, 0.0) << "samples where the pdf is zero";
  EXPECT_GT(r.dof, 20) << "too few cells for a meaningful test";
  EXPECT_GE(r.p_value, level) << "chi2 " << r.statistic << " dof " << r.dof;
  // The pdf integrates to the chance of a non-delta sample (binomial; the
  // quadrature is good to 1e-5, LobeQuadratureIsAccurate: 2e-4 leaves room
  // for float evaluation in narrow lobes).
  const double frac = double(run.produced) / n;
  const double q = std::clamp(run.integral, 0.0, 1.0);
  EXPECT_NEAR(frac, run.integral, kSigma * std::sqrt(q * (1.0 - q) / n) + 2e-4)
      << "pdf integral against the fraction of non-delta samples";
  summary.min_p = std::min(summary.min_p, r.p_value);
  summary.max_p = std::max(summary.max_p, r.p_value);
  summary.min_dof = std::min(summary.min_dof, r.dof);
  ++summary.tests;
  for (size_t k = 0; k < wrong.size(); ++k) {
    const double p_wrong = chi2_test(hist, expected_counts(wrong[k], 1e-6)).p_value;
    EXPECT_LT(p_wrong, 1e-6) << "wrong pdf #" << k << " is not rejected";
    summary.max_wrong_p = std::max(summary.max_wrong_p, p_wrong);
  }
  return run;
}

float sqr(float x) { return x * x; }
bool close(float a, float b, float rel) { return std::abs(a - b) <= rel * std::max(std::abs(a), std::abs(b)) + 1e-30f; }
bool close(const vec3& a, const vec3& b, float rel) {
  return close(a.x, b.x, rel) && close(a.y, b.y, rel) && close(a.z, b.z, rel);
}

// A non-delta sample agrees with pdf_bsdf and eval_bsdf.
bool consistent_sample(const Material& m, const vec3& wo, const BsdfSample& s) {
  if (s.delta || !unit(s.wi) || !(s.pdf > 0.0f)) return false;
  const float pdf = pdf_bsdf(m, wo, s.wi);
  const vec3 weight = eval_bsdf(m, wo, s.wi) * (std::abs(s.wi.z) / pdf);
  return close(s.pdf, pdf, 1e-3f) && close(s.weight, weight, 1e-3f);
}

Material with_alpha(Material m, float alpha) {
  m.alpha = alpha;
  return m;
}
Material with_eta(Material m, float eta) {
  m.eta = eta;
  return m;
}
std::string describe(const char* kind, float alpha, float cos_o, float eta = 0.0f) {
  std::ostringstream o;
  o << kind << " alpha " << alpha << " cos_o " << cos_o;
  if (eta > 0.0f) o << " eta " << eta;
  return o.str();
}

// ---- the quadrature behind the expected counts ---------------------------------------

// integrate_lobe_bins (adaptive to 1e-8 a sub-cell) integrates constants,
// the cosine lobe and GGX's D cos, however narrow, to 1e-5; which bounds its
// error in the expected counts (the chi-square tests allow 2e-4 between the
// fraction of samples produced and the pdf's integral).
TEST(BsdfChi2, LobeQuadratureIsAccurate) {
  auto total = [](const LobeBins& bins, const Density& f, int sub = 1) {
    double sum = 0.0;
    for (double v : integrate_lobe_bins(bins, f, sub)) sum += v;
    return sum;
  };
  LobeBins tilted;
  tilted.upper = {glm::normalize(vec3(0.3f, -0.2f, 0.5f)), 0.05};
  tilted.lower = {glm::normalize(vec3(-0.6f, 0.1f, -0.2f)), 0.3};
  EXPECT_NEAR(total(tilted, [](const vec3&) { return 0.25 / M_PI; }), 1.0, 1e-5);
  EXPECT_NEAR(total(tilted, [](const vec3& w) { return pdf_cosine_hemisphere(w.z); }), 1.0, 1e-5);
  // GGX's D cos integrates to 1, however narrow.
  for (const float alpha : {0.002f, 0.02f, 0.05f, 0.3f, 1.0f}) {
    LobeBins bins;
    bins.upper.scale = 0.5 * alpha;
    EXPECT_NEAR(total(bins, [&](const vec3& w) { return w.z > 0.0f ? ggx_d(w, alpha) * w.z : 0.0; }), 1.0, 1e-5)
        << "alpha " << alpha;
  }
  // The quadrature's nodes fall in the cells that index() gives them: the
  // integral of index(w) over cell i is i times the cell's solid angle.
  const std::vector<double> area = integrate_lobe_bins(tilted, [](const vec3&) { return 1.0; }, 2, 0);
  const std::vector<double> id =
      integrate_lobe_bins(tilted, [&](const vec3& w) { return double(tilted.index(w)); }, 2, 0);
  int misplaced = 0;
  for (int i = 0; i < tilted.size(); ++i) misplaced += std::abs(id[size_t(i)] - i * area[size_t(i)]) > 1e-9 * (i + 1);
  EXPECT_EQ(misplaced, 0);
}

// ---- chi-square: every sampler against its pdf -----------------------------------------

// Visible normals as a density over the sphere: wm faces wo's side, with
// density D_wo(wm) = G1(wo) / |cos wo| D(wm) max(0, wo . wm) there and 0 on
// the other side (pdf_ggx_visible_normal takes wm and -wm for the same
// facet, as glass needs, so the side is chosen here).
double visible_normal_density(const vec3& wo, const vec3& wm, float alpha) {
  if (!(wm.z * wo.z > 0.0f)) return 0.0;
  return pdf_ggx_visible_normal(wo, wm, alpha);
}

TEST(BsdfChi2, GgxVisibleNormals) {
  Chi2Summary summary;
  uint64_t seed = 100;
  for (const float alpha : kAlphas) {
    for (const float c : kNormalCos) {
      const vec3 wo = direction(c);
      LobeBins bins;
      bins.upper.scale = bins.lower.scale = std::max(0.5 * alpha, 0.02);  // t = tan(theta_m / 2) ~ alpha / 2
      const auto sample = [&](float, vec2 u) -> std::optional<BsdfSample> {
        return BsdfSample{sample_ggx_visible_normal(wo, alpha, u), vec3(1.0f), 1.0f, false};
      };
      const auto check = [&](const BsdfSample& s) {
        return unit(s.wi) && s.wi.z * wo.z > 0.0f && glm::dot(s.wi, wo) >= -1e-6f;  // visible: faces wo
      };
      const Chi2Run run = expect_chi2_fit(
          summary, describe("visible normals", alpha, c), bins, sample,
          [&](const vec3& wm) { return visible_normal_density(wo, wm, alpha); },
          {[&](const vec3& wm) { return visible_normal_density(wo, wm, 1.3f * alpha); }}, seed++, check);
      EXPECT_EQ(run.failed, 0);
    }
  }
}

TEST(BsdfChi2, RoughConductor) {
  Chi2Summary summary;
  uint64_t seed = 200;
  for (const float alpha : kAlphas) {
    for (const float c : kConductorCos) {
      Material m = make_conductor(vec3(0.9f, 0.6f, 0.3f), alpha);
      ASSERT_FALSE(finalize_material(m));
      const vec3 wo = direction(c);
      const Material wrong = with_alpha(m, 1.3f * alpha);
      expect_chi2_fit(
          summary, describe("conductor", alpha, c), bins_for(m, wo),
          [&](float ul, vec2 u) { return sample_bsdf(m, wo, ul, u); },
          [&](const vec3& wi) { return pdf_bsdf(m, wo, wi); },
          {[&](const vec3& wi) { return pdf_bsdf(wrong, wo, wi); }},
          seed++, [&](const BsdfSample& s) { return consistent_sample(m, wo, s); });
    }
  }
}

void rough_dielectric_chi2(const std::vector<DielectricCase>& cases, uint64_t seed) {
  Chi2Summary summary;
  for (const float alpha : kAlphas) {
    for (const DielectricCase& dc : cases) {
      Material m = make_dielectric(dc.eta, alpha, vec3(0.9f, 0.8f, 0.7f));
      ASSERT_FALSE(finalize_material(m));
      const vec3 wo = direction(dc.cos_o);
      const Material wrong_alpha = with_alpha(m, 1.3f * alpha), wrong_eta = with_eta(m, dc.eta * 1.1f);
      const Chi2Run run = expect_chi2_fit(
          summary, describe("dielectric", alpha, dc.cos_o, dc.eta), bins_for(m, wo),
          [&](float ul, vec2 u) { return sample_bsdf(m, wo, ul, u); },
          [&](const vec3& wi) { return pdf_bsdf(m, wo, wi); },
          {[&](const vec3& wi) { return pdf_bsdf(wrong_alpha, wo, wi); },
           [&](const vec3& wi) { return pdf_bsdf(wrong_eta, wo, wi); }},
          seed++, [&](const BsdfSample& s) { return consistent_sample(m, wo, s); });
      EXPECT_EQ(run.delta, 0);
    }
  }
}

// Over the whole sphere: reflection on wo's side, transmission on the other.
TEST(BsdfChi2, RoughDielectricFromOutside) {
  rough_dielectric_chi2({kDielectricCases[0], kDielectricCases[1]}, 300);
}
TEST(BsdfChi2, RoughDielectricFromInside) {  // including beyond the critical angle
  rough_dielectric_chi2({kDielectricCases[2], kDielectricCases[3]}, 310);
}
TEST(BsdfChi2, RoughDielectricEtaBelowOne) { rough_dielectric_chi2({kDielectricCases[4], kDielectricCases[5]}, 320); }

TEST(BsdfChi2, RoughPlasticLobeMixture) {
  Chi2Summary summary;
  uint64_t seed = 400;
  for (const float alpha : kPlasticAlphas) {
    for (const float c : kPlasticCos) {
      Material m = make_plastic(vec3(0.7f, 0.5f, 0.3f), vec3(0.3f), alpha);
      ASSERT_FALSE(finalize_material(m));
      const vec3 wo = direction(c);
      const Material wrong = with_alpha(m, 1.3f * alpha);  // the same coat table: only the lobe's shape is wrong
      expect_chi2_fit(
          summary, describe("plastic", alpha, c), bins_for(m, wo),
          [&](float ul, vec2 u) { return sample_bsdf(m, wo, ul, u); },
          [&](const vec3& wi) { return pdf_bsdf(m, wo, wi); },
          {[&](const vec3& wi) { return pdf_bsdf(wrong, wo, wi); }},
          seed++, [&](const BsdfSample& s) { return consistent_sample(m, wo, s); });
    }
  }
}

// The smooth coat is a delta lobe chosen with probability P (its sample's
// pdf); the base is sampled otherwise. pdf_bsdf is then the density of the
// non-delta samples per attempt, (1 - P) cos / pi: it integrates to 1 - P,
// and the delta samples, all in the mirror direction, make up P.
TEST(BsdfChi2, SmoothCoatPlastic) {
  Chi2Summary summary;
  uint64_t seed = 500;
  for (const float c : kPlasticCos) {
    Material m = make_plastic(vec3(0.7f, 0.5f, 0.3f), vec3(0.3f), 0.0f);
    ASSERT_FALSE(finalize_material(m));
    const vec3 wo = direction(c);
    const float p_coat = bsdf_detail::coat_probability(m, bsdf_detail::coat_albedo(m, std::abs(wo.z)));
    ASSERT_GT(p_coat, 0.01f);
    ASSERT_LT(p_coat, 0.99f);
    const vec3 f_coat = fresnel_schlick(m.ks, wo.z);
    const auto check = [&](const BsdfSample& s) {
      if (s.delta)  // the mirror, its probability, and F / P
        return s.wi == mirror(wo) && s.pdf == p_coat && close(s.weight, f_coat / p_coat, 1e-5f);
      return consistent_sample(m, wo, s);
    };
    // Wrong: the same total spread uniformly over the hemisphere.
    const auto uniform = [&](const vec3& wi) { return wi.z * wo.z > 0.0f ? (1.0 - p_coat) / (2.0 * M_PI) : 0.0; };
    const Chi2Run run = expect_chi2_fit(
        summary, describe("smooth-coat plastic", 0.0f, c), bins_for(m, wo),
        [&](float ul, vec2 u) { return sample_bsdf(m, wo, ul, u); },
        [&](const vec3& wi) { return pdf_bsdf(m, wo, wi); },
        {uniform}, seed++, check);
    EXPECT_EQ(run.failed, 0);
    EXPECT_NEAR(run.integral, 1.0 - p_coat, 1e-4);
    const int n = chi2_samples();
    EXPECT_NEAR(double(run.delta) / n, p_coat, kSigma * std::sqrt(p_coat * (1.0 - p_coat) / n));
  }
}

// ---- deterministic: reciprocity and where the lobes are zero --------------------------

// A uniform random direction on the sphere.
vec3 random_direction(Rng& rng) {
  const vec2 u = rng.next_2d();
  const float z = 1.0f - 2.0f * u.x, r = std::sqrt(std::max(0.0f, 1.0f - z * z)), phi = 2.0f * kPi * u.y;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

Material finalized(Material m) {
  if (const auto err = finalize_material(m)) ADD_FAILURE() << *err;
  return m;
}

// Materials with a non-delta lobe, one of each kind and several roughnesses.
std::vector<Material> rough_materials() {
  std::vector<Material> out = {finalized(make_lambert(vec3(0.7f, 0.5f, 0.3f)))};
  for (const float alpha : {0.01f, 0.05f, 0.3f, 1.0f}) {
    out.push_back(finalized(make_conductor(vec3(0.9f, 0.6f, 0.3f), alpha)));
    out.push_back(finalized(make_plastic(vec3(0.7f, 0.5f, 0.3f), vec3(0.3f), alpha)));
    out.push_back(finalized(make_dielectric(1.5f, alpha, vec3(0.9f, 0.8f, 0.7f))));
    out.push_back(finalized(make_dielectric(0.7f, alpha)));
  }
  out.push_back(finalized(make_plastic(vec3(0.7f, 0.5f, 0.3f), vec3(0.3f), 0.0f)));  // its base
  return out;
}
std::string name_of(const Material& m) {
  std::ostringstream o;
  o << to_string(m.kind) << " alpha " << m.alpha;
  if (m.kind == MaterialKind::dielectric) o << " eta " << m.eta;
  return o.str();
}

// The index of refraction on w's side of the material (1 outside).
float index_on_side(const Material& m, const vec3& w) {
  return m.kind == MaterialKind::dielectric && w.z < 0.0f ? m.eta : 1.0f;
}

// Reflection is reciprocal, f(wo, wi) = f(wi, wo). Transmission carries the
// radiance factor 1 / eta'^2, so it obeys the generalised reciprocity
// f(wo, wi) n(wi)^2 = f(wi, wo) n(wo)^2 (Veach 1997, eq. 5.14; n: the index
// on each direction's side).
//
// Refractions through a microfacet at grazing incidence on its outer side
// (the inner side at the critical angle) are left out: there 1 - F is a
// square root of a float cancellation, ill-conditioned on either side (1%
// apart at cos 1e-3 to the facet), and tiny.
TEST(BsdfUnit, ReciprocityOfEveryLobe) {
  constexpr int kPairs = 20000;
  for (const Material& m : rough_materials()) {
    SCOPED_TRACE(name_of(m));
    Rng rng(7, uint64_t(m.kind), uint64_t(m.alpha * 1000));
    int tested = 0, bad = 0, transmission = 0, grazing = 0;
    float worst = 0.0f;
    for (int i = 0; i < kPairs; ++i) {
      const vec3 wo = random_direction(rng), wi = random_direction(rng);
      const vec3 a = eval_bsdf(m, wo, wi) * sqr(index_on_side(m, wi));
      const vec3 b = eval_bsdf(m, wi, wo) * sqr(index_on_side(m, wo));
      if (a == vec3(0.0f) && b == vec3(0.0f)) continue;
      if (m.kind == MaterialKind::dielectric && wo.z * wi.z < 0.0f) {
        const auto h = bsdf_detail::dielectric_half(m.eta, wo, wi);
        if (!h || std::min(std::abs(glm::dot(wo, h->wm)), std::abs(glm::dot(wi, h->wm))) < 0.02f) {
          ++grazing;
          continue;
        }
      }
      ++tested;
      transmission += wo.z * wi.z < 0.0f;
      const vec3 d = glm::abs(a - b) / glm::max(glm::max(a, b), vec3(1e-30f));
      const float rel = std::max(d.x, std::max(d.y, d.z));
      worst = std::max(worst, rel);
      bad += rel > 1e-3f;
    }
    EXPECT_GT(tested, kPairs / 20);
    EXPECT_LT(grazing, tested / 100);
    EXPECT_EQ(bad, 0) << "of " << tested << " pairs (" << transmission
                      << " transmissions); worst relative difference " << worst;
    if (m.kind == MaterialKind::dielectric) {
      EXPECT_GT(transmission, tested / 10);
    }
  }
}

// Sampling can reach exactly where the BSDF is non-zero: eval > 0 wherever
// pdf > 0 and the other way round (a lobe with no pdf would be missed by BSDF
// sampling; a pdf with no lobe wastes samples). Reflectors never connect
// opposite sides.
TEST(BsdfUnit, EvalAndPdfAreZeroWhereSamplingNeverGoes) {
  constexpr int kPairs = 20000;
  for (const Material& m : rough_materials()) {
    SCOPED_TRACE(name_of(m));
    Rng rng(8, uint64_t(m.kind), uint64_t(m.alpha * 1000));
    int mismatched = 0, crossing_reflector = 0, nonzero = 0;
    for (int i = 0; i < kPairs; ++i) {
      const vec3 wo = random_direction(rng), wi = random_direction(rng);
      const bool f = eval_bsdf(m, wo, wi) != vec3(0.0f), p = pdf_bsdf(m, wo, wi) > 0.0f;
      nonzero += f;
      mismatched += f != p;
      if (m.kind != MaterialKind::dielectric && wo.z * wi.z < 0.0f) crossing_reflector += f || p;
    }
    EXPECT_EQ(crossing_reflector, 0) << "a reflector connects opposite sides";
    // Far in a narrow lobe's tail f or the pdf underflows on its own.
    EXPECT_LE(mismatched, kPairs / 1000) << "pairs where exactly one of eval and pdf is zero";
    EXPECT_GT(nonzero, kPairs / 20);
  }
}

// A delta material has no lobe for eval and pdf: everything it does is in
// its flagged samples. Checks the flags, pdfs and weights of those samples.
TEST(BsdfUnit, DeltaLobesAreOnlySampled) {
  const std::vector<Material> deltas = {finalized(make_conductor(vec3(0.9f, 0.6f, 0.3f), 0.0f)),
                                        finalized(make_conductor(vec3(1.0f), 1e-4f)),  // below kMinRoughAlpha
                                        finalized(make_dielectric(1.5f, 0.0f, vec3(0.9f, 0.8f, 0.7f))),
                                        finalized(make_dielectric(0.7f, 5e-4f)),
                                        finalized(make_dielectric(1.0f, 0.3f))};  // index-matched: straight through
  Rng rng(9, 0, 0);
  for (const Material& m : deltas) {
    SCOPED_TRACE(name_of(m));
    EXPECT_FALSE(has_non_delta_lobe(m));
    int bad_eval = 0, bad_sample = 0, reflected = 0;
    for (int i = 0; i < 20000; ++i) {
      const vec3 wo = random_direction(rng), wi = random_direction(rng);
      bad_eval += eval_bsdf(m, wo, wi) != vec3(0.0f) || pdf_bsdf(m, wo, wi) != 0.0f ||
                  eval_bsdf(m, wo, mirror(wo)) != vec3(0.0f);
      const float u_lobe = rng.next_float();
      const auto s = sample_bsdf(m, wo, u_lobe, rng.next_2d());
      if (!s) {
        ++bad_sample;
        continue;
      }
      bool ok = s->delta && unit(s->wi);
      if (m.kind == MaterialKind::conductor) {
        ok &= s->wi == mirror(wo) && s->pdf == 1.0f && close(s->weight, fresnel_schlick(m.ks, wo.z), 1e-6f);
      } else {
        // Reflect with probability F (its pdf), else refract with 1 - F, weight tint / eta'^2.
        const float fr = fresnel_dielectric(wo.z, m.eta);
        if (s->wi.z * wo.z > 0.0f) {
          ++reflected;
          ok &= s->wi == mirror(wo) && s->pdf == fr && s->weight == vec3(1.0f) && u_lobe < fr;
        } else {
          const auto t = refract(wo, vec3(0.0f, 0.0f, 1.0f), m.eta);
          if (m.eta == 1.0f)  // index-matched: exactly straight through, whatever the angle
            ok &= s->wi == -wo && s->weight == m.tint && s->pdf == 1.0f;
          else
            ok &= t.has_value() && close(s->wi, t->wt, 1e-6f) && close(s->pdf, 1.0f - fr, 1e-6f) &&
                  close(s->weight, m.tint / sqr(t->etap), 1e-6f) && u_lobe >= fr;
        }
      }
      bad_sample += !ok;
    }
    EXPECT_EQ(bad_eval, 0);
    EXPECT_EQ(bad_sample, 0);
    if (m.kind == MaterialKind::dielectric) {
      if (m.eta != 1.0f) EXPECT_GT(reflected, 0);
      else EXPECT_EQ(reflected, 0);
    }
  }
  // Index-matched glass passes even grazing light straight through (in
  // float, Fresnel at eta 1 is 1e-5 at cos 1e-3 and 1 at cos 1e-4).
  const Material matched = finalized(make_dielectric(1.0f, 0.0f));
  for (const float c : {1e-3f, 1e-4f, -1e-4f}) {
    const vec3 w = direction(c);
    const auto s = sample_bsdf(matched, w, 0.0f, vec2(0.5f));
    ASSERT_TRUE(s.has_value());
    EXPECT_EQ(s->wi, -w) << "cos " << c;
  }
  // The smooth coat: a delta coat plus a base that eval and pdf do cover.
  const Material plastic = finalized(make_plastic(vec3(0.5f), vec3(0.3f), 0.0f));
  EXPECT_TRUE(has_non_delta_lobe(plastic));
  const vec3 wo = direction(0.6f);
  EXPECT_NEAR(eval_bsdf(plastic, wo, mirror(wo)).x, eval_bsdf(plastic, wo, direction(0.6f, 2.0f)).x, 1e-7f)
      << "no delta peak in eval";
}

// ---- energy -----------------------------------------------------------------------------
// The directional albedo of wo, integral of f(wo, wi) |cos theta_i| dwi, two
// ways: the mean sample weight (a failed sample weighs 0) with its standard
// error, and a quadrature over the sphere (integrate_lobe_bins, adaptive to
// 1e-8 a sub-cell: within 1e-5 of a 3 x finer one, AlbedoQuadratureConverges;
// comparisons allow 1e-4 for it and for float evaluation in narrow lobes:
// 5.5e-5 seen for glass of alpha 0.005).
// Grey materials: channel x.
//
// Transmission carries radiance's 1 / eta'^2, so the "albedo" of glass
// compares like with like (weights and eval both carry it), and its "energy"
// undoes it (weight and eval times eta'^2, eta' = n(wi) / n(wo)): the fraction
// of the power arriving from wi's directions that leaves towards wo, R + T,
// which can be at most 1 (a radiance albedo can exceed 1 going into glass).

float energy_factor(const Material& m, const vec3& wo, const vec3& wi, bool energy) {
  return energy && m.kind == MaterialKind::dielectric ? sqr(index_on_side(m, wi) / index_on_side(m, wo)) : 1.0f;
}

MeanAndError sampled_albedo(const Material& m, const vec3& wo, int n, uint64_t seed, bool energy = false) {
  Rng rng(seed, 1, 0);
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const float u_lobe = rng.next_float();
    const auto s = sample_bsdf(m, wo, u_lobe, rng.next_2d());
    const double w = s ? double(s->weight.x * energy_factor(m, wo, s->wi, energy)) : 0.0;
    sum += w;
    sum2 += w * w;
  }
  const double mean = sum / n;
  return {mean, std::sqrt(std::max(0.0, sum2 / n - mean * mean) / (n - 1))};
}

// The non-delta part by quadrature; plus, for the delta lobes (mirror, smooth
// glass, smooth coat), their reflectance and transmittance.
double quadrature_albedo(const Material& m, const vec3& wo, bool energy = false, int cells = 12) {
  LobeBins bins = bins_for(m, wo);
  bins.n_x = bins.n_phi = cells;
  double sum = 0.0;
  for (const double v : integrate_lobe_bins(
           bins,
           [&](const vec3& wi) { return eval_bsdf(m, wo, wi).x * std::abs(wi.z) * energy_factor(m, wo, wi, energy); },
           1, 10, 1e-8))
    sum += v;
  if (m.kind == MaterialKind::conductor && effectively_smooth(m.alpha)) sum += fresnel_schlick(m.ks, wo.z).x;
  if (m.kind == MaterialKind::plastic && effectively_smooth(m.alpha)) sum += fresnel_schlick(m.ks, wo.z).x;
  if (m.kind == MaterialKind::dielectric && bsdf_detail::dielectric_is_delta(m)) {
    const float fr = m.eta == 1.0f ? 0.0f : fresnel_dielectric(wo.z, m.eta);
    const auto t = refract(wo, vec3(0.0f, 0.0f, 1.0f), m.eta);
    sum += fr + (t ? (1.0f - fr) * m.tint.x / (energy ? 1.0f : sqr(t->etap)) : 0.0f);
  }
  return sum;
}

TEST(BsdfEnergy, AlbedoQuadratureConverges) {
  double worst = 0.0;
  for (const float alpha : {0.005f, 0.05f, 0.5f}) {
    for (const float c : {1.0f, 0.5f, 0.05f, -0.5f}) {
      const vec3 wo = direction(c);
      for (const Material& m : {finalized(make_conductor(vec3(1.0f), alpha)), finalized(make_dielectric(1.5f, alpha)),
                                finalized(make_plastic(vec3(1.0f), vec3(0.04f), alpha))}) {
        const double coarse = quadrature_albedo(m, wo, true, 12), fine = quadrature_albedo(m, wo, true, 36);
        worst = std::max(worst, std::abs(coarse - fine));
        EXPECT_NEAR(coarse, fine, 1e-5) << name_of(m) << " cos_o " << c;
      }
    }
  }
  std::cout << "[ albedo  ] quadrature: 12 x 12 vs 36 x 36 cells differ by at most " << worst << "\n";
}

// The mean weight of sample_bsdf is the integral of eval |cos|: sampling and
// evaluation agree on the lobe's total, not only on its shape (chi-square).
void expect_albedo_matches_quadrature(const std::vector<Material>& materials, uint64_t seed) {
  const int n = samples(100000);
  const double resolution = quick_tests() ? 0.04 : 0.02;  // a quarter of the samples: twice the error
  for (const Material& m : materials) {
    for (const float c : {1.0f, 0.5f, 0.05f, -0.5f}) {
      const vec3 wo = direction(c);
      for (const bool energy : {false, true}) {
        if (energy && m.kind != MaterialKind::dielectric) continue;
        SCOPED_TRACE(name_of(m) + " cos_o " + std::to_string(c) + (energy ? " energy" : " albedo"));
        const MeanAndError mc = sampled_albedo(m, wo, n, seed++, energy);
        const double q = quadrature_albedo(m, wo, energy);
        EXPECT_NEAR(mc.mean, q, kSigma * mc.std_error + 1e-4) << "std error " << mc.std_error;
        EXPECT_LT(kSigma * mc.std_error, resolution * q + 1e-3) << "too noisy to see an error of " << resolution;
      }
    }
  }
}
TEST(BsdfEnergy, SampledAlbedoMatchesQuadratureReflectors) {
  std::vector<Material> materials;
  for (const float alpha : {0.005f, 0.1f, 0.5f, 1.0f}) {
    materials.push_back(finalized(make_conductor(vec3(1.0f), alpha)));
    materials.push_back(finalized(make_plastic(vec3(0.8f), vec3(0.2f), alpha)));
  }
  materials.push_back(finalized(make_plastic(vec3(0.8f), vec3(0.2f), 0.0f)));  // the smooth coat: F + base
  expect_albedo_matches_quadrature(materials, 600);
}
TEST(BsdfEnergy, SampledAlbedoMatchesQuadratureGlass) {
  std::vector<Material> materials;
  for (const float alpha : {0.005f, 0.1f, 0.5f, 1.0f}) {
    materials.push_back(finalized(make_dielectric(1.5f, alpha)));
    materials.push_back(finalized(make_dielectric(0.7f, alpha)));
  }
  materials.push_back(finalized(make_dielectric(1.5f, 0.0f)));
  expect_albedo_matches_quadrature(materials, 650);
}

// Single-scattering GGX loses the light that would scatter between
// microfacets; the test prints the table. A conductor of reflectance 1
// (F = 1) keeps E[G2 / G1] of the energy; rough glass R + T likewise.
TEST(BsdfEnergy, SingleScatteringGgxLoss) {
  std::ostringstream table;
  table << "[ albedo  ] single-scattering GGX albedo; conductor F = 1 | glass 1.5 energy R + T from outside"
           " | from inside:\n";
  double previous = 1.0;
  for (const float alpha : {0.1f, 0.3f, 0.5f, 1.0f}) {
    const Material conductor = finalized(make_conductor(vec3(1.0f), alpha));
    const Material glass = finalized(make_dielectric(1.5f, alpha));
    table << "[ albedo  ]   alpha " << alpha << ":";
    for (const float c : {1.0f, 0.5f, 0.05f})
      table << "  cos " << c << " " << quadrature_albedo(conductor, direction(c)) << " | "
            << quadrature_albedo(glass, direction(c), true) << " | " << quadrature_albedo(glass, direction(-c), true);
    table << "\n";
    // At normal incidence rougher loses more; nothing is ever gained.
    const double normal = quadrature_albedo(conductor, direction(1.0f));
    EXPECT_LT(normal, previous);
    previous = normal;
  }
  std::cout << table.str();
  // Closed form at alpha 1, normal incidence: tan^2 theta_m / (1 + tan^2) =
  // sin^2 theta_m is uniform under D cos, wi is at 2 theta_m (lost beyond
  // 45 degrees), G2 / G1 = 2 c / (1 + c) with c = cos 2 theta_m = 1 - 2 sin^2:
  // E = integral_0^1 c / (1 + c) dc = 1 - ln 2.
  EXPECT_NEAR(quadrature_albedo(finalized(make_conductor(vec3(1.0f), 1.0f)), direction(1.0f)), 1.0 - std::log(2.0),
              1e-5);
}

// Nothing reflects (glass: reflects and transmits) more power than arrives,
// at any angle: the sampled albedo (energy, for glass) is at most 1 + k sigma.
// Conductors and glass are also bounded sample by sample (their weights are
// F G2 / G1 <= 1; glass after undoing 1 / eta'^2): see BsdfStability. The
// plastic's coat table is the delicate part (its base gets 1 - E from the
// table): near grazing and between the table's nodes (1/31 apart), with more
// samples.
void expect_no_energy_gain(const std::vector<Material>& materials, int n, uint64_t seed, double& max_albedo) {
  const std::vector<float> angles = {1.0f, 0.7f, 0.4f, 0.2f, 0.1f, 0.05f, 1.0f / 62, 0.01f, 3e-3f, 1e-3f, 1e-4f};
  for (const Material& m : materials) {
    for (const float c : angles) {
      for (const float side : {1.0f, -1.0f}) {
        if (side < 0.0f && m.kind != MaterialKind::dielectric) continue;  // reflectors are two-sided by construction
        const vec3 wo = direction(side * c);
        SCOPED_TRACE(name_of(m) + " cos_o " + std::to_string(side * c));
        const MeanAndError mc = sampled_albedo(m, wo, n, seed++, true);
        EXPECT_LE(mc.mean, 1.0 + kSigma * mc.std_error + 1e-6) << "std error " << mc.std_error;
        max_albedo = std::max(max_albedo, mc.mean);
      }
    }
  }
}
TEST(BsdfEnergy, NoLobeReflectsMoreThanArrives) {
  std::vector<Material> materials = {finalized(make_lambert(vec3(1.0f)))};
  for (const float alpha : {0.0f, 0.001f, 0.02f, 0.1f, 0.3f, 1.0f}) {
    materials.push_back(finalized(make_conductor(vec3(1.0f), alpha)));
    for (const float eta : {1.5f, 0.7f, 1.01f, 3.0f}) materials.push_back(finalized(make_dielectric(eta, alpha)));
  }
  double max_albedo = 0.0;
  expect_no_energy_gain(materials, samples(20000), 700, max_albedo);
  std::cout << "[ albedo  ] largest sampled energy albedo, Lambert, conductors and glass: " << max_albedo << "\n";
}
TEST(BsdfEnergy, PlasticReflectsNoMoreThanArrives) {
  std::vector<Material> materials;
  for (const float alpha : {0.0f, 0.001f, 0.005f, 0.02f, 0.1f, 0.3f, 1.0f})
    for (const float ks : {0.04f, 0.5f, 1.0f})
      materials.push_back(finalized(make_plastic(vec3(1.0f), vec3(ks), alpha)));
  double max_albedo = 0.0;
  expect_no_energy_gain(materials, samples(100000), 800, max_albedo);
  std::cout << "[ albedo  ] largest sampled albedo, plastic kd 1: " << max_albedo << "\n";
}

// ---- stability --------------------------------------------------------------------------
// Every function on every edge of its parameters, many random inputs: no NaN
// or Inf, nothing negative, unit directions, positive pdfs; and no energy
// gained sample by sample where physics bounds the weight: conductor weight
// F G2 / G1 <= 1 (Ks <= 1), glass weight times eta'^2 (undoing the radiance
// scaling) <= 1, Lambert exactly kd. (A plastic's mixture weight has no such
// bound per sample; its mean is tested above.)

std::vector<Material> edge_materials() {
  const std::vector<float> alphas = {0.0f, 1e-4f, 9.99e-4f, 1e-3f, 0.01f, 0.3f, 1.0f};
  std::vector<Material> out = {finalized(make_lambert(vec3(1.0f))), finalized(make_lambert(vec3(0.0f)))};
  for (const float alpha : alphas) {
    out.push_back(finalized(make_conductor(vec3(1.0f), alpha)));
    out.push_back(finalized(make_conductor(vec3(0.9f, 0.6f, 0.0f), alpha)));
    out.push_back(finalized(make_plastic(vec3(1.0f), vec3(0.04f), alpha)));
    out.push_back(finalized(make_plastic(vec3(1.0f), vec3(1.0f), alpha)));
    out.push_back(finalized(make_plastic(vec3(0.0f), vec3(0.0f), alpha)));
    for (const float eta : {1e-3f, 0.01f, 0.1f, 0.5f, 0.9f, 0.999f, 1.0f, 1.001f, 1.1f, 1.5f, 2.4f, 10.0f})
      out.push_back(finalized(make_dielectric(eta, alpha, vec3(1.0f, 0.5f, 0.0f))));
  }
  return out;
}

TEST(BsdfStability, FiniteAndNoEnergyGainAtEveryEdge) {
  std::vector<vec3> outgoing;
  for (const float c : {1e-6f, 1e-4f, 0.01f, 0.5f, 1.0f})
    for (const float side : {1.0f, -1.0f}) outgoing.push_back(direction(side * c));
  outgoing.push_back(glm::normalize(vec3(1.0f, 0.0f, 1e-6f)));  // unnormalised input made unit in float
  Rng rng(900, 0, 0);
  for (int i = 0; i < 40; ++i) outgoing.push_back(random_direction(rng));
  const int per_wo = samples(200, 2);
  double max_conductor = 0.0, max_glass = 0.0;
  long checked = 0;
  for (const Material& m : edge_materials()) {
    SCOPED_TRACE(name_of(m) + " ks " + std::to_string(m.ks.x));
    int bad_eval = 0, bad_sample = 0, gain = 0, delta_mismatch = 0;
    for (const vec3& wo : outgoing) {
      for (int k = 0; k < per_wo; ++k) {
        // eval and pdf at random and grazing wi.
        const vec3 wi = k % 4 == 0 ? direction(k % 8 == 0 ? 1e-6f : -1e-6f, 0.1f * k) : random_direction(rng);
        const vec3 f = eval_bsdf(m, wo, wi);
        const float pdf = pdf_bsdf(m, wo, wi);
        bad_eval += !is_finite(f) || glm::any(glm::lessThan(f, vec3(0.0f))) || !std::isfinite(pdf) || pdf < 0.0f;
        const float u_lobe = rng.next_float();
        const auto s = sample_bsdf(m, wo, u_lobe, rng.next_2d());
        ++checked;
        if (!s) continue;
        // refract() loses unit length by up to 4e-4 at eta 0.01 (its terms are 1 / eta large).
        if (!is_finite(s->wi) || std::abs(glm::length(s->wi) - 1.0f) > 1e-3f || !is_finite(s->weight) ||
            glm::any(glm::lessThan(s->weight, vec3(0.0f))) ||
            !std::isfinite(s->pdf) || !(s->pdf > 0.0f)) {
          ++bad_sample;
          continue;
        }
        delta_mismatch += !has_non_delta_lobe(m) && !s->delta;
        const float w = std::max(s->weight.x, std::max(s->weight.y, s->weight.z));
        switch (m.kind) {
          case MaterialKind::lambert: gain += s->weight != m.kd; break;
          case MaterialKind::conductor:
            gain += w > 1.0f + 1e-4f;
            max_conductor = std::max(max_conductor, double(w));
            break;
          case MaterialKind::dielectric: {
            const float energy = w * energy_factor(m, wo, s->wi, true);
            gain += energy > 1.0f + 1e-4f;
            max_glass = std::max(max_glass, double(energy));
            break;
          }
          case MaterialKind::plastic: break;
        }
      }
    }
    EXPECT_EQ(bad_eval, 0) << "eval or pdf not finite or negative";
    EXPECT_EQ(bad_sample, 0) << "sample not finite, not unit, or with a non-positive pdf";
    EXPECT_EQ(gain, 0) << "sample weights above what arrives";
    EXPECT_EQ(delta_mismatch, 0) << "a non-delta sample from a material without a non-delta lobe";
  }
  std::cout << "[ stable  ] " << checked << " samples; largest weight: conductor " << max_conductor
            << ", glass (energy) " << max_glass << "\n";
}

// From inside beyond the critical angle everything reflects: smooth glass
// with probability 1 and weight 1, rough glass (almost) only reflects.
TEST(BsdfStability, TotalInternalReflectionFromInside) {
  const vec3 wo = direction(-0.3f);  // sin 0.954 > 1 / 1.5
  ASSERT_EQ(fresnel_dielectric(wo.z, 1.5f), 1.0f);
  EXPECT_FALSE(refract(wo, vec3(0.0f, 0.0f, 1.0f), 1.5f).has_value());
  const Material smooth = finalized(make_dielectric(1.5f, 0.0f));
  Rng rng(901, 0, 0);
  for (int i = 0; i < 1000; ++i) {
    const float u_lobe = rng.next_float();
    const auto s = sample_bsdf(smooth, wo, u_lobe, rng.next_2d());
    ASSERT_TRUE(s.has_value());
    EXPECT_EQ(s->wi, mirror(wo));
    EXPECT_EQ(s->weight, vec3(1.0f));
    EXPECT_EQ(s->pdf, 1.0f);
  }
  const Material rough = finalized(make_dielectric(1.5f, 0.1f));
  int reflected = 0, transmitted = 0;
  for (int i = 0; i < 10000; ++i) {
    const float u_lobe = rng.next_float();
    if (const auto s = sample_bsdf(rough, wo, u_lobe, rng.next_2d())) (s->wi.z < 0.0f ? reflected : transmitted) += 1;
  }
  EXPECT_GT(reflected, 9000);
  EXPECT_LT(transmitted, reflected / 20);  // only through facets tilted far towards wo
}

}  // namespace
}  // namespace pv::test
