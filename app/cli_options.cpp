#include "cli_options.h"

#include <filesystem>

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

namespace {

std::string format_limit(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

CLI::Validator numeric_check(std::function<bool(double)> ok, std::string rule) {
  return CLI::Validator(
      [ok = std::move(ok), rule](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v))
          return "expected a number, got '" + text + "'";
        return ok(v) ? std::string() : rule + ", got " + text;
      },
      rule);
}

}  // namespace

CLI::Validator between(double lo, double hi) {
  return numeric_check([lo, hi](double v) { return v >= lo && v <= hi; },
                       "must be between " + format_limit(lo) + " and " + format_limit(hi));
}

CLI::Validator at_least(double lo) {
  return numeric_check([lo](double v) { return v >= lo; }, "must be at least " + format_limit(lo));
}

void add_scene_options(CLI::App& cmd, SceneOptions& o, bool scene_required) {
  RenderSettings& s = o.settings;
  cmd.footer(kMtlMappingHelp);
  auto* scene = cmd.add_option("scene", o.scene_path, "Wavefront OBJ scene (materials from its MTL)");
  if (scene_required) scene->required();

  cmd.add_option("--width", s.width, "Image width in pixels")->capture_default_str()->check(between(1, 16384));
  cmd.add_option("--height", s.height, "Image height in pixels")->capture_default_str()->check(between(1, 16384));
  cmd.add_option("--spp", s.spp, "Samples (paths) per pixel")->capture_default_str()->check(at_least(1));

  add_vec3(cmd, "--eye", o.eye, "Camera position (default: the scene's camera file, else framed)");
  add_vec3(cmd, "--target", o.target, "Point the camera looks at");
  add_vec3(cmd, "--up", o.up, "Camera up vector");
  cmd.add_option_function<float>(
         "--fov", [&o](float f) { o.fov = f; }, "Vertical field of view in degrees")
      ->check(between(0.001f, 179.0f))
      ->type_name("DEG");

  cmd.add_option_function<std::string>(
         "--light-sampling", [&s](const std::string& v) { s.light_sampling = *parse_enum<LightSampling>(v); },
         "How paths find light: bsdf (only by hitting emitters), nee (a light sample at every bounce), "
         "mis (both, power heuristic) [mis]")
      ->check(CLI::IsMember({"bsdf", "nee", "mis"}))
      ->type_name("bsdf|nee|mis");
  cmd.add_option_function<std::string>(
         "--nee", [&s](const std::string& v) { s.light_sampling = v == "on" ? LightSampling::nee : LightSampling::bsdf; },
         "Alias: --nee on = --light-sampling nee, --nee off = --light-sampling bsdf")
      ->check(CLI::IsMember({"on", "off"}))
      ->type_name("on|off");
  cmd.add_option_function<std::string>(
         "--robust-traversal",
         [&o](const std::string& v) { o.embree.robust = v == "auto" ? std::nullopt : std::optional<bool>(v == "on"); },
         "Embree's robust (watertight) triangle test: auto = only where some triangle is a few float steps "
         "across, on = always (slower), off = never [auto]")
      ->check(CLI::IsMember({"auto", "on", "off"}))
      ->type_name("auto|on|off");
  cmd.add_option_function<std::string>(
         "--quads",
         [&o](const std::string& v) { o.embree.quads = v == "auto" ? std::nullopt : std::optional<bool>(v == "on"); },
         "Embree quads made of pairs of triangles that share an edge (a quad face's two halves): auto = when at "
         "least half the triangles pair up, on = always, off = triangles; never with cut-outs [auto]")
      ->check(CLI::IsMember({"auto", "on", "off"}))
      ->type_name("auto|on|off");
  cmd.add_option_function<std::string>(
         "--bvh-quality",
         [&o](const std::string& v) { o.embree.quality = parse_enum<BvhQuality>(v); },
         "Embree's BVH build: high traces fastest, medium builds about 4x faster and traces about 5% slower "
         "[high; the viewer: medium above 250000 triangles]")
      ->check(CLI::IsMember({"high", "medium", "low"}))
      ->type_name("high|medium|low");
  cmd.add_option("--rr", s.rr_alpha, "Russian-roulette termination probability alpha in [0,1), 0 = off")
      ->capture_default_str()
      ->check(between(0.0f, 0.9999f));
  cmd.add_option("--rr-start", s.rr_start,
                 "Roulette is played after every bounce beyond the first K (K = 0: from the first)")
      ->capture_default_str()
      ->check(at_least(0));
  cmd.add_option("--max-bounces", s.max_bounces,
                 "0 = emission only, 1 = direct light only, ...; -1 = unlimited (needs --rr >= 0.01)")
      ->capture_default_str()
      ->check(between(-1, kMaxBounceSetting));
  cmd.add_option("--min-bounces", s.min_bounces,
                 "Only paths of at least K reflections contribute (K = --max-bounces: that one term alone)")
      ->capture_default_str()
      ->check(between(0, kMaxBounceSetting));
  cmd.add_option_function<std::string>(
         "--filter", [&s](const std::string& v) { s.filter = *parse_enum<FilterType>(v); }, "Pixel filter: box|tent|gaussian [box]")
      ->check(CLI::IsMember({"box", "tent", "gaussian"}))
      ->type_name("NAME");
  cmd.add_option_function<std::string>(
         "--sampler", [&s](const std::string& v) { s.sampler = *parse_enum<SamplerKind>(v); },
         "Random numbers: independent (PCG32 per pixel and sample) or sobol (Owen-scrambled Sobol, a fixed "
         "dimension per decision) [sobol]")
      ->check(CLI::IsMember({"independent", "sobol"}))
      ->type_name("independent|sobol");
  cmd.add_option_function<std::string>(
         "--path-loop", [&s](const std::string& v) { s.path_loop = *parse_enum<PathLoop>(v); },
         "How paths are stepped: scalar (one path at a time) or batch (a tile's paths together, a bounce at a "
         "time, rays to Embree in packets); the same image [batch]")
      ->check(CLI::IsMember({"scalar", "batch"}))
      ->type_name("scalar|batch");
  cmd.add_option_function<std::string>(
         "--env",
         [&s](const std::string& text) {
           if (const auto error = apply_environment(s, text)) throw CLI::ValidationError("--env", *error);
         },
         "What rays that miss the scene see: R,G,B (constant radiance), FILE.hdr|.exr|.pfm (a latitude-longitude "
         "map, importance-sampled), sky (Preetham sun and sky), auto (the sky if the scene has no emitter, else "
         "black) [auto]")
      ->type_name("R,G,B|FILE|sky");
  cmd.add_option("--env-rotate", s.env_rotate, "Turn the environment map about the up axis (+y), degrees")
      ->capture_default_str()
      ->type_name("DEG");
  cmd.add_option("--env-scale", s.env_scale, "Multiply the environment map's or the sky's radiance")
      ->capture_default_str()
      ->check(at_least(0));
  cmd.add_option("--sun-elevation", s.sun_elevation, "Sky: the sun's angle above the horizon, degrees")
      ->capture_default_str()
      ->check(between(0.0f, 90.0f))
      ->type_name("DEG");
  cmd.add_option("--sun-azimuth", s.sun_azimuth, "Sky: the sun's direction, degrees from -z towards +x")
      ->capture_default_str()
      ->type_name("DEG");
  cmd.add_option("--turbidity", s.turbidity, "Sky: haze, 2 (clear) to 10 (hazy)")
      ->capture_default_str()
      ->check(between(2.0f, 10.0f));
  cmd.add_option("--seed", s.seed, "Random seed; the same seed gives the same image for any thread count")
      ->capture_default_str();
  cmd.add_option("--threads", s.threads, "Render threads, 0 = all hardware threads")
      ->capture_default_str()
      ->check(at_least(0));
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

namespace {

std::string format_number(double v) {
  std::ostringstream o;
  o.precision(9);
  o << v;
  return o.str();
}

}  // namespace

std::vector<std::string> scene_arguments(const RenderSettings& s, const CameraSpec& c, const EmbreeOptions& embree) {
  const RenderSettings d = default_app_settings();
  std::vector<std::string> a;
  auto add = [&a](const char* name, std::string value) {
    a.push_back(name);
    a.push_back(std::move(value));
  };
  add("--eye", format_vec3(c.eye));
  add("--target", format_vec3(c.target));
  add("--up", format_vec3(c.up));
  add("--fov", format_number(c.fov_y_deg));
  if (s.light_sampling != d.light_sampling) add("--light-sampling", to_string(s.light_sampling));
  if (s.rr_alpha != d.rr_alpha) add("--rr", format_number(s.rr_alpha));
  if (s.rr_start != d.rr_start) add("--rr-start", std::to_string(s.rr_start));
  if (s.max_bounces != d.max_bounces) add("--max-bounces", std::to_string(s.max_bounces));
  if (s.min_bounces != d.min_bounces) add("--min-bounces", std::to_string(s.min_bounces));
  if (s.filter != d.filter) add("--filter", to_string(s.filter));
  if (s.sampler != d.sampler) add("--sampler", to_string(s.sampler));
  if (s.path_loop != d.path_loop) add("--path-loop", to_string(s.path_loop));
  const EnvironmentKind k = s.env_kind;
  if (k != d.env_kind) add("--env", format_environment(s));
  if (k == EnvironmentKind::map && s.env_rotate != d.env_rotate) add("--env-rotate", format_number(s.env_rotate));
  const bool sky = k == EnvironmentKind::sky || k == EnvironmentKind::automatic;
  if ((sky || k == EnvironmentKind::map) && s.env_scale != d.env_scale) add("--env-scale", format_number(s.env_scale));
  if (sky && s.sun_elevation != d.sun_elevation) add("--sun-elevation", format_number(s.sun_elevation));
  if (sky && s.sun_azimuth != d.sun_azimuth) add("--sun-azimuth", format_number(s.sun_azimuth));
  if (sky && s.turbidity != d.turbidity) add("--turbidity", format_number(s.turbidity));
  if (embree.robust) add("--robust-traversal", *embree.robust ? "on" : "off");
  if (embree.quality) add("--bvh-quality", to_string(*embree.quality));
  if (embree.quads) add("--quads", *embree.quads ? "on" : "off");
  if (s.threads != d.threads) add("--threads", std::to_string(s.threads));
  add("--seed", std::to_string(s.seed));
  return a;
}

std::string to_render_command(const std::string& scene_path, const RenderSettings& s, const CameraSpec& c,
                              const std::string& out, const EmbreeOptions& embree) {
  std::ostringstream cmd;
  cmd << "pathview render " << (scene_path.empty() ? "SCENE.obj" : scene_path) << " --out " << out  //
      << " --width " << s.width << " --height " << s.height << " --spp " << s.spp;
  for (const std::string& arg : scene_arguments(s, c, embree)) cmd << " " << arg;
  return cmd.str();
}

std::optional<std::string> apply_environment(RenderSettings& s, const std::string& value) {
  if (value == "sky") {
    s.env_kind = EnvironmentKind::sky;
    return std::nullopt;
  }
  if (value == "auto") {
    s.env_kind = EnvironmentKind::automatic;
    s.environment = vec3(0.0f);
    return std::nullopt;
  }
  if (const auto v = parse_vec3(value)) {
    if (v->x < 0.0f || v->y < 0.0f || v->z < 0.0f || !is_finite(*v))
      return "expected three non-negative numbers r,g,b, got '" + value + "'";
    s.env_kind = EnvironmentKind::constant;
    s.environment = *v;
    return std::nullopt;
  }
  std::string ext = std::filesystem::path(value).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".hdr" && ext != ".exr" && ext != ".pfm")
    return "expected r,g,b, sky, auto or a .hdr/.exr/.pfm map file, got '" + value + "'";
  s.env_kind = EnvironmentKind::map;
  s.env_map = value;
  return std::nullopt;
}

std::string format_environment(const RenderSettings& s) {
  switch (s.env_kind) {
    case EnvironmentKind::constant: return format_vec3(s.environment);
    case EnvironmentKind::map: return s.env_map;
    case EnvironmentKind::sky: return "sky";
    case EnvironmentKind::automatic: return "auto";
  }
  return "auto";
}

}  // namespace pv
