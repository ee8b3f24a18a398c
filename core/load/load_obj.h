// Scene file -> Scene: Wavefront OBJ + MTL through tinyobjloader, plus an
// optional camera sidecar "<name>.camera.json" next to the OBJ.
#pragma once

#include "load/camera_json.h"  // camera_sidecar_path, load_camera_json
#include "load/load_progress.h"
#include "scene/scene.h"

#include <cstddef>
#include <string>

namespace pv {

// Where a load's time went, in wall seconds per phase (for `bench` and tests).
struct LoadTimes {
  double read = 0.0;        // the file into memory
  double parse = 0.0;       // pre-scan, tinyobjloader and conversion, chunk by chunk
  double materials = 0.0;   // MTL mapping and texture files
  double make_scene = 0.0;  // validation and per-triangle data
  size_t bytes = 0;         // of OBJ text
  size_t chunks = 0;        // parsed concurrently (1: the whole file at once)
  size_t callback_chunks = 0;  // of those, parsed through tinyobjloader's callback API
};

// How the OBJ text is cut for concurrent parsing. The cut depends on the text
// alone, never on the thread count, so the triangles keep their order and ids.
struct ObjChunking {
  size_t chunk_bytes = size_t(8) << 20;  // each chunk ends at the first line end past this
  // Chunks that tinyobjloader's callback API reads as LoadObj does (only v,
  // vn, vt, triangles of positive indices, g, o, s, usemtl; mtllib in the
  // first chunk) go through that API, straight into the scene's arrays, and
  // chunks with usemtl lines are parsed concurrently, each starting with the
  // material of the last usemtl before it; false: LoadObj for every chunk,
  // and a text with usemtl lines past its first chunk in one (the tests
  // compare the two).
  bool callback_api = true;
};

// The cut load_obj uses for a file of `bytes`: about 8 chunks, each between
// 1 and 8 MiB, so that a file of a few MB is parsed on several cores too,
// not as one chunk on one core.
ObjChunking chunking_for(size_t bytes);

// Throws SceneError with a one-line message naming the file (and line where
// known). Unsupported MTL features, unreadable MTL colours (FILE.mtl:LINE) and
// dropped geometry become warnings. `progress`, if given, follows the stages.
Scene load_obj(const std::string& path, LoadTimes* times = nullptr, LoadProgress* progress = nullptr);

// Throws the SceneError load_obj would if `path` is missing, a folder or
// unreadable: a check the viewer makes before it opens a window.
void check_scene_file(const std::string& path);

// The same from OBJ text already in memory (no camera sidecar); `path` names
// it in messages, MTL files are looked up in `mtl_dir`. The fuzzer's entry.
Scene load_obj_text(const std::string& text, const std::string& path, const std::string& mtl_dir,
                    const ObjChunking& chunking = {}, LoadTimes* times = nullptr);

}  // namespace pv
