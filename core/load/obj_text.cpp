#include "load/obj_text.h"

#include "scene/scene.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <new>
#include <set>

#include <sys/mman.h>

namespace pv::detail {
namespace {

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

// The end of a plain decimal starting at c ([+-]digits[.digits], at most 18
// digits before the point, then a blank or the line's end): where strtod
// would stop, and a finite value within +-1e18, so the costly strtod need
// not run on the usual coordinates. Null for any other text: strtod decides.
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

}  // namespace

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
    // stop there at the text's end.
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

std::map<std::string, size_t> listed_ignored(const ObjScan& scan) {
  std::map<std::string, size_t> out;
  for (size_t i = 0; i < scan.ignored_order.size() && i < 64; ++i)
    out[scan.ignored_order[i]] = scan.ignored.at(scan.ignored_order[i]);
  return out;
}

std::string usemtl_name(std::string_view after_keyword) {
  const std::string_view name = after_keyword.substr(std::min(after_keyword.find_first_not_of(" \t"), after_keyword.size()));
  return std::string(name.substr(0, std::min(name.find_first_of(std::string_view(" \t\r\0", 4)), name.size())));
}

ObjScan scan_obj_text(std::string_view text, const std::string& path, bool whole) {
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

}  // namespace pv::detail
