// The texture files an MTL file's map statements name, each read once for all
// the materials that name it. Internal to core/load.
#pragma once

#include "load/mtl.h"
#include "materials/material.h"
#include "scene/texture.h"

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

namespace pv::detail {

// Texture files, each loaded once for all the materials that name it.
class TextureLibrary {
 public:
  // The index of the texture `value` (an MTL map statement) names, relative
  // to the MTL file, or -1 with a warning naming the line and the path.
  TextureMap load(const std::string& value, TextureEncoding encoding, const MtlBlock& b, const std::string& key,
                  const Warn& warn);
  // A bump statement's texture: a height map when the image is grey (every
  // texel R = G = B), else a tangent-space normal map. The bytes are the
  // same either way, so an image read for this alone is relabelled, not re-read.
  struct Bump {
    TextureMap map;
    bool height = false;
  };
  Bump load_bump(const std::string& value, const MtlBlock& b, const std::string& key, const Warn& warn);
  std::vector<Texture> textures;

 private:
  // A statement's options and the file it names.
  struct Source {
    TextureStatement statement;
    std::string file;
  };
  using Id = std::tuple<std::string, TextureEncoding, bool>;
  static Id id_of(const Source& s, TextureEncoding encoding) { return {s.file, encoding, s.statement.clamp}; }

  std::optional<Source> resolve(const std::string& value, const MtlBlock& b, const std::string& key, const Warn& warn);
  TextureMap fetch(const Source& source, TextureEncoding encoding, const std::string& key, const Warn& warn);
  std::map<Id, int32_t> loaded_;
  std::vector<int> uses_;  // per texture, the statements that refer to it
};

}  // namespace pv::detail
