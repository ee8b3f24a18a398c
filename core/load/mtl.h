// MTL files through tinyobjloader: each file checked as it is read
// (CheckedMaterialReader), and the materials it defines mapped to the
// renderer's (convert_materials). Internal to core/load.
#pragma once

#include "materials/material.h"

#include <tiny_obj_loader.h>

#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace pv::detail {

class TextureLibrary;

// tinyobjloader's three reals as a vec3.
inline vec3 to_vec3(const tinyobj::real_t* v) { return vec3(float(v[0]), float(v[1]), float(v[2])); }

// One material of an MTL file: which statements it has and on which line, so
// the mapping can tell "absent" from tinyobjloader's defaults and name lines
// in warnings.
struct MtlBlock {
  std::string file;
  size_t line = 0;                        // of its newmtl statement; 0 before any
  std::string name;
  std::map<std::string, size_t> keys;     // statement -> line of its last occurrence
  std::map<std::string, std::string> maps;  // texture statement -> its value as written
  bool has(const std::string& key) const { return keys.count(key) > 0; }
  // "FILE:LINE" of a statement, else of the newmtl line, else the file.
  std::string where(const std::string& key = "") const {
    const auto it = keys.find(key);
    const size_t l = it != keys.end() ? it->second : line;
    return l ? file + ":" + std::to_string(l) : file;
  }
};

// A problem of one material, with the statement it is about (MTL file and line).
using Warn = std::function<void(const std::string& key, const std::string&)>;

// Opens MTL files as tinyobj::MaterialFileReader does (the name joined to each
// ':'-separated folder of mtl_dir in turn, the first that opens wins, the same
// warning when none does), checks each with scan_mtl_text, then parses the same
// text with tinyobj::LoadMtl. tinyobjloader's mtllib handling decides which
// names are opened, so exactly the files it loads are checked.
class CheckedMaterialReader : public tinyobj::MaterialReader {
 public:
  explicit CheckedMaterialReader(std::string mtl_dir) : mtl_dir_(std::move(mtl_dir)) {}

  bool operator()(const std::string& name, std::vector<tinyobj::material_t>* materials,
                  std::map<std::string, int>* names, std::string* warn, std::string* err) override;

  // Forgets what it read: for a parse started again from the text's start.
  void reset() {
    warnings.clear();
    blocks.clear();
    material_ids.clear();
    materials.clear();
  }

  std::vector<std::string> warnings;  // from scan_mtl_text, each naming its MTL file and line
  std::vector<MtlBlock> blocks;       // parallel to the materials tinyobjloader read
  std::map<std::string, int> material_ids;  // tinyobjloader's name -> material, after the last MTL file
  std::vector<tinyobj::material_t> materials;  // tinyobjloader's materials, after the last MTL file

 private:
  std::string mtl_dir_;
};

// Converts MTL materials (material_from_mtl), collecting one warning per
// unsupported feature, and loads their texture maps.
std::vector<Material> convert_materials(const std::vector<tinyobj::material_t>& mtl, const std::vector<MtlBlock>& blocks,
                                        const std::string& path, std::vector<std::string>& warnings,
                                        TextureLibrary& library);

}  // namespace pv::detail
