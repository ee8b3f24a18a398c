#include "load/texture_library.h"

#include <filesystem>
#include <utility>

namespace pv::detail {

namespace fs = std::filesystem;

TextureMap TextureLibrary::load(const std::string& value, TextureEncoding encoding, const MtlBlock& b,
                                const std::string& key, const Warn& warn) {
  const auto source = resolve(value, b, key, warn);
  return source ? fetch(*source, encoding, key, warn) : TextureMap{};
}

TextureLibrary::Bump TextureLibrary::load_bump(const std::string& value, const MtlBlock& b, const std::string& key,
                                               const Warn& warn) {
  const auto source = resolve(value, b, key, warn);
  if (!source) return {};
  if (loaded_.count(id_of(*source, TextureEncoding::snorm8))) return {fetch(*source, TextureEncoding::snorm8, key, warn)};
  const TextureMap grey = fetch(*source, TextureEncoding::linear8, key, warn);
  if (!grey.present()) return {};
  Texture& t = textures[size_t(grey.texture)];
  if (t.grey()) return {grey, true};
  if (t.encoding != TextureEncoding::linear8 || uses_[size_t(grey.texture)] > 1)
    return {fetch(*source, TextureEncoding::snorm8, key, warn)};  // HDR, or shared: read it as a normal map
  t.encoding = TextureEncoding::snorm8;
  loaded_.erase(id_of(*source, TextureEncoding::linear8));
  loaded_[id_of(*source, TextureEncoding::snorm8)] = grey.texture;
  return {grey};
}

std::optional<TextureLibrary::Source> TextureLibrary::resolve(const std::string& value, const MtlBlock& b,
                                                              const std::string& key, const Warn& warn) {
  std::string error;
  auto statement = parse_texture_statement(value, error);
  if (!statement) {
    warn(key, key + ": " + error + "; the material keeps its constant value");
    return std::nullopt;
  }
  const std::string folder = fs::path(b.file).parent_path().string();
  bool case_folded = false;
  const auto file = find_texture_file(folder, statement->name, case_folded);
  if (!file) {
    warn(key, key + " '" + statement->name + "': no such file; the material keeps its constant value");
    return std::nullopt;
  }
  if (case_folded) warn(key, key + " '" + statement->name + "' found as '" + *file + "' (letter case differs)");
  return Source{std::move(*statement), *file};
}

TextureMap TextureLibrary::fetch(const Source& source, TextureEncoding encoding, const std::string& key,
                                 const Warn& warn) {
  TextureMap map;
  map.scale = source.statement.scale;
  map.offset = source.statement.offset;
  map.bump = source.statement.bump_multiplier;
  const Id id = id_of(source, encoding);
  const auto it = loaded_.find(id);
  if (it != loaded_.end()) {
    map.texture = it->second;
    if (map.texture >= 0) ++uses_[size_t(map.texture)];
    return map;
  }
  std::string error;
  auto texture = load_texture(source.file, encoding, error);
  if (!texture) {
    warn(key, key + " '" + source.file + "': " + error + "; the material keeps its constant value");
    loaded_[id] = -1;
    return {};
  }
  texture->clamp = source.statement.clamp;
  map.texture = int32_t(textures.size());
  textures.push_back(std::move(*texture));
  uses_.push_back(1);
  loaded_[id] = map.texture;
  return map;
}

}  // namespace pv::detail
