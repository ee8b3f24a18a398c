#include "load/load_gltf.h"

#include "load/load_obj.h"  // check_scene_file

#include <tiny_gltf.h>

#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <tuple>

namespace pv {
namespace {

using glm::dmat3;
using glm::dmat4;
using wide = unsigned __int128;  // byte arithmetic that cannot overflow

// What the image loader callback keeps: each image's encoded bytes, checked
// against the buffer they come from, for decode_texture to read later.
struct ImageBytes {
  const tinygltf::Model* model = nullptr;
  std::vector<std::vector<uint8_t>> bytes;  // by image index
};

bool keep_image_bytes(tinygltf::Image* image, const int index, std::string* err, std::string*, int, int,
                      const unsigned char* data, int size, void* user) {
  ImageBytes& images = *static_cast<ImageBytes*>(user);
  // tinygltf passes a buffer view's bytes without checking them against the buffer.
  if (image->bufferView >= 0) {
    const tinygltf::BufferView& view = images.model->bufferViews[size_t(image->bufferView)];
    const tinygltf::Buffer& buffer = images.model->buffers[size_t(view.buffer)];
    if (wide(view.byteOffset) + view.byteLength > buffer.data.size()) {
      if (err)
        *err += "image " + std::to_string(index) + ": bufferView " + std::to_string(image->bufferView) +
                " reaches past the end of buffer " + std::to_string(view.buffer) + "\n";
      return false;
    }
  }
  if (size < 0) return false;
  if (images.bytes.size() <= size_t(index)) images.bytes.resize(size_t(index) + 1);
  images.bytes[size_t(index)].assign(data, data + size);
  return true;
}

// tinygltf's messages are newline-separated.
std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (!line.empty()) out.push_back(line);
    start = end + 1;
  }
  return out;
}

size_t component_bytes(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

// One component as a number; normalized integers map to [0, 1] or [-1, 1].
double component_value(const uint8_t* p, int type, bool normalized) {
  auto get = [p](auto v) {
    std::memcpy(&v, p, sizeof v);
    return v;
  };
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: return normalized ? std::max(get(int8_t()) / 127.0, -1.0) : get(int8_t());
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? get(uint8_t()) / 255.0 : get(uint8_t());
    case TINYGLTF_COMPONENT_TYPE_SHORT: return normalized ? std::max(get(int16_t()) / 32767.0, -1.0) : get(int16_t());
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return normalized ? get(uint16_t()) / 65535.0 : get(uint16_t());
    case TINYGLTF_COMPONENT_TYPE_INT: return get(int32_t());
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return get(uint32_t());
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return get(float());
    default: return 0.0;
  }
}

// Accessors read with every size checked against the buffer view and the
// buffer it lies in, sparse substitutions applied.
class AccessorReader {
 public:
  AccessorReader(const tinygltf::Model& model, const std::string& path) : model_(model), path_(path) {
    // An accessor with no buffer view is zeros: at most as many as the buffers have bytes (or 2^20).
    size_t bytes = 0;
    for (const tinygltf::Buffer& b : model.buffers) bytes += b.data.size();
    max_zero_elements_ = std::max<size_t>(bytes, size_t(1) << 20);
  }

  // The accessor's elements, `components` numbers each (its type must have
  // that many), in `kinds` of component types; `what` names it in errors.
  std::vector<double> read(int index, int components, const std::set<int>& kinds, const std::string& what) const {
    const tinygltf::Accessor& a = accessor(index, what);
    const std::string who = what + " (accessor " + std::to_string(index) + ")";
    if (tinygltf::GetNumComponentsInType(uint32_t(a.type)) != components)
      fail(who + " has " + std::to_string(std::max(0, tinygltf::GetNumComponentsInType(uint32_t(a.type)))) +
           " components per element, expected " + std::to_string(components));
    if (!kinds.count(a.componentType)) fail(who + " has unsupported component type " + std::to_string(a.componentType));
    const size_t size = component_bytes(a.componentType), element = size * size_t(components);
    std::vector<double> out;
    if (a.bufferView < 0) {
      if (a.count > max_zero_elements_)
        fail(who + " has no data but claims " + std::to_string(a.count) + " elements");
      out.assign(a.count * size_t(components), 0.0);
    } else {
      const Span s = view(a.bufferView, who);
      const size_t stride = s.stride ? s.stride : element;
      if (stride < element) fail(who + ": byteStride " + std::to_string(stride) + " is less than an element");
      if (a.count > 0 && wide(a.byteOffset) + wide(a.count - 1) * stride + element > s.length)
        fail(who + ": " + std::to_string(a.count) + " elements reach past the end of bufferView " +
             std::to_string(a.bufferView));
      out.resize(a.count * size_t(components));
      for (size_t i = 0; i < a.count; ++i)
        for (int c = 0; c < components; ++c)
          out[i * size_t(components) + size_t(c)] =
              component_value(s.data + a.byteOffset + i * stride + size_t(c) * size, a.componentType, a.normalized);
    }
    if (a.sparse.isSparse) apply_sparse(a, components, size, out, who);
    return out;
  }

  size_t count(int index, const std::string& what) const { return accessor(index, what).count; }

  [[noreturn]] void fail(const std::string& what) const { throw SceneError(path_ + ": " + what); }

 private:
  struct Span {
    const uint8_t* data;
    size_t length, stride;
  };

  const tinygltf::Accessor& accessor(int index, const std::string& what) const {
    if (index < 0 || size_t(index) >= model_.accessors.size())
      fail(what + ": accessor " + std::to_string(index) + " does not exist (the file has " +
           std::to_string(model_.accessors.size()) + ")");
    return model_.accessors[size_t(index)];
  }

  Span view(int index, const std::string& who) const {
    if (index < 0 || size_t(index) >= model_.bufferViews.size())
      fail(who + ": bufferView " + std::to_string(index) + " does not exist");
    const tinygltf::BufferView& v = model_.bufferViews[size_t(index)];
    if (v.buffer < 0 || size_t(v.buffer) >= model_.buffers.size())
      fail(who + ": bufferView " + std::to_string(index) + " names buffer " + std::to_string(v.buffer) +
           ", which does not exist");
    const tinygltf::Buffer& b = model_.buffers[size_t(v.buffer)];
    if (wide(v.byteOffset) + v.byteLength > b.data.size())
      fail(who + ": bufferView " + std::to_string(index) + " reaches past the end of buffer " +
           std::to_string(v.buffer) + " (" + std::to_string(b.data.size()) + " bytes)");
    return {b.data.data() + v.byteOffset, v.byteLength, v.byteStride};
  }

  void apply_sparse(const tinygltf::Accessor& a, int components, size_t size, std::vector<double>& out,
                    const std::string& who) const {
    const auto& sp = a.sparse;
    if (sp.count <= 0 || size_t(sp.count) > a.count)
      fail(who + ": sparse count " + std::to_string(sp.count) + " is not in [1, " + std::to_string(a.count) + "]");
    const size_t n = size_t(sp.count), index_size = component_bytes(sp.indices.componentType);
    if (sp.indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        sp.indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        sp.indices.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      fail(who + ": sparse indices must be unsigned integers");
    const Span indices = view(sp.indices.bufferView, who + " sparse indices");
    const Span values = view(sp.values.bufferView, who + " sparse values");
    const size_t element = size * size_t(components);
    if (sp.indices.byteOffset < 0 || wide(sp.indices.byteOffset) + wide(n) * index_size > indices.length)
      fail(who + ": sparse indices reach past the end of their bufferView");
    if (sp.values.byteOffset < 0 || wide(sp.values.byteOffset) + wide(n) * element > values.length)
      fail(who + ": sparse values reach past the end of their bufferView");
    for (size_t k = 0; k < n; ++k) {
      const double at = component_value(indices.data + size_t(sp.indices.byteOffset) + k * index_size,
                                        sp.indices.componentType, false);
      if (at >= double(a.count))
        fail(who + ": sparse index " + std::to_string(uint64_t(at)) + " is out of range (" + std::to_string(a.count) +
             " elements)");
      for (int c = 0; c < components; ++c)
        out[size_t(at) * size_t(components) + size_t(c)] = component_value(
            values.data + size_t(sp.values.byteOffset) + k * element + size_t(c) * size, a.componentType, a.normalized);
    }
  }

  const tinygltf::Model& model_;
  const std::string& path_;
  size_t max_zero_elements_ = 0;
};

const std::set<int> kAnyComponent = {TINYGLTF_COMPONENT_TYPE_BYTE,  TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                     TINYGLTF_COMPONENT_TYPE_SHORT, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                     TINYGLTF_COMPONENT_TYPE_INT,   TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
                                     TINYGLTF_COMPONENT_TYPE_FLOAT};
const std::set<int> kIndexComponent = {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                                       TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT};

// The extensions the mapping reads; any other the file uses is named in a warning.
const std::set<std::string> kSupportedExtensions = {"KHR_materials_emissive_strength", "KHR_materials_transmission",
                                                    "KHR_materials_ior", "KHR_texture_transform",
                                                    "KHR_mesh_quantization"};
// Extensions without which the geometry cannot be read.
const std::set<std::string> kRefusedExtensions = {"KHR_draco_mesh_compression", "EXT_meshopt_compression"};

double number_in(const tinygltf::ExtensionMap& extensions, const char* extension, const char* key, double fallback) {
  const auto it = extensions.find(extension);
  if (it == extensions.end() || !it->second.Has(key)) return fallback;
  const tinygltf::Value& v = it->second.Get(key);
  return v.IsNumber() || v.IsInt() ? v.GetNumberAsDouble() : fallback;
}

float unit_number(double v) { return std::isfinite(v) ? float(std::clamp(v, 0.0, 1.0)) : 0.0f; }

// The images the materials use, each decoded once per encoding and wrap.
class GltfTextures {
 public:
  GltfTextures(const tinygltf::Model& model, const ImageBytes& images, const std::string& path,
               std::vector<std::string>& warnings)
      : model_(model), images_(images), path_(path), warnings_(warnings) {}

  // The map a material's texture reference gives, or none with a warning.
  TextureMap load(int index, int tex_coord, const tinygltf::ExtensionMap& extensions, TextureEncoding encoding,
                  const std::string& who) {
    if (index < 0) return {};
    if (size_t(index) >= model_.textures.size()) {
      warnings_.push_back(path_ + ": " + who + ": texture " + std::to_string(index) + " does not exist; ignored");
      return {};
    }
    const tinygltf::Texture& t = model_.textures[size_t(index)];
    bool clamp = false;
    if (t.sampler >= 0 && size_t(t.sampler) < model_.samplers.size()) {
      const tinygltf::Sampler& s = model_.samplers[size_t(t.sampler)];
      const bool clamp_s = s.wrapS == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE, clamp_t = s.wrapT == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
      clamp = clamp_s && clamp_t;
      if (s.wrapS == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT || s.wrapT == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT)
        note("sampler " + std::to_string(t.sampler) + ": MIRRORED_REPEAT is rendered as REPEAT");
      else if (clamp_s != clamp_t)
        note("sampler " + std::to_string(t.sampler) + ": one axis clamped, one repeated: both repeat");
    }
    TextureMap map;
    if (const auto it = extensions.find("KHR_texture_transform"); it != extensions.end()) {
      const tinygltf::Value& x = it->second;
      auto pair = [&](const char* key, vec2 fallback) {
        if (!x.Has(key) || !x.Get(key).IsArray() || x.Get(key).ArrayLen() != 2) return fallback;
        const double a = x.Get(key).Get(0).GetNumberAsDouble(), b = x.Get(key).Get(1).GetNumberAsDouble();
        return std::isfinite(a) && std::isfinite(b) ? vec2(float(a), float(b)) : fallback;
      };
      const vec2 offset = pair("offset", vec2(0.0f)), scale = pair("scale", vec2(1.0f));
      // glTF's v runs down the image, the renderer's up (v' = 1 - v).
      map.scale = scale;
      map.offset = vec2(offset.x, 1.0f - scale.y - offset.y);
      if (x.Has("rotation") && x.Get("rotation").GetNumberAsDouble() != 0.0)
        note(who + ": KHR_texture_transform rotation is not supported; ignored");
      if (x.Has("texCoord") && x.Get("texCoord").IsInt()) tex_coord = x.Get("texCoord").GetNumberAsInt();
    }
    if (tex_coord != 0) note(who + ": TEXCOORD_" + std::to_string(tex_coord) + " is not read; TEXCOORD_0 is used");
    map.texture = fetch(t.source, encoding, clamp, who);
    return map.present() ? map : TextureMap{};
  }

  std::vector<Texture> textures;

 private:
  void note(const std::string& what) {
    if (noted_.insert(what).second) warnings_.push_back(path_ + ": " + what);
  }

  int32_t fetch(int image, TextureEncoding encoding, bool clamp, const std::string& who) {
    const auto key = std::make_tuple(image, encoding, clamp);
    if (const auto it = loaded_.find(key); it != loaded_.end()) return it->second;
    int32_t& slot = loaded_[key] = -1;
    if (image < 0 || size_t(image) >= model_.images.size()) {
      warnings_.push_back(path_ + ": " + who + ": image " + std::to_string(image) + " does not exist; ignored");
      return slot;
    }
    const tinygltf::Image& source = model_.images[size_t(image)];
    const std::string name = source.uri.empty() || source.uri.rfind("data:", 0) == 0
                                 ? path_ + " image " + std::to_string(image)
                                 : source.uri;
    const bool has_bytes = size_t(image) < images_.bytes.size() && !images_.bytes[size_t(image)].empty();
    std::string error = "its data could not be read";
    std::optional<Texture> texture;
    if (has_bytes) texture = decode_texture(images_.bytes[size_t(image)], name, encoding, error);
    if (!texture) {
      warnings_.push_back(path_ + ": " + who + ": image '" + name + "': " + error + "; the material keeps its constant value");
      return slot;
    }
    texture->clamp = clamp;
    slot = int32_t(textures.size());
    textures.push_back(std::move(*texture));
    return slot;
  }

  const tinygltf::Model& model_;
  const ImageBytes& images_;
  const std::string& path_;
  std::vector<std::string>& warnings_;
  std::map<std::tuple<int, TextureEncoding, bool>, int32_t> loaded_;
  std::set<std::string> noted_;
};

// The mean linear colour of a texture (an emissive texture's stand-in).
vec3 mean_colour(const Texture& t) {
  dvec3 sum(0.0);
  for (int y = 0; y < t.height; ++y)
    for (int x = 0; x < t.width; ++x) sum += dvec3(vec3(texel(t, x, y)));
  return vec3(sum / std::max(1.0, double(t.width) * double(t.height)));
}

// One glTF material as the renderer's (docs/gltf.md, "Materials").
Material material_from_gltf(const tinygltf::Material& g, int index, GltfTextures& textures,
                            const std::function<void(const std::string&)>& warn) {
  const std::string name = g.name.empty() ? "material " + std::to_string(index) : g.name;
  const std::string who = "material '" + name + "'";
  const tinygltf::PbrMetallicRoughness& pbr = g.pbrMetallicRoughness;
  vec4 base(1.0f);
  if (pbr.baseColorFactor.size() == 4)
    for (int k = 0; k < 4; ++k) base[k] = unit_number(pbr.baseColorFactor[size_t(k)]);
  const float metallic = unit_number(pbr.metallicFactor), roughness = unit_number(pbr.roughnessFactor);
  const double transmission = number_in(g.extensions, "KHR_materials_transmission", "transmissionFactor", 0.0);
  const double ior = number_in(g.extensions, "KHR_materials_ior", "ior", 1.5);
  const auto& base_texture = pbr.baseColorTexture;

  Material m;
  if (transmission > 0.0) {
    // Glass: the dielectric, tinted by the base colour.
    const float eta = std::isfinite(ior) && ior >= 1.0 && ior <= 1000.0 ? float(ior) : 1.5f;
    if (eta != float(ior)) warn(who + ": KHR_materials_ior " + std::to_string(ior) + " is not in [1, 1000]; using 1.5");
    m = make_dielectric(eta, roughness * roughness, vec3(base));
    if (transmission < 1.0) warn(who + ": transmissionFactor " + std::to_string(transmission) + " is rendered as 1");
    if (base_texture.index >= 0) warn(who + ": baseColorTexture on a transmissive material is ignored");
  } else {
    m = make_metallic_roughness({vec3(base), roughness, metallic});
    m.maps.kd = textures.load(base_texture.index, base_texture.texCoord, base_texture.extensions,
                              TextureEncoding::srgb8, who + " baseColorTexture");
    m.maps.kd.factor = vec3(base);
    const auto& mr = pbr.metallicRoughnessTexture;
    const TextureMap packed =
        textures.load(mr.index, mr.texCoord, mr.extensions, TextureEncoding::linear8, who + " metallicRoughnessTexture");
    if (packed.present()) {
      m.maps.roughness = m.maps.metallic = packed;
      m.maps.roughness.channel = 1;  // G
      m.maps.roughness.factor = vec3(roughness);
      m.maps.metallic.channel = 2;  // B
      m.maps.metallic.factor = vec3(metallic);
    }
    // Alpha: BLEND as a stochastic cut-out, MASK as a hard one.
    const bool blend = g.alphaMode == "BLEND", mask = g.alphaMode == "MASK" && g.alphaCutoff > 0.0;
    if (blend || mask) {
      m.coverage = base.w;
      if (m.maps.kd.present() && textures.textures[size_t(m.maps.kd.texture)].has_alpha) m.maps.alpha = m.maps.kd;
      if (mask) m.alpha_cutoff = unit_number(g.alphaCutoff);
    }
  }
  const auto& nt = g.normalTexture;
  m.maps.normal = textures.load(nt.index, nt.texCoord, nt.extensions, TextureEncoding::snorm8, who + " normalTexture");
  m.maps.normal.bump = std::isfinite(nt.scale) ? float(nt.scale) : 1.0f;

  // Emission: the factor times KHR_materials_emissive_strength, times the
  // emissive texture's mean (emission is constant over a triangle).
  vec3 ke(0.0f);
  if (g.emissiveFactor.size() == 3)
    for (int k = 0; k < 3; ++k) ke[k] = std::isfinite(g.emissiveFactor[size_t(k)]) ? float(std::max(0.0, g.emissiveFactor[size_t(k)])) : 0.0f;
  const double strength = number_in(g.extensions, "KHR_materials_emissive_strength", "emissiveStrength", 1.0);
  ke *= std::isfinite(strength) && strength >= 0.0 ? float(strength) : 1.0f;
  const auto& et = g.emissiveTexture;
  if (et.index >= 0 && ke != vec3(0.0f)) {
    const TextureMap emissive = textures.load(et.index, et.texCoord, et.extensions, TextureEncoding::srgb8, who + " emissiveTexture");
    if (emissive.present()) {
      ke *= mean_colour(textures.textures[size_t(emissive.texture)]);
      warn(who + ": emissiveTexture is rendered as its mean colour");
    }
  }
  if (!is_finite(ke)) ke = vec3(0.0f);
  m.ke = ke;
  m.name = name;
  return m;
}

// A node's local transform: its matrix, else translation * rotation * scale.
dmat4 local_transform(const tinygltf::Node& n, const AccessorReader& reader, int index) {
  const std::string who = "node " + std::to_string(index);
  auto finite = [&](const std::vector<double>& v) {
    for (double x : v)
      if (!std::isfinite(x)) reader.fail(who + " has a non-finite transform");
  };
  finite(n.matrix), finite(n.translation), finite(n.rotation), finite(n.scale);
  if (!n.matrix.empty()) {
    if (n.matrix.size() != 16) reader.fail(who + ": matrix has " + std::to_string(n.matrix.size()) + " numbers, not 16");
    return glm::make_mat4(n.matrix.data());  // column-major, as glTF stores it
  }
  dmat4 m(1.0);
  if (!n.translation.empty()) {
    if (n.translation.size() != 3) reader.fail(who + ": translation must have 3 numbers");
    m = glm::translate(m, dvec3(n.translation[0], n.translation[1], n.translation[2]));
  }
  if (!n.rotation.empty()) {
    if (n.rotation.size() != 4) reader.fail(who + ": rotation must have 4 numbers");
    glm::dquat q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);  // glTF: x, y, z, w
    const double length = glm::length(q);
    if (!(length > 0.0)) reader.fail(who + ": rotation is a zero quaternion");
    m = m * glm::mat4_cast(q / length);
  }
  if (!n.scale.empty()) {
    if (n.scale.size() != 3) reader.fail(who + ": scale must have 3 numbers");
    m = glm::scale(m, dvec3(n.scale[0], n.scale[1], n.scale[2]));
  }
  return m;
}

// Triangles of a primitive's vertex list (indices into its vertices).
std::vector<uvec3> triangles_of(int mode, const std::vector<uint32_t>& v) {
  std::vector<uvec3> out;
  const size_t n = v.size();
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    for (size_t i = 0; i + 2 < n; i += 3) out.push_back({v[i], v[i + 1], v[i + 2]});
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    // Every other triangle of a strip is wound the other way round.
    for (size_t i = 0; i + 2 < n; ++i)
      out.push_back(i % 2 == 0 ? uvec3(v[i], v[i + 1], v[i + 2]) : uvec3(v[i + 1], v[i], v[i + 2]));
  } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
    for (size_t i = 1; i + 1 < n; ++i) out.push_back({v[i], v[i + 1], v[0]});
  }
  return out;
}

struct PlacedCamera {
  vec3 eye, forward, up;
  float fov_y_deg;
};

// The scene's geometry as it is gathered, world-space.
struct Gathered {
  std::vector<vec3> positions;
  std::vector<uvec3> triangles;
  std::vector<uint32_t> material_ids;  // glTF material index, or kNoAttribute for none
  SceneAttributes attributes;
  bool any_normals = false, any_uvs = false;
  std::vector<PlacedCamera> cameras;
  size_t skipped_points_lines = 0;
};

void add_primitive(const tinygltf::Primitive& p, const std::string& who, const dmat4& world,
                   const AccessorReader& reader, Gathered& g) {
  for (const auto& [name, ext] : p.extensions)
    if (kRefusedExtensions.count(name)) reader.fail(who + " is compressed with " + name + ", which pathview does not read");
  const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
  if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) {
    if (mode < 0 || mode > TINYGLTF_MODE_TRIANGLE_FAN) reader.fail(who + ": unknown mode " + std::to_string(mode));
    ++g.skipped_points_lines;
    return;
  }
  const auto position = p.attributes.find("POSITION");
  if (position == p.attributes.end()) reader.fail(who + " has no POSITION attribute");
  const std::vector<double> pos = reader.read(position->second, 3, kAnyComponent, who + " POSITION");
  const size_t n = pos.size() / 3;
  std::vector<uint32_t> corners;
  if (p.indices >= 0) {
    const std::vector<double> idx = reader.read(p.indices, 1, kIndexComponent, who + " indices");
    corners.resize(idx.size());
    for (size_t i = 0; i < idx.size(); ++i) {
      if (idx[i] >= double(n))
        reader.fail(who + ": index " + std::to_string(uint64_t(idx[i])) + " is out of range (the primitive has " +
                    std::to_string(n) + " vertices)");
      corners[i] = uint32_t(idx[i]);
    }
  } else {
    corners.resize(n);
    for (size_t i = 0; i < n; ++i) corners[i] = uint32_t(i);
  }
  std::vector<uvec3> tris = triangles_of(mode, corners);
  if (wide(g.triangles.size()) + tris.size() > kMaxGltfTriangles || wide(g.positions.size()) + n > kMaxGltfTriangles * 3)
    reader.fail("the scene has more than " + std::to_string(kMaxGltfTriangles) + " triangles after instancing");

  // Positions by the world matrix; normals by its inverse transpose; a
  // mirroring matrix (negative determinant) turns the winding round.
  const dmat3 linear(world);
  const dmat3 normal_matrix = glm::transpose(glm::inverse(linear));
  const bool mirrored = glm::determinant(linear) < 0.0;
  const uint32_t base = uint32_t(g.positions.size());
  for (size_t i = 0; i < n; ++i)
    g.positions.push_back(vec3(world * glm::dvec4(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2], 1.0)));

  std::optional<uint32_t> normal_base, uv_base;
  if (const auto it = p.attributes.find("NORMAL"); it != p.attributes.end()) {
    const std::vector<double> nrm = reader.read(it->second, 3, kAnyComponent, who + " NORMAL");
    if (nrm.size() != pos.size()) reader.fail(who + ": NORMAL has " + std::to_string(nrm.size() / 3) + " elements, POSITION " + std::to_string(n));
    normal_base = uint32_t(g.attributes.normals.size());
    for (size_t i = 0; i < n; ++i)
      g.attributes.normals.push_back(vec3(normal_matrix * dvec3(nrm[3 * i], nrm[3 * i + 1], nrm[3 * i + 2])));
  }
  if (const auto it = p.attributes.find("TEXCOORD_0"); it != p.attributes.end()) {
    const std::vector<double> uv = reader.read(it->second, 2, kAnyComponent, who + " TEXCOORD_0");
    if (uv.size() / 2 != n) reader.fail(who + ": TEXCOORD_0 has " + std::to_string(uv.size() / 2) + " elements, POSITION " + std::to_string(n));
    uv_base = uint32_t(g.attributes.uvs.size());
    for (size_t i = 0; i < n; ++i) g.attributes.uvs.push_back(vec2(float(uv[2 * i]), float(1.0 - uv[2 * i + 1])));
  }
  // The tangent frame comes from the texture coordinates (core/scene/bump.h);
  // TANGENT is checked, not used.
  if (const auto it = p.attributes.find("TANGENT"); it != p.attributes.end())
    if (reader.count(it->second, who + " TANGENT") != n || reader.read(it->second, 4, kAnyComponent, who + " TANGENT").size() != 4 * n)
      reader.fail(who + ": TANGENT and POSITION differ in length");

  for (uvec3 t : tris) {
    if (mirrored) std::swap(t.y, t.z);
    g.triangles.push_back(t + uvec3(base));
    g.material_ids.push_back(p.material < 0 ? kNoAttribute : uint32_t(p.material));
    g.attributes.normal_corners.push_back(normal_base ? t + uvec3(*normal_base) : uvec3(kNoAttribute));
    g.attributes.uv_corners.push_back(uv_base ? t + uvec3(*uv_base) : uvec3(kNoAttribute));
  }
  g.any_normals |= normal_base.has_value();
  g.any_uvs |= uv_base.has_value();
}

// Walks the scene's node tree depth first, each node once.
void gather_scene(const tinygltf::Model& model, const tinygltf::Scene& scene, const AccessorReader& reader,
                  std::vector<std::string>& warnings, const std::string& path, Gathered& g) {
  struct Visit {
    int node;
    dmat4 parent;
    bool leaving;
  };
  std::vector<Visit> stack;
  std::vector<char> on_path(model.nodes.size(), 0), seen(model.nodes.size(), 0);
  auto push = [&](int node, const dmat4& parent, const std::string& from) {
    if (node < 0 || size_t(node) >= model.nodes.size())
      reader.fail(from + " names node " + std::to_string(node) + ", which does not exist (the file has " +
                  std::to_string(model.nodes.size()) + " nodes)");
    if (on_path[size_t(node)]) reader.fail("node " + std::to_string(node) + " is its own ancestor");
    if (seen[size_t(node)]) reader.fail("node " + std::to_string(node) + " has more than one parent");
    stack.push_back({node, parent, false});
  };
  for (auto it = scene.nodes.rbegin(); it != scene.nodes.rend(); ++it) push(*it, dmat4(1.0), "the scene");
  while (!stack.empty()) {
    const Visit v = stack.back();
    stack.pop_back();
    if (v.leaving) {
      on_path[size_t(v.node)] = 0;
      continue;
    }
    if (seen[size_t(v.node)]) reader.fail("node " + std::to_string(v.node) + " has more than one parent");
    seen[size_t(v.node)] = on_path[size_t(v.node)] = 1;
    const tinygltf::Node& node = model.nodes[size_t(v.node)];
    const dmat4 world = v.parent * local_transform(node, reader, v.node);
    stack.push_back({v.node, dmat4(1.0), true});
    for (auto c = node.children.rbegin(); c != node.children.rend(); ++c)
      push(*c, world, "node " + std::to_string(v.node));
    if (node.mesh >= 0) {
      if (size_t(node.mesh) >= model.meshes.size())
        reader.fail("node " + std::to_string(v.node) + " names mesh " + std::to_string(node.mesh) + ", which does not exist");
      const tinygltf::Mesh& mesh = model.meshes[size_t(node.mesh)];
      for (size_t k = 0; k < mesh.primitives.size(); ++k)
        add_primitive(mesh.primitives[k], "mesh " + std::to_string(node.mesh) + " primitive " + std::to_string(k),
                      world, reader, g);
    }
    if (node.camera >= 0 && size_t(node.camera) < model.cameras.size()) {
      const tinygltf::Camera& c = model.cameras[size_t(node.camera)];
      const double fov = c.perspective.yfov * 180.0 / 3.14159265358979323846;
      const dmat3 linear(world);
      const vec3 eye(world[3]), forward(glm::normalize(linear * dvec3(0, 0, -1))), up(glm::normalize(linear * dvec3(0, 1, 0)));
      const std::string who = path + ": camera " + std::to_string(node.camera);
      if (c.type != "perspective")
        warnings.push_back(who + " is " + c.type + "; only perspective cameras are used");
      else if (!(fov >= kMinFovDeg && fov <= kMaxFovDeg))
        warnings.push_back(who + ": yfov " + std::to_string(c.perspective.yfov) + " is out of range; ignored");
      else if (!is_finite(eye) || !is_finite(forward) || !is_finite(up) || glm::length(glm::cross(forward, up)) < 1e-3f)
        warnings.push_back(who + ": its node's transform is degenerate; ignored");
      else
        g.cameras.push_back({eye, forward, up, float(fov)});
    }
  }
}

}  // namespace

Scene load_gltf(const std::string& path, LoadProgress* progress) {
  if (progress) progress->begin(LoadProgress::Stage::reading);
  check_scene_file(path);
  std::string magic(4, '\0');
  std::ifstream(path, std::ios::binary).read(magic.data(), 4);

  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  ImageBytes images;
  images.model = &model;
  loader.SetImageLoader(keep_image_bytes, &images);
  std::string err, warn;
  bool ok = false;
  try {
    ok = magic == "glTF" ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                         : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  } catch (const std::exception& e) {  // nlohmann's, on a value of the wrong type
    throw SceneError(path + ": not a readable glTF file (" + e.what() + ")");
  }
  // tinygltf reads extensionsRequired before it fails on what they change.
  for (const std::string& name : model.extensionsRequired)
    if (kRefusedExtensions.count(name)) throw SceneError(path + ": requires " + name + ", which pathview does not read");
  if (!ok) {
    const auto errors = lines_of(err);
    throw SceneError(path + ": " + (errors.empty() ? std::string("not a readable glTF file") : errors.front()));
  }
  std::vector<std::string> warnings;
  for (const std::string& w : lines_of(warn)) warnings.push_back(path + ": " + w);
  for (const std::string& e : lines_of(err)) warnings.push_back(path + ": " + e);
  for (const std::string& name : model.extensionsUsed) {
    if (name == "KHR_lights_punctual")
      warnings.push_back(path + ": KHR_lights_punctual: punctual lights are not supported yet; the file's lights are ignored");
    else if (!kSupportedExtensions.count(name) && !kRefusedExtensions.count(name))
      warnings.push_back(path + ": extension " + name + " is not supported; ignored");
  }
  if (!model.skins.empty() || !model.animations.empty())
    warnings.push_back(path + ": skins and animations are not applied; the nodes' own transforms are rendered");

  if (progress) progress->begin(LoadProgress::Stage::parsing);
  if (model.scenes.empty()) throw SceneError(path + ": the file has no scene");
  const int scene_index = model.defaultScene >= 0 ? model.defaultScene : 0;
  if (size_t(scene_index) >= model.scenes.size())
    throw SceneError(path + ": the default scene " + std::to_string(scene_index) + " does not exist");
  const AccessorReader reader(model, path);
  Gathered g;
  gather_scene(model, model.scenes[size_t(scene_index)], reader, warnings, path, g);
  const std::string skipped = "skipped " + std::to_string(g.skipped_points_lines) +
                              " primitives of points or lines (only triangles are rendered)";
  if (g.triangles.empty())
    throw SceneError(path + ": the scene has no triangles" + (g.skipped_points_lines ? " (" + skipped + ")" : ""));
  if (g.skipped_points_lines > 0) warnings.push_back(path + ": " + skipped);

  if (progress) progress->begin(LoadProgress::Stage::materials);
  GltfTextures textures(model, images, path, warnings);
  std::vector<Material> materials;
  std::map<uint32_t, uint32_t> scene_material;  // glTF index (kNoAttribute: none) -> scene's
  size_t without_material = 0;
  for (uint32_t& id : g.material_ids) {
    const uint32_t gltf = id < model.materials.size() ? id : kNoAttribute;
    if (id != kNoAttribute && gltf == kNoAttribute)
      throw SceneError(path + ": a primitive names material " + std::to_string(id) + ", which does not exist");
    without_material += gltf == kNoAttribute;
    const auto [it, added] = scene_material.try_emplace(gltf, uint32_t(materials.size()));
    if (added)
      materials.push_back(gltf == kNoAttribute ? Material{}
                                               : material_from_gltf(model.materials[gltf], int(gltf), textures,
                                                                    [&](const std::string& w) { warnings.push_back(path + ": " + w); }));
    id = it->second;
  }
  if (without_material > 0)
    warnings.push_back(path + ": " + std::to_string(without_material) +
                       " triangles have no material; using default grey diffuse (Kd 0.5)");
  g.attributes.textures = std::move(textures.textures);
  if (!g.any_normals) g.attributes.normal_corners.clear(), g.attributes.normals.clear();
  if (!g.any_uvs) g.attributes.uv_corners.clear(), g.attributes.uvs.clear();
  std::vector<PlacedCamera> cameras = std::move(g.cameras);

  if (progress) progress->begin(LoadProgress::Stage::building);
  g.positions.reserve(g.positions.size() + 1);  // make_scene keeps one more for Embree
  Scene scene = make_scene(std::move(g.positions), std::move(g.triangles), std::move(g.material_ids),
                           std::move(materials), path, std::move(g.attributes));
  warnings.insert(warnings.end(), scene.warnings.begin(), scene.warnings.end());
  scene.warnings = std::move(warnings);
  // Each camera looks at the point of its view axis nearest the scene's centre.
  const vec3 centre = 0.5f * (scene.bounds.lo + scene.bounds.hi);
  const float size = std::max(glm::length(scene.bounds.hi - scene.bounds.lo), 1e-3f);
  for (const PlacedCamera& c : cameras) {
    const float distance = std::max(glm::dot(centre - c.eye, c.forward), 1e-2f * size);
    scene.cameras.push_back({c.eye, c.eye + distance * c.forward, c.up, c.fov_y_deg});
  }
  if (!scene.cameras.empty()) scene.camera = scene.cameras.front();
  return scene;
}

}  // namespace pv
