#include "cli_options.h"

#include <charconv>
#include <cmath>
#include <sstream>

namespace pv {

std::optional<vec3> parse_vec3(const std::string& text) {
  vec3 v(0.0f);
  size_t start = 0;
  for (int i = 0; i < 3; ++i) {
    const size_t end = text.find(',', start);
    if ((i < 2) != (end != std::string::npos)) return std::nullopt;
    const std::string part = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
    try {
      size_t used = 0;
      v[i] = std::stof(part, &used);
      if (used != part.size()) return std::nullopt;
    } catch (...) {
      return std::nullopt;
    }
    if (!std::isfinite(v[i])) return std::nullopt;
    start = end + 1;
  }
  return v;
}

std::string format_vec3(const vec3& v) {
  std::ostringstream s;
  s.precision(9);
  s << v.x << "," << v.y << "," << v.z;
  return s.str();
}

namespace {

// An option taking "x,y,z" into an optional<vec3>.
CLI::Option* add_vec3(CLI::App& cmd, const std::string& name, std::optional<vec3>& target, const std::string& help) {
  return cmd
      .add_option_function<std::string>(
          name,
          [&target, name](const std::string& text) {
            auto v = parse_vec3(text);
            if (!v) throw CLI::ValidationError(name, "expected three finite numbers x,y,z, got '" + text + "'");
            target = *v;
          },
          help)
      ->type_name("X,Y,Z");
}

}  // namespace

// The MTL mapping (material_from_mtl; README "Materials"), for --help.
const char* const kMtlMappingHelp = R"(
Materials from MTL (first matching row; README "Materials" has the details):
  Pr / Pm present           metallic-roughness: Pm = 1 conductor (Kd), else plastic
                            (base Kd (1 - Pm), coat mix(0.04, Kd, Pm)), GGX alpha = Pr^2
  illum 4/6/7/9, or d < 1 / Tf < 1 with Ni > 1
                            glass: IOR Ni (1.5), tint Tf, roughness from Ns
  illum 3/5/8               conductor: reflectance Ks, roughness from Ns
  illum 2 or none, Ks > 0   plastic: Kd base under a Ks coat, alpha = sqrt(2 / (Ns + 2))
  otherwise                 Lambert Kd
  roughness from Ns: alpha = sqrt(2 / (Ns + 2)); Ns absent or >= 1000: perfectly smooth.
  Ke: emission (one-sided). d < 1 on other materials, map_d: alpha cut-out.
  Textures: map_Kd, map_Ks, map_d; map_Pr, map_Pm (with Pr/Pm; they alone also make a
  material metallic-roughness); norm, map_Bump, bump: tangent-space normal map (OpenGL:
  green = +v), or a height map if the image is grey; -bm scales them. vn: smooth shading.)";

void add_scene_options(CLI::App& cmd, SceneOptions& o, bool scene_required) {
  RenderSettings& s = o.settings;
  cmd.footer(kMtlMappingHelp);
  auto* scene = cmd.add_option("scene", o.scene_path, "Wavefront OBJ scene (materials from its MTL)");
  if (scene_required) scene->required();

  cmd.add_option("--width", s.width, "Image width in pixels")->capture_default_str()->check(CLI::Range(1, 16384));
  cmd.add_option("--height", s.height, "Image height in pixels")->capture_default_str()->check(CLI::Range(1, 16384));
  cmd.add_option("--spp", s.spp, "Samples (paths) per pixel")->capture_default_str()->check(CLI::PositiveNumber);

  add_vec3(cmd, "--eye", o.eye, "Camera position (default: the scene's camera file, else framed)");
  add_vec3(cmd, "--target", o.target, "Point the camera looks at");
  add_vec3(cmd, "--up", o.up, "Camera up vector");
  cmd.add_option_function<float>(
         "--fov", [&o](float f) { o.fov = f; }, "Vertical field of view in degrees")
      ->check(CLI::Range(0.001f, 179.0f))
      ->type_name("DEG");

  cmd.add_option_function<std::string>(
         "--light-sampling", [&s](const std::string& v) { s.light_sampling = *parse_light_sampling(v); },
         "How paths find light: bsdf (only by hitting emitters), nee (a light sample at every bounce), "
         "mis (both, power heuristic) [mis]")
      ->check(CLI::IsMember({"bsdf", "nee", "mis"}))
      ->type_name("bsdf|nee|mis");
  cmd.add_option_function<std::string>(
         "--nee", [&s](const std::string& v) { s.light_sampling = v == "on" ? LightSampling::nee : LightSampling::bsdf; },
         "Alias: --nee on = --light-sampling nee, --nee off = --light-sampling bsdf")
      ->check(CLI::IsMember({"on", "off"}))
      ->type_name("on|off");
  cmd.add_option("--rr", s.rr_alpha, "Russian-roulette termination probability alpha in [0,1), 0 = off")
      ->capture_default_str()
      ->check(CLI::Range(0.0f, 0.9999f));
  cmd.add_option("--rr-start", s.rr_start,
                 "Roulette is played after every bounce beyond the first K (K = 0: from the first)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--max-bounces", s.max_bounces,
                 "0 = emission only, 1 = direct light only, ...; -1 = unlimited (needs --rr >= 0.01)")
      ->capture_default_str()
      ->check(CLI::Range(-1, kMaxBounceSetting));
  cmd.add_option_function<std::string>(
         "--filter", [&s](const std::string& v) { s.filter = *parse_filter(v); }, "Pixel filter: box|tent|gaussian [box]")
      ->check(CLI::IsMember({"box", "tent", "gaussian"}))
      ->type_name("NAME");
  cmd.add_option_function<std::string>(
         "--env",
         [&s](const std::string& text) {
           auto v = parse_vec3(text);
           if (!v || v->x < 0.0f || v->y < 0.0f || v->z < 0.0f)
             throw CLI::ValidationError("--env", "expected three non-negative numbers r,g,b, got '" + text + "'");
           s.environment = *v;
         },
         "Constant environment radiance seen by rays that miss [0,0,0]")
      ->type_name("R,G,B");
  cmd.add_option("--seed", s.seed, "Random seed; the same seed gives the same image for any thread count")
      ->capture_default_str();
  cmd.add_option("--threads", s.threads, "Render threads, 0 = all hardware threads")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
}

CameraSpec resolve_camera(const SceneOptions& o, const Scene& scene) {
  const float aspect = float(o.settings.width) / float(o.settings.height);
  CameraSpec c = scene.camera ? *scene.camera : frame_bounds(scene.bounds, o.fov.value_or(40.0f), aspect);
  if (o.fov) c.fov_y_deg = *o.fov;
  if (o.eye) c.eye = *o.eye;
  if (o.target) c.target = *o.target;
  if (o.up) c.up = *o.up;
  return c;
}

std::string to_render_command(const std::string& scene_path, const RenderSettings& s, const CameraSpec& c,
                              const std::string& out) {
  std::ostringstream cmd;
  cmd.precision(9);
  cmd << "pathview render " << (scene_path.empty() ? "SCENE.obj" : scene_path) << " --out " << out  //
      << " --width " << s.width << " --height " << s.height << " --spp " << s.spp                   //
      << " --eye " << format_vec3(c.eye) << " --target " << format_vec3(c.target) << " --up " << format_vec3(c.up)
      << " --fov " << c.fov_y_deg << " --light-sampling " << to_string(s.light_sampling) << " --rr " << s.rr_alpha << " --rr-start "
      << s.rr_start << " --max-bounces " << s.max_bounces << " --filter " << to_string(s.filter);
  if (s.environment != vec3(0.0f)) cmd << " --env " << format_vec3(s.environment);
  cmd << " --seed " << s.seed;
  return cmd.str();
}

}  // namespace pv
