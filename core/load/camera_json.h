// Camera files: the JSON camera that may sit next to an OBJ scene (its
// sidecar), read by load_obj and by whoever opens a scene.
#pragma once

#include "scene/camera.h"
#include "scene/scene.h"

#include <string>

namespace pv {

// The camera sidecar of an OBJ: same folder, ".obj" replaced by ".camera.json".
std::string camera_sidecar_path(const std::string& obj_path);

// Parses a camera JSON object {"eye":[x,y,z],"target":[...],"up":[...],"fov":deg}.
// Throws SceneError naming the file.
CameraSpec load_camera_json(const std::string& path);

}  // namespace pv
