#include "accuracy_util.h"

#include "scene/camera.h"
#include "load/load_obj.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace pv::test {
namespace {

// Regularised lower incomplete gamma P(a, x) by its series (x < a + 1).
double gamma_p_series(double a, double x) {
  double sum = 1.0 / a, term = sum;
  for (int n = 1; n < 100000; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::abs(term) < std::abs(sum) * 1e-15) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

// Regularised upper incomplete gamma Q(a, x) by Lentz's continued fraction (x >= a + 1).
double gamma_q_fraction(double a, double x) {
  constexpr double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 100000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-15) break;
  }
  return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}

}  // namespace

double chi2_survival(double x, double dof) {
  if (!(x > 0.0)) return 1.0;
  const double a = 0.5 * dof, h = 0.5 * x;
  return h < a + 1.0 ? 1.0 - gamma_p_series(a, h) : gamma_q_fraction(a, h);
}

double normal_two_sided_p(double z) { return std::erfc(std::abs(z) / std::sqrt(2.0)); }

double sidak(double family_alpha, int tests) { return 1.0 - std::pow(1.0 - family_alpha, 1.0 / double(tests)); }

Chi2Result chi2_test(const std::vector<double>& observed, const std::vector<double>& expected, double min_expected) {
  if (observed.size() != expected.size()) throw std::invalid_argument("chi2_test: size mismatch");
  Chi2Result r;
  double pool_obs = 0.0, pool_exp = 0.0;
  int cells = 0;
  for (size_t i = 0; i < observed.size(); ++i) {
    r.expected_total += expected[i];
    if (expected[i] <= 0.0) {
      r.observed_outside += observed[i];
      continue;
    }
    if (expected[i] < min_expected) {
      pool_obs += observed[i];
      pool_exp += expected[i];
      continue;
    }
    const double d = observed[i] - expected[i];
    r.statistic += d * d / expected[i];
    ++cells;
  }
  if (pool_exp > 0.0) {
    const double d = pool_obs - pool_exp;
    r.statistic += d * d / pool_exp;
    ++cells;
  }
  r.dof = cells - 1;
  r.p_value = r.observed_outside > 0.0 ? 0.0 : chi2_survival(r.statistic, r.dof);
  return r;
}

int SphereBins::index(const vec3& w) const {
  const double c = std::clamp(double(w.z), -1.0, 1.0);
  double phi = std::atan2(double(w.y), double(w.x));
  if (phi < 0.0) phi += 2.0 * M_PI;
  const int i = std::min(int((c + 1.0) * 0.5 * n_cos), n_cos - 1);
  const int j = std::min(int(phi / (2.0 * M_PI) * n_phi), n_phi - 1);
  return i * n_phi + j;
}

vec3 SphereBins::direction(double cos_theta, double phi) {
  const double s = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
  return vec3(float(s * std::cos(phi)), float(s * std::sin(phi)), float(cos_theta));
}

namespace {

// Midpoint-rule integral of pdf over the (cos, phi) rectangle, refined where
// the region id changes across the rectangle.
double integrate_rect(double c0, double c1, double p0, double p1, const std::function<double(const vec3&)>& pdf,
                      const std::function<int(const vec3&)>& region, int levels) {
  const double cm = 0.5 * (c0 + c1), pm = 0.5 * (p0 + p1);
  if (region && levels > 0) {
    const int r = region(SphereBins::direction(cm, pm));
    const bool uniform = region(SphereBins::direction(c0, p0)) == r && region(SphereBins::direction(c0, p1)) == r &&
                         region(SphereBins::direction(c1, p0)) == r && region(SphereBins::direction(c1, p1)) == r;
    if (!uniform) {
      return integrate_rect(c0, cm, p0, pm, pdf, region, levels - 1) +
             integrate_rect(cm, c1, p0, pm, pdf, region, levels - 1) +
             integrate_rect(c0, cm, pm, p1, pdf, region, levels - 1) +
             integrate_rect(cm, c1, pm, p1, pdf, region, levels - 1);
    }
  }
  return pdf(SphereBins::direction(cm, pm)) * (c1 - c0) * (p1 - p0);
}

}  // namespace

std::vector<double> integrate_sphere_pdf(const SphereBins& bins, const std::function<double(const vec3&)>& pdf,
                                         int sub, const std::function<int(const vec3&)>& region, int refine_levels) {
  std::vector<double> out(size_t(bins.size()), 0.0);
  const double dc = 2.0 / (bins.n_cos * sub), dp = 2.0 * M_PI / (bins.n_phi * sub);
  for (int i = 0; i < bins.n_cos * sub; ++i) {
    for (int j = 0; j < bins.n_phi * sub; ++j) {
      const double c0 = -1.0 + i * dc, p0 = j * dp;
      out[size_t((i / sub) * bins.n_phi + j / sub)] +=
          integrate_rect(c0, c0 + dc, p0, p0 + dp, pdf, region, refine_levels);
    }
  }
  return out;
}

namespace {

// An orthonormal frame in double about a unit axis (Duff et al. 2017).
struct DFrame {
  dvec3 t, b, n;
  explicit DFrame(const dvec3& axis) : n(glm::normalize(axis)) {
    const double sign = std::copysign(1.0, n.z);
    const double a = -1.0 / (sign + n.z), bb = n.x * n.y * a;
    t = dvec3(1.0 + sign * n.x * n.x * a, sign * bb, -sign * n.x);
    b = dvec3(bb, sign + n.y * n.y * a, -n.y);
  }
};

// A lobe grid's x of T = t^2: half the cells resolve the lobe (slopes up to
// about s), half the rest of the sphere (as equal solid-angle cells would):
// x = (T / (T + s^2) + T / (T + 1)) / 2.
double lobe_x(double s, double t2) {
  if (!std::isfinite(t2)) return 1.0;
  return 0.5 * (t2 / (t2 + s * s) + t2 / (t2 + 1.0));
}
// Its inverse, the positive root of 2 (1 - x) T^2 - (1 + s^2) (2x - 1) T - 2 x s^2 = 0,
// in the form without cancellation.
double lobe_t2(double s, double x) {
  if (x >= 1.0) return std::numeric_limits<double>::infinity();
  const double a = 2.0 * (1.0 - x), b = -(1.0 + s * s) * (2.0 * x - 1.0), c = -2.0 * x * s * s;
  const double root = std::sqrt(b * b - 4.0 * a * c);
  return b > 0.0 ? -2.0 * c / (b + root) : (-b + root) / (2.0 * a);
}
// The direction at (x, phi): cos theta = (1 - t^2) / (1 + t^2), sin theta = 2 t / (1 + t^2).
dvec3 lobe_direction(const DFrame& f, double s, double x, double phi) {
  const double t2 = lobe_t2(s, x);
  if (!std::isfinite(t2)) return -f.n;
  const double c = (1.0 - t2) / (1.0 + t2), sn = 2.0 * std::sqrt(t2) / (1.0 + t2);
  return sn * std::cos(phi) * f.t + sn * std::sin(phi) * f.b + c * f.n;
}

}  // namespace

int LobeBins::index(const vec3& w) const {
  const bool up = w.z >= 0.0f;
  const Grid& g = up ? upper : lower;
  const DFrame f{dvec3(g.axis)};
  const dvec3 d(w);
  const double lx = glm::dot(d, f.t), ly = glm::dot(d, f.b), lz = glm::dot(d, f.n);
  // t = tan(theta / 2) = sin theta / (1 + cos theta), accurate near the axis.
  const double sin_t = std::sqrt(lx * lx + ly * ly);
  const double t2 = lz > -1.0 ? (sin_t / (1.0 + lz)) * (sin_t / (1.0 + lz)) : std::numeric_limits<double>::infinity();
  const double x = lobe_x(g.scale, t2);
  double phi = std::atan2(ly, lx);
  if (phi < 0.0) phi += 2.0 * M_PI;
  const int i = std::clamp(int(x * n_x), 0, n_x - 1), j = std::clamp(int(phi / (2.0 * M_PI) * n_phi), 0, n_phi - 1);
  return (up ? 0 : n_x * n_phi) + i * n_phi + j;
}

namespace {

// |d cos theta / dx| of a lobe grid: dcos/dT = -2 / (1 + T)^2 over dx/dT.
double lobe_jacobian(double s, double x) {
  const double t2 = lobe_t2(s, x);
  if (!std::isfinite(t2)) return 4.0 / (1.0 + s * s);
  const double dx_dt2 = 0.5 * (s * s / ((t2 + s * s) * (t2 + s * s)) + 1.0 / ((t2 + 1.0) * (t2 + 1.0)));
  return 2.0 / ((1.0 + t2) * (1.0 + t2)) / dx_dt2;
}

// Adaptive 2 x 2-point Gauss-Legendre over rectangles [x0, x1] x [p0, p1] of a
// lobe grid (f times the solid-angle Jacobian), restricted to the grid's
// hemisphere.
struct LobeRectIntegrator {
  const DFrame& frame;
  double scale;
  bool up;
  const std::function<double(const vec3&)>& f;
  double tolerance;

  struct Estimate {
    double value = 0.0;
    int key = -1;          // hemisphere and f != 0 of the nodes and corners, -2 if they differ
    double largest = 0.0;  // of |f| times the Jacobian at the nodes and corners
  };
  void note(Estimate& e, const vec3& w, double v, double jac) const {
    const int k = int(w.z >= 0.0f) * 2 + int(v != 0.0);
    e.key = e.key == -1 ? k : e.key == k ? k : -2;
    e.largest = std::max(e.largest, std::abs(v) * jac);
  }
  Estimate estimate(double x0, double x1, double p0, double p1) const {
    const double g = 0.5 / std::sqrt(3.0), xm = 0.5 * (x0 + x1), pm = 0.5 * (p0 + p1);
    Estimate e;
    for (const double x : {xm - g * (x1 - x0), xm + g * (x1 - x0)}) {
      const double jac = lobe_jacobian(scale, x);
      for (const double p : {pm - g * (p1 - p0), pm + g * (p1 - p0)}) {
        const vec3 w(lobe_direction(frame, scale, x, p));
        const double v = f(w);
        note(e, w, v, jac);
        if ((w.z >= 0.0f) == up) e.value += v * jac;  // else the other grid's cell
      }
    }
    e.value *= 0.25 * (x1 - x0) * (p1 - p0);
    return e;
  }
  // Refines a rectangle whose estimate is `coarse` while its four halves
  // disagree with it by more than the tolerance or straddle an edge of the
  // hemisphere or of f's support (seen at the nodes or the corners).
  double integrate(double x0, double x1, double p0, double p1, Estimate coarse, int levels) const {
    const double xm = 0.5 * (x0 + x1), pm = 0.5 * (p0 + p1);
    const Estimate parts[4] = {estimate(x0, xm, p0, pm), estimate(xm, x1, p0, pm), estimate(x0, xm, pm, p1),
                               estimate(xm, x1, pm, p1)};
    double fine = 0.0;
    bool uniform = true;
    for (const Estimate& e : parts) {
      fine += e.value;
      uniform &= e.key >= 0 && e.key == coarse.key;
      coarse.largest = std::max(coarse.largest, e.largest);
    }
    if (levels <= 0) return fine;
    for (const double x : {x0, x1})
      for (const double p : {p0, p1}) {
        const vec3 w(lobe_direction(frame, scale, x, p));
        note(coarse, w, f(w), lobe_jacobian(scale, x));
      }
    uniform &= coarse.key >= 0;
    // An edge matters only where f is not negligible (not where it underflows in a lobe's tail).
    const bool negligible = coarse.largest * (x1 - x0) * (p1 - p0) <= tolerance;
    if ((uniform || negligible) && std::abs(fine - coarse.value) <= tolerance) return fine;
    return integrate(x0, xm, p0, pm, parts[0], levels - 1) + integrate(xm, x1, p0, pm, parts[1], levels - 1) +
           integrate(x0, xm, pm, p1, parts[2], levels - 1) + integrate(xm, x1, pm, p1, parts[3], levels - 1);
  }
};

}  // namespace

std::vector<double> integrate_lobe_bins(const LobeBins& bins, const std::function<double(const vec3&)>& f, int sub,
                                        int refine_levels, double tolerance) {
  std::vector<double> out(size_t(bins.size()), 0.0);
  for (int g = 0; g < 2; ++g) {
    const LobeBins::Grid& grid = g == 0 ? bins.upper : bins.lower;
    const DFrame frame{dvec3(grid.axis)};
    const LobeRectIntegrator integrator{frame, grid.scale, g == 0, f, tolerance};
    const double dx = 1.0 / (bins.n_x * sub), dp = 2.0 * M_PI / (bins.n_phi * sub);
    for (int i = 0; i < bins.n_x * sub; ++i)
      for (int j = 0; j < bins.n_phi * sub; ++j) {
        const double x0 = i * dx, x1 = (i + 1) * dx, p0 = j * dp, p1 = (j + 1) * dp;
        out[size_t(g * bins.n_x * bins.n_phi + (i / sub) * bins.n_phi + j / sub)] +=
            integrator.integrate(x0, x1, p0, p1, integrator.estimate(x0, x1, p0, p1), refine_levels);
      }
  }
  return out;
}

RenderSettings small_settings(int size, int spp, uint64_t seed) {
  RenderSettings s;
  s.width = s.height = size;
  s.spp = spp;
  s.seed = seed;
  s.threads = 2;
  return s;
}

RenderResult render(const std::shared_ptr<const PreparedScene>& scene, const RenderSettings& settings,
                    const CameraSpec& camera) {
  if (const auto err = validate(settings)) throw std::invalid_argument(*err);
  Renderer r(scene, settings, camera);
  for (int i = 0; i < settings.spp; ++i) r.render_pass();
  return {r.film(), r.stats()};
}

AlbedoRender render_albedo(const std::shared_ptr<const PreparedScene>& scene, const CameraSpec& camera, int size,
                           const vec3& env, int n, double relative, double absolute,
                           const std::function<vec3(const vec3& direction)>& albedo) {
  RenderSettings s = small_settings(size, quick_tests() ? 32 : 128, 3);
  s.environment = env;
  AlbedoRender out{render(scene, s, camera)};
  const Camera rays(camera, size, size);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      vec3 expected(0.0f);
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
          expected += albedo(rays.direction(float(x) + (float(i) + 0.5f) / float(n), float(y) + (float(j) + 0.5f) / float(n)));
      expected = expected / float(n * n) * env;
      const vec3 mean = out.result.film.mean(x, y), var = out.result.film.variance_of_mean(x, y);
      for (int c = 0; c < 3; ++c) {
        const double tol = 5.0 * std::sqrt(double(var[c])) + relative * expected[c] + absolute;
        const double diff = std::abs(double(mean[c]) - double(expected[c]));
        out.worst = std::max(out.worst, diff / std::max(tol, 1e-9));
        out.rejected += diff > tol;
        ++out.checked;
      }
    }
  }
  return out;
}

Scene cornell_scene(bool coplanar_light) {
  Scene s = load_obj(std::string(PATHVIEW_ASSETS_DIR) + "/cornell-box/cornell-box.obj");
  if (!coplanar_light) return s;
  // The measured data: the light at the ceiling's height, y = 548.8.
  std::vector<vec3> positions = s.positions;
  for (uint32_t t = 0; t < s.triangles.size(); ++t) {
    if (!s.material_of(t).emissive()) continue;
    for (int k = 0; k < 3; ++k) positions[s.triangles[t][k]].y = 548.8f;
  }
  Scene out = make_scene(positions, s.triangles, s.material_ids, s.materials, s.source);
  out.camera = s.camera;
  return out;
}

CameraSpec cornell_camera() {
  const Scene s = load_obj(std::string(PATHVIEW_ASSETS_DIR) + "/cornell-box/cornell-box.obj");
  if (!s.camera) throw std::runtime_error("the Cornell box has no camera sidecar");
  return *s.camera;
}

Scene transform_scene(const Scene& s, float scale, const vec3& offset) {
  std::vector<vec3> positions = s.positions;
  for (vec3& p : positions) p = scale * p + offset;
  Scene out = make_scene(positions, s.triangles, s.material_ids, s.materials, s.source);
  if (s.camera) out.camera = transform_camera(*s.camera, scale, offset);
  return out;
}

CameraSpec transform_camera(const CameraSpec& c, float scale, const vec3& offset) {
  CameraSpec t = c;
  t.eye = scale * c.eye + offset;
  t.target = scale * c.target + offset;
  return t;
}

Deviation deviation(const Film& film, const std::function<vec3(int, int)>& expected) {
  std::vector<double> diffs;
  double sum_value = 0.0, sum_expected = 0.0;
  for (int y = 0; y < film.height(); ++y) {
    for (int x = 0; x < film.width(); ++x) {
      const vec3 m = film.mean(x, y), e = expected(x, y);
      for (int c = 0; c < 3; ++c) {
        sum_value += m[c];
        sum_expected += e[c];
      }
      // One value per pixel (channels of a pixel are correlated).
      diffs.push_back((double(m.x) + m.y + m.z - e.x - e.y - e.z) / 3.0);
    }
  }
  const MeanAndError me = mean_and_error(diffs);
  const double n = 3.0 * double(diffs.size());
  return {sum_value / n, sum_expected / n, me.mean, me.std_error};
}

ZTestResult z_test_images(const Film& a, const Film& b, double family_alpha, float scale_b,
                          double max_relative_error, int bin) {
  if (a.width() != b.width() || a.height() != b.height()) throw std::invalid_argument("z_test_images: sizes differ");
  ZTestResult r;
  const int bw = a.width() / bin, bh = a.height() / bin;
  r.tests = 3 * bw * bh;
  r.level = sidak(family_alpha, r.tests);
  for (int by = 0; by < bh; ++by) {
    for (int bx = 0; bx < bw; ++bx) {
      dvec3 ma(0.0), mb(0.0), va(0.0), vb(0.0);
      for (int y = by * bin; y < (by + 1) * bin; ++y)
        for (int x = bx * bin; x < (bx + 1) * bin; ++x) {
          ma += dvec3(a.mean(x, y));
          mb += double(scale_b) * dvec3(b.mean(x, y));
          va += dvec3(a.variance_of_mean(x, y));
          vb += double(scale_b) * double(scale_b) * dvec3(b.variance_of_mean(x, y));
        }
      const double n = double(bin * bin);
      ma /= n, mb /= n, va /= n * n, vb /= n * n;
      for (int c = 0; c < 3; ++c) {
        const double var = va[c] + vb[c];
        const double d = ma[c] - mb[c];
        if (var <= 0.0) {
          // Both noiseless: they must agree to float rounding.
          if (std::abs(d) > 1e-5 * std::abs(ma[c])) ++r.rejected;
          continue;
        }
        if (std::sqrt(va[c]) > max_relative_error * std::abs(ma[c]) ||
            std::sqrt(vb[c]) > max_relative_error * std::abs(mb[c])) {
          ++r.skipped;
          continue;
        }
        const double z = d / std::sqrt(var);
        r.max_abs_z = std::max(r.max_abs_z, std::abs(z));
        if (normal_two_sided_p(z) < r.level) ++r.rejected;
      }
    }
  }
  return r;
}

MeanDifference mean_difference(const Film& a, const Film& b, float scale_b) {
  MeanDifference r;
  double var = 0.0;
  const double n = 3.0 * a.width() * a.height();
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x)
      for (int c = 0; c < 3; ++c) {
        r.difference += (a.mean(x, y)[c] - scale_b * b.mean(x, y)[c]) / n;
        r.mean_a += a.mean(x, y)[c] / n;
        var += (a.variance_of_mean(x, y)[c] + scale_b * scale_b * b.variance_of_mean(x, y)[c]) / (n * n);
      }
  r.std_error = std::sqrt(var);
  return r;
}

void expect_images_agree(const Film& a, const Film& b, int bin, double mean_resolution) {
  const ZTestResult z = z_test_images(a, b, 0.01, 1.0f, 0.1, bin);
  EXPECT_EQ(z.rejected, 0) << "of " << z.tests << " pixel channels at level " << z.level << ", max |z| "
                           << z.max_abs_z;
  EXPECT_LT(z.skipped, z.tests / 10) << "too many pixel channels too noisy to test";
  const MeanDifference m = mean_difference(a, b);
  EXPECT_LE(std::abs(m.difference), kSigma * m.std_error) << "image means differ: " << m.difference;
  EXPECT_GT(z_test_images(a, b, 0.01, 1.1f, 0.1, bin).rejected, 0) << "too noisy to see a 10% error in any pixel";
  EXPECT_LT(kSigma * m.std_error, mean_resolution * m.mean_a)
      << "the image mean cannot resolve a " << 100 * mean_resolution << "% bias";
}

void expect_dark_images_agree(const Film& a, const Film& b, double max_relative_error) {
  const ZTestResult z = z_test_images(a, b, 0.01, 1.0f, max_relative_error, 4);
  EXPECT_EQ(z.rejected, 0) << "of " << z.tests << " block channels (max |z| " << z.max_abs_z << ")";
  EXPECT_LE(z.skipped, z.tests * 2 / 3) << "too many block channels too noisy to test";
  const MeanDifference m = mean_difference(a, b);
  EXPECT_LE(std::abs(m.difference), kSigma * m.std_error) << "image means differ";
  EXPECT_GT(z_test_images(a, b, 0.01, 1.25f, max_relative_error, 4).rejected, 0) << "a 25% error would go unseen";
}

double polygon_irradiance_factor(const std::vector<dvec3>& vertices, const dvec3& p, const dvec3& n) {
  double sum = 0.0;
  for (size_t i = 0; i < vertices.size(); ++i) {
    const dvec3 a = glm::normalize(vertices[i] - p), b = glm::normalize(vertices[(i + 1) % vertices.size()] - p);
    const double angle = std::acos(std::clamp(glm::dot(a, b), -1.0, 1.0));
    sum += angle * glm::dot(n, glm::normalize(glm::cross(a, b)));
  }
  return 0.5 * std::abs(sum);
}

Scene LambertScene::build(int needles) const {
  std::vector<vec3> p;
  std::vector<uvec3> t;
  std::vector<uint32_t> mats;
  const int strips = std::max(needles, 1);
  for (int i = 0; i < strips; ++i) {
    const float x0 = -extent + 2.0f * extent * float(i) / float(strips);
    const float x1 = -extent + 2.0f * extent * float(i + 1) / float(strips);
    append_quad(p, t, mats, {x0, -extent, 0}, {x1, -extent, 0}, {x1, extent, 0}, {x0, extent, 0}, 0);  // faces +z
  }
  for (int i = 0; i < strips; ++i) {
    const float y0 = -half + 2.0f * half * float(i) / float(strips);
    const float y1 = -half + 2.0f * half * float(i + 1) / float(strips);
    append_quad(p, t, mats, {-half, y0, h}, {-half, y1, h}, {half, y1, h}, {half, y0, h}, 1);  // faces -z
  }
  Material plane, light;
  plane.kd = rho;
  light.kd = vec3(0.0f);
  light.ke = le;
  return make_scene(p, t, mats, {plane, light});
}

double LambertScene::irradiance_factor(const dvec3& p) const {
  const std::vector<dvec3> square = {{-half, -half, h}, {half, -half, h}, {half, half, h}, {-half, half, h}};
  return polygon_irradiance_factor(square, p, normal);
}

std::vector<vec3> LambertScene::expected_image(const CameraSpec& camera, int width, int height) const {
  const Camera cam(camera, width, height);
  std::vector<vec3> expected(size_t(width * height));
  constexpr int kSub = 16;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      double sum = 0.0;
      for (int j = 0; j < kSub; ++j) {
        for (int i = 0; i < kSub; ++i) {
          const vec3 d = cam.direction(float(x) + (i + 0.5f) / kSub, float(y) + (j + 0.5f) / kSub);
          const double t = -double(camera.eye.z) / double(d.z);
          const dvec3 hit = dvec3(camera.eye) + t * dvec3(d);
          if (t > 0.0 && std::abs(hit.x) < extent && std::abs(hit.y) < extent) sum += irradiance_factor(hit);
        }
      }
      expected[size_t(y * width + x)] = float(sum / (kSub * kSub) / M_PI) * rho * le;
    }
  }
  return expected;
}

FurnaceBounds furnace_bounds(const std::shared_ptr<const PreparedScene>& scene, float rho, RenderSettings settings,
                             const CameraSpec& outside, const CameraSpec& inside) {
  FurnaceBounds b;
  const vec3 env = settings.environment;
  const RenderResult r = render(scene, settings, outside);
  for (int y = 0; y < r.film.height(); ++y) {
    for (int x = 0; x < r.film.width(); ++x) {
      const vec3 v = r.film.mean(x, y);
      b.object_pixels += v != env;
      for (int c = 0; c < 3; ++c)
        if (!(v[c] >= rho * env[c] * (1.0f - 1e-5f) && v[c] <= env[c] * (1.0f + 1e-5f))) ++b.off;
    }
  }
  settings.max_bounces = -1;
  settings.rr_alpha = 0.5f;
  const RenderResult in = render(scene, settings, inside);
  for (int y = 0; y < in.film.height(); ++y)
    for (int x = 0; x < in.film.width(); ++x) b.brightest_inside = std::max(b.brightest_inside, max_component(in.film.mean(x, y)));
  b.nonfinite = uint32_t(r.stats.nonfinite + in.stats.nonfinite);
  return b;
}

}  // namespace pv::test
