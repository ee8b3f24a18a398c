#include "load/mtl.h"

#include "load/texture_library.h"
#include "scene/scene.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <set>
#include <sstream>
#include <string_view>

namespace pv::detail {
namespace {

namespace fs = std::filesystem;

// The colour the renderer uses for one tinyobjloader read: a non-finite
// component becomes 0, the rest is clamped to [0, hi] (Kd: 1, Ke: no limit).
vec3 usable_colour(vec3 c, float hi) {
  for (int k = 0; k < 3; ++k) c[k] = std::isfinite(c[k]) ? std::clamp(c[k], 0.0f, hi) : 0.0f;
  return c;
}
vec3 usable_kd(const vec3& kd) { return usable_colour(kd, 1.0f); }
vec3 usable_ke(const vec3& ke) { return usable_colour(ke, std::numeric_limits<float>::infinity()); }

// A decimal number as the MTL format writes one: [+-]digits[.digits][e[+-]digits]
// (or .digits). Unlike strtod, no hex, "nan" or "inf": tinyobjloader reads none.
bool is_decimal_number(std::string_view t) {
  size_t i = 0, digits = 0;
  auto skip_digits = [&] {
    size_t n = 0;
    while (i < t.size() && t[i] >= '0' && t[i] <= '9') ++i, ++n;
    return n;
  };
  if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
  digits += skip_digits();
  if (i < t.size() && t[i] == '.') {
    ++i;
    digits += skip_digits();
  }
  if (digits == 0) return false;
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) ++i;
    if (skip_digits() == 0) return false;
  }
  return i == t.size();
}

bool is_nan_or_inf(std::string_view t) {
  if (!t.empty() && (t[0] == '+' || t[0] == '-')) t.remove_prefix(1);
  std::string lower(t.substr(0, 16));
  for (char& ch : lower) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  return lower == "nan" || lower == "inf" || lower == "infinity";
}

// A token as quoted in a warning: at most 24 characters.
std::string shown(std::string_view t) {
  return t.size() <= 24 ? std::string(t) : std::string(t.substr(0, 24)) + "...";
}

// "'a' is not a number" / "'a', 'b' are not numbers".
std::string listed(const std::vector<std::string>& tokens, const std::string& one, const std::string& many) {
  std::string out;
  for (size_t i = 0; i < tokens.size(); ++i) out += (i ? ", " : "") + tokens[i];
  return out + (tokens.size() == 1 ? one : many);
}

// What tinyobjloader reads for a single Kd/Ke line: parse the line alone.
vec3 tinyobj_colour(std::string_view line, bool kd) {
  std::istringstream in{std::string(line)};
  std::map<std::string, int> names;
  std::vector<tinyobj::material_t> one;
  std::string warn, err;
  tinyobj::LoadMtl(&names, &one, &in, &warn, &err);
  return one.empty() ? vec3(0.0f) : to_vec3(kd ? one.back().diffuse : one.back().emission);
}

constexpr size_t kMaxMtlWarnings = 20;  // per MTL file; the rest are counted

// Checks, with line numbers, the MTL statements whose values are rendered (Kd
// and Ke; convert_materials only tests the others for presence) for what
// tinyobjloader silently reads as 0 or as infinity: words, nan/inf, too few or
// too many numbers, overflow; and negative values, which are clamped to 0.
// Returns one warning per bad line, "FILE:LINE: Kd: ...; read as r g b", with
// the colour the renderer will use (usable_kd/usable_ke of what was read).
//
// Also returns the text for tinyobjloader to parse: the MTL format allows one
// number for a colour ("Kd 0.5" is grey, g and b equal to r), which
// tinyobjloader alone reads as (0.5, 0, 0), so such lines are spelled out as
// three numbers; every other line, and every line ending, is kept as it is.
//
// And it records, per material, which statements it has and on which line
// (MtlBlock), in the order tinyobjloader adds the materials, so the mapping
// can tell "absent" from tinyobjloader's defaults and name lines in warnings.
struct MtlScan {
  std::vector<std::string> warnings;
  std::string text;
  std::vector<MtlBlock> blocks;
};
MtlScan scan_mtl_text(const std::string& text, const std::string& file) {
  MtlScan scan;
  std::vector<std::string>& warnings = scan.warnings;
  // tinyobjloader adds a material at each newmtl that follows a named one,
  // and the current one at the end of the file.
  MtlBlock block{file, 0, "", {}, {}};
  static const std::set<std::string_view> kTracked = {"Kd", "Ks", "Ke", "Ns", "Ni", "d",  "Tr",
                                                      "Tf", "Kt", "illum", "Pr", "Pm"};
  static const std::set<std::string_view> kTextures = {"map_Kd", "map_Ks", "map_Ka", "map_Ke", "map_Ns", "map_d",
                                                       "map_Tr", "map_bump", "map_Bump", "bump", "norm", "map_Pr",
                                                       "map_Pm", "map_Ps", "disp", "decal", "refl"};
  scan.text.reserve(text.size());
  size_t bad_lines = 0;
  size_t line_no = 0;
  size_t pos = 0;
  while (pos < text.size()) {
    // Lines end at \n, \r\n or \r, as tinyobjloader splits them.
    size_t end = text.find_first_of("\r\n", pos);
    if (end == std::string::npos) end = text.size();
    ++line_no;
    std::string_view line(text.data() + pos, end - pos);
    const size_t line_start = scan.text.size(), line_length = end - pos;  // in scan.text, without the ending
    const size_t next = std::min(end + (text.compare(end, 2, "\r\n") == 0 ? 2 : 1), text.size());
    scan.text.append(text, pos, next - pos);
    pos = next;
    line = line.substr(0, line.find('\0'));  // tinyobjloader reads up to a NUL
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string_view::npos) continue;
    line = line.substr(first, line.find_last_not_of(" \t") + 1 - first);
    const std::string_view keyword = line.substr(0, std::min(line.find_first_of(" \t"), line.size()));
    if (keyword == "newmtl" && line.size() > 6) {
      if (!block.name.empty()) scan.blocks.push_back(std::move(block));
      block = MtlBlock{file, line_no, std::string(line.substr(7)), {}, {}};
      continue;
    }
    if ((kTracked.count(keyword) || kTextures.count(keyword)) && keyword.size() < line.size())
      block.keys[std::string(keyword)] = line_no;
    if (kTextures.count(keyword) && keyword.size() < line.size())
      block.maps[std::string(keyword)] = std::string(line.substr(keyword.size() + 1));
    if (line.size() < 2 || line[0] != 'K' || (line[1] != 'd' && line[1] != 'e')) continue;
    if (line.size() > 2 && line[2] != ' ' && line[2] != '\t') continue;  // another keyword
    const bool kd = line[1] == 'd';

    std::vector<std::string_view> tokens;
    for (size_t i = 2; (i = line.find_first_not_of(" \t", i)) != std::string_view::npos;) {
      const size_t j = std::min(line.find_first_of(" \t", i), line.size());
      tokens.push_back(line.substr(i, j - i));
      i = j;
    }
    std::string grey_line;  // "Kd v v v" for a one-number colour
    if (tokens.size() == 1 && is_decimal_number(tokens[0])) {
      const std::string v(tokens[0]);
      grey_line = std::string(line.substr(0, 2)) + " " + v + " " + v + " " + v;
      scan.text.replace(line_start, line_length, grey_line);
      line = grey_line;
      tokens = {line.substr(3, v.size()), line.substr(4 + v.size(), v.size()), line.substr(5 + 2 * v.size(), v.size())};
    }
    // Fast path: three plain numbers (no sign, no exponent) are read exactly.
    auto plain = [](std::string_view t) {
      return t.size() <= 30 && t.find_first_of("-eE") == std::string_view::npos && is_decimal_number(t);
    };
    if (tokens.size() == 3 && plain(tokens[0]) && plain(tokens[1]) && plain(tokens[2])) continue;
    std::vector<std::string> problems;
    std::string value;
    if (tokens.empty()) {
      problems.push_back("no values");
      value = "the statement is ignored";
    } else {
      const vec3 read = tinyobj_colour(line, kd);
      if (tokens[0] == "spectral" || tokens[0] == "xyz") {
        problems.push_back("'" + std::string(tokens[0]) + "' colours are not supported");
      } else {
        if (tokens.size() != 3)
          problems.push_back("expected 3 numbers (r g b) or 1 (grey), got " + std::to_string(tokens.size()));
        std::vector<std::string> words, non_finite, overflow, negative;
        for (size_t k = 0; k < tokens.size() && k < 3; ++k) {
          if (!is_decimal_number(tokens[k]))
            (is_nan_or_inf(tokens[k]) ? non_finite : words).push_back("'" + shown(tokens[k]) + "'");
          else if (!std::isfinite(read[int(k)]))
            overflow.push_back(shown(tokens[k]));
          else if (read[int(k)] < 0.0f)
            negative.push_back(shown(tokens[k]));
        }
        if (!words.empty()) problems.push_back(listed(words, " is not a number", " are not numbers"));
        if (!non_finite.empty())
          problems.push_back(listed(non_finite, " is not a finite number", " are not finite numbers"));
        if (!overflow.empty())
          problems.push_back(listed(overflow, " is beyond the float range", " are beyond the float range"));
        if (!negative.empty()) problems.push_back(listed(negative, " is negative", " are negative"));
      }
      if (!problems.empty()) {
        const vec3 used = kd ? usable_kd(read) : usable_ke(read);
        std::ostringstream o;
        o << "read as " << used.x << ' ' << used.y << ' ' << used.z;
        value = o.str();
      }
    }
    if (problems.empty()) continue;
    if (++bad_lines > kMaxMtlWarnings) continue;
    std::string msg = file + ":" + std::to_string(line_no) + ": " + (kd ? "Kd: " : "Ke: ");
    for (const std::string& p : problems) msg += p + "; ";
    warnings.push_back(msg + value);
  }
  if (bad_lines > kMaxMtlWarnings)
    warnings.push_back(file + ": " + std::to_string(bad_lines - kMaxMtlWarnings) + " more bad Kd/Ke lines not listed");
  scan.blocks.push_back(std::move(block));
  return scan;
}

// A value of a number statement clamped to [lo, hi]; non-finite becomes lo.
float usable_number(float v, float lo, float hi) { return std::isfinite(v) ? std::clamp(v, lo, hi) : lo; }

// The MTL mapping (README, "Materials"): what one MTL material renders as.
// `note` collects a feature shared by many materials (reported once, with
// the material names); `warn` a problem of this material (with file and line).
Material material_from_mtl(const tinyobj::material_t& t, const MtlBlock& b,
                           const std::function<void(const std::string&)>& note,
                           const std::function<void(const std::string& key, const std::string&)>& warn) {
  // Colours: non-finite and negative values become 0 (scan_mtl_text named
  // their lines); reflectances above 1 are clamped.
  const vec3 kd = usable_kd(to_vec3(t.diffuse));
  const vec3 ke = usable_ke(to_vec3(t.emission));
  const vec3 ks = usable_kd(to_vec3(t.specular));
  const vec3 ks_raw = to_vec3(t.specular);
  if (glm::any(glm::greaterThan(to_vec3(t.diffuse), vec3(1.0f)))) note("Kd above 1, clamped to 1");
  if (glm::any(glm::greaterThan(ks_raw, vec3(1.0f)))) warn("Ks", "Ks above 1 would reflect more light than arrives; clamped to 1");

  const bool has_illum = b.has("illum");
  const int illum = t.illum;
  const bool has_ks = max_component(ks) > 0.0f;
  const bool has_tf = b.has("Tf") || b.has("Kt");
  const vec3 tf = has_tf ? usable_kd(to_vec3(t.transmittance)) : vec3(1.0f);
  const bool see_through = (b.has("d") || b.has("Tr")) && t.dissolve < 1.0f;
  const float coverage = see_through ? usable_number(t.dissolve, 0.0f, 1.0f) : 1.0f;
  const bool tinted = has_tf && glm::any(glm::lessThan(tf, vec3(1.0f)));
  const float ni = t.ior;
  if (b.has("Ni") && !(std::isfinite(ni) && ni >= 0.001f && ni <= 1000.0f)) warn("Ni", "Ni must be in [0.001, 1000]; using 1.5");
  const float eta = b.has("Ni") && std::isfinite(ni) && ni >= 0.001f && ni <= 1000.0f ? ni : 1.5f;
  // Roughness from the Phong exponent; a mirror when Ns is absent or >= 1000.
  const float ns = usable_number(t.shininess, 0.0f, 1e30f);
  const float alpha_ns = !b.has("Ns") || ns >= 1000.0f ? 0.0f : alpha_from_phong_exponent(ns);

  // What every kind shares: the name, the emission, and (but for glass) the coverage.
  const auto finish = [&](Material r, float r_coverage) {
    r.name = t.name;
    r.ke = ke;
    r.coverage = r_coverage;
    return r;
  };
  Material m = finish(make_lambert(kd), 1.0f);
  const auto lambert = [&](const std::string& key, const std::string& why) {
    warn(key, why + "; rendered as Lambert Kd");
    return m;
  };

  // The PBR extension wins over illum (exporters write both); its maps
  // alone make a material PBR too (the constants then default to 0).
  if (b.has("Pr") || b.has("Pm") || b.has("map_Pr") || b.has("map_Pm")) {
    const float pm = usable_number(t.metallic, 0.0f, 1.0f), pr = usable_number(t.roughness, 0.0f, 1.0f);
    if (pm != t.metallic || pr != t.roughness) warn(b.has("Pm") ? "Pm" : "Pr", "Pr and Pm must be in [0, 1]; clamped");
    return finish(make_metallic_roughness({kd, pr, pm}), coverage);
  }
  const bool glass_illum = illum == 4 || illum == 6 || illum == 7 || illum == 9;
  if (glass_illum || ((see_through || tinted) && b.has("Ni") && ni > 1.0f)) {
    return finish(make_dielectric(eta, alpha_ns, tf), 1.0f);
  }
  // Not glass: d < 1 is coverage (an alpha cut-out), as for map_d.
  m.coverage = coverage;
  if (illum == 3 || illum == 5 || illum == 8) {
    if (!has_ks) return lambert("illum", "illum " + std::to_string(illum) + " is a mirror but Ks is 0 or absent");
    return finish(make_conductor(ks, alpha_ns), coverage);
  }
  if (has_illum && (illum < 0 || illum > 2))
    return lambert("illum", "illum " + std::to_string(illum) + " is not supported");
  if (has_ks) {
    // illum 2, or no illum at all: a glossy coat over the diffuse base.
    if (has_illum && illum < 2)
      return lambert("Ks", "Ks > 0 with illum " + std::to_string(illum) + " (no specular term)");
    return finish(make_plastic(kd, ks, alpha_from_phong_exponent(b.has("Ns") ? ns : 1.0f)), coverage);
  }
  return m;
}

}  // namespace

bool CheckedMaterialReader::operator()(const std::string& name, std::vector<tinyobj::material_t>* materials,
                                       std::map<std::string, int>* names, std::string* warn, std::string* err) {
  std::vector<std::string> dirs;
  std::istringstream split(mtl_dir_);
  for (std::string d; std::getline(split, d, ':');) dirs.push_back(d);
  // An absolute name (`mtllib /abs/scene.mtl`) is used as given, not
  // joined to the OBJ's folder; an empty mtl_dir also means the name as it is.
  if (dirs.empty() || fs::path(name).is_absolute()) dirs.assign(1, "");
  for (const std::string& dir : dirs) {
    const std::string file = dir.empty() ? name : dir.back() == '/' ? dir + name : dir + "/" + name;
    // A folder (an empty or folder name after mtllib) is not an MTL file:
    // reading one fails with an I/O exception, so it counts as not found.
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) continue;
    std::ifstream f(file, std::ios::binary);
    if (!f) continue;
    std::string raw;
    try {
      raw.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    } catch (const std::exception& e) {
      throw SceneError(file + ": read error: " + e.what());
    }
    MtlScan scan = scan_mtl_text(raw, file);
    warnings.insert(warnings.end(), scan.warnings.begin(), scan.warnings.end());
    std::istringstream in(std::move(scan.text));
    const size_t before = materials->size();
    tinyobj::LoadMtl(names, materials, &in, warn, err);
    // One block per material added; should the counts ever differ, the
    // materials keep their file but no statement lines.
    const size_t added = materials->size() - before;
    if (scan.blocks.size() != added) scan.blocks.assign(added, MtlBlock{file, 0, "", {}, {}});
    blocks.insert(blocks.end(), scan.blocks.begin(), scan.blocks.end());
    material_ids = *names;
    this->materials = *materials;
    return true;
  }
  if (warn) *warn += "Material file [ " + name + " ] not found in a path : " + mtl_dir_ + "\n";
  return false;
}

std::vector<Material> convert_materials(const std::vector<tinyobj::material_t>& mtl, const std::vector<MtlBlock>& blocks,
                                        const std::string& path, std::vector<std::string>& warnings,
                                        TextureLibrary& library) {
  std::map<std::string, std::vector<std::string>> unsupported;  // feature -> material names
  std::vector<Material> out;
  for (size_t i = 0; i < mtl.size(); ++i) {
    const tinyobj::material_t& m = mtl[i];
    const MtlBlock block = i < blocks.size() ? blocks[i] : MtlBlock{path, 0, m.name, {}, {}};
    auto note = [&](const std::string& feature) { unsupported[feature].push_back(m.name); };
    auto warn = [&](const std::string& key, const std::string& what) {
      warnings.push_back(block.where(key) + ": material '" + m.name + "': " + what);
    };
    if (m.sheen != 0.0f || m.clearcoat_thickness != 0.0f)
      note("the PBR sheen and clearcoat (Ps/Pc) are not supported, ignored");
    for (const auto& [key, value] : m.unknown_parameter) note("unknown statement '" + key + "' ignored");
    Material material = material_from_mtl(m, block, note, warn);
    // Texture maps: the colour maps this material's kind reads.
    // One normal perturbation: norm, else the first bump statement.
    std::string bump_key;
    for (const char* key : {"norm", "map_Bump", "map_bump", "bump"})
      if (bump_key.empty() && block.maps.count(key)) bump_key = key;
    for (const auto& [key, value] : block.maps) {
      if (key == bump_key && key == "norm") {
        material.maps.normal = library.load(value, TextureEncoding::snorm8, block, key, warn);
      } else if (key == bump_key) {
        const TextureLibrary::Bump bump = library.load_bump(value, block, key, warn);
        (bump.height ? material.maps.height : material.maps.normal) = bump.map;
      } else if (key == "norm" || key == "map_Bump" || key == "map_bump" || key == "bump") {
        warn(key, key + " ignored: the material's normal comes from " + bump_key);
      } else if ((key == "map_Pr" || key == "map_Pm") && material.pbr) {
        (key == "map_Pr" ? material.maps.roughness : material.maps.metallic) =
            library.load(value, TextureEncoding::linear8, block, key, warn);
      } else if (key == "map_Kd" && material.kind != MaterialKind::dielectric) {
        material.maps.kd = library.load(value, TextureEncoding::srgb8, block, key, warn);
      } else if (key == "map_Ks" && (material.kind == MaterialKind::conductor || material.kind == MaterialKind::plastic)) {
        material.maps.ks = library.load(value, TextureEncoding::srgb8, block, key, warn);
      } else if (key == "map_d" && material.kind != MaterialKind::dielectric) {
        material.maps.alpha = library.load(value, TextureEncoding::linear8, block, key, warn);
      } else if (key == "map_Kd" || key == "map_Ks" || key == "map_d") {
        note(key + " on a material that does not use it, ignored");
      } else {
        note(key + " texture maps are not supported yet, ignored");
      }
    }
    out.push_back(std::move(material));
  }
  for (const auto& [feature, names] : unsupported) {
    std::string list;
    list = names.size() == 1 ? "material" : "materials";
    for (size_t i = 0; i < names.size() && i < 4; ++i) list += (i ? ", '" : " '") + names[i] + "'";
    if (names.size() > 4) list += ", ... (" + std::to_string(names.size()) + " materials)";
    warnings.push_back(path + ": MTL " + list + ": " + feature);
  }
  return out;
}

}  // namespace pv::detail
