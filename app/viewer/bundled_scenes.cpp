#include "bundled_scenes.h"

#include "load/open_scene.h"

#include <algorithm>
#include <filesystem>
#include <set>
#include <system_error>

namespace pv {
namespace fs = std::filesystem;

std::vector<BundledScene> find_bundled_scenes(const std::vector<std::string>& folders) {
  std::vector<BundledScene> found;
  std::set<std::string> names;
  for (const std::string& folder : folders) {
    std::error_code ec;
    if (folder.empty() || !fs::is_directory(folder, ec)) continue;
    std::vector<BundledScene> here;
    for (const fs::directory_entry& sub : fs::directory_iterator(folder, ec)) {
      std::error_code sub_ec;
      if (!sub.is_directory(sub_ec)) continue;
      std::vector<fs::path> objs;
      for (const fs::directory_entry& f : fs::directory_iterator(sub.path(), sub_ec))
        if (is_scene_file(f.path().string()) && f.is_regular_file(sub_ec)) objs.push_back(f.path());
      std::sort(objs.begin(), objs.end());
      const std::string dir_name = sub.path().filename().string();
      for (const fs::path& obj : objs)
        here.push_back({objs.size() == 1 ? dir_name : dir_name + "/" + obj.stem().string(), obj.string()});
    }
    std::sort(here.begin(), here.end(), [](const BundledScene& a, const BundledScene& b) { return a.name < b.name; });
    for (BundledScene& s : here)
      if (names.insert(s.name).second) found.push_back(std::move(s));
  }
  return found;
}

std::vector<std::string> bundled_scene_folders() {
  std::vector<std::string> folders;
#ifdef PATHVIEW_ASSETS_DIR
  folders.push_back(PATHVIEW_ASSETS_DIR);
#endif
  folders.push_back("assets");
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) folders.push_back((exe.parent_path() / ".." / "share" / "pathview" / "assets").lexically_normal().string());
  return folders;
}

const BundledScene* find_scene_by_name(const std::vector<BundledScene>& scenes, const std::string& name) {
  for (const BundledScene& s : scenes)
    if (s.name == name) return &s;
  return nullptr;
}

}  // namespace pv
