#include "lights/environment.h"

#include "film/image_io.h"
#include "scene/texture.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>

namespace pv {

namespace fs = std::filesystem;

namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

EnvironmentImage read_environment_image(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw EnvironmentError("env map '" + path + "': no such file");
  if (fs::is_directory(path, ec)) throw EnvironmentError("env map '" + path + "': is a folder, not an image");
  EnvironmentImage env;
  env.path = path;
  const std::string ext = lower_extension(path);
  if (ext == ".exr" || ext == ".pfm") {
    try {
      Image img = ext == ".exr" ? read_exr(path) : read_pfm(path);
      env.width = img.width;
      env.height = img.height;
      env.texels = std::move(img.pixels);
    } catch (const ImageError& e) {
      throw EnvironmentError(std::string("env map: ") + e.what());
    }
  } else if (ext == ".hdr") {
    std::string error;
    const auto t = load_texture(path, TextureEncoding::float32, error);
    if (!t) throw EnvironmentError("env map '" + path + "': " + error);
    env.width = t->width;
    env.height = t->height;
    env.texels.resize(t->floats.size());
    for (size_t i = 0; i < t->floats.size(); ++i) env.texels[i] = vec3(t->floats[i]);
  } else {
    throw EnvironmentError("env map '" + path + "': unknown format '" + ext +
                           "' (a latitude-longitude .hdr, .exr or .pfm is needed)");
  }
  if (env.width < 1 || env.height < 1 || env.texels.size() != size_t(env.width) * size_t(env.height))
    throw EnvironmentError("env map '" + path + "': empty image");
  if (uint64_t(env.width) * uint64_t(env.height) > kMaxTexturePixels)
    throw EnvironmentError("env map '" + path + "': larger than " + std::to_string(kMaxTexturePixels) + " pixels");
  for (vec3& t : env.texels) {
    for (int c = 0; c < 3; ++c) {
      if (!(t[c] >= 0.0f) || !std::isfinite(t[c])) {
        t[c] = 0.0f;
        ++env.replaced;
      }
    }
  }
  return env;
}

// Perez et al. (1993): F(theta, gamma) = (1 + A e^(B / cos theta)) (1 + C e^(D gamma) + E cos^2 gamma),
// per channel of (Y, x, y).
vec3 perez_f(const vec3 (&k)[5], float cos_theta, float gamma, float cos_gamma) {
  const float inv_cos = 1.0f / std::max(cos_theta, 1e-3f);
  vec3 f;
  for (int c = 0; c < 3; ++c)
    f[c] = (1.0f + k[0][c] * std::exp(k[1][c] * inv_cos)) *
           (1.0f + k[2][c] * std::exp(k[3][c] * gamma) + k[4][c] * cos_gamma * cos_gamma);
  return f;
}

vec3 xyY_to_linear_srgb(float x, float y, float Y) {
  if (!(y > 0.0f)) return vec3(0.0f);
  const float X = x / y * Y, Z = (1.0f - x - y) / y * Y;
  const vec3 rgb(3.2406f * X - 1.5372f * Y - 0.4986f * Z, -0.9689f * X + 1.8758f * Y + 0.0415f * Z,
                 0.0557f * X - 0.2040f * Y + 1.0570f * Z);
  return glm::max(rgb, vec3(0.0f));
}

// Angle between two unit vectors, accurate for small angles (the sun's neighbourhood).
float angle_between(const vec3& a, const vec3& b) {
  const vec3 e = a - b;
  return 2.0f * std::asin(std::min(1.0f, 0.5f * glm::length(e)));
}

// Transmittance of the clear atmosphere along the sun's path at zenith
// angle theta_z, per RGB channel.
vec3 sun_transmittance(float theta_z, float turbidity) {
  const double zenith_deg = double(theta_z) * 180.0 / kPi;
  // Kasten and Young (1989) relative optical air mass.
  const double air_mass = 1.0 / (std::cos(double(theta_z)) + 0.50572 * std::pow(96.07995 - zenith_deg, -1.6364));
  const double beta = 0.04608 * double(turbidity) - 0.04586;  // Angstrom turbidity (Preetham 1999, A.2)
  const double wavelengths_um[3] = {0.65, 0.55, 0.45};
  vec3 t;
  for (int c = 0; c < 3; ++c) {
    const double l = wavelengths_um[c];
    const double tau = 0.008735 * std::pow(l, -4.08) + beta * std::pow(l, -1.3);  // Rayleigh + aerosol
    t[c] = float(std::exp(-air_mass * tau));
  }
  return t;
}

constexpr double kExtraterrestrialIlluminanceLux = 128000.0;

}  // namespace

std::shared_ptr<const EnvironmentImage> load_environment_image(const std::string& path) {
  static std::mutex mutex;
  struct Entry {
    fs::file_time_type mtime;
    std::shared_ptr<const EnvironmentImage> image;
  };
  static std::map<std::string, Entry> cache;
  std::error_code ec;
  const auto mtime = fs::last_write_time(path, ec);
  std::lock_guard lock(mutex);
  const auto it = cache.find(path);
  if (!ec && it != cache.end() && it->second.mtime == mtime) return it->second.image;
  auto image = std::make_shared<const EnvironmentImage>(read_environment_image(path));
  if (!ec) cache[path] = Entry{mtime, image};
  return image;
}

vec3 direction_from_equirect(vec2 uv) {
  const float phi = 2.0f * kPi * uv.x, theta = kPi * uv.y;
  const float sin_theta = std::sin(theta);
  return {-std::sin(phi) * sin_theta, std::cos(theta), std::cos(phi) * sin_theta};
}

vec2 equirect_from_direction(const vec3& d) {
  float u = std::atan2(-d.x, d.z) * (0.5f * kInvPi);
  if (u < 0.0f) u += 1.0f;
  // atan2 of (sin, cos) rather than acos: accurate near the poles too.
  const float v = std::atan2(std::sqrt(d.x * d.x + d.z * d.z), d.y) * kInvPi;
  return {std::min(u, 0x1.fffffep-1f), std::min(v, 0x1.fffffep-1f)};
}

vec3 sun_direction(float sun_elevation_deg, float sun_azimuth_deg) {
  const float el = glm::radians(sun_elevation_deg), az = glm::radians(std::fmod(sun_azimuth_deg, 360.0f));
  return glm::normalize(vec3(std::sin(az) * std::cos(el), std::sin(el), -std::cos(az) * std::cos(el)));
}

vec3 SkyModel::sky(const vec3& d) const {
  if (d.y <= 0.0f) return ground;
  const float gamma = angle_between(d, sun_dir);
  const vec3 f = perez_f(perez, d.y, gamma, glm::dot(d, sun_dir));
  const vec3 Yxy = zenith_over_f0 * f;
  return xyY_to_linear_srgb(Yxy.y, Yxy.z, Yxy.x);
}

SkyModel make_sky(float sun_elevation_deg, float sun_azimuth_deg, float turbidity) {
  SkyModel m;
  const float t = std::clamp(turbidity, 2.0f, 10.0f);
  m.turbidity = t;
  m.sun_dir = sun_direction(sun_elevation_deg, sun_azimuth_deg);
  // Preetham et al. (1999), appendix A.2: the coefficients for Y, x and y.
  m.perez[0] = vec3(0.1787f * t - 1.4630f, -0.0193f * t - 0.2592f, -0.0167f * t - 0.2608f);
  m.perez[1] = vec3(-0.3554f * t + 0.4275f, -0.0665f * t + 0.0008f, -0.0950f * t + 0.0092f);
  m.perez[2] = vec3(-0.0227f * t + 5.3251f, -0.0004f * t + 0.2125f, -0.0079f * t + 0.2102f);
  m.perez[3] = vec3(0.1206f * t - 2.5771f, -0.0641f * t - 0.8989f, -0.0441f * t - 1.6537f);
  m.perez[4] = vec3(-0.0670f * t + 0.3703f, -0.0033f * t + 0.0452f, -0.0109f * t + 0.0529f);
  const float theta_s = 0.5f * kPi - glm::radians(std::clamp(sun_elevation_deg, 0.0f, 90.0f));
  const float chi = (4.0f / 9.0f - t / 120.0f) * (kPi - 2.0f * theta_s);
  const float zenith_Y_kcd = std::max((4.0453f * t - 4.9710f) * std::tan(chi) - 0.2155f * t + 2.4192f, 0.0f);
  const float s1 = theta_s, s2 = s1 * s1, s3 = s2 * s1, t2 = t * t;
  const float zenith_x = t2 * (0.00166f * s3 - 0.00375f * s2 + 0.00209f * s1) +
                         t * (-0.02903f * s3 + 0.06377f * s2 - 0.03202f * s1 + 0.00394f) +
                         (0.11693f * s3 - 0.21196f * s2 + 0.06052f * s1 + 0.25886f);
  const float zenith_y = t2 * (0.00275f * s3 - 0.00610f * s2 + 0.00317f * s1) +
                         t * (-0.04214f * s3 + 0.08970f * s2 - 0.04153f * s1 + 0.00516f) +
                         (0.15346f * s3 - 0.26756f * s2 + 0.06670f * s1 + 0.26688f);
  const vec3 f0 = perez_f(m.perez, 1.0f, theta_s, std::cos(theta_s));
  m.zenith_over_f0 = vec3(zenith_Y_kcd * 1000.0f / kSkyUnitCdM2, zenith_x, zenith_y) / f0;

  // The sun: the extraterrestrial luminance spread over the disc, attenuated.
  const double disc = 2.0 * kPi * 2.0 * std::pow(std::sin(0.5 * double(kSunAngularRadius)), 2.0);
  const float sun_luminance = float(kExtraterrestrialIlluminanceLux / disc / double(kSkyUnitCdM2));
  m.sun_radiance = sun_luminance * sun_transmittance(theta_s, t);

  // The ground: Lambertian, lit by the sun and the sky above the horizon
  // (midpoint quadrature of the sky's irradiance).
  dvec3 e(0.0);
  constexpr int kTheta = 64, kPhi = 128;
  for (int i = 0; i < kTheta; ++i) {
    const double theta = (i + 0.5) * (0.5 * kPi / kTheta);
    for (int j = 0; j < kPhi; ++j) {
      const double phi = (j + 0.5) * (2.0 * kPi / kPhi);
      const vec3 d(float(std::sin(theta) * std::cos(phi)), float(std::cos(theta)), float(std::sin(theta) * std::sin(phi)));
      e += dvec3(m.sky(d)) * (std::cos(theta) * std::sin(theta) * (0.5 * kPi / kTheta) * (2.0 * kPi / kPhi));
    }
  }
  e += dvec3(m.sun_radiance) * (disc * std::max(0.0, double(m.sun_dir.y)));
  m.ground = vec3(e * (double(kGroundAlbedo) / kPi));
  return m;
}

Cone make_cone(const vec3& axis, float half_angle) {
  const double s = std::sin(0.5 * double(half_angle));
  return Cone{axis, Frame::from_normal(axis), float(2.0 * s * s)};
}

vec3 sample_cone(const Cone& c, vec2 u) {
  // 1 - cos theta uniform in [0, one_minus_cos]; sin theta from it without cancellation.
  const float h = u.x * c.one_minus_cos;
  const float cos_theta = 1.0f - h;
  const float sin_theta = std::sqrt(std::max(0.0f, h * (2.0f - h)));
  const float phi = 2.0f * kPi * u.y;
  return glm::normalize(c.frame.to_world(vec3(std::cos(phi) * sin_theta, std::sin(phi) * sin_theta, cos_theta)));
}

EnvironmentLight::EnvironmentLight(std::shared_ptr<const EnvironmentImage> image, float rotate_deg, float scale)
    : image_(std::move(image)), scale_(scale) {
  const float r = glm::radians(std::fmod(rotate_deg, 360.0f));
  cos_r_ = std::cos(r);
  sin_r_ = std::sin(r);
  const int w = image_->width, h = image_->height;
  // Each texel's weight is the mean of the bilinear radiance over its
  // footprint: (1/8, 3/4, 1/8) across its neighbours in u (wrapping) and v
  // (clamped). It is positive wherever the looked-up radiance is, so the
  // density never misses light the map shows.
  std::vector<float> lum(size_t(w) * size_t(h));
  for (size_t i = 0; i < lum.size(); ++i) lum[i] = luminance(image_->texels[i]);
  const float k[3] = {0.125f, 0.75f, 0.125f};
  std::vector<float> filtered(lum.size(), 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float sum = 0.0f;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int yy = std::clamp(y + dy, 0, h - 1), xx = (x + dx + w) % w;
          sum += k[dy + 1] * k[dx + 1] * lum[size_t(yy) * size_t(w) + size_t(xx)];
        }
      filtered[size_t(y) * size_t(w) + size_t(x)] = sum;
    }
  // The density's grid: the map's, or coarser for very large maps (each
  // cell the mean of the texels it overlaps, so it stays positive where
  // they are).
  constexpr int kMaxCellsU = 2048, kMaxCellsV = 1024;
  const int nu = std::min(w, kMaxCellsU), nv = std::min(h, kMaxCellsV);
  std::vector<float> weights(size_t(nu) * size_t(nv));
  for (int j = 0; j < nv; ++j) {
    const int y0 = int(int64_t(j) * h / nv), y1 = std::max(y0 + 1, int((int64_t(j + 1) * h + nv - 1) / nv));
    const float sin_theta = std::sin(kPi * (float(j) + 0.5f) / float(nv));
    for (int i = 0; i < nu; ++i) {
      const int x0 = int(int64_t(i) * w / nu), x1 = std::max(x0 + 1, int((int64_t(i + 1) * w + nu - 1) / nu));
      double sum = 0.0;
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) sum += filtered[size_t(y) * size_t(w) + size_t(x)];
      weights[size_t(j) * size_t(nu) + size_t(i)] = float(sum / double((y1 - y0) * (x1 - x0))) * sin_theta;
    }
  }
  distribution_ = PiecewiseConstant2D(weights, nu, nv);
  double integral = 0.0;  // of luminance over the sphere, from the texels
  for (int y = 0; y < h; ++y) {
    const double sin_theta = std::sin(kPi * (y + 0.5) / h);
    for (int x = 0; x < w; ++x) integral += double(lum[size_t(y) * size_t(w) + size_t(x)]) * sin_theta;
  }
  luminance_integral_ = integral * (2.0 * kPi / w) * (kPi / h) * double(scale_);
}

EnvironmentLight::EnvironmentLight(const SkyModel& sky, float scale, float sun_angular_radius)
    : sky_(sky), scale_(scale) {
  sun_ = make_cone(sky.sun_dir, sun_angular_radius);
  // The sky without the sun, tabulated for its density; eval stays analytic.
  constexpr int nu = 256, nv = 128;
  std::vector<float> weights(size_t(nu) * size_t(nv));
  double sky_integral = 0.0;
  for (int j = 0; j < nv; ++j) {
    const float v = (float(j) + 0.5f) / float(nv);
    const float sin_theta = std::sin(kPi * v);
    for (int i = 0; i < nu; ++i) {
      const vec3 d = direction_from_equirect(vec2((float(i) + 0.5f) / float(nu), v));
      const float w = luminance(sky.sky(d)) * sin_theta;
      weights[size_t(j) * size_t(nu) + size_t(i)] = w;
      sky_integral += double(w);
    }
  }
  sky_integral *= (2.0 * kPi / nu) * (kPi / nv);
  distribution_ = PiecewiseConstant2D(weights, nu, nv);
  const double sun_power = double(luminance(sky.sun_radiance)) * (1.0 / double(sun_->pdf()));
  p_sun_ = sun_power > 0.0 ? float(sun_power / (sun_power + sky_integral)) : 0.0f;
  luminance_integral_ = (sky_integral + sun_power) * double(scale_);
}

vec3 EnvironmentLight::map_radiance(vec2 uv) const {
  const int w = image_->width, h = image_->height;
  const float x = uv.x * float(w) - 0.5f, y = uv.y * float(h) - 0.5f;
  const float fx0 = std::floor(x), fy0 = std::floor(y);
  const float tx = x - fx0, ty = y - fy0;
  const int x0 = ((int(fx0) % w) + w) % w, x1 = (x0 + 1) % w;
  const int y0 = std::clamp(int(fy0), 0, h - 1), y1 = std::clamp(int(fy0) + 1, 0, h - 1);
  const auto at = [&](int xx, int yy) { return image_->texels[size_t(yy) * size_t(w) + size_t(xx)]; };
  return (1.0f - ty) * ((1.0f - tx) * at(x0, y0) + tx * at(x1, y0)) + ty * ((1.0f - tx) * at(x0, y1) + tx * at(x1, y1));
}

float EnvironmentLight::pdf_map(vec2 uv, float sin_theta) const {
  if (!(sin_theta > 0.0f)) return 0.0f;
  return distribution_.pdf(uv) / (2.0f * kPi * kPi * sin_theta);
}

float EnvironmentLight::pdf_unrotated(const vec3& dm, vec2 uv) const {
  float p = (1.0f - p_sun_) * pdf_map(uv, std::sqrt(dm.x * dm.x + dm.z * dm.z));
  if (sun_ && sun_->contains(dm)) p += p_sun_ * sun_->pdf();
  return p;
}

vec3 EnvironmentLight::eval_unrotated(const vec3& dm, vec2 uv) const {
  if (sky_) {
    vec3 l = sky_->sky(dm);
    if (sun_->contains(dm)) l += sky_->sun_radiance;
    return l * scale_;
  }
  return map_radiance(uv) * scale_;
}

vec3 EnvironmentLight::eval(const vec3& d) const {
  const vec3 dm = to_map(d);
  return eval_unrotated(dm, sky_ ? vec2(0.0f) : equirect_from_direction(dm));
}

float EnvironmentLight::pdf(const vec3& d) const {
  const vec3 dm = to_map(d);
  return pdf_unrotated(dm, equirect_from_direction(dm));
}

std::optional<EnvironmentSample> EnvironmentLight::sample(float u_choice, vec2 u) const {
  vec3 dm;
  vec2 uv;  // the map coordinates of dm
  if (sun_ && u_choice < p_sun_) {
    dm = sample_cone(*sun_, u);
    uv = equirect_from_direction(dm);
  } else {
    const auto s = distribution_.sample(u);
    if (!(s.pdf > 0.0f) || !(std::sin(kPi * s.uv.y) > 0.0f)) return std::nullopt;
    dm = direction_from_equirect(s.uv);
    uv = s.uv;
  }
  // The density of the direction under both strategies (one-sample MIS with
  // the balance heuristic between the sun's cone and the sky's table), and
  // its radiance, from the map coordinates already at hand.
  const float p = pdf_unrotated(dm, uv);
  const vec3 l = eval_unrotated(dm, uv);
  if (!(p > 0.0f) || !std::isfinite(p) || !is_finite(l)) return std::nullopt;
  return make_optional_aggregate<EnvironmentSample>(from_map(dm), l, p);
}

EnvironmentKind resolve_environment(const RenderSettings& s, bool scene_has_emitters) {
  if (s.env_kind != EnvironmentKind::automatic) return s.env_kind;
  return scene_has_emitters || s.environment != vec3(0.0f) ? EnvironmentKind::constant : EnvironmentKind::sky;
}

std::optional<std::string> automatic_environment_notice(const RenderSettings& s, bool scene_has_emitters) {
  if (s.env_kind != EnvironmentKind::automatic || resolve_environment(s, scene_has_emitters) != EnvironmentKind::sky)
    return std::nullopt;
  return "the scene has no emitter and no --env was given: it is lit by the built-in sun and sky (--env sky; "
         "--env 0,0,0 for black)";
}

std::shared_ptr<const EnvironmentLight> make_environment_light(const RenderSettings& s, bool scene_has_emitters) {
  switch (resolve_environment(s, scene_has_emitters)) {
    case EnvironmentKind::map:
      if (s.env_scale == 0.0f) return nullptr;
      return std::make_shared<const EnvironmentLight>(load_environment_image(s.env_map), s.env_rotate, s.env_scale);
    case EnvironmentKind::sky: {
      if (s.env_scale == 0.0f) return nullptr;
      // The sun's azimuth turns the sky (env-rotate is for maps).
      return std::make_shared<const EnvironmentLight>(make_sky(s.sun_elevation, s.sun_azimuth, s.turbidity), s.env_scale);
    }
    case EnvironmentKind::constant:
    case EnvironmentKind::automatic: return nullptr;
  }
  return nullptr;
}

}  // namespace pv
