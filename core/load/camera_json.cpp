#include "load/camera_json.h"

#include <nlohmann/json.hpp>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace pv {

namespace fs = std::filesystem;

std::string camera_sidecar_path(const std::string& obj_path) {
  fs::path p(obj_path);
  p.replace_extension(".camera.json");
  return p.string();
}

CameraSpec load_camera_json(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw SceneError(path + ": cannot open camera file: " + std::strerror(errno));
  try {
    const nlohmann::json j = nlohmann::json::parse(f);
    auto v3 = [&](const char* key) {
      const auto& a = j.at(key);
      if (!a.is_array() || a.size() != 3) throw SceneError(path + ": camera '" + key + "' must be [x, y, z]");
      return vec3(a[0].get<float>(), a[1].get<float>(), a[2].get<float>());
    };
    CameraSpec c;
    c.eye = v3("eye");
    c.target = v3("target");
    if (j.contains("up")) c.up = v3("up");
    c.fov_y_deg = j.at("fov").get<float>();
    if (j.contains("aperture")) c.aperture = j.at("aperture").get<float>();
    if (j.contains("focus_distance")) c.focus_distance = j.at("focus_distance").get<float>();
    if (auto err = validate(c)) throw SceneError(path + ": " + *err);
    return c;
  } catch (const nlohmann::json::exception& e) {
    throw SceneError(path + ": bad camera file: " + e.what());
  }
}

nlohmann::json camera_to_json(const CameraSpec& c) {
  return {{"eye", {c.eye.x, c.eye.y, c.eye.z}},
          {"target", {c.target.x, c.target.y, c.target.z}},
          {"up", {c.up.x, c.up.y, c.up.z}},
          {"fov", c.fov_y_deg},
          {"aperture", c.aperture},
          {"focus_distance", focus_distance_of(c)}};
}

}  // namespace pv
