// Opening a scene as `render`, `bench` and the viewer do: the loader for the
// file's type, the BVH and lights (prepare_scene), the camera from the scene
// and the command line, and what the scene's lights leave of the settings.
#pragma once

#include "load/load_progress.h"
#include "render/renderer.h"
#include "render/settings.h"
#include "scene/camera.h"
#include "scene/embree_scene.h"

#include <memory>
#include <optional>
#include <string>

namespace pv {

// The command line's and the viewer's starting settings: the environment
// is decided per scene (the sky when it has no emitter).
inline RenderSettings default_app_settings() {
  RenderSettings s;
  s.env_kind = EnvironmentKind::automatic;
  return s;
}

// A scene to open and how: what the command line's scene options hold.
struct SceneOptions {
  std::string scene_path;
  RenderSettings settings = default_app_settings();
  // Camera overrides; whatever is not given comes from the scene's camera
  // sidecar, or else from framing the scene's bounds.
  std::optional<vec3> eye, target, up;
  std::optional<float> fov, aperture, focus_distance;
  // Which of the scene file's cameras (Scene::cameras, from 0); unset: the first.
  std::optional<int> camera;
  // How Embree tests triangles (--robust-traversal): unset = decided per scene.
  EmbreeOptions embree;
};

// The camera the options describe for this scene: the file's camera that
// o.camera names (else its first, or its sidecar camera) or, without one,
// its bounds framed at the options' aspect ratio; then the overrides. Not
// validated (open_scene does that), but throws SceneError when o.camera
// names a camera the scene does not have.
CameraSpec resolve_camera(const SceneOptions& o, const Scene& scene);

// headless: an unset BVH quality is high (render, bench). interactive: it
// is decided by the scene's size (interactive_bvh_quality), since the build
// holds up the viewer's first image.
enum class SceneUse { headless, interactive };

struct OpenedScene {
  std::shared_ptr<const PreparedScene> prepared;
  CameraSpec camera;  // resolve_camera's, valid
  bool has_emitters = false;  // emissive triangles
  EnvironmentKind environment = EnvironmentKind::constant;  // the settings' with "automatic" decided
  // Emitters, a map or the sky: something for light sampling to find.
  bool has_lights = false;
  // The settings' light sampling where the scene has lights, else bsdf;
  // bdpt with a map or the sky is mis (effective_light_sampling).
  LightSampling light_sampling = LightSampling::mis;
  // Set when "automatic" picked the sky (automatic_environment_notice).
  std::optional<std::string> environment_notice;
};

// Loads o.scene_path with the loader for its type, prepares it and resolves
// the camera. Throws SceneError with a one-line message naming the file: the
// loader's, an unknown file type, or an invalid camera. `progress`, if given,
// follows the stages. The scene's warnings are in prepared->scene.warnings.
OpenedScene open_scene(const SceneOptions& o, SceneUse use = SceneUse::headless, LoadProgress* progress = nullptr);

// The loader for the file's type (by extension, any case: .obj, .gltf,
// .glb) and its result. Throws SceneError, for an unknown type "PATH:
// unsupported scene format '.xyz' (pathview reads .obj, .gltf, .glb)".
Scene load_scene_file(const std::string& path, LoadProgress* progress = nullptr);

// Throws the SceneError open_scene would for a path it cannot open at all:
// an unknown type, a missing file, a folder or an unreadable file. The
// viewer checks this before it opens a window.
void check_scene_path(const std::string& path);

// Whether the path's extension is one open_scene reads (the viewer's Scenes list).
bool is_scene_file(const std::string& path);

}  // namespace pv
