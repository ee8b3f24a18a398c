#include "key_actions.h"

#include "script.h"

#include <algorithm>
#include <cctype>

namespace pv {

const std::vector<std::string>& key_names() {
  static const std::vector<std::string> names = {"F", "R", "S", "F12", "C", "Space", "N", "B",
                                                 "V", "T", "+", "-",   "[", "]",     "O", "Tab", "Ctrl+Q"};
  return names;
}

std::string canonical_key_name(const std::string& name) {
  auto lower = [](std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
  };
  for (const std::string& k : key_names())
    if (lower(k) == lower(name)) return k;
  return "";
}

void step_single_term(RenderSettings& s, int step) {
  const bool single = s.min_bounces == s.max_bounces;
  const int term = std::clamp(single ? s.min_bounces + step : s.min_bounces, 0, kMaxBounceSetting);
  s.min_bounces = s.max_bounces = term;
}

bool press_key(const std::string& name, ViewParams& p, PanelActions& a) {
  const std::string k = canonical_key_name(name);
  const SettingRange& stops = view_setting_row(ViewSettingId::exposure).spec.range;
  if (k == "F") a.frame_scene = true;
  else if (k == "R") a.reset_camera = true;
  else if (k == "S" || k == "F12") a.screenshot = true;
  else if (k == "C") a.copy_command = true;
  else if (k == "Space") p.paused = !p.paused;
  else if (k == "N") p.settings.light_sampling = next_in_table(p.settings.light_sampling);
  else if (k == "B") p.compare = !p.compare;
  else if (k == "V") p.view = next_in_table(p.view);
  else if (k == "T") p.display.tonemap = next_in_table(p.display.tonemap);
  else if (k == "+") p.display.exposure = float(std::min(p.display.exposure + 0.5, stops.max));
  else if (k == "-") p.display.exposure = float(std::max(p.display.exposure - 0.5, stops.min));
  else if (k == "[") step_single_term(p.settings, -1);
  else if (k == "]") step_single_term(p.settings, +1);
  else if (k == "O") p.show_overlay = !p.show_overlay;
  else if (k == "Tab") p.show_panel = !p.show_panel;
  else if (k == "Ctrl+Q") a.quit = true;
  else return false;
  return true;
}

}  // namespace pv
