// Scene file -> Scene: Wavefront OBJ + MTL through tinyobjloader, plus an
// optional camera sidecar "<name>.camera.json" next to the OBJ.
#pragma once

#include "scene.h"

#include <string>

namespace pv {

// Throws SceneError with a one-line message naming the file (and line where
// known). Unsupported MTL features, unreadable MTL colours (FILE.mtl:LINE) and
// dropped geometry become warnings.
Scene load_obj(const std::string& path);

// The same from OBJ text already in memory (no camera sidecar); `path` names
// it in messages, MTL files are looked up in `mtl_dir`. The fuzzer's entry.
Scene load_obj_text(const std::string& text, const std::string& path, const std::string& mtl_dir);

// The camera sidecar of an OBJ: same folder, ".obj" replaced by ".camera.json".
std::string camera_sidecar_path(const std::string& obj_path);

// Parses a camera JSON object {"eye":[x,y,z],"target":[...],"up":[...],"fov":deg}.
CameraSpec load_camera_json(const std::string& path);

}  // namespace pv
