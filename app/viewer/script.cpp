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
      {"wait-loaded", {0, 0, A::none}},       {"wait-seconds", {1, 1, A::number}},
      {"echo", {0, 1000, A::text}},           {"quit", {0, 0, A::none}},
      {"key", {1, 1, A::text}},               {"open-bundled", {1, 1, A::text}},
      {"focus-at", {2, 2, A::number}},
  };
  return shapes;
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

namespace {

// Designated initializers leave the members they skip at their defaults;
// GCC 12 warns of that all the same.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
std::vector<ViewSettingRow> make_view_rows() {
  using K = SettingKind;
  using R = SettingRange;
  using Id = ViewSettingId;
  const std::vector<std::string> on_off = {"on", "off"};
  auto toggle = [&](Id id, const char* key, const char* help) {
    return ViewSettingRow{id, {.key = key, .help = help, .kind = K::toggle, .names = on_off}};
  };
  return {
      {Id::exposure,
       {.key = "exposure", .help = "Display exposure in stops", .kind = K::real, .range = R::closed(-20, 20),
        .slider = R::closed(-10, 10)}},
      {Id::tonemap,
       {.key = "tonemap", .help = "Display tonemap", .kind = K::choice, .names = enum_name_list<Tonemap>()}},
      {Id::view,
       {.key = "view", .help = "What the viewport shows: the image, its relative error, or the sample weight",
        .kind = K::choice, .names = enum_name_list<ViewMode>()}},
      {Id::scale,
       {.key = "scale", .help = "Render pixels per viewport pixel", .kind = K::real, .range = R::closed(0.1, 2)}},
      toggle(Id::preview, "preview", "Render at a low resolution while the camera moves"),
      toggle(Id::compare, "compare", "Split view: two light-sampling modes side by side"),
      {Id::compare_left,
       {.key = "compare-left", .help = "The split view's left mode", .kind = K::choice,
        .names = enum_name_list<LightSampling>()}},
      {Id::compare_right,
       {.key = "compare-right", .help = "The split view's right mode", .kind = K::choice,
        .names = enum_name_list<LightSampling>()}},
      {Id::split,
       {.key = "split", .help = "The divider, a fraction of the viewport width", .kind = K::real,
        .range = R::closed(0, 1)}},
      {Id::target_spp,
       {.key = "target-spp", .help = "Stop at this many samples per pixel", .kind = K::integer,
        .range = R::closed(1, 1 << 30)}},
      {Id::target_time,
       {.key = "target-time", .help = "Stop after this many seconds", .kind = K::real, .range = R::above(0)}},
      toggle(Id::forever, "forever", "on: never stop (off changes nothing)"),
      toggle(Id::paused, "paused", "Pause the render"),
      toggle(Id::panel, "panel", "Show the side panel"),
      toggle(Id::overlay, "overlay", "Show the stats label, the divider and messages over the image"),
      toggle(Id::path_lengths, "path-lengths",
             "Open the panel's energy-by-length charts (paths are counted by length only while open)"),
  };
}
#pragma GCC diagnostic pop

// A render setting's checked value into the view: the camera's rows here,
// the rest as the command line applies them.
std::optional<std::string> apply_render_row(const SettingRow& row, const SettingValue& v, ViewParams& p) {
  switch (row.id) {
    case SettingId::eye: p.camera.eye = std::get<vec3>(v); return std::nullopt;
    case SettingId::target: p.camera.target = std::get<vec3>(v); return std::nullopt;
    case SettingId::up: p.camera.up = std::get<vec3>(v); return std::nullopt;
    case SettingId::fov: p.camera.fov_y_deg = std::get<float>(v); return std::nullopt;
    case SettingId::aperture: p.camera.aperture = std::get<float>(v); return std::nullopt;
    case SettingId::focus_distance: p.camera.focus_distance = std::get<float>(v); return std::nullopt;
    default: return apply_render_setting(row, v, p.settings);
  }
}

void apply_view_row(const ViewSettingRow& row, const SettingValue& v, ViewParams& p) {
  const auto name = [&] { return std::get<std::string>(v); };
  const auto on = [&] { return std::get<bool>(v); };
  switch (row.id) {
    case ViewSettingId::exposure: p.display.exposure = std::get<float>(v); break;
    case ViewSettingId::tonemap: p.display.tonemap = *parse_enum<Tonemap>(name()); break;
    case ViewSettingId::view: p.view = *parse_enum<ViewMode>(name()); break;
    case ViewSettingId::scale: p.resolution_scale = std::get<float>(v); break;
    case ViewSettingId::preview: p.preview_while_moving = on(); break;
    case ViewSettingId::compare: p.compare = on(); break;
    // Equal modes are allowed: both sides then render the same image.
    case ViewSettingId::compare_left: p.compare_left = *parse_enum<LightSampling>(name()); break;
    case ViewSettingId::compare_right: p.compare_right = *parse_enum<LightSampling>(name()); break;
    case ViewSettingId::split: p.split = std::get<float>(v); break;
    case ViewSettingId::target_spp:
      p.stop.kind = StopRule::Kind::at_spp;
      p.stop.target_spp = std::get<int>(v);
      break;
    case ViewSettingId::target_time:
      p.stop.kind = StopRule::Kind::at_time;
      p.stop.target_seconds = std::get<float>(v);
      break;
    case ViewSettingId::forever:
      if (on()) p.stop.kind = StopRule::Kind::forever;
      break;
    case ViewSettingId::paused: p.paused = on(); break;
    case ViewSettingId::panel: p.show_panel = on(); break;
    case ViewSettingId::overlay: p.show_overlay = on(); break;
    case ViewSettingId::path_lengths: p.show_path_lengths = on(); break;
  }
}

}  // namespace

std::span<const ViewSettingRow> view_setting_rows() {
  static const std::vector<ViewSettingRow> rows = rows_in_id_order(make_view_rows());
  return rows;
}

const ViewSettingRow& view_setting_row(ViewSettingId id) { return view_setting_rows()[size_t(id)]; }

const std::vector<std::string>& setting_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    for (const SettingRow& row : setting_rows())
      if (row.script) k.push_back(row.spec.key);
    for (const ViewSettingRow& row : view_setting_rows()) k.push_back(row.spec.key);
    return k;
  }();
  return keys;
}

std::optional<std::string> apply_setting(ViewParams& params, const std::string& key, const std::string& value) {
  const SettingRow* row = find_setting_row(key);
  if (row && !row->script) row = nullptr;
  const ViewSettingRow* view_row = row ? nullptr : find_row(view_setting_rows(), key);
  if (!row && !view_row) return "set: unknown setting '" + key + "'";
  const ParsedSetting parsed = parse_setting(row ? row->spec : view_row->spec, value);
  if (!parsed.value) return "set " + key + ": " + parsed.error;
  ViewParams p = params;
  if (row) {
    if (auto err = apply_render_row(*row, *parsed.value, p)) return "set " + key + ": " + *err;
  } else {
    apply_view_row(*view_row, *parsed.value, p);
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
    if (cmd.name == "focus-at")
      for (const std::string& a : cmd.args)
        if (!(*parse_number(a) >= 0.0 && *parse_number(a) <= 1.0))
          fail("focus-at: '" + a + "' is not a fraction of the image from 0 to 1");
    if (cmd.name == "wait-seconds" && !(*parse_number(cmd.args[0]) >= 0.0 && *parse_number(cmd.args[0]) <= 3600.0))
      fail("wait-seconds: the time must be 0 to 3600 seconds");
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
