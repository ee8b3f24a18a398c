// Command line -> RenderSettings + camera: the options `render`, `view` and
// `bench` share, defined once.
#pragma once

#include "camera.h"
#include "scene.h"
#include "settings.h"

#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

namespace pv {

struct SceneOptions {
  std::string scene_path;
  RenderSettings settings;
  // Camera overrides; whatever is not given comes from the scene's camera
  // sidecar, or else from framing the scene's bounds.
  std::optional<vec3> eye, target, up;
  std::optional<float> fov;
};

// Adds the scene, settings and camera options to a (sub)command.
void add_scene_options(CLI::App& cmd, SceneOptions& o, bool scene_required);

// The camera the options describe for this scene.
CameraSpec resolve_camera(const SceneOptions& o, const Scene& scene);

// A `pathview render` command line that reproduces this view headless.
std::string to_render_command(const std::string& scene_path, const RenderSettings& s, const CameraSpec& c,
                              const std::string& out = "render.exr");

// "x,y,z" <-> vec3 (also used by the viewer's script commands).
std::optional<vec3> parse_vec3(const std::string& text);
std::string format_vec3(const vec3& v);

}  // namespace pv
