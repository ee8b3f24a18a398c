#include "render/setting_table.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace pv {

bool SettingRange::contains(double v) const {
  if (std::isnan(v)) return false;
  const bool above_min = min_open ? v > min : v >= min;
  const bool below_max = max_open ? v < max : v <= max;
  return above_min && below_max;
}

bool SettingRange::bounded() const { return std::isfinite(min) || std::isfinite(max); }

std::string SettingRange::rule() const {
  const bool lo = std::isfinite(min), hi = std::isfinite(max);
  if (!lo && !hi) return "must be a finite number";
  if (!hi) return (min_open ? "must be greater than " : "must be at least ") + format_number(min);
  if (!lo) return (max_open ? "must be less than " : "must be at most ") + format_number(max);
  if (!min_open && !max_open) return "must be between " + format_number(min) + " and " + format_number(max);
  return std::string("must be in ") + (min_open ? "(" : "[") + format_number(min) + ", " + format_number(max) +
         (max_open ? ")" : "]");
}

std::string format_number(double v) {
  std::ostringstream o;
  o.precision(9);
  o << v;
  return o.str();
}

namespace {

// The whole text as a finite number.
std::optional<double> parse_real(std::string_view text) {
  const std::string s(text);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

// The whole text as a decimal integer of type T.
template <class T>
std::optional<T> parse_whole(std::string_view text) {
  T v{};
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}

std::optional<vec3> parse_xyz(std::string_view text) {
  vec3 v(0.0f);
  size_t start = 0;
  for (int i = 0; i < 3; ++i) {
    const size_t end = text.find(',', start);
    if ((i < 2) != (end != std::string_view::npos)) return std::nullopt;
    const size_t length = end == std::string_view::npos ? std::string_view::npos : end - start;
    const auto part = parse_real(text.substr(start, length));
    if (!part || !std::isfinite(float(*part))) return std::nullopt;
    v[i] = float(*part);
    start = end + 1;
  }
  return v;
}

}  // namespace

std::optional<vec3> parse_vec3(std::string_view text) { return parse_xyz(text); }

std::string format_vec3(const vec3& v) {
  std::ostringstream s;
  s.precision(9);
  s << v.x << "," << v.y << "," << v.z;
  return s.str();
}

bool in_range(const SettingSpec& spec, double v) {
  if (spec.kind == SettingKind::real) {
    const float f = float(v);
    return std::isfinite(f) && spec.range.contains(double(f));
  }
  return spec.range.contains(v);
}

ParsedSetting parse_setting(const SettingSpec& spec, std::string_view text) {
  const std::string t(text);
  auto fail = [](std::string why) { return ParsedSetting{std::nullopt, std::move(why)}; };
  auto expected = [&](const std::string& what) { return fail("expected " + what + ", got '" + t + "'"); };
  auto ok = [](SettingValue v) { return ParsedSetting{std::move(v), {}}; };
  switch (spec.kind) {
    case SettingKind::integer:
    case SettingKind::unsigned64:
    case SettingKind::real: {
      const auto number = parse_real(text);
      if (!number) return expected("a number");
      if (!in_range(spec, *number)) return fail(spec.range.rule() + ", got " + t);
      if (spec.kind == SettingKind::real) return ok(float(*number));
      if (spec.kind == SettingKind::integer) {
        if (const auto v = parse_whole<int>(text)) return ok(*v);
        if (!parse_whole<long long>(text)) return expected("an integer");
        return fail(*number > 0 ? "must be at most " + std::to_string(std::numeric_limits<int>::max()) + ", got " + t
                                : "must be at least " + std::to_string(std::numeric_limits<int>::min()) + ", got " + t);
      }
      if (const auto v = parse_whole<uint64_t>(text)) return ok(*v);
      if (t.find_first_not_of("0123456789") != std::string::npos) return expected("an integer");
      return fail("must be at most " + std::to_string(std::numeric_limits<uint64_t>::max()) + ", got " + t);
    }
    case SettingKind::choice:
      if (std::find(spec.names.begin(), spec.names.end(), t) == spec.names.end())
        return expected(join_names(spec.names));
      return ok(t);
    case SettingKind::toggle:
      if (t == "on" || t == "true" || t == "1") return ok(true);
      if (t == "off" || t == "false" || t == "0") return ok(false);
      return expected("on|off");
    case SettingKind::vec3:
      if (const auto v = parse_xyz(text)) return ok(*v);
      return expected("three finite numbers x,y,z");
    case SettingKind::text: return ok(t);
  }
  return expected("a value");
}

std::string format_setting_value(const SettingValue& v) {
  struct Format {
    std::string operator()(int i) const { return std::to_string(i); }
    std::string operator()(uint64_t u) const { return std::to_string(u); }
    std::string operator()(float f) const { return format_number(f); }
    std::string operator()(const std::string& s) const { return s; }
    std::string operator()(bool b) const { return b ? "on" : "off"; }
    std::string operator()(const vec3& x) const { return format_vec3(x); }
  };
  return std::visit(Format{}, v);
}

namespace {

template <NamedEnum E>
SettingRow choice_row(SettingId id, SettingSpec spec, E RenderSettings::*m) {
  spec.kind = SettingKind::choice;
  spec.names = enum_name_list<E>();
  ChoiceField field{[m](const RenderSettings& s) { return std::string(to_string(s.*m)); },
                    [m](RenderSettings& s, const std::string& name) { s.*m = *parse_enum<E>(name); }};
  return {id, std::move(spec), std::move(field)};
}

// Designated initializers leave the members they skip at their defaults;
// GCC 12 warns of that all the same.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
std::vector<SettingRow> make_rows() {
  using K = SettingKind;
  using R = SettingRange;
  using Id = SettingId;
  using S = RenderSettings;
  const RenderSettings d;
  const std::vector<std::string> auto_on_off = {"auto", "on", "off"};
  // Slider spans (`slider`) are the panel's usual values; its Ctrl+click
  // input reaches the whole range.
  std::vector<SettingRow> rows = {
      {Id::width,
       {.key = "width", .json = "width", .help = "Image width in pixels", .kind = K::integer,
        .range = R::closed(1, kMaxImageSide)},
       &S::width, false},
      {Id::height,
       {.key = "height", .json = "height", .help = "Image height in pixels", .kind = K::integer,
        .range = R::closed(1, kMaxImageSide)},
       &S::height, false},
      {Id::spp,
       {.key = "spp", .json = "spp", .help = "Samples (paths) per pixel", .kind = K::integer, .range = R::at_least(1)},
       &S::spp, false},
      {Id::eye,
       {.key = "eye", .json = "eye", .help = "Camera position (default: the scene's camera file, else framed)",
        .kind = K::vec3, .type_name = "X,Y,Z"}},
      {Id::target,
       {.key = "target", .json = "target", .help = "Point the camera looks at", .kind = K::vec3, .type_name = "X,Y,Z"}},
      {Id::up, {.key = "up", .json = "up", .help = "Camera up vector", .kind = K::vec3, .type_name = "X,Y,Z"}},
      {Id::fov,
       {.key = "fov", .json = "fov", .help = "Vertical field of view in degrees", .kind = K::real,
        .range = R::closed(kMinFovDeg, kMaxFovDeg), .slider = R::closed(5, 120), .type_name = "DEG"}},
      {Id::aperture,
       {.key = "aperture", .json = "aperture",
        .help = "Lens radius in scene units, for depth of field; 0 = a pinhole, everything sharp [0]", .kind = K::real,
        .range = R::at_least(0), .slider = R::closed(0, 100), .type_name = "R"}},
      {Id::focus_distance,
       {.key = "focus-distance", .json = "focus_distance",
        .help = "Distance along the view axis to the plane in focus (with --aperture) [the target's distance]",
        .kind = K::real, .range = R::above(0), .slider = R::closed(0.01, 10000), .type_name = "D"}},
      {Id::camera,
       {.key = "camera", .help = "Which of the scene file's cameras to use, from 0 (glTF; default: the first)",
        .kind = K::integer, .range = R::at_least(0), .type_name = "N"},
       {},
       false},
      choice_row(Id::light_sampling,
                 {.key = "light-sampling", .json = "light_sampling",
                  .help = "How paths find light: bsdf (only by hitting emitters), nee (a light sample at every "
                          "bounce), mis (both, power heuristic), bdpt (bidirectional: camera and light subpaths joined, "
                          "scalar loop, emitters only) [" + std::string(to_string(d.light_sampling)) + "]"},
                 &S::light_sampling),
      {Id::nee,
       {.key = "nee", .help = "Alias: --nee on = --light-sampling nee, --nee off = --light-sampling bsdf",
        .kind = K::toggle, .names = {"on", "off"}, .type_name = "on|off"}},
      {Id::robust_traversal,
       {.key = "robust-traversal",
        .help = "Embree's robust (watertight) triangle test: auto = only where some triangle is a few float steps "
                "across, on = always (slower), off = never [auto]",
        .kind = K::choice, .names = auto_on_off},
       {}, false},
      {Id::quads,
       {.key = "quads",
        .help = "Embree quads made of pairs of triangles that share an edge (a quad face's two halves): auto = when "
                "at least half the triangles pair up, on = always, off = triangles; never with cut-outs [auto]",
        .kind = K::choice, .names = auto_on_off},
       {}, false},
      {Id::bvh_quality,
       {.key = "bvh-quality",
        .help = "Embree's BVH build: high traces fastest, medium builds about 4x faster and traces about 5% slower "
                "[high; the viewer: medium above 250000 triangles]",
        .kind = K::choice, .names = enum_name_list<BvhQuality>()},
       {}, false},
      {Id::rr,
       {.key = "rr", .json = "rr", .help = "Russian-roulette termination probability alpha in [0,1), 0 = off",
        .kind = K::real, .range = R::half_open(0, 1), .slider = R::closed(0, 0.95)},
       &S::rr_alpha},
      {Id::rr_start,
       {.key = "rr-start", .json = "rr_start",
        .help = "Roulette is played after every bounce beyond the first K (K = 0: from the first)",
        .kind = K::integer, .range = R::closed(0, kMaxBounceSetting), .slider = R::closed(0, 16)},
       &S::rr_start},
      {Id::max_bounces,
       {.key = "max-bounces", .json = "max_bounces",
        .help = "0 = emission only, 1 = direct light only, ...; -1 = unlimited (needs --rr >= 0.01)",
        .kind = K::integer, .range = R::closed(-1, kMaxBounceSetting), .slider = R::closed(0, 64)},
       &S::max_bounces},
      {Id::min_bounces,
       {.key = "min-bounces", .json = "min_bounces",
        .help = "Only paths of at least K reflections contribute (K = --max-bounces: that one term alone)",
        .kind = K::integer, .range = R::closed(0, kMaxBounceSetting), .slider = R::closed(0, 64)},
       &S::min_bounces},
      choice_row(Id::filter,
                 {.key = "filter", .json = "filter",
                  .help = "Pixel filter: " + join_names(enum_name_list<FilterType>()) + " [" +
                          to_string(d.filter) + "]",
                  .type_name = "NAME"},
                 &S::filter),
      choice_row(Id::sampler,
                 {.key = "sampler", .json = "sampler",
                  .help = "Random numbers: independent (PCG32 per pixel and sample) or sobol (Owen-scrambled Sobol, "
                          "a fixed dimension per decision) [" + std::string(to_string(d.sampler)) + "]"},
                 &S::sampler),
      choice_row(Id::path_loop,
                 {.key = "path-loop", .json = "path_loop",
                  .help = "How paths are stepped: scalar (one path at a time) or batch (a tile's paths together, a "
                          "bounce at a time, rays to Embree in packets); the same image [" +
                          std::string(to_string(d.path_loop)) + "]"},
                 &S::path_loop),
      {Id::env,
       {.key = "env", .json = "env",
        .help = "What rays that miss the scene see: R,G,B (constant radiance), FILE.hdr|.exr|.pfm (a "
                "latitude-longitude map, importance-sampled), sky (Preetham sun and sky), auto (the sky if the scene "
                "has no emitter, else black) [auto]",
        .kind = K::text, .type_name = "R,G,B|FILE|sky"}},
      {Id::env_rotate,
       {.key = "env-rotate", .json = "env_rotate", .help = "Turn the environment map about the up axis (+y), degrees",
        .kind = K::real, .slider = R::closed(-180, 180), .type_name = "DEG"},
       &S::env_rotate},
      {Id::env_scale,
       {.key = "env-scale", .json = "env_scale", .help = "Multiply the environment map's or the sky's radiance",
        .kind = K::real, .range = R::at_least(0), .slider = R::closed(0, 16)},
       &S::env_scale},
      {Id::sun_elevation,
       {.key = "sun-elevation", .json = "sun_elevation", .help = "Sky: the sun's angle above the horizon, degrees",
        .kind = K::real, .range = R::closed(0, 90), .type_name = "DEG"},
       &S::sun_elevation},
      {Id::sun_azimuth,
       {.key = "sun-azimuth", .json = "sun_azimuth", .help = "Sky: the sun's direction, degrees from -z towards +x",
        .kind = K::real, .slider = R::closed(-180, 180), .type_name = "DEG"},
       &S::sun_azimuth},
      {Id::turbidity,
       {.key = "turbidity", .json = "turbidity", .help = "Sky: haze, 2 (clear) to 10 (hazy)", .kind = K::real,
        .range = R::closed(2, 10)},
       &S::turbidity},
      {Id::seed,
       {.key = "seed", .json = "seed", .help = "Random seed; the same seed gives the same image for any thread count",
        .kind = K::unsigned64, .range = R::at_least(0)},
       &S::seed},
      // More threads than this are no faster, and TBB fails on far more.
      {Id::threads,
       {.key = "threads", .json = "threads", .help = "Render threads, 0 = all hardware threads", .kind = K::integer,
        .range = R::closed(0, kMaxThreadsSetting), .slider = R::closed(0, 64)},
       &S::threads},
  };
  return rows;
}
#pragma GCC diagnostic pop

}  // namespace

std::span<const SettingRow> setting_rows() {
  static const std::vector<SettingRow> rows = rows_in_id_order(make_rows());
  return rows;
}

const SettingRow& setting_row(SettingId id) { return setting_rows()[size_t(id)]; }

const SettingRow* find_setting_row(std::string_view key) { return find_row(setting_rows(), key); }

SettingValue get_setting(const SettingRow& row, const RenderSettings& s) {
  struct Get {
    const RenderSettings& s;
    SettingValue operator()(std::monostate) const { return std::string(); }
    SettingValue operator()(int RenderSettings::*m) const { return s.*m; }
    SettingValue operator()(float RenderSettings::*m) const { return s.*m; }
    SettingValue operator()(uint64_t RenderSettings::*m) const { return s.*m; }
    SettingValue operator()(const ChoiceField& c) const { return c.get(s); }
  };
  return std::visit(Get{s}, row.field);
}

void set_setting(const SettingRow& row, RenderSettings& s, const SettingValue& v) {
  struct Set {
    RenderSettings& s;
    const SettingValue& v;
    void operator()(std::monostate) const {}
    void operator()(int RenderSettings::*m) const { s.*m = std::get<int>(v); }
    void operator()(float RenderSettings::*m) const { s.*m = std::get<float>(v); }
    void operator()(uint64_t RenderSettings::*m) const { s.*m = std::get<uint64_t>(v); }
    void operator()(const ChoiceField& c) const { c.set(s, std::get<std::string>(v)); }
  };
  std::visit(Set{s, v}, row.field);
}

std::optional<std::string> check_setting(const SettingRow& row, const RenderSettings& s) {
  const SettingValue v = get_setting(row, s);
  double number = 0.0;
  if (const int* i = std::get_if<int>(&v)) number = *i;
  else if (const float* f = std::get_if<float>(&v)) number = *f;
  else return std::nullopt;  // a seed is any uint64_t; a name is one of its enum's
  if (in_range(row.spec, number)) return std::nullopt;
  return row.spec.key + " " + row.spec.range.rule() + ", got " + format_setting_value(v);
}

}  // namespace pv
