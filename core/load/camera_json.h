// Camera files: the JSON camera that may sit next to an OBJ scene (its
// sidecar), read by load_obj and by whoever opens a scene.
#pragma once

#include "scene/camera.h"
#include "scene/scene.h"

#include <nlohmann/json_fwd.hpp>

#include <string>

namespace pv {

// The camera sidecar of an OBJ: same folder, ".obj" replaced by ".camera.json".
std::string camera_sidecar_path(const std::string& obj_path);

// Parses a camera JSON object {"eye":[x,y,z],"target":[...],"up":[...],"fov":deg,
// "aperture":r,"focus_distance":d}; up, aperture and focus_distance may be
// left out (+y, a pinhole, the target's distance). Throws SceneError naming
// the file.
CameraSpec load_camera_json(const std::string& path);
// The same object for a camera (the render report's, a screenshot's, a
// shard's), focus_distance the one the camera focuses at (focus_distance_of).
nlohmann::json camera_to_json(const CameraSpec& c);

}  // namespace pv
