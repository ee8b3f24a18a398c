#include "partial_film.h"

#include "film/film_io.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace pv {

namespace {
namespace fs = std::filesystem;

struct Fnv1a {
  uint64_t h = 0xcbf29ce484222325ULL;
  void add(const char* data, size_t n) {
    for (size_t i = 0; i < n; ++i) {
      h ^= uint64_t(static_cast<unsigned char>(data[i]));
      h *= 0x100000001b3ULL;
    }
  }
  void add_file(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw SceneError(path + ": cannot read it again to hash the scene");
    char buf[1 << 16];
    uint64_t size = 0;
    while (f.read(buf, sizeof buf) || f.gcount() > 0) {
      add(buf, size_t(f.gcount()));
      size += uint64_t(f.gcount());
    }
    add(reinterpret_cast<const char*>(&size), sizeof size);
  }
};

// The MTL files an OBJ names, as the loader finds them: relative to the
// OBJ's folder unless absolute; names that do not exist are skipped (the
// loader warned about them).
std::vector<std::string> mtl_files(const std::string& obj_path) {
  std::ifstream f(obj_path);
  std::vector<std::string> out;
  const fs::path dir = fs::path(obj_path).parent_path();
  for (std::string line; std::getline(f, line);) {
    std::istringstream words(line);
    std::string keyword;
    if (!(words >> keyword) || keyword != "mtllib") continue;
    for (std::string name; words >> name;) {
      const fs::path p = fs::path(name).is_absolute() ? fs::path(name) : dir / name;
      std::error_code ec;
      if (fs::is_regular_file(p, ec)) out.push_back(p.string());
    }
  }
  return out;
}

}  // namespace

std::string scene_content_hash(const std::string& obj_path, const Scene& scene, const RenderSettings& settings) {
  Fnv1a hash;
  hash.add_file(obj_path);
  for (const std::string& mtl : mtl_files(obj_path)) hash.add_file(mtl);
  for (const Texture& t : scene.textures)
    if (!t.path.empty()) hash.add_file(t.path);
  if (settings.env_kind == EnvironmentKind::map) hash.add_file(settings.env_map);
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", (unsigned long long)hash.h);
  return hex;
}

nlohmann::json partial_film_metadata(const RenderReport& r, const std::string& scene_hash, const ShardSpec& shard) {
  const RenderStats& st = r.stats;
  return {{"format", "pathview partial film"},
          {"version", kPartialFilmVersion},
          {"scene", r.scene},
          {"scene_hash", scene_hash},
          {"settings", to_json(r.settings)},
          {"camera", to_json(r.camera)},
          {"light_sampling_active", to_string(r.light_sampling_active)},
          {"shard", {{"index", shard.index}, {"count", shard.count}}},
          {"spp", r.settings.spp},
          {"seed", r.settings.seed},
          {"stats",
           {{"passes", st.passes},
            {"paths", st.paths},
            {"extension_rays", st.extension_rays},
            {"shadow_rays", st.shadow_rays},
            {"nonfinite", st.nonfinite},
            {"seconds", st.seconds}}},
          {"warnings", r.warnings}};
}

}  // namespace pv
