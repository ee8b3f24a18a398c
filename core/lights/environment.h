// Light from infinitely far away: a latitude-longitude HDR map or an analytic
// sun and sky. Either one is a light like the emissive triangles: rays that
// escape see it, light samples choose it in proportion to its power, and MIS
// weighs the two ways of finding it. (A constant --env r,g,b is not a light:
// for a constant radiance the BSDF's own density is the better strategy
// everywhere, so it is only ever found by BSDF sampling; pbrt-v4 does the
// same with MIS.)
//
// Directions: +y is up (the OBJ convention). A map's centre column looks
// along -z, its right quarter along +x (seen from inside, so the map is not
// mirrored); the top row is straight up. The sun's azimuth is measured the
// same way: 0 = towards -z, 90 = towards +x.
#pragma once

#include "base/math.h"
#include "sampling/sampling.h"
#include "render/settings.h"

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace pv {

class EnvironmentError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A latitude-longitude radiance map, row 0 at the top (straight up), as read.
struct EnvironmentImage {
  int width = 0, height = 0;
  std::vector<vec3> texels;  // linear RGB, finite and non-negative
  std::string path;
  size_t replaced = 0;       // texels that were NaN, infinite or negative, set to 0
};

// Reads .hdr (Radiance RGBE), .exr or .pfm; throws EnvironmentError naming
// the file and the reason. Images are cached by path (and modification time),
// so re-opening the same map in the viewer costs nothing.
std::shared_ptr<const EnvironmentImage> load_environment_image(const std::string& path);

// Map coordinates <-> directions (unrotated), as described above.
vec3 direction_from_equirect(vec2 uv);
vec2 equirect_from_direction(const vec3& d);

// Preetham, Shirley and Smits (1999), "A Practical Analytic Model for
// Daylight": the Perez sky luminance distribution with turbidity-linear
// coefficients and their zenith luminance and chromaticity, converted from
// CIE xyY to linear sRGB. Below the horizon: a diffuse ground of albedo
// kGroundAlbedo lit by the same sun and sky. The sun is a disc of the real
// sun's angular radius whose radiance is the extraterrestrial sun's,
// attenuated along the air mass (Kasten and Young 1989) by Rayleigh and
// aerosol (Angstrom, with Preetham's turbidity relation) optical depths at
// one wavelength per RGB channel; ozone and water vapour are left out.
// Radiance unit: kSkyUnitCdM2 cd/m^2, so that a white diffuse floor under
// the default sun (45 degrees up, turbidity 3) shows about 1.
inline constexpr float kSunAngularRadius = 0.004654f;  // radians (0.2667 degrees)
inline constexpr float kGroundAlbedo = 0.3f;
inline constexpr float kSkyUnitCdM2 = 25000.0f;

struct SkyModel {
  vec3 sun_dir{0.0f, 1.0f, 0.0f};
  float turbidity = 3.0f;
  // Perez coefficients A..E for (Y, x, y), and the zenith value over F(0, theta_s).
  vec3 perez[5];
  vec3 zenith_over_f0;  // (Y_z / F_Y(0, theta_s), x_z / F_x(0, theta_s), y_z / F_y(0, theta_s))
  vec3 sun_radiance{0.0f};
  vec3 ground{0.0f};    // radiance of the ground below the horizon

  // Sky radiance (without the sun's disc) arriving from unit direction d.
  vec3 sky(const vec3& d) const;
};
SkyModel make_sky(float sun_elevation_deg, float sun_azimuth_deg, float turbidity);
vec3 sun_direction(float sun_elevation_deg, float sun_azimuth_deg);

// A small cone of directions about a unit axis, sampled uniformly: the sun.
// The cone is kept as its chord length squared, |d - axis|^2 = 2 (1 - cos),
// which stays exact for a cone this narrow where 1 - cos theta in float
// would lose most of its digits.
struct Cone {
  vec3 axis;
  Frame frame;
  float one_minus_cos;  // 1 - cos(half angle), computed in double
  bool contains(const vec3& d) const {
    const vec3 e = d - axis;
    return glm::dot(e, e) < 2.0f * one_minus_cos;
  }
  float pdf() const { return 1.0f / (2.0f * kPi * one_minus_cos); }
};
Cone make_cone(const vec3& axis, float half_angle);
vec3 sample_cone(const Cone& c, vec2 u);

struct EnvironmentSample {
  vec3 wi;        // unit direction towards the environment
  vec3 radiance;  // arriving along -wi
  float pdf;      // solid-angle density of wi (within the environment light)
};

// The environment as a light: radiance, sampling and density in one object,
// built once per render from the settings.
class EnvironmentLight {
 public:
  // A map (times scale, rotated by rotate_deg about +y).
  EnvironmentLight(std::shared_ptr<const EnvironmentImage> image, float rotate_deg, float scale);
  // The sun and sky (times scale); the sun's disc may be made larger (tests).
  EnvironmentLight(const SkyModel& sky, float scale, float sun_angular_radius = kSunAngularRadius);

  vec3 eval(const vec3& d) const;  // radiance arriving from unit direction d
  std::optional<EnvironmentSample> sample(float u_choice, vec2 u) const;
  float pdf(const vec3& d) const;  // of sample(), for MIS

  // Integral of luminance over the sphere of directions, for light selection
  // by power (with the scene's bounding radius: r^2 times this, in the units
  // of light_power_weight).
  double luminance_integral() const { return luminance_integral_; }
  bool is_sky() const { return sky_.has_value(); }
  const std::optional<SkyModel>& sky() const { return sky_; }
  const EnvironmentImage* image() const { return image_.get(); }

 private:
  vec3 to_map(const vec3& d) const { return {cos_r_ * d.x - sin_r_ * d.z, d.y, sin_r_ * d.x + cos_r_ * d.z}; }
  vec3 from_map(const vec3& d) const { return {cos_r_ * d.x + sin_r_ * d.z, d.y, -sin_r_ * d.x + cos_r_ * d.z}; }
  vec3 map_radiance(vec2 uv) const;  // bilinear, u wraps, v clamps
  // The density of the map's table at map coordinates uv (of a direction
  // whose sin theta is given), and pdf and eval of an unrotated direction dm
  // whose map coordinates uv are known.
  float pdf_map(vec2 uv, float sin_theta) const;
  float pdf_unrotated(const vec3& dm, vec2 uv) const;
  vec3 eval_unrotated(const vec3& dm, vec2 uv) const;

  std::shared_ptr<const EnvironmentImage> image_;
  std::optional<SkyModel> sky_;
  std::optional<Cone> sun_;
  float scale_ = 1.0f;
  float cos_r_ = 1.0f, sin_r_ = 0.0f;
  PiecewiseConstant2D distribution_;  // over the map's (u, v), weighted by sin theta
  float p_sun_ = 0.0f;                // chance that sample() draws the sun's cone
  double luminance_integral_ = 0.0;
};

// What the environment of a render is, once "automatic" is decided: the sky
// when the scene has no emitter, else the constant colour.
EnvironmentKind resolve_environment(const RenderSettings& s, bool scene_has_emitters);

// The one notice when "automatic" picks the sky, else nothing.
std::optional<std::string> automatic_environment_notice(const RenderSettings& s, bool scene_has_emitters);

// The environment light of a render: null for a constant (or black)
// environment. Throws EnvironmentError when the map cannot be read.
std::shared_ptr<const EnvironmentLight> make_environment_light(const RenderSettings& s, bool scene_has_emitters);

}  // namespace pv
