// A --script run against the live window: a few commands per frame, each
// done at once or waiting (for samples, frames, a load, a screenshot), and
// dump-state's JSON.
#include "viewer_internal.h"

#include "convergence_plot.h"
#include "file_util.h"
#include "key_actions.h"
#include "orbit_camera.h"
#include "report.h"

#include <GLFW/glfw3.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <exception>
#include <fstream>

namespace pv {

namespace {

// This process's resident memory (VmRSS of /proc/self/status) in KiB; -1
// where that is not available.
long long resident_kib() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::atoll(line.c_str() + 6);
  return -1;
}

}  // namespace

void Viewer::script_failed(const std::string& text) {
  ++script_failures_;
  log(text, true);
}

bool Viewer::write_state(const std::string& path) {
  nlohmann::json sides = nlohmann::json::array();
  if (shown_) {
    for (const SideFrame& s : shown_->sides) {
      sides.push_back({{"light_sampling", to_string(s.light_sampling)},
                       {"light_sampling_active", to_string(s.light_sampling_active)},
                       {"width", s.width},
                       {"height", s.height},
                       {"spp", s.stats.passes},
                       {"seconds", s.stats.seconds},
                       {"paths", s.stats.paths},
                       {"extension_rays", s.stats.extension_rays},
                       {"shadow_rays", s.stats.shadow_rays},
                       {"nonfinite_samples", s.stats.nonfinite},
                       {"relative_error", s.error},
                       {"relmse", s.relmse},
                       {"convergence_points", s.convergence.size()},
                       {"convergence_slope", fit_loglog_slope(s.convergence).value_or(0.0)}});
      // The path-length count (the chart's), when there is one: its paths
      // and those of the passes since it began, which it must equal.
      if (s.path_lengths)
        sides.back()["path_lengths"] = {{"counted_paths", s.path_lengths->alive[0]},
                                        {"paths_since_start", s.stats.paths - s.path_lengths_from.paths},
                                        {"from_spp", s.path_lengths_from.passes}};
    }
  }
  uint64_t nonfinite_total = nonfinite_earlier_;
  if (shown_)
    for (const SideFrame& s : shown_->sides) nonfinite_total += s.stats.nonfinite;
  nlohmann::json log_lines = nlohmann::json::array();
  for (const LogLine& l : log_) log_lines.push_back(l.text);
  nlohmann::json bundled = nlohmann::json::array();
  for (const BundledScene& b : bundled_) bundled.push_back({{"name", b.name}, {"path", b.path}});
  const nlohmann::json state = {
      {"scene", scene_.path},
      {"bvh_quality", scene_.prepared ? to_string(scene_.prepared->embree->quality()) : ""},
      {"loading", loading_.valid()},
      {"loading_stage", loading_.valid() && load_progress_ ? describe(load_progress_->stage.load()) : ""},
      {"loading_fraction", loading_.valid() && load_progress_ ? load_progress_->fraction.load() : 0.0f},
      {"generation", session_.generation()},
      {"restarts", restarts_},
      {"displayed_generation", shown_ ? shown_->generation : 0},
      {"displayed_is_current", shown_ && shown_->generation == session_.generation()},
      {"preview", shown_ && shown_->preview},
      {"spp", shown_ ? shown_->spp() : 0},
      {"state", to_string(state_)},
      {"settings", to_json(params_.settings)},
      {"camera", to_json(params_.camera)},
      {"view", to_string(params_.view)},
      {"exposure", params_.display.exposure},
      {"tonemap", to_string(params_.display.tonemap)},
      {"compare", params_.compare},
      {"compare_left", to_string(params_.compare_left)},
      {"compare_right", to_string(params_.compare_right)},
      {"split", params_.split},
      {"paused", params_.paused},
      {"panel", params_.show_panel},
      {"overlay", params_.show_overlay},
      {"resolution_scale", params_.resolution_scale},
      {"viewport", {viewport_w_, viewport_h_}},
      {"sides", sides},
      {"frames", frames_drawn_},
      {"path_length_chart", params_.show_panel && params_.show_path_lengths},
      {"nonfinite_samples_total", nonfinite_total},
      {"rss_kib", resident_kib()},
      {"screenshots", screenshots_},
      {"bundled_scenes", bundled},
      {"last_error", last_error_},
      {"log", log_lines}};
  const std::string text = state.dump(2) + "\n";
  try {
    write_file_atomic(path, text.data(), text.size());
  } catch (const std::exception& e) {
    log("dump-state: " + std::string(e.what()), true);
    return false;
  }
  return true;
}

bool Viewer::run_command(const ScriptCommand& c) {
  const auto& a = c.args;
  auto num = [&](size_t i) { return float(*parse_number(a[i])); };
  auto count = [&](size_t i) { return *parse_integer(a[i]); };
  const std::string where = script_->name + ":" + std::to_string(c.line) + ": ";

  if (c.name == "wait-frames") {
    if (wait_frames_left_ < 0) wait_frames_left_ = int(count(0));
    if (wait_frames_left_-- > 0) return false;
    wait_frames_left_ = -1;
  } else if (c.name == "wait-seconds") {
    // Wall time, with the window drawing only what needs drawing.
    if (!script_wait_until_)
      script_wait_until_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                              std::chrono::duration<double>(*parse_number(a[0])));
    if (Clock::now() < *script_wait_until_) return false;
    script_wait_until_.reset();
  } else if (c.name == "wait-spp") {
    // Full resolution, current settings, enough samples; or the render stopped.
    const bool current = shown_ && job_ && shown_->generation == session_.generation() && !job_->preview;
    if (!current) return false;
    if (shown_->spp() < uint64_t(count(0))) {
      if (state_ != SessionState::paused && state_ != SessionState::finished) return false;
      log(where + "wait-spp: the render " + to_string(state_) + " at " + std::to_string(shown_->spp()) + " spp");
    }
  } else if (c.name == "orbit") {
    params_.camera = orbit(params_.camera, num(0), num(1));
    camera_changed();
  } else if (c.name == "dolly") {
    params_.camera = dolly(params_.camera, num(0));
    camera_changed();
  } else if (c.name == "pan") {
    params_.camera = pan(params_.camera, num(0), num(1));
    camera_changed();
  } else if (c.name == "focus-at") {
    focus_at(num(0), num(1));
  } else if (c.name == "frame") {
    PanelActions frame;
    frame.frame_scene = true;
    handle_actions(frame);
  } else if (c.name == "reset-camera") {
    PanelActions reset;
    reset.reset_camera = true;
    handle_actions(reset);
  } else if (c.name == "set") {
    const CameraSpec before = params_.camera;
    if (auto err = apply_setting(params_, a[0], a[1])) script_failed(where + *err);
    else script_set_pending_ = true;  // what apply_params finds wrong (an unreadable map) fails it too
    if (!(before.eye == params_.camera.eye && before.target == params_.camera.target)) camera_changed();
  } else if (c.name == "pause" || c.name == "resume") {
    params_.paused = c.name == "pause";
  } else if (c.name == "resize") {
    // The window system resizes in its own time, under load some frames
    // later: wait until this frame's window has the size, so the commands
    // after it see the render restarted at it (else a `wait-spp` could be
    // met by the old size's render, and a screenshot catch that).
    const int w = int(count(0)) + (params_.show_panel ? int(kPanelWidth) : 0), h = int(count(1));
    constexpr int kResizeWaitFrames = 600;
    if (script_resize_frames_ < 0) {
      glfwSetWindowSize(window_, w, h);
      script_resize_frames_ = 0;
    }
    const bool resized = window_w_ == w && window_h_ == h;
    if (!resized && ++script_resize_frames_ < kResizeWaitFrames) return false;
    if (!resized)
      script_failed(where + "resize: the window is still " + std::to_string(window_w_) + " x " +
                    std::to_string(window_h_) + " after " + std::to_string(kResizeWaitFrames) + " frames, not " +
                    std::to_string(w) + " x " + std::to_string(h));
    script_resize_frames_ = -1;
  } else if (c.name == "screenshot") {
    // Wait for the first finished pass, issue it once, then wait until every
    // queued screenshot is written.
    if (!script_waiting_screenshot_) {
      if (!shown_ || shown_->sides.empty()) {
        if (state_ != SessionState::paused) return false;
        script_failed(where + "screenshot: paused before the first pass finished: nothing to save");
        return true;
      }
      request_screenshot(a.empty() ? "" : a[0]);
      script_waiting_screenshot_ = true;
    }
    if (!screenshot_queue_.empty() || screenshot_writing_.valid()) return false;
    script_waiting_screenshot_ = false;
  } else if (c.name == "screenshot-window") {
    // Captured after this frame is drawn; wait for it.
    if (!script_waiting_capture_) {
      window_capture_ = a[0];
      script_waiting_capture_ = true;
    }
    if (!window_capture_.empty()) return false;
    script_waiting_capture_ = false;
  } else if (c.name == "dump-state") {
    if (!write_state(a[0])) ++script_failures_;
  } else if (c.name == "wait-loaded") {
    if (loading_.valid()) return false;
  } else if (c.name == "open" && a.size() == 2) {
    // `open FILE nowait`: the script goes on while the scene loads.
    if (a[1] != "nowait") {
      script_failed(where + "open: the second word can only be 'nowait', got '" + a[1] + "'");
      return true;
    }
    if (open_file(a[0])) script_load_nowait_ = true;
    else ++script_failures_;  // open_file said why
  } else if (c.name == "open" || c.name == "open-bundled") {
    if (!script_waiting_load_) {
      bool started = false;
      if (c.name == "open") {
        started = open_file(a[0]);
      } else if (const BundledScene* b = find_scene_by_name(bundled_, a[0])) {
        panel_state_.open_path = b->path;
        started = open_file(b->path);
      } else {
        std::string known;
        for (const BundledScene& s : bundled_) known += (known.empty() ? "" : ", ") + s.name;
        script_failed(where + "open-bundled: no bundled scene '" + a[0] + "' (have: " +
                      (known.empty() ? "none" : known) + ")");
        return true;
      }
      if (!started) {
        ++script_failures_;  // open_file said why
        return true;
      }
      script_waiting_load_ = true;
    }
    if (loading_.valid()) return false;
    script_waiting_load_ = false;
  } else if (c.name == "key") {
    PanelActions keyed;
    press_key(a[0], params_, keyed);
    handle_actions(keyed);
  } else if (c.name == "copy-command") {
    copy_render_command();
  } else if (c.name == "echo") {
    std::string text;
    for (const std::string& w : a) text += (text.empty() ? "" : " ") + w;
    log(text);
  } else if (c.name == "quit") {
    quit_ = true;
  }
  return true;
}

bool Viewer::step_script() {
  if (!script_ || !scene_.prepared) return true;  // a script starts on the loaded scene
  // Several commands per frame, up to the first one that waits.
  for (int budget = 0; budget < 64 && script_pc_ < script_->commands.size() && !quit_; ++budget) {
    if (!run_command(script_->commands[script_pc_])) break;
    ++script_pc_;
    // A change takes effect (restart) at the end of this frame; waiting
    // commands see it from the next one.
    if (script_pc_ < script_->commands.size() && script_->commands[script_pc_].name.rfind("wait", 0) == 0) break;
  }
  return !quit_;
}

}  // namespace pv
