#include "load/open_scene.h"

#include "lights/environment.h"
#include "load/load_gltf.h"
#include "load/load_obj.h"

#include <cctype>
#include <filesystem>

namespace pv {

namespace {

// A file type pathview reads: its extension (lower case), its loader, and
// the check of a path that loader would refuse at once.
struct SceneFormat {
  const char* extension;
  Scene (*load)(const std::string& path, LoadProgress* progress);
  void (*check)(const std::string& path);
};

constexpr SceneFormat kSceneFormats[] = {
    {".obj", [](const std::string& path, LoadProgress* progress) { return load_obj(path, nullptr, progress); },
     check_scene_file},
    {".gltf", load_gltf, check_scene_file},
    {".glb", load_gltf, check_scene_file},
};

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

const SceneFormat* find_scene_format(const std::string& path) {
  const std::string ext = lower_extension(path);
  for (const SceneFormat& f : kSceneFormats)
    if (ext == f.extension) return &f;
  return nullptr;
}

const SceneFormat& scene_format(const std::string& path) {
  if (const SceneFormat* f = find_scene_format(path)) return *f;
  const std::string ext = lower_extension(path);
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw SceneError(path + ": is a directory, not a scene file");
  std::string known;
  for (const SceneFormat& f : kSceneFormats) known += (known.empty() ? "" : ", ") + std::string(f.extension);
  const std::string what = ext.empty() ? "(no file extension; " : "'" + ext + "' (";
  throw SceneError(path + ": unsupported scene format " + what + "pathview reads " + known + ")");
}

}  // namespace

CameraSpec resolve_camera(const SceneOptions& o, const Scene& scene) {
  const float aspect = float(o.settings.width) / float(o.settings.height);
  if (o.camera && size_t(*o.camera) >= scene.cameras.size())
    throw SceneError(scene.source + ": --camera " + std::to_string(*o.camera) + ": the scene has " +
                     std::to_string(scene.cameras.size()) + " camera" + (scene.cameras.size() == 1 ? "" : "s"));
  const std::optional<CameraSpec> own = o.camera ? scene.cameras[size_t(*o.camera)] : scene.camera;
  CameraSpec c = own ? *own : frame_bounds(scene.bounds, o.fov.value_or(40.0f), aspect);
  if (o.fov) c.fov_y_deg = *o.fov;
  if (o.eye) c.eye = *o.eye;
  if (o.target) c.target = *o.target;
  if (o.up) c.up = *o.up;
  if (o.aperture) c.aperture = *o.aperture;
  if (o.focus_distance) c.focus_distance = *o.focus_distance;
  return c;
}

Scene load_scene_file(const std::string& path, LoadProgress* progress) { return scene_format(path).load(path, progress); }

void check_scene_path(const std::string& path) { scene_format(path).check(path); }

bool is_scene_file(const std::string& path) { return find_scene_format(path) != nullptr; }

OpenedScene open_scene(const SceneOptions& o, SceneUse use, LoadProgress* progress) {
  Scene scene = load_scene_file(o.scene_path, progress);
  EmbreeOptions embree = o.embree;
  if (use == SceneUse::interactive && !embree.quality) embree.quality = interactive_bvh_quality(scene.triangles.size());
  OpenedScene s;
  s.prepared = prepare_scene(std::move(scene), embree, progress);
  s.camera = resolve_camera(o, s.prepared->scene);
  if (auto err = validate(s.camera)) throw SceneError(o.scene_path + ": camera: " + *err);
  s.has_emitters = !s.prepared->lights.empty();
  s.environment = resolve_environment(o.settings, s.has_emitters);
  s.has_lights = s.has_emitters || s.environment == EnvironmentKind::map || s.environment == EnvironmentKind::sky;
  s.light_sampling = s.has_lights ? o.settings.light_sampling : LightSampling::bsdf;
  // bdpt starts light subpaths on emitters only (effective_light_sampling).
  const bool environment_light = s.environment == EnvironmentKind::map || s.environment == EnvironmentKind::sky;
  if (s.light_sampling == LightSampling::bdpt && environment_light) s.light_sampling = LightSampling::mis;
  s.environment_notice = automatic_environment_notice(o.settings, s.has_emitters);
  return s;
}

}  // namespace pv
