#include "script.h"

#include "cli_options.h"
#include "file_util.h"
#include "key_actions.h"

#include <cmath>
#include <map>
#include <sstream>

namespace pv {

namespace {

struct CommandShape {
  size_t min_args, max_args;
  enum class Arg { none, number, integer, text } kind;
};

const std::map<std::string, CommandShape>& command_shapes() {
  using A = CommandShape::Arg;
  static const std::map<std::string, CommandShape> shapes = {
      {"wait-frames", {1, 1, A::integer}},    {"wait-spp", {1, 1, A::integer}},
      {"orbit", {2, 2, A::number}},           {"dolly", {1, 1, A::number}},
      {"pan", {2, 2, A::number}},             {"frame", {0, 0, A::none}},
      {"reset-camera", {0, 0, A::none}},      {"set", {2, 2, A::text}},
      {"pause", {0, 0, A::none}},             {"resume", {0, 0, A::none}},
      {"resize", {2, 2, A::integer}},         {"screenshot", {0, 1, A::text}},
      {"screenshot-window", {1, 1, A::text}}, {"dump-state", {1, 1, A::text}},
      {"open", {1, 2, A::text}},              {"copy-command", {0, 0, A::none}},
      {"wait-loaded", {0, 0, A::none}},
      {"echo", {0, 1000, A::text}},           {"quit", {0, 0, A::none}},
      {"key", {1, 1, A::text}},               {"open-bundled", {1, 1, A::text}},
  };
  return shapes;
}

std::optional<bool> parse_on_off(const std::string& v) {
  if (v == "on" || v == "true" || v == "1") return true;
  if (v == "off" || v == "false" || v == "0") return false;
  return std::nullopt;
}

}  // namespace

std::optional<double> parse_number(const std::string& text) {
  try {
    size_t used = 0;
    const double v = std::stod(text, &used);
    if (used != text.size() || !std::isfinite(v)) return std::nullopt;
    return v;
  } catch (...) {
    return std::nullopt;
  }
}

std::optional<long long> parse_integer(const std::string& text) {
  try {
    size_t used = 0;
    const long long v = std::stoll(text, &used);
    if (used != text.size()) return std::nullopt;
    return v;
  } catch (...) {
    return std::nullopt;
  }
}

const std::vector<std::string>& setting_keys() {
  static const std::vector<std::string> keys = {
      "light-sampling", "nee",           "rr",      "rr-start",  "max-bounces", "min-bounces", "filter", "sampler", "path-loop", "seed",
      "threads",        "env",           "env-rotate", "env-scale", "sun-elevation", "sun-azimuth", "turbidity",
      "exposure",       "tonemap",       "view",        "scale",      "preview",
      "compare",        "compare-left",  "compare-right", "split", "target-spp", "target-time", "forever",
      "paused",         "fov",           "eye",     "target",    "up",          "panel",      "overlay"};
  return keys;
}

std::optional<std::string> apply_setting(ViewParams& params, const std::string& key, const std::string& value) {
  ViewParams p = params;
  RenderSettings& s = p.settings;
  const auto number = parse_number(value);
  const auto integer = parse_integer(value);
  const auto on_off = parse_on_off(value);
  auto bad = [&](const char* expected) {
    return std::optional<std::string>("set " + key + ": expected " + expected + ", got '" + value + "'");
  };

  if (key == "light-sampling") {
    const auto l = parse_enum<LightSampling>(value);
    if (!l) return bad("bsdf|nee|mis");
    s.light_sampling = *l;
  } else if (key == "nee") {  // alias: on = nee, off = bsdf
    if (!on_off) return bad("on|off");
    s.light_sampling = *on_off ? LightSampling::nee : LightSampling::bsdf;
  } else if (key == "rr") {
    if (!number || *number < 0.0 || *number >= 1.0) return bad("a probability in [0,1)");
    s.rr_alpha = float(*number);
  } else if (key == "rr-start") {
    if (!integer || *integer < 0 || *integer > kMaxBounceSetting) return bad("a bounce count >= 0");
    s.rr_start = int(*integer);
  } else if (key == "max-bounces") {
    if (!integer || *integer < -1 || *integer > kMaxBounceSetting) return bad("-1 (unlimited) or a count >= 0");
    s.max_bounces = int(*integer);
  } else if (key == "min-bounces") {  // at most max-bounces (validate says so)
    if (!integer || *integer < 0 || *integer > kMaxBounceSetting) return bad("a bounce count >= 0");
    s.min_bounces = int(*integer);
  } else if (key == "filter") {
    const auto f = parse_enum<FilterType>(value);
    if (!f) return bad("box|tent|gaussian");
    s.filter = *f;
  } else if (key == "sampler") {
    const auto k = parse_enum<SamplerKind>(value);
    if (!k) return bad("independent|sobol");
    s.sampler = *k;
  } else if (key == "path-loop") {
    const auto l = parse_enum<PathLoop>(value);
    if (!l) return bad("scalar|batch");
    s.path_loop = *l;
  } else if (key == "seed") {
    if (!integer || *integer < 0) return bad("a seed >= 0");
    s.seed = uint64_t(*integer);
  } else if (key == "threads") {
    if (!integer || *integer < 0 || *integer > 1024) return bad("a thread count (0 = all)");
    s.threads = int(*integer);
  } else if (key == "env") {
    if (const auto error = apply_environment(s, value)) return "set env: " + *error;
  } else if (key == "env-rotate") {
    if (!number || !std::isfinite(*number)) return bad("an angle in degrees");
    s.env_rotate = float(*number);
  } else if (key == "env-scale") {
    if (!number || *number < 0.0 || *number > 1e30) return bad("a scale >= 0");
    s.env_scale = float(*number);
  } else if (key == "sun-elevation") {
    if (!number || *number < 0.0 || *number > 90.0) return bad("degrees in [0,90]");
    s.sun_elevation = float(*number);
  } else if (key == "sun-azimuth") {
    if (!number || !std::isfinite(*number)) return bad("an angle in degrees");
    s.sun_azimuth = float(*number);
  } else if (key == "turbidity") {
    if (!number || *number < 2.0 || *number > 10.0) return bad("a turbidity in [2,10]");
    s.turbidity = float(*number);
  } else if (key == "exposure") {
    if (!number || std::abs(*number) > 20.0) return bad("stops in [-20,20]");
    p.display.exposure = float(*number);
  } else if (key == "tonemap") {
    const auto t = parse_enum<Tonemap>(value);
    if (!t) return bad("none|reinhard|aces");
    p.display.tonemap = *t;
  } else if (key == "view") {
    if (value == "beauty") p.view = ViewMode::beauty;
    else if (value == "error") p.view = ViewMode::relative_error;
    else if (value == "weight") p.view = ViewMode::sample_weight;
    else return bad("beauty|error|weight");
  } else if (key == "scale") {
    if (!number || *number < 0.1 || *number > 2.0) return bad("a resolution scale in [0.1,2]");
    p.resolution_scale = float(*number);
  } else if (key == "preview") {
    if (!on_off) return bad("on|off");
    p.preview_while_moving = *on_off;
  } else if (key == "compare") {
    if (!on_off) return bad("on|off");
    p.compare = *on_off;
  } else if (key == "compare-left" || key == "compare-right") {
    // Equal modes are allowed: both sides then render the same image.
    const auto l = parse_enum<LightSampling>(value);
    if (!l) return bad("bsdf|nee|mis");
    (key == "compare-left" ? p.compare_left : p.compare_right) = *l;
  } else if (key == "split") {
    if (!number || *number < 0.0 || *number > 1.0) return bad("a fraction in [0,1]");
    p.split = float(*number);
  } else if (key == "target-spp") {
    if (!integer || *integer < 1 || *integer > (1ll << 30)) return bad("a sample count >= 1");
    p.stop.kind = StopRule::Kind::at_spp;
    p.stop.target_spp = int(*integer);
  } else if (key == "target-time") {
    if (!number || *number <= 0.0) return bad("seconds > 0");
    p.stop.kind = StopRule::Kind::at_time;
    p.stop.target_seconds = *number;
  } else if (key == "forever") {
    if (!on_off) return bad("on|off");
    if (*on_off) p.stop.kind = StopRule::Kind::forever;
  } else if (key == "paused") {
    if (!on_off) return bad("on|off");
    p.paused = *on_off;
  } else if (key == "panel") {
    if (!on_off) return bad("on|off");
    p.show_panel = *on_off;
  } else if (key == "overlay") {
    if (!on_off) return bad("on|off");
    p.show_overlay = *on_off;
  } else if (key == "fov") {
    if (!number || *number <= 0.0 || *number >= 180.0) return bad("degrees in (0,180)");
    p.camera.fov_y_deg = float(*number);
  } else if (key == "eye" || key == "target" || key == "up") {
    const auto v = parse_vec3(value);
    if (!v) return bad("x,y,z");
    (key == "eye" ? p.camera.eye : key == "target" ? p.camera.target : p.camera.up) = *v;
  } else {
    return "set: unknown setting '" + key + "'";
  }
  if (auto err = validate(p.settings)) return "set " + key + " " + value + ": " + *err;
  if (auto err = validate(p.camera)) return "set " + key + " " + value + ": camera: " + *err;
  params = p;
  return std::nullopt;
}

Script parse_script(const std::string& text, const std::string& name) {
  Script script{name, {}};
  std::istringstream in(text);
  std::string raw;
  int line_no = 0;
  while (std::getline(in, raw)) {
    ++line_no;
    if (const size_t hash = raw.find('#'); hash != std::string::npos) raw.resize(hash);
    std::istringstream words(raw);
    ScriptCommand cmd;
    cmd.line = line_no;
    if (!(words >> cmd.name)) continue;
    for (std::string w; words >> w;) cmd.args.push_back(w);
    auto fail = [&](const std::string& why) {
      throw ScriptError(name + ":" + std::to_string(line_no) + ": " + why);
    };

    const auto shape = command_shapes().find(cmd.name);
    if (shape == command_shapes().end()) fail("unknown command '" + cmd.name + "'");
    const CommandShape& s = shape->second;
    if (cmd.args.size() < s.min_args || cmd.args.size() > s.max_args)
      fail(cmd.name + " takes " +
           (s.min_args == s.max_args ? std::to_string(s.min_args) : std::to_string(s.min_args) + " to " +
                                                                        std::to_string(s.max_args)) +
           " argument(s), got " + std::to_string(cmd.args.size()));
    for (const std::string& a : cmd.args) {
      if (s.kind == CommandShape::Arg::number && !parse_number(a)) fail(cmd.name + ": '" + a + "' is not a number");
      if (s.kind == CommandShape::Arg::integer) {
        const auto v = parse_integer(a);
        if (!v || *v < 0 || *v > (1ll << 30)) fail(cmd.name + ": '" + a + "' is not a count >= 0");
      }
    }
    if (cmd.name == "dolly" && !(*parse_number(cmd.args[0]) > 0.0)) fail("dolly: the distance factor must be > 0");
    if (cmd.name == "resize" && (*parse_integer(cmd.args[0]) < 16 || *parse_integer(cmd.args[1]) < 16))
      fail("resize: the viewport must be at least 16 x 16");
    if (cmd.name == "key" && canonical_key_name(cmd.args[0]).empty()) {
      std::string known;
      for (const std::string& k : key_names()) known += (known.empty() ? "" : " ") + k;
      fail("key: unknown key '" + cmd.args[0] + "' (keys: " + known + ")");
    }
    if (cmd.name == "set") {
      // Check the key and the value's form on defaults; combinations are
      // checked again when the command runs.
      ViewParams probe;
      probe.settings.max_bounces = 8;
      if (auto err = apply_setting(probe, cmd.args[0], cmd.args[1])) fail(*err);
    }
    script.commands.push_back(std::move(cmd));
  }
  return script;
}

Script load_script(const std::string& path) {
  const std::optional<std::string> text = read_file(path);
  if (!text) throw ScriptError(path + ": cannot open the script");
  return parse_script(*text, path);
}

}  // namespace pv
