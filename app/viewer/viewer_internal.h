// The viewer's window class, shared by the files that implement it:
// viewer.cpp (the window and its frame loop, input, overlay, the render
// session's settings), viewer_loading.cpp (a scene loaded in the background,
// then swapped in), viewer_screenshots.cpp (the screenshot queue) and
// viewer_script.cpp (a --script run against the live window). Not for use
// outside app/viewer.
#pragma once

#include "bundled_scenes.h"
#include "display.h"
#include "load/open_scene.h"
#include "render_session.h"
#include "screenshot.h"
#include "script.h"
#include "ui_panel.h"
#include "view_params.h"

#include <chrono>
#include <deque>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

struct GLFWwindow;

namespace pv {

using Clock = std::chrono::steady_clock;

template <class T>
bool is_ready(const std::future<T>& f) {
  return f.valid() && f.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
}

// A scene with what the viewer keeps about it.
struct LoadedScene {
  std::shared_ptr<const PreparedScene> prepared;
  std::string path;
  CameraSpec camera;  // its starting camera (R resets to it)
};

struct LoadResult {
  std::optional<LoadedScene> scene;
  std::optional<std::string> environment_notice;  // OpenedScene's
  std::string error;
  double seconds = 0.0;
};

struct ScreenshotRequest {
  std::shared_ptr<const SessionFrame> frame;
  DisplayOptions display;
  std::string target;  // folder or file, see screenshot_paths()
};

// Shared between the GLFW callbacks and the loop (window thread only).
struct InputEvents {
  double wheel = 0.0;
  std::vector<std::string> dropped;
  bool any = false;  // an input or window event since the loop last looked
};

// Wakes the window's event loop from any thread (glfwPostEmptyEvent): the
// render session calls it when it hands over a pass or changes state.
void wake_event_loop();

class Viewer {
 public:
  // The window opens at once; the scene loads in the background while the
  // window shows its progress. If it cannot be loaded, run() says why and
  // returns 2.
  Viewer(GLFWwindow* window, const SceneOptions& scene, const ViewParams& params, std::optional<Script> script)
      : window_(window), embree_(scene.embree), params_(params), script_(std::move(script)) {
    start_loading(scene);
  }

  int run();
  InputEvents& events() { return events_; }

 private:
  // viewer.cpp: the window, input and the render session.
  void log(const std::string& text, bool error = false);
  DisplayOptions display_options() const;
  void receive_frame();
  void handle_mouse(float viewport_width, float window_height);
  void handle_keys();
  // Focuses the lens on the surface under viewport point (fx, fy), fractions
  // of its width and height: ctrl+click, the script's `focus-at`.
  void focus_at(float fx, float fy);
  void handle_actions(const PanelActions& a);
  void camera_changed() { last_camera_change_ = Clock::now(); }
  void poll_background_work();
  // The loop draws a frame only when one is needed; in between it sleeps.
  bool needs_frame();
  bool must_keep_drawing() const;  // a drag, a widget in use, a load, a screenshot, a script's frame count
  std::optional<Clock::time_point> next_deadline() const;  // a timed change on screen
  void wait_until_needed();
  void copy_render_command();
  void apply_params(int viewport_w, int viewport_h, bool restart);
  bool fits_in_memory(const glm::ivec3& footprint);  // (width, height, sides); says why not, once per size
  void draw_overlay(float viewport_width, float viewport_height);

  // viewer_loading.cpp: opening scenes.
  bool open_file(const std::string& path);  // false: refused (a load is running)
  void start_loading(const SceneOptions& options);
  void draw_loading(float viewport_width, float viewport_height);
  void poll_loading();  // a finished load: swap the scene in, or say why not

  // viewer_screenshots.cpp: saving the displayed image, one file set at a time.
  void request_screenshot(const std::string& target);
  void poll_screenshots();

  // viewer_script.cpp: the --script interpreter.
  bool step_script();  // false: the script asked to quit
  bool run_command(const ScriptCommand& c);  // true: done, false: wait and retry next frame
  bool write_state(const std::string& path);
  void script_failed(const std::string& text);

  GLFWwindow* window_;
  LoadedScene scene_;  // no prepared scene until the first load is done
  EmbreeOptions embree_;  // the command line's, for every scene opened
  std::shared_ptr<LoadProgress> load_progress_;
  std::string initial_error_;  // why the command line's scene could not be loaded
  ViewParams params_;
  std::optional<Script> script_;
  size_t script_pc_ = 0;
  int wait_frames_left_ = -1;
  bool script_waiting_screenshot_ = false;
  bool script_waiting_load_ = false;
  bool script_load_nowait_ = false;  // a script's `open FILE nowait` is loading
  bool script_waiting_capture_ = false;
  int script_resize_frames_ = -1;  // frames a script's `resize` has waited, -1: none waiting
  int script_failures_ = 0;  // script commands that failed: the exit status is then 1
  bool script_set_pending_ = false;  // a script's `set` not yet applied by apply_params
  std::optional<Clock::time_point> script_wait_until_;  // a script's `wait-seconds` ends then
  glm::ivec3 accepted_footprint_{0, 0, 0};  // (width, height, sides) rendered at
  glm::ivec3 refused_footprint_{0, 0, 0};   // the last one too large for memory
  bool quit_ = false;

  RenderSession session_{wake_event_loop};
  std::optional<RenderJob> job_;  // what the session renders
  uint64_t restarts_ = 0;
  std::shared_ptr<const SessionFrame> shown_;
  SessionState state_ = SessionState::idle;
  std::optional<Display> display_;

  Clock::time_point last_camera_change_ = Clock::now() - std::chrono::hours(1);
  int drag_button_ = -1;
  bool dragging_divider_ = false;
  InputEvents events_;

  std::future<LoadResult> loading_;
  std::string loading_path_;
  std::deque<ScreenshotRequest> screenshot_queue_;
  std::future<ScreenshotResult> screenshot_writing_;
  std::vector<std::string> screenshots_;  // saved PNGs
  std::string window_capture_;            // screenshot-window target, taken after drawing
  std::vector<BundledScene> bundled_ = find_bundled_scenes(bundled_scene_folders());

  PanelState panel_state_;
  std::vector<LogLine> log_;
  std::string message_;
  bool message_is_error_ = false;
  Clock::time_point message_time_;
  std::string last_error_;
  float ui_fps_ = 0.0f;
  int viewport_w_ = 1, viewport_h_ = 1;
  int window_w_ = 0, window_h_ = 0;  // this frame's window size, in screen units
  uint64_t frames_drawn_ = 0;
  int settle_frames_ = 0;  // frames still to draw after an event (ImGui settles over a few)
  uint64_t nonfinite_earlier_ = 0;  // non-finite samples of the jobs before shown_'s
};

}  // namespace pv
