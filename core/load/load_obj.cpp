#include "load/load_obj.h"

#include <nlohmann/json.hpp>
#include <tiny_obj_loader.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <chrono>
#include <cstdlib>
#include <iterator>
#include <limits>
#include <cstring>
#include <filesystem>
#include <functional>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <tuple>
#include <string_view>
#include <sstream>
#include <streambuf>

#include <tbb/parallel_for.h>

#include <sys/mman.h>

namespace pv {
namespace {

namespace fs = std::filesystem;

// Fails early, with a clear reason, for paths tinyobjloader would misreport.

// The OBJ text in memory: a file read into a buffer of its own, or text the
// caller holds (borrowed). A large file's buffer asks for transparent huge
// pages (madvise; a hint, nothing happens where THP is off): reading a
// 420 MB file took 3.1 s in 4 KB pages, one page fault each, and 0.7-1.1 s
// in 2 MB pages, measured here.
class ObjText {
 public:
  static ObjText borrow(std::string_view text) {
    ObjText t;
    t.view_ = text;
    return t;
  }
  // Reads the whole file; rejects encodings tinyobjloader would misread.
  static ObjText read_file(const std::string& path);
  std::string_view view() const { return view_; }
  void release() {
    buffer_.reset();
    view_ = {};
  }

 private:
  struct Free {
    void operator()(char* p) const { std::free(p); }
  };
  std::unique_ptr<char, Free> buffer_;
  std::string_view view_;
};

ObjText ObjText::read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  ObjText t;
  t.view_ = std::string_view("", 0);  // an empty file: still a string, with a NUL at its end
  const std::streamoff size = f.tellg();
  if (size > 0) {
    constexpr size_t kHugePage = size_t(2) << 20;
    const size_t n = size_t(size);
    const bool huge = n >= 2 * kHugePage;
    // One byte more for a terminating NUL: the pre-scan's strtod/strtoll
    // stop there at the text's end, as they did on a std::string.
    const size_t capacity = huge ? (n + kHugePage) / kHugePage * kHugePage : n + 1;
    char* p = static_cast<char*>(huge ? std::aligned_alloc(kHugePage, capacity) : std::malloc(capacity));
    if (!p) throw std::bad_alloc();
    t.buffer_.reset(p);
    if (huge) madvise(p, capacity, MADV_HUGEPAGE);
    f.seekg(0);
    f.read(p, size);
    t.view_ = std::string_view(p, size_t(f.gcount()));
    p[t.view_.size()] = '\0';
  }
  if (f.bad()) throw SceneError(path + ": read error: " + std::strerror(errno));
  const std::string_view text = t.view_;
  if (text.size() >= 2 && ((uint8_t(text[0]) == 0xFF && uint8_t(text[1]) == 0xFE) ||
                           (uint8_t(text[0]) == 0xFE && uint8_t(text[1]) == 0xFF)))
    throw SceneError(path + ": UTF-16 text is not supported; save the file as UTF-8 or ASCII");
  if (text.substr(0, 3) == "\xEF\xBB\xBF") t.view_.remove_prefix(3);  // UTF-8 BOM
  return t;
}

// What scan_obj_text found in some OBJ text.
struct ObjScan {
  std::optional<std::string> error;    // the first problem, "PATH:LINE: ..." (lines counted from the text's start)
  // Statements tinyobjloader skips silently (keyword, at most 32 characters)
  // -> count, and the keywords in the order they first appear.
  std::map<std::string, size_t> ignored;
  std::vector<std::string> ignored_order;
  long long vertices = 0, normals = 0, texcoords = 0, faces = 0;
  long long max_index = 0;
  // Whether the text can be parsed on its own after other text (a chunk past
  // the first): no relative index, only triangles, no line ending
  // tinyobjloader reads differently ("\r" alone). Material statements are
  // counted apart (mtllib, usemtl).
  bool independent = true;
  // Whether tinyobjloader's callback API reads the text as LoadObj does: no
  // l, p or vw statement (LoadObj may fail on them, the callback API skips
  // them), no NUL, every face a plain triangle (is_plain_triangle), and every
  // usemtl keyword followed by a blank (LoadObj takes "usemtlx" for one, the
  // callback API skips it).
  bool plain = true;
  bool mtllib = false;  // a line starting "mtllib": the MTL files it reads change what later usemtl lines mean
  bool usemtl = false;  // a line starting "usemtl"
  bool mtllib_after_usemtl = false;  // an mtllib after the last usemtl
  std::string last_usemtl;  // the name of the last usemtl statement, as tinyobjloader reads it
};

void count_ignored(ObjScan& scan, const std::string& key, size_t count) {
  constexpr size_t kMaxKeywords = 4096;  // a bound on the memory for garbage
  auto it = scan.ignored.find(key);
  if (it == scan.ignored.end()) {
    if (scan.ignored.size() >= kMaxKeywords) return;
    it = scan.ignored.emplace(key, 0).first;
    scan.ignored_order.push_back(key);
  }
  it->second += count;
}

// The first 64 ignored keywords, each with its count: what the warnings list.
std::map<std::string, size_t> listed_ignored(const ObjScan& scan) {
  std::map<std::string, size_t> out;
  for (size_t i = 0; i < scan.ignored_order.size() && i < 64; ++i)
    out[scan.ignored_order[i]] = scan.ignored.at(scan.ignored_order[i]);
  return out;
}

// Whether a face's corners (the text after "f") are three of v, v/vt, v//vn
// or v/vt/vn, each index a positive decimal of at most 9 digits, apart by
// spaces or tabs: what LoadObj and tinyobjloader's callback API read alike
// (LoadObj fails on a zero or missing index, the callback API passes it as 0,
// which also means "absent").
bool is_plain_triangle(std::string_view corners) {
  size_t i = 0, count = 0;
  const auto at = [&](char ch) { return i < corners.size() && corners[i] == ch; };
  const auto at_blank = [&] { return at(' ') || at('\t') || at('\r'); };
  const auto positive_index = [&] {
    size_t digits = 0;
    bool nonzero = false;
    for (; i < corners.size() && corners[i] >= '0' && corners[i] <= '9'; ++i, ++digits) nonzero |= corners[i] != '0';
    return digits > 0 && digits <= 9 && nonzero;
  };
  for (;;) {
    while (at_blank()) ++i;
    if (i >= corners.size()) break;
    if (++count > 3 || !positive_index()) return false;
    if (at('/')) {
      ++i;
      if (!at('/') && !positive_index()) return false;  // vt
      if (at('/')) {
        ++i;
        if (!positive_index()) return false;  // vn
      }
    }
    if (i < corners.size() && !at_blank()) return false;
  }
  return count == 3;
}

// The material name of a usemtl statement (the text after the keyword) as
// LoadObj reads it: the first word, up to a blank, a "\r" or a NUL.
std::string usemtl_name(std::string_view after_keyword) {
  const std::string_view name = after_keyword.substr(std::min(after_keyword.find_first_not_of(" \t"), after_keyword.size()));
  return std::string(name.substr(0, std::min(name.find_first_of(std::string_view(" \t\r\0", 4)), name.size())));
}

// The end of a plain decimal starting at c ([+-]digits[.digits], at most 18
// digits before the point, then a blank or the line's end): where strtod
// would stop, and a finite value within +-1e18, so strtod need not run (it
// was half the pre-scan). Null for any other text: strtod decides.
const char* plain_decimal_end(const char* c, const char* stop) {
  const auto digits_from = [stop](const char*& p) {
    const char* from = p;
    while (p < stop && *p >= '0' && *p <= '9') ++p;
    return size_t(p - from);
  };
  const char* p = c;
  if (p < stop && (*p == '-' || *p == '+')) ++p;
  const size_t integer_digits = digits_from(p);
  size_t fraction_digits = 0;
  if (p < stop && *p == '.') fraction_digits = digits_from(++p);
  if (integer_digits + fraction_digits == 0 || integer_digits > 18) return nullptr;
  const bool blank_or_end = p == stop || *p == ' ' || *p == '\t' || *p == '\r' || *p == '\v' || *p == '\f';
  return blank_or_end ? p : nullptr;
}

// Checks, with line numbers, what tinyobjloader would silently get wrong:
// "nan"/"inf" or overflowing vertex coordinates (it reads them as 0 or inf),
// face indices that overflow an int, and indices outside the vertex list.
// Counts each statement that is not rendered (lines, points, curves, unknown
// keywords), which tinyobjloader skips silently.
// A chunk (`whole` false) leaves the check of indices against the file's
// vertex count to its caller.
ObjScan scan_obj_text(std::string_view text, const std::string& path, bool whole = true) {
  ObjScan scan;
  auto fail = [&](size_t line, const std::string& what) {
    scan.error = path + ":" + std::to_string(line) + ": " + what;
  };
  long long& vertices = scan.vertices;
  size_t max_index_line = 0;
  size_t line_no = 0;
  size_t pos = 0;
  bool seen_usemtl = false;
  auto is_space = [](char ch) { return ch == ' ' || ch == '\t' || ch == '\n' || ch == '\v' || ch == '\f' || ch == '\r'; };
  while (pos < text.size() && !scan.error) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    ++line_no;
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    size_t i = line.find_first_not_of(" \t\r");
    if (i == std::string_view::npos || line[i] == '#') continue;
    const size_t key_end = std::min(line.find_first_of(" \t\r", i), line.size());
    const std::string_view key = line.substr(i, key_end - i);
    const bool vertex = key == "v", face = key == "f";
    scan.normals += key == "vn";
    scan.texcoords += key == "vt";
    if (!vertex && !face) {
      static const std::set<std::string_view> kRendered = {"vt", "vn", "g", "o", "s", "usemtl", "mtllib"};
      if (!kRendered.count(key)) count_ignored(scan, std::string(key.substr(0, 32)), 1);
      if (key == "l" || key == "p" || key == "vw") scan.plain = false;
      // tinyobjloader takes any line starting "usemtl" for one.
      const std::string_view rest = line.substr(i);
      if (rest.substr(0, 6) == "usemtl") {
        seen_usemtl = true;
        scan.usemtl = true;
        scan.mtllib_after_usemtl = false;
        if (rest.size() < 7 || (rest[6] != ' ' && rest[6] != '\t')) scan.plain = false;
        scan.last_usemtl = usemtl_name(rest.substr(6));
      }
      if (rest.substr(0, 6) == "mtllib") {
        scan.mtllib = true;
        scan.mtllib_after_usemtl = seen_usemtl;
      }
      continue;
    }
    // Parse up to a NUL, as from a C string.
    const char* c = line.data() + key_end;  // just past the keyword
    const char* const stop = line.data() + std::min(line.find('\0', key_end), line.size());
    // A number starts at c, within the line.
    auto number_ahead = [&](const char* at) {
      while (at < stop && is_space(*at)) ++at;
      return at < stop;
    };
    if (vertex) {
      ++vertices;
      for (int k = 0; k < 3; ++k) {
        while (c < stop && (*c == ' ' || *c == '\t')) ++c;
        if (!number_ahead(c)) break;
        if (const char* end = plain_decimal_end(c, stop)) {
          c = end;
          continue;
        }
        char* next = nullptr;
        const double value = std::strtod(c, &next);
        if (next == c) break;  // not a number: leave it to the parser
        if (!std::isfinite(value) || std::abs(value) > double(std::numeric_limits<float>::max())) {
          fail(line_no, "vertex " + std::to_string(vertices) + " has a non-finite coordinate");
          break;
        }
        if (std::abs(value) > double(kMaxCoordinate)) {
          fail(line_no, "vertex " + std::to_string(vertices) + " coordinate " + std::string(c, size_t(next - c)) +
                            " is beyond the supported range of +-1e18");
          break;
        }
        c = next;
      }
      continue;
    }
    // A face: each corner is v, v/vt, v//vn or v/vt/vn; check v.
    ++scan.faces;
    if (std::memchr(c, '-', size_t(stop - c))) scan.independent = false;  // a relative index
    if (scan.plain && !is_plain_triangle(std::string_view(c, size_t(stop - c)))) scan.plain = false;
    int corners = 0;
    while (c < stop) {
      while (c < stop && (*c == ' ' || *c == '\t' || *c == '\r')) ++c;
      if (c >= stop || !number_ahead(c)) break;
      char* next = nullptr;
      errno = 0;
      const long long idx = std::strtoll(c, &next, 10);
      if (next == c) break;  // not an index: leave it to the parser
      ++corners;
      if (errno == ERANGE || idx > std::numeric_limits<int>::max() || idx < -std::numeric_limits<int>::max()) {
        fail(line_no, "face index " + std::string(c, size_t(next - c)) + " is out of range");
        break;
      }
      if (idx == 0) {
        fail(line_no, "face index 0 is invalid (OBJ indices start at 1)");
        break;
      }
      if (idx < 0 && vertices + idx < 0) {
        fail(line_no, "face index " + std::to_string(idx) + " points before the first vertex (only " +
                          std::to_string(vertices) + " defined so far)");
        break;
      }
      if (idx > scan.max_index) {
        scan.max_index = idx;
        max_index_line = line_no;
      }
      c = next;
      while (c < stop && *c != ' ' && *c != '\t') ++c;  // skip /vt/vn
    }
    if (corners != 3) scan.independent = false;
  }
  if (whole && !scan.error && scan.max_index > vertices)
    fail(max_index_line, "face references vertex " + std::to_string(scan.max_index) + " but the file has only " +
                             std::to_string(vertices) + " vertices");
  for (size_t r = text.find('\r'); r != std::string_view::npos && scan.independent; r = text.find('\r', r + 1))
    if (r + 1 >= text.size() || text[r + 1] != '\n') scan.independent = false;
  if (scan.plain && std::memchr(text.data(), '\0', text.size())) scan.plain = false;
  return scan;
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
      material_ids = *names;
      this->materials = *materials;
      return true;
    }
    if (warn) *warn += "Material file [ " + name + " ] not found in a path : " + mtl_dir_ + "\n";
    return false;
  }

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

namespace {

// Reads text in place (std::istringstream would copy it).
class TextBuffer : public std::streambuf {
 public:
  explicit TextBuffer(std::string_view text) {
    char* p = const_cast<char*>(text.data());  // only read
    setg(p, p, p + text.size());
  }
};

// A face's material when tinyobjloader gives none (its -1).
constexpr uint32_t kNoMaterial = 0xffffffffu;

// LoadObj's warning for a usemtl naming no material it has read.
std::string unknown_material_warning(const std::string& name) { return "material [ '" + name + "' ] not found in .mtl\n"; }

// How many of each statement some OBJ text has (ObjScan's counts).
struct ObjCounts {
  long long vertices = 0, normals = 0, texcoords = 0, faces = 0;
};

// One chunk of OBJ text as tinyobjloader read it, converted: vertex data in
// file order, and per triangle its corners (indices into the whole file's
// arrays) and tinyobjloader's material (kNoMaterial: none).
struct ObjChunk {
  std::string_view text;
  ObjScan scan;
  bool parsed = false;
  bool callback = false;  // parsed through the callback API (parse_plain_chunk)
  std::string tiny_warn, tiny_err;
  std::vector<vec3> positions, normals;
  std::vector<vec2> uvs;
  std::vector<uvec3> triangles, normal_corners, uv_corners;
  std::vector<uint32_t> materials;  // tinyobjloader's material id, kNoMaterial for none
  std::vector<tinyobj::material_t> mtl;  // what the MTL files define (the first chunk reads them)
  // Past the first chunk, each usemtl as (triangles before it in the chunk,
  // material name): resolved once the first chunk has read the MTL files.
  std::vector<std::pair<size_t, std::string>> usemtl_runs;
  long long greatest_normal = -1, greatest_texcoord = -1;  // corner indices, as tinyobjloader checks them
};

// Parses one chunk with tinyobjloader and converts what it read, releasing
// tinyobjloader's buffers before it returns. Corners of vn / vt are kept
// when the whole file has such values.
void parse_chunk(ObjChunk& chunk, tinyobj::MaterialReader* reader, bool keep_normals, bool keep_uvs,
                 const std::string& path) {
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  TextBuffer buffer(chunk.text);
  std::istream stream(&buffer);
  chunk.parsed = tinyobj::LoadObj(&attrib, &shapes, &chunk.mtl, &chunk.tiny_warn, &chunk.tiny_err, &stream,
                                  reader, /*triangulate=*/true, /*default_vcols_fallback=*/false);
  if (!chunk.parsed) return;
  chunk.positions.reserve(attrib.vertices.size() / 3 + 1);  // make_scene keeps one more for Embree
  chunk.positions.resize(attrib.vertices.size() / 3);
  for (size_t i = 0; i < chunk.positions.size(); ++i) chunk.positions[i] = to_vec3(&attrib.vertices[3 * i]);
  std::vector<tinyobj::real_t>().swap(attrib.vertices);
  chunk.normals.resize(attrib.normals.size() / 3);
  for (size_t i = 0; i < chunk.normals.size(); ++i) chunk.normals[i] = to_vec3(&attrib.normals[3 * i]);
  chunk.uvs.resize(attrib.texcoords.size() / 2);
  for (size_t i = 0; i < chunk.uvs.size(); ++i)
    chunk.uvs[i] = vec2(float(attrib.texcoords[2 * i]), float(attrib.texcoords[2 * i + 1]));
  attrib = {};

  size_t n_triangles = 0;
  for (const tinyobj::shape_t& shape : shapes)
    for (unsigned char nv : shape.mesh.num_face_vertices) n_triangles += nv == 3;
  chunk.triangles.reserve(n_triangles);
  chunk.materials.reserve(n_triangles);
  if (keep_normals) chunk.normal_corners.reserve(n_triangles);
  if (keep_uvs) chunk.uv_corners.reserve(n_triangles);
  auto corner_index = [](int i) { return i < 0 ? kNoAttribute : uint32_t(i); };
  for (tinyobj::shape_t& shape : shapes) {
    const tinyobj::mesh_t& mesh = shape.mesh;
    size_t offset = 0;
    for (size_t f = 0; f < mesh.num_face_vertices.size(); ++f) {
      const size_t nv = mesh.num_face_vertices[f];
      if (offset + nv > mesh.indices.size()) throw SceneError(path + ": internal error: truncated face list");
      for (size_t k = 0; k < nv; ++k) {
        chunk.greatest_normal = std::max<long long>(chunk.greatest_normal, mesh.indices[offset + k].normal_index);
        chunk.greatest_texcoord = std::max<long long>(chunk.greatest_texcoord, mesh.indices[offset + k].texcoord_index);
      }
      if (nv == 3) {
        uvec3 tri;
        for (int k = 0; k < 3; ++k) {
          const int vi = mesh.indices[offset + k].vertex_index;
          // Checked against the whole file's vertices when the chunks are joined.
          tri[k] = vi < 0 ? std::numeric_limits<uint32_t>::max() : static_cast<uint32_t>(vi);
        }
        chunk.triangles.push_back(tri);
        if (keep_normals) {
          uvec3 n;
          for (int k = 0; k < 3; ++k) n[k] = corner_index(mesh.indices[offset + k].normal_index);
          // A face with vn on only some corners is flat.
          if (n.x == kNoAttribute || n.y == kNoAttribute || n.z == kNoAttribute) n = uvec3(kNoAttribute);
          chunk.normal_corners.push_back(n);
        }
        if (keep_uvs) {
          uvec3 t;
          for (int k = 0; k < 3; ++k) t[k] = corner_index(mesh.indices[offset + k].texcoord_index);
          if (t.x == kNoAttribute || t.y == kNoAttribute || t.z == kNoAttribute) t = uvec3(kNoAttribute);
          chunk.uv_corners.push_back(t);
        }
        chunk.materials.push_back(f < mesh.material_ids.size() ? uint32_t(mesh.material_ids[f]) : kNoMaterial);
      }
      offset += nv;
    }
    shape = {};  // release as we go
  }
}

// Parses a plain chunk (ObjScan::plain and independent) through
// tinyobjloader's callback API, straight into the chunk's arrays, reserved
// from the scan (at least `room` of each): no attrib_t, shape_t or per-face
// buffers. Returns false, leaving the chunk empty, where LoadObj would warn
// (an empty group name; in the first chunk, an index past its data): then
// LoadObj parses it, so the warning reads as before.
//
// Materials: the first chunk gets `reader` and reads the MTL files at its
// mtllib lines, as LoadObj does (the same reader, the same warnings); each
// usemtl then takes the material of that name read so far, with LoadObj's
// warning for an unknown name. A chunk past the first records its usemtl
// names (ObjChunk::usemtl_runs) for load_obj_from to resolve.
bool parse_plain_chunk(ObjChunk& chunk, CheckedMaterialReader* reader, bool keep_normals, bool keep_uvs, bool first,
                       const ObjCounts& room) {
  struct Reading {
    ObjChunk& chunk;
    CheckedMaterialReader* reader;
    bool keep_normals, keep_uvs;
    bool as_loadobj = true;  // false: LoadObj would read this differently
    long long greatest_vertex = -1;
    uint32_t material = kNoMaterial;  // in force (the first chunk; past it, resolved later)
  } reading{chunk, reader, keep_normals, keep_uvs};
  const ObjScan& scan = chunk.scan;
  chunk.positions.reserve(size_t(std::max(room.vertices, scan.vertices)) + 1);  // make_scene keeps one more for Embree
  chunk.normals.reserve(size_t(std::max(room.normals, scan.normals)));
  chunk.uvs.reserve(size_t(std::max(room.texcoords, scan.texcoords)));
  const size_t faces = size_t(std::max(room.faces, scan.faces));
  chunk.triangles.reserve(faces);
  chunk.materials.reserve(faces);
  if (keep_normals) chunk.normal_corners.reserve(faces);
  if (keep_uvs) chunk.uv_corners.reserve(faces);

  tinyobj::callback_t callbacks;
  callbacks.vertex_cb = [](void* r, tinyobj::real_t x, tinyobj::real_t y, tinyobj::real_t z, tinyobj::real_t) {
    static_cast<Reading*>(r)->chunk.positions.emplace_back(float(x), float(y), float(z));
  };
  callbacks.normal_cb = [](void* r, tinyobj::real_t x, tinyobj::real_t y, tinyobj::real_t z) {
    static_cast<Reading*>(r)->chunk.normals.emplace_back(float(x), float(y), float(z));
  };
  callbacks.texcoord_cb = [](void* r, tinyobj::real_t u, tinyobj::real_t v, tinyobj::real_t) {
    static_cast<Reading*>(r)->chunk.uvs.emplace_back(float(u), float(v));
  };
  callbacks.group_cb = [](void* r, const char**, int names) {
    if (names == 0) static_cast<Reading*>(r)->as_loadobj = false;  // LoadObj: "Empty group name"
  };
  // Raw OBJ indices: 1-based, 0 for an absent vt or vn (a plain text has no
  // zero, relative or missing index).
  callbacks.index_cb = [](void* r, tinyobj::index_t* corners, int count) {
    Reading& in = *static_cast<Reading*>(r);
    ObjChunk& c = in.chunk;
    if (count != 3) {
      in.as_loadobj = false;
      return;
    }
    uvec3 tri, n, t;
    for (int k = 0; k < 3; ++k) {
      const int v = corners[k].vertex_index - 1, vn = corners[k].normal_index - 1, vt = corners[k].texcoord_index - 1;
      if (v < 0) in.as_loadobj = false;
      in.greatest_vertex = std::max<long long>(in.greatest_vertex, v);
      c.greatest_normal = std::max<long long>(c.greatest_normal, vn);
      c.greatest_texcoord = std::max<long long>(c.greatest_texcoord, vt);
      tri[k] = uint32_t(v);
      n[k] = vn < 0 ? kNoAttribute : uint32_t(vn);
      t[k] = vt < 0 ? kNoAttribute : uint32_t(vt);
    }
    c.triangles.push_back(tri);
    // A face with vn (vt) on only some corners has none.
    if (in.keep_normals)
      c.normal_corners.push_back(n.x == kNoAttribute || n.y == kNoAttribute || n.z == kNoAttribute ? uvec3(kNoAttribute) : n);
    if (in.keep_uvs)
      c.uv_corners.push_back(t.x == kNoAttribute || t.y == kNoAttribute || t.z == kNoAttribute ? uvec3(kNoAttribute) : t);
    c.materials.push_back(in.material);
  };
  // The name as LoadObj reads it: the callback API passes the whole rest of
  // the line, LoadObj its first word. With this callback set, the callback
  // API warns of no unknown name: LoadObj's warning is made here.
  callbacks.usemtl_cb = [](void* r, const char* rest, int) {
    Reading& in = *static_cast<Reading*>(r);
    std::string name = usemtl_name(rest);
    if (!in.reader) {
      in.chunk.usemtl_runs.emplace_back(in.chunk.triangles.size(), std::move(name));
      return;
    }
    const auto it = in.reader->material_ids.find(name);
    in.material = it != in.reader->material_ids.end() ? uint32_t(it->second) : kNoMaterial;
    if (it == in.reader->material_ids.end()) in.chunk.tiny_warn += unknown_material_warning(name);
  };
  TextBuffer buffer(chunk.text);
  std::istream stream(&buffer);
  chunk.parsed = tinyobj::LoadObjWithCallback(stream, callbacks, &reading, reader, &chunk.tiny_warn, &chunk.tiny_err);
  if (reader) chunk.mtl = reader->materials;
  // LoadObj's end-of-text check; past the first chunk, chunks_agree checks the whole file instead.
  const bool out_of_bounds = reading.greatest_vertex >= (long long)chunk.positions.size() ||
                             chunk.greatest_normal >= (long long)chunk.normals.size() ||
                             chunk.greatest_texcoord >= (long long)chunk.uvs.size();
  // The warnings are LoadObj's: of the MTL files (the reader's), of unknown
  // materials (usemtl_cb's); the callback API has no other.
  if (chunk.parsed && reading.as_loadobj && chunk.tiny_err.empty() && !(first && out_of_bounds)) return true;
  if (reader) reader->reset();  // LoadObj reads the MTL files again
  ObjChunk retry;
  retry.text = chunk.text;
  retry.scan = std::move(chunk.scan);
  chunk = std::move(retry);
  return false;
}

// Parses a chunk: through the callback API where it reads the text as
// LoadObj would (parse_plain_chunk), else with LoadObj (parse_chunk). Only
// the first chunk reads MTL files (`reader`). A chunk past the first with a
// usemtl that the callback API cannot read is left unparsed (LoadObj would
// not know the materials): then the text is parsed as one.
void parse_any_chunk(ObjChunk& chunk, CheckedMaterialReader* reader, bool keep_normals, bool keep_uvs, bool first,
                     const ObjCounts& room, const ObjChunking& chunking, const std::string& path) {
  chunk.callback = chunking.callback_api && chunk.scan.plain && chunk.scan.independent &&
                   (first || !chunk.scan.mtllib) &&
                   parse_plain_chunk(chunk, first ? reader : nullptr, keep_normals, keep_uvs, first, room);
  if (chunk.callback || (!first && chunk.scan.usemtl)) return;
  parse_chunk(chunk, reader, keep_normals, keep_uvs, path);
}

// The text cut at the first line end past every `chunk_bytes`.
std::vector<std::string_view> cut_into_chunks(std::string_view text, size_t chunk_bytes) {
  std::vector<std::string_view> chunks;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.size();
    if (text.size() - start > chunk_bytes) {
      end = text.find('\n', start + chunk_bytes);
      end = end == std::string_view::npos ? text.size() : end + 1;
    }
    chunks.push_back(text.substr(start, end - start));
    start = end;
  }
  if (chunks.empty()) chunks.push_back(text);
  return chunks;
}

// tinyobjloader's end-of-file check of a chunk past the first: its faces
// refer to earlier chunks' vertices, which chunks_agree checked instead.
std::string without_bounds_warnings(const std::string& warn) {
  std::string out;
  for (const std::string& line : split_lines(warn))
    if (line.find("indices out of bounds") == std::string::npos) out += line + "\n";
  return out;
}

// Whether a chunk past the first can be parsed on its own: independent, no
// mtllib (the first chunk reads every MTL file, before any later usemtl is
// resolved), and its usemtl lines, if any, read through the callback API
// (which leaves their names to be resolved; LoadObj would not know them).
bool stands_alone(const ObjScan& scan, const ObjChunking& chunking) {
  return scan.independent && !scan.mtllib && (!scan.usemtl || (chunking.callback_api && scan.plain));
}

// Whether the chunks, parsed each on its own, read as the whole text would:
// the chunks after the first stand alone (stands_alone) and give no warning
// of their own (a line number would count from the chunk's start), the
// material in force at the end of the first is known, and no check needs
// the whole text (then the whole text is parsed again, which words the
// messages as for one chunk).
bool chunks_agree(const std::vector<ObjChunk>& chunks, const ObjChunking& chunking) {
  long long vertices = 0, normals = 0, texcoords = 0, max_index = 0, greatest_normal = -1, greatest_texcoord = -1;
  for (size_t k = 0; k < chunks.size(); ++k) {
    const ObjChunk& c = chunks[k];
    if (c.scan.error || !c.parsed || !c.tiny_err.empty()) return false;
    if (k == 0 && (c.scan.mtllib_after_usemtl || c.tiny_warn.find("indices out of bounds") != std::string::npos))
      return false;
    if (k > 0 && (!stands_alone(c.scan, chunking) || (long long)(c.triangles.size()) != c.scan.faces ||
                  !without_bounds_warnings(c.tiny_warn).empty()))
      return false;
    vertices += c.scan.vertices;
    normals += (long long)c.normals.size();
    texcoords += (long long)c.uvs.size();
    max_index = std::max(max_index, c.scan.max_index);
    greatest_normal = std::max(greatest_normal, c.greatest_normal);
    greatest_texcoord = std::max(greatest_texcoord, c.greatest_texcoord);
  }
  return max_index <= vertices && greatest_normal < normals && greatest_texcoord < texcoords;
}

Scene load_obj_from(ObjText held, const std::string& path, const std::string& mtl_dir,
                     const ObjChunking& chunking, LoadTimes* times, LoadProgress* progress) {
  const std::string_view text = held.view();
  using clock = std::chrono::steady_clock;
  auto seconds_since = [](clock::time_point t) { return std::chrono::duration<double>(clock::now() - t).count(); };
  LoadTimes timing;
  timing.bytes = text.size();
  const auto parse_start = clock::now();
  if (progress) progress->begin(LoadProgress::Stage::parsing);
  // Each chunk is scanned, then parsed: two steps per byte of text.
  std::atomic<size_t> steps_done{0};
  const double steps = 2.0 * double(std::max<size_t>(text.size(), 1));
  const auto step_done = [&](size_t bytes) {
    const size_t done = steps_done.fetch_add(bytes, std::memory_order_relaxed) + bytes;
    if (progress) progress->fraction.store(float(double(done) / steps), std::memory_order_relaxed);
  };

  // Scan and parse chunk by chunk, concurrently; the first chunk reads the MTL files.
  std::vector<ObjChunk> chunks;
  for (std::string_view piece : cut_into_chunks(text, std::max<size_t>(chunking.chunk_bytes, 1)))
    chunks.emplace_back().text = piece;
  auto reader = std::make_unique<CheckedMaterialReader>(mtl_dir);
  if (chunks.size() > 1) {
    tbb::parallel_for(size_t(0), chunks.size(), [&](size_t k) {
      chunks[k].scan = scan_obj_text(chunks[k].text, path, false);
      step_done(chunks[k].text.size());
    });
    // The first chunk takes in every chunk that cannot stand alone (quads,
    // say, all through the file; or an mtllib line past the first chunk).
    size_t joined = 0;
    for (size_t k = 1; k < chunks.size(); ++k)
      if (!stands_alone(chunks[k].scan, chunking)) joined = k;
    if (joined > 0) {
      const std::string_view first(chunks.front().text.data(),
                                   size_t(chunks[joined].text.data() + chunks[joined].text.size() - chunks.front().text.data()));
      chunks.erase(chunks.begin() + 1, chunks.begin() + long(joined) + 1);
      chunks.front().text = first;
      chunks.front().scan = scan_obj_text(first, path, false);
    }
    ObjCounts total;
    for (const ObjChunk& c : chunks)
      total.vertices += c.scan.vertices, total.normals += c.scan.normals, total.texcoords += c.scan.texcoords,
          total.faces += c.scan.faces;
    const bool scans_agree = std::all_of(chunks.begin(), chunks.end(), [&](const ObjChunk& c) {
      return !c.scan.error && (&c == &chunks.front() || stands_alone(c.scan, chunking));
    });
    if (scans_agree) {
      // The first chunk's arrays, reserved for the whole file, become the scene's.
      tbb::parallel_for(size_t(0), chunks.size(), [&](size_t k) {
        parse_any_chunk(chunks[k], k == 0 ? reader.get() : nullptr, total.normals > 0, total.texcoords > 0, k == 0,
                        k == 0 ? total : ObjCounts{}, chunking, path);
        step_done(chunks[k].text.size());
      });
    }
    if (!scans_agree || !chunks_agree(chunks, chunking)) {
      chunks.assign(1, ObjChunk{});
      chunks.front().text = text;
      reader = std::make_unique<CheckedMaterialReader>(mtl_dir);
    }
  }
  if (chunks.size() == 1) {
    ObjChunk& whole = chunks.front();
    if (!whole.parsed) {
      whole.scan = scan_obj_text(whole.text, path);
      if (whole.scan.error) throw SceneError(*whole.scan.error);
      parse_any_chunk(whole, reader.get(), whole.scan.normals > 0, whole.scan.texcoords > 0, true, {}, chunking, path);
    }
    if (!whole.parsed) {
      const auto errors = split_lines(whole.tiny_err);
      throw SceneError(path + ": " + (errors.empty() ? std::string("cannot parse OBJ") : errors.front()));
    }
  }
  timing.chunks = chunks.size();
  timing.callback_chunks = size_t(std::count_if(chunks.begin(), chunks.end(), [](const ObjChunk& c) { return c.callback; }));
  held.release();  // the text is no longer needed: free it before the scene is built

  // Faces past the first chunk: the material of the last usemtl before them,
  // by the MTL files the first chunk read (every mtllib is in it, and, past
  // its last usemtl, none: chunks_agree), with LoadObj's warning for an
  // unknown name in the chunk that has the usemtl.
  if (chunks.size() > 1) {
    const auto material_named = [&reader](const std::string& name) {
      const auto it = reader->material_ids.find(name);
      return it != reader->material_ids.end() ? uint32_t(it->second) : kNoMaterial;
    };
    uint32_t material = chunks.front().scan.usemtl ? material_named(chunks.front().scan.last_usemtl) : kNoMaterial;
    for (size_t k = 1; k < chunks.size(); ++k) {
      ObjChunk& c = chunks[k];
      size_t from = 0;
      for (const auto& [start, name] : c.usemtl_runs) {
        std::fill(c.materials.begin() + long(from), c.materials.begin() + long(start), material);
        material = material_named(name);
        if (material == kNoMaterial) c.tiny_warn += unknown_material_warning(name);
        from = start;
      }
      std::fill(c.materials.begin() + long(from), c.materials.end(), material);
    }
  }

  // The warnings as one tinyobjloader run over the whole text would give them.
  ObjScan scan;
  for (const ObjChunk& c : chunks)
    for (const std::string& key : c.scan.ignored_order) count_ignored(scan, key, c.scan.ignored.at(key));
  std::vector<std::string> warnings;
  for (const auto& [key, count] : listed_ignored(scan))
    warnings.push_back(path + ": ignored " + std::to_string(count) + " '" + key + "' statement" +
                       (count == 1 ? "" : "s") + " (only triangles and polygons are rendered)");
  for (size_t k = 0; k < chunks.size(); ++k) {
    const std::string tiny_warn = k == 0 ? chunks[k].tiny_warn : without_bounds_warnings(chunks[k].tiny_warn);
    for (const std::string& w : split_lines(tiny_warn)) warnings.push_back(path + ": " + w);
    for (const std::string& e : split_lines(chunks[k].tiny_err)) warnings.push_back(path + ": " + e);
  }
  warnings.insert(warnings.end(), reader->warnings.begin(), reader->warnings.end());

  // Join the chunks: vertex data in file order, then the triangles.
  size_t n_positions = 0, n_normals = 0, n_uvs = 0, n_triangles = 0;
  for (const ObjChunk& c : chunks)
    n_positions += c.positions.size(), n_normals += c.normals.size(), n_uvs += c.uvs.size(),
        n_triangles += c.triangles.size();
  const bool has_vn = n_normals > 0, has_vt = n_uvs > 0;
  // One array over the chunks: the first chunk's when it has room for all
  // (no second copy of the data), else a new one; each chunk's array is
  // freed once it is in.
  auto join = [&chunks](auto& to, auto member, size_t total) {
    auto& first = chunks.front().*member;
    if (first.capacity() >= total) to.swap(first);
    else to.reserve(total);
    for (ObjChunk& c : chunks) {
      auto& from = c.*member;
      to.insert(to.end(), from.begin(), from.end());
      std::decay_t<decltype(from)>().swap(from);
    }
  };
  std::vector<vec3> positions;
  std::vector<uvec3> triangles;
  std::vector<uint32_t> material_ids;  // tinyobjloader's (kNoMaterial: none), then the scene's
  SceneAttributes attributes;
  join(positions, &ObjChunk::positions, n_positions + 1);  // make_scene keeps one more for Embree
  join(attributes.normals, &ObjChunk::normals, n_normals);
  join(attributes.uvs, &ObjChunk::uvs, n_uvs);
  join(triangles, &ObjChunk::triangles, n_triangles);
  if (has_vn) join(attributes.normal_corners, &ObjChunk::normal_corners, n_triangles);
  if (has_vt) join(attributes.uv_corners, &ObjChunk::uv_corners, n_triangles);
  join(material_ids, &ObjChunk::materials, n_triangles);
  const std::vector<tinyobj::material_t> mtl_materials = std::move(chunks.front().mtl);
  chunks.clear();
  for (size_t i = 0; i < positions.size(); ++i)
    if (!is_finite(positions[i]))  // scan_obj_text reports these with a line; this is a safety net
      throw SceneError(path + ": vertex " + std::to_string(i + 1) + " has a non-finite coordinate");
  for (const uvec3& tri : triangles)
    for (int k = 0; k < 3; ++k)
      if (tri[k] >= positions.size())
        throw SceneError(path + ": a face references vertex " + std::to_string(int64_t(int32_t(tri[k])) + 1) +
                         " but the file has " + std::to_string(positions.size()) + " vertices");
  timing.parse = seconds_since(parse_start);

  const auto materials_start = clock::now();
  if (progress) progress->begin(LoadProgress::Stage::materials);
  TextureLibrary textures;
  std::vector<Material> materials =
      convert_materials(mtl_materials, reader->blocks, path, warnings, textures);
  const int n_file_materials = static_cast<int>(materials.size());
  size_t faces_without_material = 0;
  for (uint32_t& mid : material_ids) {
    if (mid >= uint32_t(n_file_materials)) {  // kNoMaterial, or beyond what the MTL files define
      ++faces_without_material;
      mid = uint32_t(n_file_materials);  // the default material, added below
    }
  }
  if (faces_without_material > 0) {
    materials.push_back(Material{});
    warnings.push_back(path + ": " + std::to_string(faces_without_material) +
                       " triangles have no material; using default grey diffuse (Kd 0.5)");
  }
  attributes.textures = std::move(textures.textures);
  timing.materials = seconds_since(materials_start);

  const auto scene_start = clock::now();
  if (progress) progress->begin(LoadProgress::Stage::building);
  Scene scene = make_scene(std::move(positions), std::move(triangles), std::move(material_ids), std::move(materials),
                           path, std::move(attributes));
  timing.make_scene = seconds_since(scene_start);
  warnings.insert(warnings.end(), scene.warnings.begin(), scene.warnings.end());
  scene.warnings = std::move(warnings);
  if (times) {
    timing.read = times->read;
    *times = timing;
  }
  return scene;
}

}  // namespace

void check_scene_file(const std::string& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw SceneError(path + ": no such file");
  if (fs::is_directory(st)) throw SceneError(path + ": is a directory, not an OBJ file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw SceneError(path + ": cannot open: " + std::strerror(errno));
}

ObjChunking chunking_for(size_t bytes) {
  constexpr size_t kMin = size_t(1) << 20, kMax = size_t(8) << 20;
  return ObjChunking{std::clamp(bytes / 8, kMin, kMax)};
}

Scene load_obj(const std::string& path, LoadTimes* times, LoadProgress* progress) {
  const auto read_start = std::chrono::steady_clock::now();
  if (progress) progress->begin(LoadProgress::Stage::reading);
  check_scene_file(path);
  const std::string base_dir = fs::path(path).has_parent_path() ? fs::path(path).parent_path().string() + "/" : "";
  ObjText text = ObjText::read_file(path);
  LoadTimes timing;
  timing.read = std::chrono::duration<double>(std::chrono::steady_clock::now() - read_start).count();
  const ObjChunking chunking = chunking_for(text.view().size());
  Scene scene = load_obj_from(std::move(text), path, base_dir, chunking, &timing, progress);
  const std::string sidecar = camera_sidecar_path(path);
  if (fs::exists(sidecar)) scene.camera = load_camera_json(sidecar);
  if (times) *times = timing;
  return scene;
}

Scene load_obj_text(const std::string& text, const std::string& path, const std::string& mtl_dir,
                    const ObjChunking& chunking, LoadTimes* times) {
  return load_obj_from(ObjText::borrow(text), path, mtl_dir, chunking, times, nullptr);
}

}  // namespace pv
