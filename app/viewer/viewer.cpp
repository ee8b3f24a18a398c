#include "viewer.h"

#include "convergence_plot.h"
#include "bundled_scenes.h"
#include "display.h"
#include "key_actions.h"
#include "load/load_obj.h"
#include "memory_check.h"
#include "orbit_camera.h"
#include "render_session.h"
#include "report.h"
#include "screenshot.h"
#include "script.h"
#include "ui_panel.h"
#include "view_image.h"

#include <epoxy/gl.h>
// epoxy first: GLFW must not pull in its own GL header.
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>

#include <chrono>
#include <cstdio>
#include <deque>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <new>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace pv {

namespace {

using Clock = std::chrono::steady_clock;

// How long after the last camera motion the preview resolution is kept.
constexpr double kPreviewHoldSeconds = 0.15;
constexpr double kTargetFrameSeconds = 1.0 / 60.0;
constexpr double kMessageSeconds = 6.0;
constexpr size_t kMaxLogLines = 200;

// This process's resident memory (VmRSS of /proc/self/status) in KiB; -1
// where that is not available.
long long resident_kib() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::atoll(line.c_str() + 6);
  return -1;
}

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

// Loads and prepares a scene; the camera comes from `options` (overrides,
// else the scene's sidecar, else framing its bounds). Throws SceneError.
LoadedScene load_scene(const SceneOptions& options, LoadProgress* progress) {
  LoadedScene s;
  s.path = options.scene_path;
  Scene scene = load_obj(options.scene_path, nullptr, progress);
  EmbreeOptions embree = options.embree;
  if (!embree.quality) embree.quality = interactive_bvh_quality(scene.triangles.size());
  s.prepared = prepare_scene(std::move(scene), embree, progress);
  s.camera = resolve_camera(options, s.prepared->scene);
  if (auto err = validate(s.camera)) throw SceneError(options.scene_path + ": camera: " + *err);
  return s;
}

struct LoadResult {
  std::optional<LoadedScene> scene;
  std::string error;
  double seconds = 0.0;
};

// A load that takes longer than this starts with a preview-resolution pass,
// so that a large scene shows an image as soon as its BVH is built.
constexpr double kSlowLoadSeconds = 0.5;

struct ScreenshotRequest {
  std::shared_ptr<const SessionFrame> frame;
  DisplayOptions display;
  std::string target;  // folder or file, see screenshot_paths()
};

// Shared between the GLFW callbacks and the loop (window thread only).
struct InputEvents {
  double wheel = 0.0;
  std::vector<std::string> dropped;
};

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
  void log(const std::string& text, bool error = false);
  DisplayOptions display_options() const;
  void receive_frame();
  void handle_mouse(float viewport_width, float window_height);
  void handle_keys();
  void handle_actions(const PanelActions& a);
  void camera_changed() { last_camera_change_ = Clock::now(); }
  bool open_scene(const std::string& path);  // false: refused (a load is running)
  void start_loading(const SceneOptions& options);
  void draw_loading(float viewport_width, float viewport_height);
  void poll_background_work();
  void request_screenshot(const std::string& target);
  void copy_render_command();
  void apply_params(int viewport_w, int viewport_h, bool restart);
  bool step_script();  // false: the script asked to quit
  bool run_command(const ScriptCommand& c);  // true: done, false: wait and retry next frame
  bool write_state(const std::string& path);
  bool fits_in_memory(const glm::ivec3& footprint);  // (width, height, sides); says why not, once per size
  void script_failed(const std::string& text);
  void draw_overlay(float viewport_width, float viewport_height);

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
  int script_failures_ = 0;
  bool script_set_pending_ = false;  // a script's `set` not yet applied by apply_params
  glm::ivec3 accepted_footprint_{0, 0, 0};  // (width, height, sides) rendered at
  glm::ivec3 refused_footprint_{0, 0, 0};   // the last one too large for memory  // script commands that failed: the exit status is then 1
  bool quit_ = false;

  RenderSession session_;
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
  uint64_t nonfinite_earlier_ = 0;  // non-finite samples of the jobs before shown_'s
};

void Viewer::log(const std::string& text, bool error) {
  std::fprintf(stderr, "pathview view: %s%s\n", error ? "error: " : "", text.c_str());
  log_.push_back({text, error});
  if (log_.size() > kMaxLogLines) log_.erase(log_.begin());
  message_ = text;
  message_is_error_ = error;
  message_time_ = Clock::now();
  if (error) last_error_ = text;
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

  // A drag starts only on the viewport, never on the panel.
  if (drag_button_ < 0 && over_viewport) {
    for (int b = 0; b < 3; ++b) {
      if (!ImGui::IsMouseClicked(b)) continue;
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
  if (!a.open_path.empty()) open_scene(a.open_path);
  if (a.quit) quit_ = true;
}

bool Viewer::open_scene(const std::string& path) {
  if (loading_.valid()) {
    log("still loading " + loading_path_ + "; try again when it is done", true);
    return false;
  }
  SceneOptions options;
  options.scene_path = path;
  options.settings = params_.settings;
  options.embree = embree_;
  start_loading(options);
  return true;
}

void Viewer::start_loading(const SceneOptions& options) {
  loading_path_ = options.scene_path;
  log("loading " + options.scene_path);
  load_progress_ = std::make_shared<LoadProgress>();
  loading_ = std::async(std::launch::async, [options, progress = load_progress_] {
    const auto start = Clock::now();
    LoadResult r;
    try {
      r.scene = load_scene(options, progress.get());
    } catch (const std::bad_alloc&) {
      r.error = "out of memory while loading " + options.scene_path;
    } catch (const std::exception& e) {
      r.error = e.what();
    }
    r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return r;
  });
}

// While a scene loads: its name, the stage, and a bar for the stage's share
// done, in the middle of the viewport (over the previous scene's image, if any).
void Viewer::draw_loading(float viewport_width, float viewport_height) {
  if (!loading_.valid() || !load_progress_) return;
  const LoadProgress::Stage stage = load_progress_->stage.load(std::memory_order_relaxed);
  const float fraction = std::clamp(load_progress_->fraction.load(std::memory_order_relaxed), 0.0f, 1.0f);
  const float width = std::min(420.0f, viewport_width - 20.0f);
  ImGui::SetNextWindowPos(ImVec2(0.5f * viewport_width, 0.5f * viewport_height), ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(std::max(width, 40.0f), 0.0f), ImGuiCond_Always);
  ImGui::Begin("##loading", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
                   ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav);
  ImGui::TextWrapped("Loading %s", std::filesystem::path(loading_path_).filename().string().c_str());
  ImGui::TextUnformatted(describe(stage));
  ImGui::ProgressBar(fraction, ImVec2(-1.0f, 0.0f));
  ImGui::End();
}

void Viewer::poll_background_work() {
  if (is_ready(loading_)) {
    LoadResult r = loading_.get();
    if (r.scene) {
      scene_ = std::move(*r.scene);
      params_.camera = scene_.camera;
      // A scene slow to load starts with a low-resolution pass.
      if (r.seconds > kSlowLoadSeconds) camera_changed();
      log("opened " + scene_.path + " (" + std::to_string(scene_.prepared->scene.triangles.size()) + " triangles)");
      for (const std::string& w : scene_.prepared->scene.warnings) log("warning: " + w);
      if (const auto notice = automatic_environment_notice(params_.settings, !scene_.prepared->lights.empty()))
        log("note: " + *notice);
    } else if (!scene_.prepared) {
      initial_error_ = r.error;  // the command line's scene: nothing to show
      quit_ = true;
    } else if (script_waiting_load_ || script_load_nowait_) {
      script_failed("cannot open scene, keeping the current one: " + r.error);
    } else {
      log("cannot open scene, keeping the current one: " + r.error, true);
    }
    script_load_nowait_ = false;
  }
  if (is_ready(screenshot_writing_)) {
    const ScreenshotResult r = screenshot_writing_.get();
    if (r.ok()) {
      screenshots_.push_back(r.paths.png);
      log("saved " + r.paths.png + " (+ .exr, .json)");
    } else if (script_waiting_screenshot_) {
      script_failed(r.error);
    } else {
      log(r.error, true);
    }
  }
  if (!screenshot_writing_.valid() && !screenshot_queue_.empty()) {
    // One at a time, so that automatic numbers never collide.
    ScreenshotRequest req = std::move(screenshot_queue_.front());
    screenshot_queue_.pop_front();
    const std::string scene = scene_.path;
    screenshot_writing_ = std::async(std::launch::async, [req = std::move(req), scene] {
      ScreenshotResult r;
      try {
        r.paths = screenshot_paths(req.target, std::chrono::system_clock::now());
      } catch (const std::exception& e) {
        r.error = std::string("cannot save screenshot: ") + e.what();
        return r;
      }
      const ViewImage image = make_view_image(*req.frame, req.display);
      return write_screenshot(r.paths, image, screenshot_sidecar(*req.frame, scene, req.display, r.paths));
    });
  }
}

void Viewer::request_screenshot(const std::string& target) {
  if (!shown_ || shown_->sides.empty()) {
    log("nothing to save yet: no pass has finished", true);
    return;
  }
  screenshot_queue_.push_back({shown_, display_options(), target});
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
    if (open_scene(a[0])) script_load_nowait_ = true;
    else ++script_failures_;  // open_scene said why
  } else if (c.name == "open" || c.name == "open-bundled") {
    if (!script_waiting_load_) {
      bool started = false;
      if (c.name == "open") {
        started = open_scene(a[0]);
      } else if (const BundledScene* b = find_scene_by_name(bundled_, a[0])) {
        panel_state_.open_path = b->path;
        started = open_scene(b->path);
      } else {
        std::string known;
        for (const BundledScene& s : bundled_) known += (known.empty() ? "" : ", ") + s.name;
        script_failed(where + "open-bundled: no bundled scene '" + a[0] + "' (have: " +
                      (known.empty() ? "none" : known) + ")");
        return true;
      }
      if (!started) {
        ++script_failures_;  // open_scene said why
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
      open_scene(path);
    }
    events_.dropped.clear();
    if (!step_script()) quit_ = true;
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

    // UI at about 60 fps; the rest of the time belongs to the render threads.
    const double dt = std::chrono::duration<double>(Clock::now() - last_frame).count();
    ui_fps_ = dt > 0 ? 0.9f * ui_fps_ + 0.1f * float(1.0 / dt) : ui_fps_;
    last_frame = Clock::now();
    const double busy = std::chrono::duration<double>(Clock::now() - frame_start).count();
    if (busy < kTargetFrameSeconds) glfwWaitEventsTimeout(kTargetFrameSeconds - busy);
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

// GLFW reports errors through a C callback without user data, so its last
// message has to live in a function-local static.
std::string& glfw_error_text() {
  static std::string text = "unknown error";
  return text;
}
void on_glfw_error(int, const char* description) { glfw_error_text() = description ? description : "unknown error"; }

void on_scroll(GLFWwindow* w, double, double dy) {
  static_cast<Viewer*>(glfwGetWindowUserPointer(w))->events().wheel += dy;
}

void on_drop(GLFWwindow* w, int count, const char** paths) {
  // The first file of the drop; the loader reports what it cannot read.
  if (count > 0) static_cast<Viewer*>(glfwGetWindowUserPointer(w))->events().dropped.push_back(paths[0]);
}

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
    check_scene_file(o.scene_path);  // the rest of the load runs with the window open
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
