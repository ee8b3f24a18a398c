// Scene file -> Scene: glTF 2.0 (.gltf with its .bin files or base64
// buffers, or .glb) through tinygltf. The default scene's node tree is
// flattened to world-space triangles; materials map onto the renderer's
// through make_metallic_roughness (docs/gltf.md has the table); images are
// decoded by decode_texture; the perspective cameras become Scene::cameras.
#pragma once

#include "load/load_progress.h"
#include "scene/scene.h"

#include <cstdint>
#include <string>

namespace pv {

// At most this many triangles after instancing: a file whose nodes repeat a
// mesh beyond it is refused before anything that size is allocated.
inline constexpr uint64_t kMaxGltfTriangles = uint64_t(1) << 26;

// Throws SceneError with a one-line message naming the file and what is
// wrong (a bad accessor, an index out of range, a missing .bin, no scene, a
// cycle in the node tree, draco compression). What is read but not rendered
// (points and lines, unsupported extensions, punctual lights) becomes a
// warning. `progress`, if given, follows the stages.
Scene load_gltf(const std::string& path, LoadProgress* progress = nullptr);

}  // namespace pv
