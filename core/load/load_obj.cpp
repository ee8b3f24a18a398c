#include "load/load_obj.h"

#include "base/parallel.h"
#include "load/mtl.h"
#include "load/obj_text.h"
#include "load/texture_library.h"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <streambuf>
#include <string_view>
#include <vector>


namespace pv {
namespace {

namespace fs = std::filesystem;
using detail::CheckedMaterialReader;
using detail::ObjScan;
using detail::ObjText;
using detail::TextureLibrary;
using detail::convert_materials;
using detail::count_ignored;
using detail::listed_ignored;
using detail::scan_obj_text;
using detail::to_vec3;
using detail::usemtl_name;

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
// LoadObj parses it and gives that warning in its own words.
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
    parallel_for_index(size_t(0), chunks.size(), [&](size_t k) {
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
      parallel_for_index(size_t(0), chunks.size(), [&](size_t k) {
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

// Fails early, with a clear reason, for paths tinyobjloader would misreport.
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
