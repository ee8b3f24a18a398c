// Viewer automation: a small line-based command script (for tests and demos),
// parsed and checked completely before the window opens. One command a line,
// '#' starts a comment:
//   wait-frames N | wait-spp N | wait-seconds S | orbit DX DY | dolly F |
//   pan DX DY | frame | focus-at FX FY |
//   reset-camera | set KEY VALUE | pause | resume | resize W H |
//   screenshot [PATH] | screenshot-window PATH | dump-state PATH | open PATH |
//   open-bundled NAME | key NAME | copy-command | echo TEXT | quit
// `key NAME` presses a shortcut (key_names()); `open-bundled NAME` opens a
// scene of the panel's Scenes list (the name is checked when it runs).
#pragma once

#include "render/setting_table.h"
#include "view_params.h"

#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace pv {

// "FILE:LINE: what is wrong".
class ScriptError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ScriptCommand {
  int line = 0;
  std::string name;
  std::vector<std::string> args;
};

struct Script {
  std::string name;
  std::vector<ScriptCommand> commands;
};

// Throws ScriptError on an unknown command, a wrong argument count, or an
// argument that is not what the command takes.
Script parse_script(const std::string& text, const std::string& name);
// Reads and parses a file; throws ScriptError if it cannot be read.
Script load_script(const std::string& path);

// The viewer's own settings (the display, the split view, when to stop, the
// panel), as rows like the render settings' (render/setting_table.h).
enum class ViewSettingId {
  exposure, tonemap, view, scale, preview, compare, compare_left, compare_right, split,
  target_spp, target_time, forever, paused, panel, overlay, path_lengths,
};
struct ViewSettingRow {
  ViewSettingId id;
  SettingSpec spec;
};
std::span<const ViewSettingRow> view_setting_rows();
const ViewSettingRow& view_setting_row(ViewSettingId id);

// The keys `set KEY VALUE` takes: the render settings' rows it offers
// (SettingRow::script), then the viewer's.
const std::vector<std::string>& setting_keys();

// Applies `set KEY VALUE` to params. Returns the error for an unknown key, a
// malformed value, or a combination that validate() rejects (params are then
// left unchanged).
std::optional<std::string> apply_setting(ViewParams& params, const std::string& key, const std::string& value);

// Number parsing shared with the command executor: the whole text must be a
// finite number.
std::optional<double> parse_number(const std::string& text);
std::optional<long long> parse_integer(const std::string& text);

}  // namespace pv
