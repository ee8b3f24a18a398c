#include "load_obj.h"

#include <nlohmann/json.hpp>
#include <tiny_obj_loader.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iterator>
#include <limits>
#include <cstring>
#include <filesystem>
#include <functional>
#include <fstream>
#include <map>
#include <set>
#include <tuple>
#include <string_view>
#include <sstream>

namespace pv {
namespace {

namespace fs = std::filesystem;

// Fails early, with a clear reason, for paths tinyobjloader would misreport.
void check_readable_file(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw SceneError(path + ": no such file");
  if (fs::is_directory(st)) throw SceneError(path + ": is a directory, not an OBJ file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw SceneError(path + ": cannot open: " + std::strerror(errno));
}

// Reads the whole file; rejects encodings tinyobjloader would misread.
std::string read_obj_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  if (f.bad()) throw SceneError(path + ": read error: " + std::strerror(errno));
  if (text.size() >= 2 && ((uint8_t(text[0]) == 0xFF && uint8_t(text[1]) == 0xFE) ||
                           (uint8_t(text[0]) == 0xFE && uint8_t(text[1]) == 0xFF)))
    throw SceneError(path + ": UTF-16 text is not supported; save the file as UTF-8 or ASCII");
  if (text.size() >= 3 && text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);  // UTF-8 BOM
  return text;
}

// Checks, with line numbers, what tinyobjloader would silently get wrong:
// "nan"/"inf" or overflowing vertex coordinates (it reads them as 0 or inf),
// face indices that overflow an int, and indices outside the vertex list.
// Returns how often each statement that is not rendered occurs (lines,
// points, curves, unknown keywords), which tinyobjloader skips silently.
std::map<std::string, size_t> scan_obj_text(const std::string& text, const std::string& path) {
  std::map<std::string, size_t> ignored;
  auto fail = [&](size_t line, const std::string& what) {
    throw SceneError(path + ":" + std::to_string(line) + ": " + what);
  };
  long long vertices = 0;
  long long max_index = 0;
  size_t max_index_line = 0;
  size_t line_no = 0;
  size_t pos = 0;
  std::string line;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    ++line_no;
    line.assign(text, pos, end - pos);
    pos = end + 1;
    size_t i = line.find_first_not_of(" \t\r");
    if (i == std::string::npos || line[i] == '#') continue;
    const size_t key_end = std::min(line.find_first_of(" \t\r", i), line.size());
    const std::string_view key(line.data() + i, key_end - i);
    static const std::set<std::string_view> kRendered = {"v", "vt", "vn", "f", "g", "o", "s", "usemtl", "mtllib"};
    if (!kRendered.count(key)) {
      if (ignored.size() < 64 || ignored.count(std::string(key))) ++ignored[std::string(key.substr(0, 32))];
      continue;
    }
    if (key != "v" && key != "f") continue;
    const char kind = line[i];
    const char* c = line.c_str() + key_end;  // just past the keyword
    if (kind == 'v') {
      ++vertices;
      for (int k = 0; k < 3; ++k) {
        while (*c == ' ' || *c == '\t') ++c;
        char* next = nullptr;
        const double value = std::strtod(c, &next);
        if (next == c) break;  // not a number: leave it to the parser
        if (!std::isfinite(value) || std::abs(value) > double(std::numeric_limits<float>::max()))
          fail(line_no, "vertex " + std::to_string(vertices) + " has a non-finite coordinate");
        if (std::abs(value) > double(kMaxCoordinate))
          fail(line_no, "vertex " + std::to_string(vertices) + " coordinate " + std::string(c, size_t(next - c)) +
                            " is beyond the supported range of +-1e18");
        c = next;
      }
      continue;
    }
    // A face: each corner is v, v/vt, v//vn or v/vt/vn; check v.
    while (*c) {
      while (*c == ' ' || *c == '\t' || *c == '\r') ++c;
      if (!*c) break;
      char* next = nullptr;
      errno = 0;
      const long long idx = std::strtoll(c, &next, 10);
      if (next == c) break;  // not an index: leave it to the parser
      if (errno == ERANGE || idx > std::numeric_limits<int>::max() || idx < -std::numeric_limits<int>::max())
        fail(line_no, "face index " + std::string(c, size_t(next - c)) + " is out of range");
      if (idx == 0) fail(line_no, "face index 0 is invalid (OBJ indices start at 1)");
      if (idx < 0 && vertices + idx < 0)
        fail(line_no, "face index " + std::to_string(idx) + " points before the first vertex (only " +
                          std::to_string(vertices) + " defined so far)");
      if (idx > max_index) {
        max_index = idx;
        max_index_line = line_no;
      }
      c = next;
      while (*c && *c != ' ' && *c != '\t') ++c;  // skip /vt/vn
    }
  }
  if (max_index > vertices)
    fail(max_index_line, "face references vertex " + std::to_string(max_index) + " but the file has only " +
                             std::to_string(vertices) + " vertices");
  return ignored;
}

// tinyobjloader's messages are newline-separated; fold them to one line each.
std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    while (!line.empty() && (line.front() == '.' || line.front() == ' ')) line.erase(0, 1);
    if (!line.empty()) out.push_back(line);
  }
  return out;
}

vec3 to_vec3(const tinyobj::real_t* v) { return vec3(float(v[0]), float(v[1]), float(v[2])); }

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

// Opens MTL files as tinyobj::MaterialFileReader does (the name joined to each
// ':'-separated folder of mtl_dir in turn, the first that opens wins, the same
// warning when none does), checks each with scan_mtl_text, then parses the same
// text with tinyobj::LoadMtl. tinyobjloader's mtllib handling decides which
// names are opened, so exactly the files it loads are checked.
class CheckedMaterialReader : public tinyobj::MaterialReader {
 public:
  explicit CheckedMaterialReader(std::string mtl_dir) : mtl_dir_(std::move(mtl_dir)) {}

  bool operator()(const std::string& name, std::vector<tinyobj::material_t>* materials,
                  std::map<std::string, int>* names, std::string* warn, std::string* err) override {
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
      return true;
    }
    if (warn) *warn += "Material file [ " + name + " ] not found in a path : " + mtl_dir_ + "\n";
    return false;
  }

  std::vector<std::string> warnings;  // from scan_mtl_text, each naming its MTL file and line
  std::vector<MtlBlock> blocks;       // parallel to the materials tinyobjloader read

 private:
  std::string mtl_dir_;
};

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
    const MetallicRoughness pbr{kd, pr, pm};
    Material r;
    static_cast<BsdfParams&>(r) = bsdf_from_metallic_roughness(pbr);
    r.pbr = pbr;
    return finish(r, coverage);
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

// A problem of one material, with the statement it is about (MTL file and line).
using Warn = std::function<void(const std::string& key, const std::string&)>;

// Texture files, each loaded once for all the materials that name it.
class TextureLibrary {
 public:
  // The index of the texture `value` (an MTL map statement) names, relative
  // to the MTL file, or -1 with a warning naming the line and the path.
  TextureMap load(const std::string& value, TextureEncoding encoding, const MtlBlock& b, const std::string& key,
                  const Warn& warn) {
    const auto source = resolve(value, b, key, warn);
    return source ? fetch(*source, encoding, key, warn) : TextureMap{};
  }
  // A bump statement's texture: a height map when the image is grey (every
  // texel R = G = B), else a tangent-space normal map. The bytes are the
  // same either way, so an image read for this alone is relabelled, not re-read.
  struct Bump {
    TextureMap map;
    bool height = false;
  };
  Bump load_bump(const std::string& value, const MtlBlock& b, const std::string& key, const Warn& warn) {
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
  std::vector<Texture> textures;

 private:
  // A statement's options and the file it names.
  struct Source {
    TextureStatement statement;
    std::string file;
  };
  using Id = std::tuple<std::string, TextureEncoding, bool>;
  static Id id_of(const Source& s, TextureEncoding encoding) { return {s.file, encoding, s.statement.clamp}; }

  std::optional<Source> resolve(const std::string& value, const MtlBlock& b, const std::string& key, const Warn& warn) {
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
  TextureMap fetch(const Source& source, TextureEncoding encoding, const std::string& key, const Warn& warn) {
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
  std::map<Id, int32_t> loaded_;
  std::vector<int> uses_;  // per texture, the statements that refer to it
};

// Converts MTL materials (material_from_mtl), collecting one warning per
// unsupported feature, and loads their texture maps.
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

}  // namespace

std::string camera_sidecar_path(const std::string& obj_path) {
  fs::path p(obj_path);
  p.replace_extension(".camera.json");
  return p.string();
}

CameraSpec load_camera_json(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw SceneError(path + ": cannot open camera file: " + std::strerror(errno));
  try {
    const nlohmann::json j = nlohmann::json::parse(f);
    auto v3 = [&](const char* key) {
      const auto& a = j.at(key);
      if (!a.is_array() || a.size() != 3) throw SceneError(path + ": camera '" + key + "' must be [x, y, z]");
      return vec3(a[0].get<float>(), a[1].get<float>(), a[2].get<float>());
    };
    CameraSpec c;
    c.eye = v3("eye");
    c.target = v3("target");
    if (j.contains("up")) c.up = v3("up");
    c.fov_y_deg = j.at("fov").get<float>();
    if (auto err = validate(c)) throw SceneError(path + ": " + *err);
    return c;
  } catch (const nlohmann::json::exception& e) {
    throw SceneError(path + ": bad camera file: " + e.what());
  }
}

Scene load_obj(const std::string& path) {
  check_readable_file(path);
  const std::string base_dir = fs::path(path).has_parent_path() ? fs::path(path).parent_path().string() + "/" : "";
  Scene scene = load_obj_text(read_obj_text(path), path, base_dir);
  const std::string sidecar = camera_sidecar_path(path);
  if (fs::exists(sidecar)) scene.camera = load_camera_json(sidecar);
  return scene;
}

Scene load_obj_text(const std::string& text, const std::string& path, const std::string& mtl_dir) {
  const std::map<std::string, size_t> ignored = scan_obj_text(text, path);

  // Parse from memory; MTL files are looked up in mtl_dir.
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> mtl_materials;
  std::string tiny_warn, tiny_err;
  std::istringstream stream(text);
  CheckedMaterialReader material_reader(mtl_dir);
  const bool ok = tinyobj::LoadObj(&attrib, &shapes, &mtl_materials, &tiny_warn, &tiny_err, &stream,
                                   &material_reader, /*triangulate=*/true, /*default_vcols_fallback=*/false);
  if (!ok) {
    const auto errors = split_lines(tiny_err);
    throw SceneError(path + ": " + (errors.empty() ? std::string("cannot parse OBJ") : errors.front()));
  }

  std::vector<std::string> warnings;
  for (const auto& [key, count] : ignored)
    warnings.push_back(path + ": ignored " + std::to_string(count) + " '" + key + "' statement" +
                       (count == 1 ? "" : "s") + " (only triangles and polygons are rendered)");
  for (const std::string& w : split_lines(tiny_warn)) warnings.push_back(path + ": " + w);
  for (const std::string& e : split_lines(tiny_err)) warnings.push_back(path + ": " + e);
  warnings.insert(warnings.end(), material_reader.warnings.begin(), material_reader.warnings.end());

  std::vector<vec3> positions(attrib.vertices.size() / 3);
  for (size_t i = 0; i < positions.size(); ++i) {
    positions[i] = to_vec3(&attrib.vertices[3 * i]);
    if (!is_finite(positions[i]))  // scan_obj_text reports these with a line; this is a safety net
      throw SceneError(path + ": vertex " + std::to_string(i + 1) + " has a non-finite coordinate");
  }

  TextureLibrary textures;
  std::vector<Material> materials = convert_materials(mtl_materials, material_reader.blocks, path, warnings, textures);
  const int n_file_materials = static_cast<int>(materials.size());
  std::optional<uint32_t> default_material;
  auto get_default = [&]() {
    if (!default_material) {
      default_material = static_cast<uint32_t>(materials.size());
      materials.push_back(Material{});
    }
    return *default_material;
  };

  std::vector<uvec3> triangles;
  std::vector<uint32_t> material_ids;
  size_t faces_without_material = 0;
  const auto n_vertices = static_cast<long long>(positions.size());
  // vn and vt per corner, kept only if the file has them (make_scene checks
  // the indices and the values).
  SceneAttributes attributes;
  const bool has_vn = !attrib.normals.empty(), has_vt = !attrib.texcoords.empty();
  if (has_vn) {
    attributes.normals.resize(attrib.normals.size() / 3);
    for (size_t i = 0; i < attributes.normals.size(); ++i) attributes.normals[i] = to_vec3(&attrib.normals[3 * i]);
  }
  if (has_vt) {
    attributes.uvs.resize(attrib.texcoords.size() / 2);
    for (size_t i = 0; i < attributes.uvs.size(); ++i)
      attributes.uvs[i] = vec2(float(attrib.texcoords[2 * i]), float(attrib.texcoords[2 * i + 1]));
  }
  auto corner_index = [](int i) { return i < 0 ? kNoAttribute : uint32_t(i); };
  for (const tinyobj::shape_t& shape : shapes) {
    const tinyobj::mesh_t& mesh = shape.mesh;
    size_t offset = 0;
    for (size_t f = 0; f < mesh.num_face_vertices.size(); ++f) {
      const size_t nv = mesh.num_face_vertices[f];
      if (offset + nv > mesh.indices.size()) throw SceneError(path + ": internal error: truncated face list");
      if (nv == 3) {
        uvec3 tri;
        for (int k = 0; k < 3; ++k) {
          const long long vi = mesh.indices[offset + k].vertex_index;
          if (vi < 0 || vi >= n_vertices)
            throw SceneError(path + ": face in '" + shape.name + "' references vertex " + std::to_string(vi + 1) +
                             " but the file has " + std::to_string(n_vertices) + " vertices");
          tri[k] = static_cast<uint32_t>(vi);
        }
        triangles.push_back(tri);
        if (has_vn) {
          uvec3 n;
          for (int k = 0; k < 3; ++k) n[k] = corner_index(mesh.indices[offset + k].normal_index);
          // A face with vn on only some corners is flat.
          if (n.x == kNoAttribute || n.y == kNoAttribute || n.z == kNoAttribute) n = uvec3(kNoAttribute);
          attributes.normal_corners.push_back(n);
        }
        if (has_vt) {
          uvec3 t;
          for (int k = 0; k < 3; ++k) t[k] = corner_index(mesh.indices[offset + k].texcoord_index);
          if (t.x == kNoAttribute || t.y == kNoAttribute || t.z == kNoAttribute) t = uvec3(kNoAttribute);
          attributes.uv_corners.push_back(t);
        }
        const int mid = f < mesh.material_ids.size() ? mesh.material_ids[f] : -1;
        if (mid < 0 || mid >= n_file_materials) {
          ++faces_without_material;
          material_ids.push_back(get_default());
        } else {
          material_ids.push_back(static_cast<uint32_t>(mid));
        }
      }
      offset += nv;
    }
  }
  if (faces_without_material > 0)
    warnings.push_back(path + ": " + std::to_string(faces_without_material) +
                       " triangles have no material; using default grey diffuse (Kd 0.5)");

  attributes.textures = std::move(textures.textures);
  Scene scene = make_scene(std::move(positions), std::move(triangles), std::move(material_ids),
                           std::move(materials), path, std::move(attributes));
  warnings.insert(warnings.end(), scene.warnings.begin(), scene.warnings.end());
  scene.warnings = std::move(warnings);
  return scene;
}

}  // namespace pv
