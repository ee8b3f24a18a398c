// Opening a scene in the window: the load runs in the background (open_scene,
// with the window drawing its progress) and the finished scene is swapped in.
#include "viewer_internal.h"

#include <imgui.h>

#include <algorithm>
#include <exception>
#include <filesystem>
#include <new>

namespace pv {

namespace {

// A load that takes longer than this starts with a preview-resolution pass,
// so that a large scene shows an image as soon as its BVH is built.
constexpr double kSlowLoadSeconds = 0.5;

}  // namespace

bool Viewer::open_file(const std::string& path) {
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
      OpenedScene opened = open_scene(options, SceneUse::interactive, progress.get());
      r.scene = LoadedScene{std::move(opened.prepared), options.scene_path, opened.camera};
      r.environment_notice = std::move(opened.environment_notice);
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

void Viewer::poll_loading() {
  if (is_ready(loading_)) {
    LoadResult r = loading_.get();
    if (r.scene) {
      scene_ = std::move(*r.scene);
      params_.camera = scene_.camera;
      // A scene slow to load starts with a low-resolution pass.
      if (r.seconds > kSlowLoadSeconds) camera_changed();
      log("opened " + scene_.path + " (" + std::to_string(scene_.prepared->scene.triangles.size()) + " triangles)");
      for (const std::string& w : scene_.prepared->scene.warnings) log("warning: " + w);
      if (r.environment_notice) log("note: " + *r.environment_notice);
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
}

}  // namespace pv
