#include "scene_sizes.h"

#include "file_util.h"
#include "measure.h"
#include "progress.h"
#include "throughput.h"

#include <tbb/info.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <malloc.h>  // malloc_trim

namespace pv::bench {

Scene make_sphere_scene(const Scene& base, uint64_t triangles) {
  std::vector<vec3> positions = base.positions;
  std::vector<uvec3> tris = base.triangles;
  std::vector<uint32_t> mats = base.material_ids;
  std::vector<Material> materials = base.materials;
  const uint32_t sphere_mat = uint32_t(materials.size());
  materials.push_back(make_lambert(vec3(0.6f)));
  materials.back().name = "bench-sphere";

  // A UV sphere: rings x segments quads, two triangles each, segments = 2 rings.
  const uint64_t wanted = triangles > tris.size() ? triangles - tris.size() : 2;
  const int rings = std::max(2, int(std::lround(std::sqrt(double(wanted) / 4.0))));
  const int segments = 2 * rings;
  const vec3 centre = base.bounds.center();
  const vec3 extent = base.bounds.diagonal();
  const float radius = 0.25f * std::min(extent.x, std::min(extent.y, extent.z));
  const auto first = uint32_t(positions.size());
  positions.reserve(positions.size() + size_t(rings + 1) * size_t(segments));
  for (int i = 0; i <= rings; ++i) {
    const float theta = kPi * float(i) / float(rings);
    for (int j = 0; j < segments; ++j) {
      const float phi = 2.0f * kPi * float(j) / float(segments);
      positions.push_back(centre + radius * vec3(std::sin(theta) * std::cos(phi), std::cos(theta),
                                                 std::sin(theta) * std::sin(phi)));
    }
  }
  auto vertex = [&](int i, int j) { return first + uint32_t(i * segments + (j % segments)); };
  tris.reserve(tris.size() + size_t(rings) * size_t(segments) * 2);
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      // Outward winding; the pole rows' degenerate halves are dropped by make_scene.
      const uint32_t a = vertex(i, j), b = vertex(i, j + 1), c = vertex(i + 1, j), d = vertex(i + 1, j + 1);
      tris.push_back({a, b, c});
      tris.push_back({b, d, c});
    }
  }
  mats.resize(tris.size(), sphere_mat);
  // The scene's own shading attributes and textures come along, so that its
  // materials' maps still resolve; the sphere's corners have none.
  SceneAttributes attributes{base.shading_normals, base.normal_corners, base.uvs, base.uv_corners, base.textures};
  for (std::vector<uvec3>* corners : {&attributes.normal_corners, &attributes.uv_corners})
    if (!corners->empty()) corners->resize(tris.size(), uvec3(kNoAttribute));
  Scene s = make_scene(std::move(positions), std::move(tris), std::move(mats), std::move(materials),
                       base.source + " + sphere", std::move(attributes));
  s.camera = base.camera;
  s.warnings.clear();  // the pole triangles are degenerate by construction
  return s;
}

std::vector<uint64_t> parse_sizes(const std::string& list) {
  std::vector<uint64_t> out;
  std::istringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      size_t used = 0;
      const double v = std::stod(item, &used);
      if (used != item.size() || !(v >= 1.0) || v > 1e9) return {};
      out.push_back(uint64_t(std::llround(v)));
    } catch (...) {
      return {};
    }
  }
  return out;
}

namespace {

// Closes a file written with fprintf: a write that failed (a full disk) or a
// failed close throws, so that a truncated file is never loaded and timed.
void close_written(std::FILE* f, const std::string& name) {
  const bool failed = std::ferror(f) != 0;
  if (std::fclose(f) != 0 || failed) throw SceneError(name + ": cannot write (the disk may be full)");
}

}  // namespace

void write_obj(const std::filesystem::path& path, const Scene& scene, uint64_t usemtl_every) {
  const std::string name = path.string();
  std::filesystem::path mtl_path = path;
  mtl_path.replace_extension(".mtl");
  if (usemtl_every > 0) {  // the MTL file first, so that only one file is ever open
    std::FILE* mtl = std::fopen(mtl_path.string().c_str(), "wb");
    if (!mtl) throw SceneError(mtl_path.string() + ": cannot write");
    for (int m = 0; m < kUsemtlMaterials; ++m) {
      const float k = 0.2f + 0.5f * float(m) / float(kUsemtlMaterials);
      std::fprintf(mtl, "newmtl bench-%d\nKd %.3f %.3f %.3f\n", m, k, 0.6f, 0.9f - k);
    }
    close_written(mtl, mtl_path.string());
  }
  std::FILE* f = std::fopen(name.c_str(), "wb");
  if (!f) throw SceneError(name + ": cannot write");
  if (usemtl_every > 0) std::fprintf(f, "mtllib %s\n", mtl_path.filename().string().c_str());
  for (const vec3& p : scene.positions) std::fprintf(f, "v %.6f %.6f %.6f\n", p.x, p.y, p.z);
  for (size_t i = 0; i < scene.triangles.size(); ++i) {
    if (usemtl_every > 0 && i % usemtl_every == 0)
      std::fprintf(f, "usemtl bench-%d\n", int(i / usemtl_every % kUsemtlMaterials));
    const uvec3& t = scene.triangles[i];
    std::fprintf(f, "f %u %u %u\n", t.x + 1, t.y + 1, t.z + 1);
  }
  close_written(f, name);
}

namespace {

// The process's peak resident memory, after restarting its count (Linux: clear_refs 5).
void reset_peak_resident() { std::ofstream("/proc/self/clear_refs") << "5"; }
uint64_t peak_resident_bytes() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("VmHWM:", 0) == 0) return uint64_t(std::stoull(line.substr(6))) * 1024;
  return 0;
}

// Loads the triangles back from an OBJ file (with materials when
// `usemtl_every` > 0), as `render` and `view` open a scene. The file lives in
// its own scratch folder: runs at once never clash, and it goes even when
// loading throws.
ObjLoadRow measure_obj_load(const Scene& scene, uint64_t usemtl_every) {
  const ScratchDir dir("pathview-sizes");
  const std::filesystem::path path = dir.path() / "scene.obj";
  write_obj(path, scene, usemtl_every);
  ObjLoadRow row;
  row.bytes = double(std::filesystem::file_size(path));
  // Hand the heap that earlier loads freed back to the system, so that this
  // load's pages count as added whichever file went before.
  malloc_trim(0);
  reset_peak_resident();
  const uint64_t before = resident_bytes();
  {
    Scene loaded = load_obj(path.string(), &row.load);
    row.load_peak_bytes = double(peak_resident_bytes()) - double(before);
    row.triangles = loaded.triangles.size();
    row.materials = loaded.materials.size();
    for (size_t i = 1; i < loaded.material_ids.size(); ++i)
      row.material_changes += loaded.material_ids[i] != loaded.material_ids[i - 1];
    const Stopwatch build;
    auto prepared = prepare_scene(std::move(loaded));
    row.build_seconds = build.seconds();
    row.resident_bytes = double(resident_bytes()) - double(before);
    row.peak_bytes = double(peak_resident_bytes()) - double(before);
  }
  return row;
}

}  // namespace

std::vector<SceneSizeRow> measure_scene_sizes(const SceneSizeRequest& req, const Scene& base) {
  struct Entry {
    SceneSizeRow row;
    std::unique_ptr<Renderer> renderer, recording;
    std::vector<double> paths_s, rays_s, embree_s, ratio;
  };
  std::vector<Entry> entries;
  ProgressBar progress("scene sizes", long(req.triangles.size()) * (1 + req.rounds), "steps");
  long step = 0;

  // Build one at a time, so each one's memory is what it added.
  for (uint64_t n : req.triangles) {
    Entry e;
    if (req.obj_load) {
      const Scene written = make_sphere_scene(base, n);
      e.row.obj = measure_obj_load(written, 0);
      e.row.obj_usemtl = measure_obj_load(written, kUsemtlEvery);
    }
    // The OBJ loads' freed heap handed back first, else the scene reuses it
    // and its memory reads near zero.
    malloc_trim(0);
    const uint64_t before = resident_bytes();
    const Stopwatch generate;
    Scene scene = make_sphere_scene(base, n);
    e.row.generate_seconds = generate.seconds();
    e.row.triangles = scene.triangles.size();
    const Stopwatch build;
    auto prepared = prepare_scene(std::move(scene));
    e.row.build_seconds = build.seconds();
    e.row.memory_bytes = double(resident_bytes()) - double(before);
    e.renderer = std::make_unique<Renderer>(prepared, req.settings, req.camera);
    e.renderer->render_pass();  // warm up
    // Its twin that records the rays for Embree alone (measure_throughput's
    // way), warmed up here too, so that its record is allocated before the
    // next size's memory is measured.
    e.recording = std::make_unique<Renderer>(prepared, req.settings, req.camera);
    e.recording->set_ray_recording(true);
    measure_embree_alone(*e.recording, false);
    entries.push_back(std::move(e));
    progress.update(++step);
  }

  // Interleave the renders over the sizes, round by round. Each size's
  // measured pass follows a pass of its own, not counted: it would otherwise
  // start in caches that the size before it filled, while the replay after it
  // finds them warm (1e6 triangles at 256 x 256: integrator / Embree 0.84
  // after the smaller sizes, 0.94-0.96 alone).
  for (int round = 0; round < req.rounds; ++round) {
    for (Entry& e : entries) {
      e.renderer->render_pass();
      const RenderStats st = e.renderer->render_pass();
      e.paths_s.push_back(per_second(double(st.paths), st.seconds));
      e.rays_s.push_back(per_second(double(st.extension_rays + st.shadow_rays), st.seconds));
      e.embree_s.push_back(measure_embree_alone(*e.recording, false).single);
      e.ratio.push_back(e.rays_s.back() / e.embree_s.back());
      progress.update(++step);
    }
  }
  progress.finish();

  const int threads = req.settings.threads > 0 ? req.settings.threads : tbb::info::default_concurrency();
  std::vector<SceneSizeRow> rows;
  for (Entry& e : entries) {
    e.row.paths_per_second = median(e.paths_s);
    e.row.rays_per_second = median(e.rays_s);
    e.row.ns_per_ray_thread = e.row.rays_per_second > 0.0 ? 1e9 * threads / e.row.rays_per_second : 0.0;
    e.row.embree_rays_per_second = median(e.embree_s);
    e.row.ratio_to_embree = median(e.ratio);
    rows.push_back(e.row);
  }
  return rows;
}

}  // namespace pv::bench
