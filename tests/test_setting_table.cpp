// The setting rows (core/render/setting_table.h) as each of their readers
// sees them: the command line, the viewer's `set`, the panel, validate()
// and the JSON report take the same values, names and ranges.
#include "cli_options.h"
#include "report.h"
#include "render/setting_table.h"
#include "script.h"
#include "ui_panel.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

namespace pv {
namespace {

// The accepted value nearest one end of a spec's range and its neighbour
// outside, as text (nullopt: that end is unbounded).
struct Edge {
  std::string inside, outside;
  double inside_value;
};

std::optional<Edge> edge(const SettingSpec& spec, bool upper) {
  const SettingRange& r = spec.range;
  const double end = upper ? r.max : r.min;
  const bool open = upper ? r.max_open : r.min_open;
  if (!std::isfinite(end)) return std::nullopt;
  const double inward = upper ? -INFINITY : INFINITY;
  if (spec.kind == SettingKind::real) {
    float in = float(end);
    const bool outside = upper ? (double(in) > end || (open && double(in) == end))
                               : (double(in) < end || (open && double(in) == end));
    if (outside) in = std::nextafter(in, float(inward));
    const float out = std::nextafter(in, float(-inward));
    return Edge{format_number(in), format_number(out), in};
  }
  const long long in = (long long)end + (open ? (upper ? -1 : 1) : 0);
  const long long out = in + (upper ? 1 : -1);
  return Edge{std::to_string(in), std::to_string(out), double(in)};
}

bool numeric(SettingKind k) {
  return k == SettingKind::integer || k == SettingKind::unsigned64 || k == SettingKind::real;
}

// Parses `--KEY TEXT` with the command line's own options: the options, or
// the error.
struct CliResult {
  SceneOptions options;
  std::string error;
};
CliResult parse_cli(const std::string& key, const std::string& text) {
  CLI::App app;
  CliResult r;
  add_scene_options(app, r.options, /*scene_required=*/false);
  try {
    app.parse(std::vector<std::string>{text, "--" + key});  // CLI11 takes a vector last word first
  } catch (const CLI::ParseError& e) {
    r.error = e.what();
    if (r.error.empty()) r.error = "?";
  }
  return r;
}

// Settings the other settings of which let `id` take any value of its range
// (rr = 0 needs bounded paths; min-bounces up to 1024 needs unlimited ones).
RenderSettings probe(SettingId id) {
  RenderSettings s = default_app_settings();
  if (id == SettingId::rr) s.max_bounces = 8;
  return s;
}
ViewParams view_probe(SettingId id) {
  ViewParams p;
  p.settings = probe(id);
  return p;
}

TEST(SettingTable, RowsAreIndexedByIdWithUniqueKeysAndJsonNames) {
  std::set<std::string> keys, json;
  for (const SettingRow& row : setting_rows()) {
    EXPECT_EQ(&setting_row(row.id), &row) << row.spec.key;
    EXPECT_EQ(find_setting_row(row.spec.key), &row) << row.spec.key;
    EXPECT_TRUE(keys.insert(row.spec.key).second) << row.spec.key << " twice";
    if (!row.spec.json.empty()) {
      EXPECT_TRUE(json.insert(row.spec.json).second) << row.spec.json << " twice";
    }
    EXPECT_FALSE(row.spec.help.empty()) << row.spec.key;
    if (row.spec.kind == SettingKind::choice || row.spec.kind == SettingKind::toggle) {
      EXPECT_GE(row.spec.names.size(), 2u) << row.spec.key;
    }
    if (row.spec.slider) {
      EXPECT_TRUE(numeric(row.spec.kind)) << row.spec.key;
      EXPECT_LE(row.spec.slider->min, row.spec.slider->max) << row.spec.key;
    }
  }
  for (const ViewSettingRow& row : view_setting_rows()) {
    EXPECT_EQ(&view_setting_row(row.id), &row) << row.spec.key;
    EXPECT_TRUE(keys.insert(row.spec.key).second) << row.spec.key << " twice (or a render setting's)";
  }
  EXPECT_EQ(find_setting_row("no-such-setting"), nullptr);
}

// The defaults are inside every row, and validate() takes them.
TEST(SettingTable, DefaultsAreInsideEveryRow) {
  for (const RenderSettings& s : {RenderSettings{}, default_app_settings()}) {
    for (const SettingRow& row : setting_rows()) EXPECT_EQ(check_setting(row, s), std::nullopt) << row.spec.key;
    EXPECT_EQ(validate(s), std::nullopt);
  }
  EXPECT_TRUE(in_range(setting_row(SettingId::fov).spec, CameraSpec{}.fov_y_deg));
  const ViewParams v;
  EXPECT_TRUE(in_range(view_setting_row(ViewSettingId::exposure).spec, v.display.exposure));
  EXPECT_TRUE(in_range(view_setting_row(ViewSettingId::scale).spec, v.resolution_scale));
  EXPECT_TRUE(in_range(view_setting_row(ViewSettingId::split).spec, v.split));
  EXPECT_TRUE(in_range(view_setting_row(ViewSettingId::target_spp).spec, v.stop.target_spp));
  EXPECT_TRUE(in_range(view_setting_row(ViewSettingId::target_time).spec, v.stop.target_seconds));
}

// Each end of each range: the command line, the script's `set` and
// validate() take the last value inside and refuse the first outside; the
// panel clamps typed values to the same values.
TEST(SettingTable, CliScriptValidateAndPanelShareEachRange) {
  int ends = 0;
  for (const SettingRow& row : setting_rows()) {
    if (!numeric(row.spec.kind)) continue;
    const PanelRange panel = panel_range(row.spec);
    EXPECT_LE(panel.min, panel.slider_min) << row.spec.key;
    EXPECT_LE(panel.slider_min, panel.slider_max) << row.spec.key;
    EXPECT_LE(panel.slider_max, panel.max) << row.spec.key;
    for (const bool upper : {false, true}) {
      const auto e = edge(row.spec, upper);
      const std::string where = row.spec.key + (upper ? " max " : " min ");
      if (!e) {
        if (row.spec.kind == SettingKind::real) {
          EXPECT_EQ(upper ? panel.max : -panel.min, std::numeric_limits<float>::max()) << where;
        }
        continue;
      }
      ++ends;
      EXPECT_EQ(parse_cli(row.spec.key, e->inside).error, "") << where << e->inside;
      const std::string cli_error = parse_cli(row.spec.key, e->outside).error;
      EXPECT_NE(cli_error.find("--" + row.spec.key), std::string::npos) << where << e->outside << ": " << cli_error;

      if (row.script) {
        ViewParams p = view_probe(row.id);
        EXPECT_EQ(apply_setting(p, row.spec.key, e->inside), std::nullopt) << where << e->inside;
        ViewParams q = view_probe(row.id);
        EXPECT_TRUE(apply_setting(q, row.spec.key, e->outside).has_value()) << where << e->outside;
      } else {
        ViewParams p;
        EXPECT_TRUE(apply_setting(p, row.spec.key, e->inside).has_value()) << where << "is the command line's";
      }

      if (!std::holds_alternative<std::monostate>(row.field)) {
        RenderSettings s = probe(row.id);
        set_setting(row, s, *parse_setting(row.spec, e->inside).value);
        EXPECT_EQ(validate(s), std::nullopt) << where << e->inside;
        // The field set past the row's end directly (no parse refuses it).
        bool stored = true;
        if (const auto* m = std::get_if<int RenderSettings::*>(&row.field))
          s.**m = std::stoi(e->outside);
        else if (const auto* f = std::get_if<float RenderSettings::*>(&row.field))
          s.**f = std::strtof(e->outside.c_str(), nullptr);
        else
          stored = false;  // a seed below 0 cannot be stored
        if (stored) {
          const auto error = validate(s);
          ASSERT_TRUE(error.has_value()) << where << e->outside;
          EXPECT_NE(error->find(row.spec.key), std::string::npos) << *error;
        }
      }
      EXPECT_EQ(upper ? panel.max : panel.min, e->inside_value) << where;
    }
  }
  EXPECT_GE(ends, 20);
}

// The same for the viewer's own rows, through `set` and the panel.
TEST(SettingTable, ViewRowsShareTheirRangeWithThePanel) {
  for (const ViewSettingRow& row : view_setting_rows()) {
    if (!numeric(row.spec.kind)) continue;
    const PanelRange panel = panel_range(row.spec);
    for (const bool upper : {false, true}) {
      const auto e = edge(row.spec, upper);
      if (!e) continue;
      const std::string where = row.spec.key + (upper ? " max " : " min ");
      ViewParams p;
      EXPECT_EQ(apply_setting(p, row.spec.key, e->inside), std::nullopt) << where << e->inside;
      EXPECT_TRUE(apply_setting(p, row.spec.key, e->outside).has_value()) << where << e->outside;
      EXPECT_EQ(upper ? panel.max : panel.min, e->inside_value) << where;
    }
  }
}

// Whole-number rows refuse fractions; the seed takes any uint64_t.
TEST(SettingTable, WholeNumbersAndTheSeed) {
  EXPECT_NE(parse_cli("rr-start", "1.5").error.find("expected an integer, got '1.5'"), std::string::npos);
  ViewParams p;
  EXPECT_TRUE(apply_setting(p, "rr-start", "1.5").has_value());
  EXPECT_NE(parse_cli("spp", "3000000000").error.find("must be at most 2147483647"), std::string::npos);
  for (const char* seed : {"0", "18446744073709551615"}) {
    const CliResult r = parse_cli("seed", seed);
    EXPECT_EQ(r.error, "") << seed;
    EXPECT_EQ(std::to_string(r.options.settings.seed), seed);
    ViewParams v;
    EXPECT_EQ(apply_setting(v, "seed", seed), std::nullopt) << seed;
    EXPECT_EQ(std::to_string(v.settings.seed), seed);
  }
  for (const char* seed : {"-1", "18446744073709551616", "1e3", "x"}) {
    EXPECT_NE(parse_cli("seed", seed).error, "") << seed;
    ViewParams v;
    EXPECT_TRUE(apply_setting(v, "seed", seed).has_value()) << seed;
  }
}

// Every name of every choice row: the command line and `set` take it and the
// field reads it back; an unknown name is refused by both alike.
TEST(SettingTable, ChoiceNamesRoundTripThroughCliScriptAndField) {
  for (const SettingRow& row : setting_rows()) {
    if (row.spec.kind != SettingKind::choice && row.spec.kind != SettingKind::toggle) continue;
    for (const std::string& name : row.spec.names) {
      const CliResult r = parse_cli(row.spec.key, name);
      EXPECT_EQ(r.error, "") << row.spec.key << " " << name;
      if (std::holds_alternative<ChoiceField>(row.field)) {
        EXPECT_EQ(get_setting(row, r.options.settings), SettingValue(name)) << row.spec.key;
      }
      if (row.script) {
        ViewParams p;
        EXPECT_EQ(apply_setting(p, row.spec.key, name), std::nullopt) << row.spec.key << " " << name;
        if (std::holds_alternative<ChoiceField>(row.field)) {
          EXPECT_EQ(get_setting(row, p.settings), SettingValue(name)) << row.spec.key;
        }
      }
    }
    const std::string cli_error = parse_cli(row.spec.key, "no-such-name").error;
    EXPECT_NE(cli_error, "") << row.spec.key;
    if (row.script) {
      ViewParams p;
      const auto script_error = apply_setting(p, row.spec.key, "no-such-name");
      ASSERT_TRUE(script_error.has_value()) << row.spec.key;
      EXPECT_EQ(*script_error, "set " + cli_error.substr(2)) << "the same message";
    }
  }
  // The enum rows list their enum's names, in its table's order.
  EXPECT_EQ(setting_row(SettingId::light_sampling).spec.names, enum_name_list<LightSampling>());
  EXPECT_EQ(setting_row(SettingId::filter).spec.names, enum_name_list<FilterType>());
  EXPECT_EQ(setting_row(SettingId::sampler).spec.names, enum_name_list<SamplerKind>());
  EXPECT_EQ(setting_row(SettingId::path_loop).spec.names, enum_name_list<PathLoop>());
  EXPECT_EQ(setting_row(SettingId::bvh_quality).spec.names, enum_name_list<BvhQuality>());
  EXPECT_EQ(view_setting_row(ViewSettingId::tonemap).spec.names, enum_name_list<Tonemap>());
  EXPECT_EQ(view_setting_row(ViewSettingId::view).spec.names, enum_name_list<ViewMode>());
}

// The command line's options are the rows: their names, help and order.
TEST(SettingTable, CliOptionsAreTheRows) {
  CLI::App app;
  SceneOptions o;
  add_scene_options(app, o, /*scene_required=*/false);
  std::vector<std::string> names;
  for (const CLI::Option* opt : app.get_options())
    if (opt->get_name() != "--help" && opt->get_name() != "scene") names.push_back(opt->get_name());
  std::vector<std::string> expected;
  for (const SettingRow& row : setting_rows()) {
    expected.push_back("--" + row.spec.key);
    EXPECT_EQ(app.get_option("--" + row.spec.key)->get_description(), row.spec.help) << row.spec.key;
  }
  EXPECT_EQ(names, expected);
  // `set` takes the rows the script offers, then the viewer's own.
  std::vector<std::string> keys;
  for (const SettingRow& row : setting_rows())
    if (row.script) keys.push_back(row.spec.key);
  for (const ViewSettingRow& row : view_setting_rows()) keys.push_back(row.spec.key);
  EXPECT_EQ(setting_keys(), keys);
}

// The JSON names the report, the bench and merge read, and a round trip
// through to_json / settings_from_json.
TEST(SettingTable, JsonKeepsItsNamesAndReadsBack) {
  const nlohmann::json j = to_json(RenderSettings{});
  std::set<std::string> names;
  for (const auto& [k, v] : j.items()) names.insert(k);
  EXPECT_EQ(names, (std::set<std::string>{"width", "height", "spp", "light_sampling", "rr", "rr_start", "max_bounces",
                                          "min_bounces", "filter", "sampler", "path_loop", "seed", "threads", "env",
                                          "env_kind", "env_map", "env_rotate", "env_scale", "sun_elevation",
                                          "sun_azimuth", "turbidity"}));

  // Every field at its range's upper end (or its last name), a map environment.
  RenderSettings s;
  for (const SettingRow& row : setting_rows()) {
    if (std::holds_alternative<std::monostate>(row.field)) continue;
    if (const auto e = edge(row.spec, true)) set_setting(row, s, *parse_setting(row.spec, e->inside).value);
    else if (!row.spec.names.empty()) set_setting(row, s, row.spec.names.back());
  }
  s.seed = ~uint64_t(0);
  s.env_rotate = -33.25f;
  s.sun_azimuth = 1e-3f;
  ASSERT_EQ(apply_environment(s, "dome.exr"), std::nullopt);
  s.environment = vec3(0.5f, 0.25f, 2.0f);
  ASSERT_NE(s, RenderSettings{});
  EXPECT_EQ(settings_from_json(nlohmann::json::parse(to_json(s).dump())), s);
  // What the object lacks keeps its default; a wrong name is an error.
  EXPECT_EQ(settings_from_json(nlohmann::json::object()), RenderSettings{});
  EXPECT_THROW(settings_from_json({{"filter", "sinc"}}), std::runtime_error);
  EXPECT_THROW(settings_from_json({{"spp", "many"}}), nlohmann::json::exception);
}

// The rows the command line keeps elsewhere: the camera, the environment,
// the --nee alias.
TEST(SettingTable, CameraEnvironmentAndAliasRows) {
  EXPECT_EQ(parse_cli("eye", "1,2,3").options.eye, std::optional<vec3>(vec3(1, 2, 3)));
  EXPECT_NE(parse_cli("eye", "1,2").error.find("expected three finite numbers x,y,z, got '1,2'"), std::string::npos);
  EXPECT_EQ(parse_cli("fov", "179").options.fov, std::optional<float>(179.0f));
  ViewParams p;
  EXPECT_EQ(apply_setting(p, "fov", "179"), std::nullopt);
  EXPECT_EQ(p.camera.fov_y_deg, 179.0f);
  EXPECT_TRUE(apply_setting(p, "eye", "1,2").has_value());
  // The camera's own check takes the fov row's range.
  CameraSpec c;
  c.fov_y_deg = float(kMaxFovDeg);
  EXPECT_EQ(validate(c), std::nullopt);
  c.fov_y_deg = std::nextafter(float(kMaxFovDeg), 180.0f);
  EXPECT_TRUE(validate(c).has_value());

  EXPECT_EQ(parse_cli("nee", "on").options.settings.light_sampling, LightSampling::nee);
  EXPECT_EQ(parse_cli("nee", "off").options.settings.light_sampling, LightSampling::bsdf);
  EXPECT_EQ(parse_cli("env", "sky").options.settings.env_kind, EnvironmentKind::sky);
  EXPECT_NE(parse_cli("env", "map.jpg").error.find(".hdr/.exr/.pfm"), std::string::npos);
  EXPECT_EQ(apply_setting(p, "env", "0.5,0.5,0.5"), std::nullopt);
  EXPECT_EQ(p.settings.environment, vec3(0.5f));
  EXPECT_NE(apply_setting(p, "env", "map.jpg").value_or("").find(".hdr/.exr/.pfm"), std::string::npos);
  EXPECT_EQ(parse_cli("robust-traversal", "on").options.embree.robust, std::optional<bool>(true));
  EXPECT_EQ(parse_cli("quads", "auto").options.embree.quads, std::nullopt);
  EXPECT_EQ(parse_cli("bvh-quality", "low").options.embree.quality, std::optional<BvhQuality>(BvhQuality::low));
}

}  // namespace
}  // namespace pv
