// OBJ text before tinyobjloader reads it: the text in memory (ObjText) and
// the pre-scan (scan_obj_text), which checks, with line numbers, what
// tinyobjloader would silently get wrong and tells whether a chunk of the
// text can be parsed on its own. Internal to core/load.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pv::detail {

// The OBJ text in memory: a file read into a buffer of its own, or text the
// caller holds (borrowed). A large file's buffer asks for transparent huge
// pages (madvise; a hint, nothing happens where THP is off): in 4 KB pages
// reading it costs one page fault per page, which dominates a large load.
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

// Adds `count` statements of `key` to the ignored ones (up to a bound on the
// number of distinct keywords).
void count_ignored(ObjScan& scan, const std::string& key, size_t count);

// The first 64 ignored keywords, each with its count: what the warnings list.
std::map<std::string, size_t> listed_ignored(const ObjScan& scan);

// The material name of a usemtl statement (the text after the keyword) as
// LoadObj reads it: the first word, up to a blank, a "\r" or a NUL.
std::string usemtl_name(std::string_view after_keyword);

// Checks, with line numbers, what tinyobjloader would silently get wrong:
// "nan"/"inf" or overflowing vertex coordinates (it reads them as 0 or inf),
// face indices that overflow an int, and indices outside the vertex list.
// Counts each statement that is not rendered (lines, points, curves, unknown
// keywords), which tinyobjloader skips silently.
// A chunk (`whole` false) leaves the check of indices against the file's
// vertex count to its caller.
ObjScan scan_obj_text(std::string_view text, const std::string& path, bool whole = true);

}  // namespace pv::detail
