// The scenes shipped with pathview (assets/NAME/*.obj, or any file type
// open_scene reads: is_scene_file), found at run time so
// that the panel lists whatever exists: scenes added later need no code.
#pragma once

#include <string>
#include <vector>

namespace pv {

struct BundledScene {
  std::string name;  // the folder's name ("cornell-box"); "folder/stem" when a folder holds several scenes
  std::string path;  // the scene file
};

// Every scene file (folder/SUBFOLDER/*.obj, *.gltf, *.glb) of the given asset folders, sorted by name
// within a folder. Folders are searched in order; a name already found in an
// earlier folder is skipped (the first wins), so the same tree reached by two
// routes is listed once. Missing or unreadable folders are skipped. Pure but
// for reading the directories.
std::vector<BundledScene> find_bundled_scenes(const std::vector<std::string>& folders);

// Where bundled scenes may be: the source tree's assets (compile time), then
// ./assets, then EXE_DIR/../share/pathview/assets (an installed layout).
std::vector<std::string> bundled_scene_folders();

// The scene called `name`, or null.
const BundledScene* find_scene_by_name(const std::vector<BundledScene>& scenes, const std::string& name);

}  // namespace pv
