// The window: GLFW + OpenGL + ImGui set up, the frame loop, mouse and keys,
// the overlay, and the settings that restart the render session.
#include "viewer.h"

#include "viewer_internal.h"

#include "key_actions.h"
#include "memory_check.h"
#include "orbit_camera.h"
#include "view_image.h"

#include <epoxy/gl.h>
// epoxy first: GLFW must not pull in its own GL header.
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace pv {

namespace {

// How long after the last camera motion the preview resolution is kept.
constexpr double kPreviewHoldSeconds = 0.15;
constexpr double kTargetFrameSeconds = 1.0 / 60.0;
constexpr double kMessageSeconds = 6.0;
constexpr size_t kMaxLogLines = 200;
// Frames drawn after an event: ImGui takes a couple to settle (a click's
// effect, a hover, a header opening).
constexpr int kSettleFrames = 3;
// The longest sleep between looks at what needs a frame: a wake that went
// missing costs at most this much delay, and no frame.
constexpr double kLongestSleepSeconds = 0.5;

}  // namespace

void wake_event_loop() { glfwPostEmptyEvent(); }

void Viewer::log(const std::string& text, bool error) {
  std::fprintf(stderr, "pathview view: %s%s\n", error ? "error: " : "", text.c_str());
  log_.push_back({text, error});
  if (log_.size() > kMaxLogLines) log_.erase(log_.begin());
  message_ = text;
  message_is_error_ = error;
  message_time_ = Clock::now();
  if (error) last_error_ = text;
  settle_frames_ = kSettleFrames;  // the log and the toast show it
}

DisplayOptions Viewer::display_options() const {
  return {params_.view, params_.display, params_.compare ? params_.split : -1.0f};
}

void Viewer::receive_frame() {
  // State first: once it says finished/paused, latest() is the final frame.
  state_ = session_.state();
  auto latest = session_.latest();
  if (latest && latest != shown_) {
    if (shown_ && shown_->generation != latest->generation)
      for (const SideFrame& s : shown_->sides) nonfinite_earlier_ += s.stats.nonfinite;
    display_->upload(*latest);
    shown_ = std::move(latest);
  }
}

void Viewer::handle_mouse(float viewport_width, float window_height) {
  ImGuiIO& io = ImGui::GetIO();
  const ImVec2 m = io.MousePos;
  const bool over_viewport = !io.WantCaptureMouse && m.x >= 0 && m.x < viewport_width && m.y >= 0 &&
                             m.y < window_height;
  const float divider_x = params_.split * viewport_width;

  // A drag starts only on the viewport, never on the panel; ctrl+click
  // starts none, it focuses.
  if (drag_button_ < 0 && over_viewport) {
    for (int b = 0; b < 3; ++b) {
      if (!ImGui::IsMouseClicked(b)) continue;
      if (b == 0 && io.KeyCtrl) {
        focus_at(m.x / viewport_width, m.y / window_height);
        break;
      }
      drag_button_ = b;
      dragging_divider_ = b == 0 && params_.compare && std::abs(m.x - divider_x) < 6.0f;
      break;
    }
  }
  if (drag_button_ >= 0 && !ImGui::IsMouseDown(drag_button_)) {
    drag_button_ = -1;
    dragging_divider_ = false;
  }
  const ImVec2 d = io.MouseDelta;
  if (drag_button_ >= 0 && (d.x != 0.0f || d.y != 0.0f)) {
    const bool shift = io.KeyShift;
    if (dragging_divider_) {
      params_.split = std::clamp(m.x / viewport_width, 0.0f, 1.0f);
    } else if (drag_button_ == 2 || (drag_button_ == 0 && shift)) {
      params_.camera = pan(params_.camera, d.x / window_height, d.y / window_height);
      camera_changed();
    } else if (drag_button_ == 0) {
      params_.camera = orbit(params_.camera, d.x * kOrbitDegPerPixel, d.y * kOrbitDegPerPixel);
      camera_changed();
    } else if (drag_button_ == 1) {
      params_.camera = dolly(params_.camera, std::exp(d.y * kDollyPerPixel));
      camera_changed();
    }
  }
  if (events_.wheel != 0.0 && over_viewport) {
    params_.camera = dolly(params_.camera, std::pow(kDollyPerWheelStep, float(events_.wheel)));
    camera_changed();
  }
  events_.wheel = 0.0;
  // Keep the preview while a camera drag is held still.
  if (drag_button_ >= 0 && !dragging_divider_) camera_changed();
  if (params_.compare && (dragging_divider_ || (drag_button_ < 0 && over_viewport &&
                                                    std::abs(m.x - divider_x) < 6.0f)))
    ImGui::SetMouseCursor(ImGuiMouseCursor_ResizeEW);
}

void Viewer::focus_at(float fx, float fy) {
  if (!scene_.prepared) return;
  const RenderSettings& s = params_.settings;
  const Camera camera(params_.camera, s.width, s.height);
  const auto depth = surface_depth(*scene_.prepared->embree, camera, fx * float(s.width), fy * float(s.height));
  if (!depth) {
    log("focus: nothing under the cursor; the focus stays at " + format_number(focus_distance_of(params_.camera)));
    return;
  }
  params_.camera.focus_distance = *depth;
  char text[128];
  std::snprintf(text, sizeof text, "focus distance %.6g (the surface under the cursor)%s", double(*depth),
                params_.camera.aperture > 0.0f ? "" : "; with no aperture the image stays sharp everywhere");
  log(text);
}

void Viewer::handle_keys() {
  ImGuiIO& io = ImGui::GetIO();
  if (io.WantCaptureKeyboard) return;
  // GLFW key -> the shortcut's name (press_key does the rest, as for `key NAME`).
  struct Binding {
    int key;
    const char* name;
    bool repeat;  // held down: repeats
  };
  static constexpr Binding kBindings[] = {
      {GLFW_KEY_F, "F", false},          {GLFW_KEY_R, "R", false},     {GLFW_KEY_S, "S", false},
      {GLFW_KEY_F12, "F12", false},      {GLFW_KEY_C, "C", false},     {GLFW_KEY_SPACE, "Space", false},
      {GLFW_KEY_N, "N", false},          {GLFW_KEY_B, "B", false},     {GLFW_KEY_V, "V", false},
      {GLFW_KEY_T, "T", false},          {GLFW_KEY_EQUAL, "+", true},  {GLFW_KEY_KP_ADD, "+", true},
      {GLFW_KEY_MINUS, "-", true},       {GLFW_KEY_KP_SUBTRACT, "-", true},
      {GLFW_KEY_LEFT_BRACKET, "[", true}, {GLFW_KEY_RIGHT_BRACKET, "]", true},
      {GLFW_KEY_O, "O", false},          {GLFW_KEY_TAB, "Tab", false},
  };
  PanelActions a;
  for (const Binding& b : kBindings)
    if (ImGui::IsKeyPressed(b.key, b.repeat)) press_key(b.name, params_, a);
  if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_Q, false)) press_key("Ctrl+Q", params_, a);
  handle_actions(a);
}

void Viewer::handle_actions(const PanelActions& a) {
  const float aspect = float(viewport_w_) / float(std::max(viewport_h_, 1));
  if (!scene_.prepared) {  // still loading the first scene
    if (a.quit) quit_ = true;
    return;
  }
  if (a.frame_scene) {
    params_.camera = frame_scene(params_.camera, scene_.prepared->scene.bounds, aspect);
    camera_changed();
  }
  if (a.reset_camera) {
    params_.camera = scene_.camera;
    camera_changed();
  }
  if (a.screenshot) request_screenshot("");
  if (a.copy_command) copy_render_command();
  if (!a.open_path.empty()) open_file(a.open_path);
  if (a.quit) quit_ = true;
}

void Viewer::poll_background_work() {
  poll_loading();
  poll_screenshots();
}

bool Viewer::must_keep_drawing() const {
  if (drag_button_ >= 0 || ImGui::IsAnyItemActive()) return true;  // orbiting, a slider held, typing
  for (const bool down : ImGui::GetIO().MouseDown)
    if (down) return true;
  // The progress bar, and background work that nothing wakes the loop for.
  if (loading_.valid() || !screenshot_queue_.empty() || screenshot_writing_.valid() || !window_capture_.empty())
    return true;
  // A script's command waits for frames, but for passes and time: those wake the loop.
  if (script_ && scene_.prepared && script_pc_ < script_->commands.size()) {
    const std::string& name = script_->commands[script_pc_].name;
    if (name != "wait-spp" && name != "wait-seconds") return true;
  }
  return false;
}

std::optional<Clock::time_point> Viewer::next_deadline() const {
  std::optional<Clock::time_point> first;
  auto consider = [&](Clock::time_point t) {
    if (!first || t < *first) first = t;
  };
  // The preview gives way to the full resolution once the camera rests.
  if (job_ && job_->preview)
    consider(last_camera_change_ + std::chrono::duration_cast<Clock::duration>(
                                       std::chrono::duration<double>(kPreviewHoldSeconds)));
  // The toast goes.
  const auto toast_end =
      message_time_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(kMessageSeconds));
  if (!message_.empty() && Clock::now() < toast_end) consider(toast_end);
  if (script_wait_until_) consider(*script_wait_until_);
  return first;
}

bool Viewer::needs_frame() {
  if (glfwWindowShouldClose(window_) || quit_) return true;
  if (events_.any) {
    events_.any = false;
    settle_frames_ = kSettleFrames;
  }
  if (settle_frames_ > 0 || must_keep_drawing()) return true;
  if (session_.latest() != shown_ || session_.state() != state_) return true;  // a pass, or a new state
  const auto deadline = next_deadline();
  return deadline && *deadline <= Clock::now();
}

void Viewer::wait_until_needed() {
  while (!needs_frame()) {
    double sleep = kLongestSleepSeconds;
    if (const auto deadline = next_deadline())
      sleep = std::clamp(std::chrono::duration<double>(*deadline - Clock::now()).count(), 0.001, sleep);
    glfwWaitEventsTimeout(sleep);  // events, and the render session's wake
  }
}

void Viewer::copy_render_command() {
  RenderSettings s = params_.settings;
  const uint64_t spp = shown_ ? shown_->spp() : 0;
  s.spp = params_.stop.kind == StopRule::Kind::at_spp ? params_.stop.target_spp : int(std::max<uint64_t>(spp, 1));
  const std::string cmd = to_render_command(scene_.path, s, params_.camera, "render.exr", embree_);
  glfwSetClipboardString(window_, cmd.c_str());
  log("copied to the clipboard: " + cmd);
}

void Viewer::apply_params(int viewport_w, int viewport_h, bool restart) {
  if (!scene_.prepared) return;  // the first scene is still loading
  // Render resolution follows the viewport.
  params_.settings.width = std::max(1, int(std::lround(float(viewport_w) * params_.resolution_scale)));
  params_.settings.height = std::max(1, int(std::lround(float(viewport_h) * params_.resolution_scale)));
  // A size (or a second side) the memory cannot hold keeps the previous
  // size; the display stretches it.
  const glm::ivec3 footprint(params_.settings.width, params_.settings.height, params_.compare ? 2 : 1);
  if (accepted_footprint_.z > 0 && footprint != accepted_footprint_ && !fits_in_memory(footprint)) {
    params_.settings.width = accepted_footprint_.x;
    params_.settings.height = accepted_footprint_.y;
    params_.compare = accepted_footprint_.z == 2;
  } else {
    accepted_footprint_ = footprint;
  }
  if (auto err = validate(params_.settings)) {
    // Only reachable through a bug elsewhere: keep rendering what we have.
    log("invalid settings: " + *err, true);
    if (job_) params_.settings = job_->settings;
    return;
  }
  const bool new_map = params_.settings.env_kind == EnvironmentKind::map &&
                       (!job_ || job_->settings.env_kind != EnvironmentKind::map ||
                        job_->settings.env_map != params_.settings.env_map);
  if (new_map) {
    // Read (or find in the cache) a newly chosen map here, so a bad file is
    // a message in the window and the previous environment stays. Only when
    // the choice changes: this runs on every frame's settings.
    try {
      load_environment_image(params_.settings.env_map);
    } catch (const EnvironmentError& e) {
      const std::string text = std::string("cannot use the environment map: ") + e.what();
      if (script_set_pending_) script_failed(text);  // a script's `set env FILE`
      else log(text, true);
      const RenderSettings previous = job_ ? job_->settings : default_app_settings();
      const bool previous_usable = previous.env_kind != EnvironmentKind::map || previous.env_map != params_.settings.env_map;
      params_.settings.env_kind = previous_usable ? previous.env_kind : EnvironmentKind::automatic;
      params_.settings.env_map = previous_usable ? previous.env_map : "";
    }
  }
  script_set_pending_ = false;
  const bool moving =
      drag_button_ >= 0 ||
      std::chrono::duration<double>(Clock::now() - last_camera_change_).count() < kPreviewHoldSeconds;

  RenderJob job{scene_.prepared, params_.settings, params_.camera, params_.compare, params_.compare_left, params_.compare_right,
                moving && params_.preview_while_moving && params_.preview_divisor > 1};
  if (job.preview) {
    job.settings.width = std::max(1, job.settings.width / params_.preview_divisor);
    job.settings.height = std::max(1, job.settings.height / params_.preview_divisor);
  }
  // Counting path lengths slows the passes: only while the chart is on
  // screen. Before a restart, so that an open chart counts its first pass.
  session_.set_path_length_stats(params_.show_panel && params_.show_path_lengths);
  if (restart || !job_ || !same_job(job, *job_)) {
    session_.start(job);
    job_ = std::move(job);
    ++restarts_;
  }
  session_.set_paused(params_.paused);
  session_.set_stop_rule(params_.stop);
}

bool Viewer::fits_in_memory(const glm::ivec3& footprint) {
  // The films, and (as for the command line's output image) the snapshot
  // handed to the window, per side.
  const RenderMemory need = estimate_render_memory(footprint.x, footprint.y, footprint.z, /*with_outputs=*/true, 0);
  const auto refusal = check_render_memory(footprint.x, footprint.y, need);
  if (!refusal) return true;
  if (footprint != refused_footprint_)
    log("keeping " + std::to_string(accepted_footprint_.x) + " x " + std::to_string(accepted_footprint_.y) + ": " +
            *refusal,
        true);
  refused_footprint_ = footprint;
  return false;
}

void Viewer::draw_overlay(float viewport_width, float viewport_height) {
  if (!params_.show_overlay) return;
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const SessionFrame* f = shown_.get();
  char buf[160];
  // Split view: the divider and each side's label.
  if (params_.compare && f && f->sides.size() > 1) {
    const float x = params_.split * viewport_width;
    dl->AddLine(ImVec2(x, 0), ImVec2(x, viewport_height), IM_COL32(255, 255, 255, 200), 2.0f);
    // Left label at the left edge, right label at the right edge (a row
    // lower if they would overlap).
    float left_end = 0.0f;
    for (int i = 0; i < 2; ++i) {
      const SideFrame& s = f->sides[size_t(i)];
      if (s.error >= 0)
        std::snprintf(buf, sizeof buf, "%s  %llu spp  err %.3g%%", light_sampling_label(s).c_str(),
                      (unsigned long long)s.stats.passes, 100.0 * s.error);
      else
        std::snprintf(buf, sizeof buf, "%s  %llu spp  err -", light_sampling_label(s).c_str(),
                      (unsigned long long)s.stats.passes);
      const ImVec2 size = ImGui::CalcTextSize(buf);
      ImVec2 pos = i == 0 ? ImVec2(7.0f, 6.0f) : ImVec2(std::max(viewport_width - size.x - 7.0f, 7.0f), 6.0f);
      if (i == 1 && pos.x < left_end + 12.0f) pos.y += size.y + 8.0f;
      left_end = pos.x + size.x;
      dl->AddRectFilled(ImVec2(pos.x - 4, pos.y - 3), ImVec2(pos.x + size.x + 4, pos.y + size.y + 3),
                        IM_COL32(0, 0, 0, 150), 3.0f);
      dl->AddText(pos, i == 0 ? kCompareLeftColor : kCompareRightColor, buf);
    }
  } else if (f && !f->sides.empty()) {
    const SideFrame& s = f->sides[0];
    std::snprintf(buf, sizeof buf, "%s  %llu spp  %s  %s%s", light_sampling_label(s).c_str(),
                  (unsigned long long)s.stats.passes, format_seconds(s.stats.seconds).c_str(), to_string(state_),
                  f->preview ? "  (preview)" : "");
    const ImVec2 size = ImGui::CalcTextSize(buf);
    dl->AddRectFilled(ImVec2(3, 3), ImVec2(size.x + 11, size.y + 9), IM_COL32(0, 0, 0, 150), 3.0f);
    dl->AddText(ImVec2(7, 6), IM_COL32(255, 255, 255, 230), buf);
  }
  if (!f) dl->AddText(ImVec2(7, 6), IM_COL32(255, 255, 255, 230), "rendering...");

  // The latest message (errors in red) as a toast at the bottom.
  const double age = std::chrono::duration<double>(Clock::now() - message_time_).count();
  if (!message_.empty() && age < kMessageSeconds) {
    ImGui::SetNextWindowPos(ImVec2(8.0f, viewport_height - 8.0f), ImGuiCond_Always, ImVec2(0.0f, 1.0f));
    ImGui::SetNextWindowSizeConstraints(ImVec2(0, 0), ImVec2(std::max(viewport_width - 16.0f, 50.0f), 200.0f));
    ImGui::SetNextWindowBgAlpha(0.85f);
    ImGui::Begin("##message", nullptr,
                 ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings |
                     ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav);
    ImGui::PushTextWrapPos(std::max(viewport_width - 40.0f, 50.0f));
    if (message_is_error_) ImGui::TextColored(ImVec4(1.0f, 0.45f, 0.35f, 1.0f), "%s", message_.c_str());
    else ImGui::TextUnformatted(message_.c_str());
    ImGui::PopTextWrapPos();
    ImGui::End();
  }
}

int Viewer::run() {
  display_.emplace();
  auto last_frame = Clock::now();

  while (!glfwWindowShouldClose(window_) && !quit_) {
    const auto frame_start = Clock::now();
    glfwPollEvents();
    int fb_w = 0, fb_h = 0, win_w = 0, win_h = 0;
    glfwGetFramebufferSize(window_, &fb_w, &fb_h);
    glfwGetWindowSize(window_, &win_w, &win_h);
    window_w_ = win_w;
    window_h_ = win_h;
    if (fb_w <= 0 || fb_h <= 0 || win_w <= 0 || win_h <= 0) {  // minimised
      glfwWaitEventsTimeout(0.1);
      continue;
    }
    const float px_per_unit = float(fb_w) / float(win_w);
    const float panel_units = params_.show_panel ? std::min(kPanelWidth, float(win_w) - 16.0f) : 0.0f;
    const float viewport_units = std::max(float(win_w) - panel_units, 1.0f);
    viewport_w_ = std::max(1, int(std::lround(viewport_units * px_per_unit)));
    viewport_h_ = fb_h;

    receive_frame();
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();

    PanelActions actions;
    if (params_.show_panel) {
      PanelInfo info{shown_.get(), state_,      scene_.path, loading_.valid(), ui_fps_,
                     viewport_w_,  viewport_h_, &log_,       &bundled_};
      const CameraSpec before = params_.camera;
      actions = draw_ui_panel(params_, panel_state_, info, float(win_w), float(win_h));
      if (before.fov_y_deg != params_.camera.fov_y_deg) camera_changed();
    }
    handle_mouse(viewport_units, float(win_h));
    handle_keys();
    handle_actions(actions);
    for (const std::string& path : events_.dropped) {
      panel_state_.open_path = path;
      open_file(path);
    }
    events_.dropped.clear();
    const size_t script_pc = script_pc_;
    if (!step_script()) quit_ = true;
    if (script_pc_ != script_pc) settle_frames_ = kSettleFrames;
    poll_background_work();
    draw_overlay(viewport_units, float(win_h));
    draw_loading(viewport_units, float(win_h));
    apply_params(viewport_w_, viewport_h_, actions.restart);

    glViewport(0, 0, fb_w, fb_h);
    glClearColor(0.08f, 0.08f, 0.09f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    display_->draw({0, 0, viewport_w_, viewport_h_}, display_options());
    ImGui::Render();
    glViewport(0, 0, fb_w, fb_h);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (!window_capture_.empty()) {
      try {
        write_png_rgb8(window_capture_, fb_w, fb_h, read_framebuffer(fb_w, fb_h));
        log("saved window capture " + window_capture_);
      } catch (const std::exception& e) {
        if (script_waiting_capture_) script_failed(std::string("cannot save the window capture: ") + e.what());
        else log(std::string("cannot save the window capture: ") + e.what(), true);
      }
      window_capture_.clear();
    }
    glfwSwapBuffers(window_);
    ++frames_drawn_;
    if (settle_frames_ > 0) --settle_frames_;

    // The rate the window draws at: display rate while busy, less as passes land, none asleep.
    const double dt = std::chrono::duration<double>(Clock::now() - last_frame).count();
    ui_fps_ = dt > 0 ? 0.9f * ui_fps_ + 0.1f * float(1.0 / dt) : ui_fps_;
    last_frame = Clock::now();
    // At most about 60 fps; events that arrive meanwhile are handled (and
    // wait for the next frame), the rest of the time belongs to the render
    // threads. Then sleep until something needs a frame.
    for (double left; (left = kTargetFrameSeconds - std::chrono::duration<double>(Clock::now() - frame_start).count()) > 0;)
      glfwWaitEventsTimeout(left);
    wait_until_needed();
  }
  // Let background writes finish so that no screenshot is cut short.
  if (screenshot_writing_.valid()) {
    const ScreenshotResult r = screenshot_writing_.get();
    if (!r.ok()) {
      if (script_waiting_screenshot_) script_failed(r.error);
      else log(r.error, true);
    }
  }
  if (loading_.valid()) loading_.wait();
  if (!initial_error_.empty()) {
    std::fprintf(stderr, "pathview view: %s\n", initial_error_.c_str());
    return 2;
  }
  // An automated run that failed a step must not look successful.
  if (script_failures_ > 0) {
    std::fprintf(stderr, "pathview view: %d script command%s failed; exit status 1\n", script_failures_,
                 script_failures_ == 1 ? "" : "s");
    return 1;
  }
  return 0;
}

namespace {

// GLFW reports errors through a C callback without user data, so its last
// message has to live in a function-local static.
std::string& glfw_error_text() {
  static std::string text = "unknown error";
  return text;
}
void on_glfw_error(int, const char* description) { glfw_error_text() = description ? description : "unknown error"; }

void on_scroll(GLFWwindow* w, double, double dy) {
  static_cast<Viewer*>(glfwGetWindowUserPointer(w))->events().wheel += dy;
  static_cast<Viewer*>(glfwGetWindowUserPointer(w))->events().any = true;
}

void on_drop(GLFWwindow* w, int count, const char** paths) {
  // The first file of the drop; the loader reports what it cannot read.
  if (count > 0) static_cast<Viewer*>(glfwGetWindowUserPointer(w))->events().dropped.push_back(paths[0]);
  static_cast<Viewer*>(glfwGetWindowUserPointer(w))->events().any = true;
}

// Any input or change of the window asks for frames (the loop sleeps
// otherwise); ImGui's backend reads the input itself.
void on_event(GLFWwindow* w) {
  if (auto* viewer = static_cast<Viewer*>(glfwGetWindowUserPointer(w))) viewer->events().any = true;
}
void on_key(GLFWwindow* w, int, int, int, int) { on_event(w); }
void on_char(GLFWwindow* w, unsigned) { on_event(w); }
void on_mouse_button(GLFWwindow* w, int, int, int) { on_event(w); }
void on_cursor_pos(GLFWwindow* w, double, double) { on_event(w); }
void on_cursor_enter(GLFWwindow* w, int) { on_event(w); }
void on_focus(GLFWwindow* w, int) { on_event(w); }
void on_size(GLFWwindow* w, int, int) { on_event(w); }
void on_refresh(GLFWwindow* w) { on_event(w); }
void on_iconify(GLFWwindow* w, int) { on_event(w); }

int no_window(const std::string& why) {
  std::fprintf(stderr,
               "pathview view: cannot open a window: %s\n"
               "No display is available (is DISPLAY set?). Render headless instead, e.g.\n"
               "  pathview render SCENE.obj --out image.png --spp 64\n",
               why.c_str());
  return 2;
}

}  // namespace

int run_viewer(const ViewCommand& cmd) {
  const SceneOptions& o = cmd.scene;
  if (auto err = validate(o.settings)) {
    std::fprintf(stderr, "pathview view: %s\n", err->c_str());
    return 2;
  }
  std::optional<Script> script;
  if (!cmd.script.empty()) {
    try {
      script = load_script(cmd.script);
    } catch (const ScriptError& e) {
      std::fprintf(stderr, "pathview view: %s\n", e.what());
      return 2;
    }
  }

  try {
    check_scene_path(o.scene_path);  // the rest of the load runs with the window open
  } catch (const SceneError& e) {
    std::fprintf(stderr, "pathview view: %s\n", e.what());
    return 2;
  }

  glfwSetErrorCallback(on_glfw_error);
  if (!glfwInit()) return no_window(glfw_error_text());
  struct GlfwTerminate {
    ~GlfwTerminate() { glfwTerminate(); }
  } glfw_terminate;

  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  // The viewport gets --width x --height; the panel sits to its right.
  const std::string title = "pathview - " + std::filesystem::path(o.scene_path).filename().string();
  GLFWwindow* window =
      glfwCreateWindow(o.settings.width + int(kPanelWidth), o.settings.height, title.c_str(), nullptr, nullptr);
  if (!window) return no_window("no OpenGL 3.3 core context: " + glfw_error_text());
  glfwMakeContextCurrent(window);
  glfwSwapInterval(1);

  ViewParams params;
  params.settings = o.settings;
  if (cmd.stop_at_spp) {
    params.stop.kind = StopRule::Kind::at_spp;
    params.stop.target_spp = o.settings.spp;
  }
  int status = 0;
  {
    Viewer viewer(window, o, params, std::move(script));
    glfwSetWindowUserPointer(window, &viewer);
    // Ours first: the ImGui backend chains to them.
    glfwSetScrollCallback(window, on_scroll);
    glfwSetDropCallback(window, on_drop);
    glfwSetKeyCallback(window, on_key);
    glfwSetCharCallback(window, on_char);
    glfwSetMouseButtonCallback(window, on_mouse_button);
    glfwSetCursorPosCallback(window, on_cursor_pos);
    glfwSetCursorEnterCallback(window, on_cursor_enter);
    glfwSetWindowFocusCallback(window, on_focus);
    glfwSetWindowSizeCallback(window, on_size);
    glfwSetFramebufferSizeCallback(window, on_size);
    glfwSetWindowRefreshCallback(window, on_refresh);
    glfwSetWindowIconifyCallback(window, on_iconify);

    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini in the user's folder
    ImGui::StyleColorsDark();
    ImGui::GetStyle().WindowRounding = 0.0f;
    ImGui_ImplGlfw_InitForOpenGL(window, true);
    ImGui_ImplOpenGL3_Init("#version 330 core");
    try {
      status = viewer.run();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "pathview view: %s\n", e.what());
      status = 1;
    }
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    glfwSetWindowUserPointer(window, nullptr);
  }
  glfwDestroyWindow(window);
  return status;
}

}  // namespace pv
