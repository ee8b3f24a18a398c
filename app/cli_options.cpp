#include "cli_options.h"

#include <filesystem>

#include <cmath>
#include <sstream>

namespace pv {

// The MTL mapping (material_from_mtl; docs/rendering.md), for --help.
const char* const kMtlMappingHelp = R"(
Materials from MTL (first matching row; docs/rendering.md has the details):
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

CLI::Validator range_check(const SettingRange& r) {
  return numeric_check([r](double v) { return r.contains(v); }, r.rule());
}

// A row's text checked as the script's `set` checks it (parse_setting).
CLI::Validator setting_check(const SettingSpec& spec) {
  std::string description;
  if (spec.kind == SettingKind::choice || spec.kind == SettingKind::toggle)
    description = "{" + join_names(spec.names, ",") + "}";
  else if (spec.range.bounded() && spec.kind != SettingKind::unsigned64)  // UINT says it all
    description = spec.range.rule();
  return CLI::Validator([&spec](std::string& text) { return parse_setting(spec, text).error; }, description);
}

std::string cli_type_name(const SettingSpec& spec) {
  if (!spec.type_name.empty()) return spec.type_name;
  switch (spec.kind) {
    case SettingKind::integer: return "INT";
    case SettingKind::unsigned64: return "UINT";
    case SettingKind::real: return "FLOAT";
    case SettingKind::choice:
    case SettingKind::toggle: return join_names(spec.names);
    case SettingKind::vec3: return "X,Y,Z";
    case SettingKind::text: return "TEXT";
  }
  return "TEXT";
}

std::optional<bool> auto_on_off(const std::string& name) {
  if (name == "auto") return std::nullopt;
  return name == "on";
}

// A checked value of `row` into the options: the settings' field, or where
// the rows without one keep theirs.
void apply_option(const SettingRow& row, const SettingValue& v, SceneOptions& o) {
  switch (row.id) {
    case SettingId::eye: o.eye = std::get<vec3>(v); break;
    case SettingId::target: o.target = std::get<vec3>(v); break;
    case SettingId::up: o.up = std::get<vec3>(v); break;
    case SettingId::fov: o.fov = std::get<float>(v); break;
    case SettingId::aperture: o.aperture = std::get<float>(v); break;
    case SettingId::focus_distance: o.focus_distance = std::get<float>(v); break;
    case SettingId::camera: o.camera = std::get<int>(v); break;
    case SettingId::robust_traversal: o.embree.robust = auto_on_off(std::get<std::string>(v)); break;
    case SettingId::quads: o.embree.quads = auto_on_off(std::get<std::string>(v)); break;
    case SettingId::bvh_quality: o.embree.quality = parse_enum<BvhQuality>(std::get<std::string>(v)); break;
    default:
      if (const auto error = apply_render_setting(row, v, o.settings))
        throw CLI::ValidationError("--" + row.spec.key, *error);
      break;
  }
}

bool is_number_field(const SettingField& f) {
  return !std::holds_alternative<std::monostate>(f) && !std::holds_alternative<ChoiceField>(f);
}

}  // namespace

CLI::Validator between(double lo, double hi) { return range_check(SettingRange::closed(lo, hi)); }

CLI::Validator at_least(double lo) { return range_check(SettingRange::at_least(lo)); }

void add_scene_options(CLI::App& cmd, SceneOptions& o, bool scene_required) {
  cmd.footer(kMtlMappingHelp);
  auto* scene = cmd.add_option("scene", o.scene_path, "Scene file: Wavefront OBJ (materials from its MTL), glTF 2.0 (.gltf, .glb)");
  if (scene_required) scene->required();
  for (const SettingRow& row : setting_rows()) {
    CLI::Option* option = cmd.add_option_function<std::string>(
        "--" + row.spec.key,
        [&row, &o](const std::string& text) { apply_option(row, *parse_setting(row.spec, text).value, o); },
        row.spec.help);
    option->type_name(cli_type_name(row.spec));
    if (row.spec.kind != SettingKind::text) option->check(setting_check(row.spec));
    if (is_number_field(row.field)) option->default_str(format_setting_value(get_setting(row, o.settings)));
  }
}

namespace {

// The argument scene_arguments gives for `row`, if any.
std::optional<std::string> argument(const SettingRow& row, const RenderSettings& s, const CameraSpec& c,
                                    const EmbreeOptions& embree) {
  const auto on_off = [](const std::optional<bool>& b) {
    return b ? std::optional<std::string>(*b ? "on" : "off") : std::nullopt;
  };
  const EnvironmentKind k = s.env_kind;
  const bool sky = k == EnvironmentKind::sky || k == EnvironmentKind::automatic;
  switch (row.id) {
    case SettingId::width:
    case SettingId::height:
    case SettingId::spp:
    case SettingId::nee:
    case SettingId::camera: return std::nullopt;  // the camera is given by eye, target, up and fov
    case SettingId::eye: return format_vec3(c.eye);
    case SettingId::target: return format_vec3(c.target);
    case SettingId::up: return format_vec3(c.up);
    case SettingId::fov: return format_number(c.fov_y_deg);
    // The lens only where there is one (a pinhole's command stays as it was).
    case SettingId::aperture: return c.aperture > 0.0f ? std::optional(format_number(c.aperture)) : std::nullopt;
    case SettingId::focus_distance:
      return c.aperture > 0.0f && c.focus_distance ? std::optional(format_number(*c.focus_distance)) : std::nullopt;
    case SettingId::robust_traversal: return on_off(embree.robust);
    case SettingId::quads: return on_off(embree.quads);
    case SettingId::bvh_quality:
      return embree.quality ? std::optional<std::string>(to_string(*embree.quality)) : std::nullopt;
    case SettingId::env:
      return k != default_app_settings().env_kind ? std::optional<std::string>(format_environment(s)) : std::nullopt;
    case SettingId::seed: return std::to_string(s.seed);
    // The environment's settings only where the environment uses them.
    case SettingId::env_rotate:
      if (k != EnvironmentKind::map) return std::nullopt;
      break;
    case SettingId::env_scale:
      if (!sky && k != EnvironmentKind::map) return std::nullopt;
      break;
    case SettingId::sun_elevation:
    case SettingId::sun_azimuth:
    case SettingId::turbidity:
      if (!sky) return std::nullopt;
      break;
    default: break;
  }
  const SettingValue v = get_setting(row, s);
  if (v == get_setting(row, default_app_settings())) return std::nullopt;
  return format_setting_value(v);
}

}  // namespace

std::vector<std::string> scene_arguments(const RenderSettings& s, const CameraSpec& c, const EmbreeOptions& embree) {
  std::vector<std::string> a;
  for (const SettingRow& row : setting_rows()) {
    if (auto value = argument(row, s, c, embree)) {
      a.push_back("--" + row.spec.key);
      a.push_back(std::move(*value));
    }
  }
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

std::optional<std::string> apply_render_setting(const SettingRow& row, const SettingValue& v, RenderSettings& s) {
  switch (row.id) {
    case SettingId::nee: s.light_sampling = std::get<bool>(v) ? LightSampling::nee : LightSampling::bsdf; break;
    case SettingId::env: return apply_environment(s, std::get<std::string>(v));
    default: set_setting(row, s, v); break;
  }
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
