// The keyboard shortcuts by name: the window's key handler and the script's
// `key NAME` both call press_key, so a script (and a test) presses exactly
// what the user presses.
#pragma once

#include "ui_panel.h"
#include "view_params.h"

#include <string>
#include <vector>

namespace pv {

// "F", "R", "S", "F12", "C", "Space", "N", "B", "Tab", "O", "V", "T", "+", "-",
// "[", "]", "Ctrl+Q", in the order of the key table in docs/viewer.md.
const std::vector<std::string>& key_names();

// The key's name as key_names() spells it (letters in any case), or "".
std::string canonical_key_name(const std::string& name);

// Applies the key: edits to params, one-shot requests (screenshot, frame,
// quit, ...) to actions. False for a name that is no shortcut.
bool press_key(const std::string& name, ViewParams& params, PanelActions& actions);

// [ and ]: one path length alone (min = max bounces), the next shorter or
// longer one; from a range of lengths, its shortest.
void step_single_term(RenderSettings& s, int step);

}  // namespace pv
