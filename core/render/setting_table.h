// Every user-visible render setting declared once, a row each: its name on
// the command line and in scripts, its JSON name, help, kind, range or names,
// and the RenderSettings field it sets. The command line, the viewer's `set`
// and panel, the JSON report and validate() all read these rows, so a range
// or a name cannot differ between them.
#pragma once

#include "render/settings.h"
#include "scene/camera.h"
#include "scene/embree_scene.h"

#include <cstdlib>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace pv {

// An interval of accepted numbers; an infinite end is no bound.
struct SettingRange {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;  // the end itself is excluded

  static constexpr SettingRange closed(double lo, double hi) { return {lo, hi}; }
  static constexpr SettingRange at_least(double lo) { return {.min = lo}; }
  static constexpr SettingRange above(double lo) { return {.min = lo, .min_open = true}; }
  static constexpr SettingRange half_open(double lo, double hi) { return {lo, hi, false, true}; }  // [lo, hi)

  bool contains(double v) const;
  bool bounded() const;
  // "must be between 1 and 16384", "must be at least 0", "must be in [0, 1)";
  // with no bound, "must be a finite number".
  std::string rule() const;
};

enum class SettingKind {
  integer,     // an int in decimal
  unsigned64,  // a uint64_t in decimal (the seed)
  real,        // a float; finite, checked after rounding to float
  choice,      // one of the row's names
  toggle,      // on|off (true|false and 1|0 too)
  vec3,        // x,y,z
  text,        // anything; the row's user parses it (--env)
};

// What a setting is, apart from where it is kept: enough to parse, check,
// print and offer it.
struct SettingSpec {
  std::string key;        // --KEY on the command line, `set KEY` in scripts
  std::string json;       // its name in report JSON ("": not written)
  std::string help;       // the command line's help
  SettingKind kind = SettingKind::real;
  SettingRange range;     // integer, unsigned64, real
  // The panel's slider spans the usual values, within range; Ctrl+click
  // typing takes the whole range (ui_panel.h, panel_range). Unset: range.
  std::optional<SettingRange> slider;
  std::vector<std::string> names;  // choice, toggle
  std::string type_name;  // the command line's placeholder ("": from the kind)
};

// A value parsed by its spec: int (integer), uint64_t (unsigned64), float
// (real), std::string (choice: one of the names; text), bool (toggle), vec3.
using SettingValue = std::variant<int, uint64_t, float, std::string, bool, vec3>;

struct ParsedSetting {
  std::optional<SettingValue> value;
  std::string error;  // when no value: "must be at least 0, got -1", "expected bsdf|nee|mis, got 'x'"
};
// `text` as the spec takes it, or why not. The command line's checks and the
// script's `set` both come here, so they accept the same values.
ParsedSetting parse_setting(const SettingSpec& spec, std::string_view text);
// Whether `v` is in the spec's range, after rounding to float for a real.
bool in_range(const SettingSpec& spec, double v);
// "0.25", "-1", "mis", "on", "1,2,3": what parse_setting takes back.
std::string format_setting_value(const SettingValue& v);
// A number with up to 9 significant digits (what round-trips a float).
std::string format_number(double v);
// "x,y,z" <-> vec3: three finite numbers.
std::optional<vec3> parse_vec3(std::string_view text);
std::string format_vec3(const vec3& v);

// The rows of the render settings, in the order of the command line's help.
// A row whose value lives outside RenderSettings (the camera, Embree's
// options, the environment, the --nee alias) has no field; its users apply
// it by id.
enum class SettingId {
  width, height, spp,
  eye, target, up, fov, aperture, focus_distance, camera,
  light_sampling, nee, robust_traversal, quads, bvh_quality,
  rr, rr_start, max_bounces, min_bounces,
  filter, sampler, path_loop,
  env, env_rotate, env_scale, sun_elevation, sun_azimuth, turbidity,
  seed, threads,
};

// An enum member of RenderSettings, through its name table.
struct ChoiceField {
  std::function<std::string(const RenderSettings&)> get;
  std::function<void(RenderSettings&, const std::string&)> set;  // a name of the row
};
using SettingField = std::variant<std::monostate, int RenderSettings::*, float RenderSettings::*,
                                  uint64_t RenderSettings::*, ChoiceField>;

struct SettingRow {
  SettingId id;
  SettingSpec spec;
  SettingField field;   // monostate: kept elsewhere, applied by id
  bool script = true;   // `set KEY` takes it (the image size, spp and Embree's are the command line's)
};

// A table's rows, checked to stand in id order (row lookup by id indexes).
template <class Row>
std::vector<Row> rows_in_id_order(std::vector<Row> rows) {
  for (size_t i = 0; i < rows.size(); ++i)
    if (size_t(rows[i].id) != i) std::abort();  // a row out of place: the table is wrong
  return rows;
}
// The row of `key` in a table, or null.
template <class Row>
const Row* find_row(std::span<const Row> rows, std::string_view key) {
  for (const Row& row : rows)
    if (row.spec.key == key) return &row;
  return nullptr;
}

std::span<const SettingRow> setting_rows();
const SettingRow& setting_row(SettingId id);
const SettingRow* find_setting_row(std::string_view key);

// The row's field (rows with a field only).
SettingValue get_setting(const SettingRow& row, const RenderSettings& s);
void set_setting(const SettingRow& row, RenderSettings& s, const SettingValue& v);
// "KEY must be RULE, got VALUE" when the field is outside its row.
std::optional<std::string> check_setting(const SettingRow& row, const RenderSettings& s);

}  // namespace pv
