// What a shard's partial film says about the render it belongs to (the
// pathview.metadata JSON of core/film/film_io.h), and the scene content hash that
// tells the merge that every shard saw the same scene files.
#pragma once

#include "report.h"
#include "scene/scene.h"
#include "render/shard.h"

#include <nlohmann/json.hpp>

#include <string>

namespace pv {

// 64-bit FNV-1a over the bytes of the files that make the scene: the OBJ, the
// MTL files its mtllib lines name, the texture files, the environment map,
// each followed by its size. Paths are not hashed: shards on other machines
// may keep the scene elsewhere. 16 hex digits; throws SceneError if a file
// the scene used can no longer be read.
std::string scene_content_hash(const std::string& obj_path, const Scene& scene, const RenderSettings& settings);

// The metadata of one shard: format version, scene path and hash, settings,
// camera, shard K/M, spp (of the whole render), seed, this shard's stats.
nlohmann::json partial_film_metadata(const RenderReport& report, const std::string& scene_hash, const ShardSpec& shard);

}  // namespace pv
