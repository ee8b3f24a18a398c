// libFuzzer entry: any bytes as OBJ text must either load into a valid scene
// (which Embree then builds and a few rays query) or throw SceneError.
//
// The input may carry an MTL file too: everything after the first line that
// reads exactly "#mtl" is written to a private folder as fuzz.mtl, and the OBJ
// part is given `mtllib fuzz.mtl`, so the MTL pre-scan and tinyobjloader's MTL
// parser see fuzzed text as well. Without it, MTL files named by the OBJ are
// looked up in the corpus folder, so seeds that name one work.
#include "load/load_obj.h"
#include "render/renderer.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

namespace {

// A folder of this process's own, made once.
const std::string& mtl_folder() {
  static const std::string dir = [] {
    char templ[] = "/tmp/pathview-fuzz-XXXXXX";
    if (!mkdtemp(templ)) std::abort();
    return std::string(templ);
  }();
  return dir;
}

void write_file(const std::string& path, const std::string& text) {
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (!text.empty() && std::fwrite(text.data(), 1, text.size(), f) != text.size()) std::abort();
  std::fclose(f);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  std::string mtl_dir = PATHVIEW_CORPUS_DIR "/";
  const std::string marker = "#mtl\n";
  const size_t at = text.rfind(marker, 0) == 0 ? 0 : text.find("\n" + marker);
  if (at != std::string::npos) {
    const size_t mtl_start = at == 0 ? marker.size() : at + 1 + marker.size();
    write_file(mtl_folder() + "/fuzz.mtl", text.substr(mtl_start));
    text = "mtllib fuzz.mtl\n" + text.substr(0, at);
    mtl_dir = mtl_folder() + "/";
  }
  try {
    pv::Scene scene = pv::load_obj_text(text, "fuzz.obj", mtl_dir);
    if (scene.triangles.empty()) std::abort();  // make_scene promises at least one
    for (const pv::vec3& p : scene.positions)
      if (!pv::is_finite(p)) std::abort();
    for (const pv::Material& m : scene.materials)  // the MTL scan promises usable colours
      if (!pv::is_finite(m.kd) || !pv::is_finite(m.ke) || glm::any(glm::lessThan(m.kd, pv::vec3(0.0f))) ||
          glm::any(glm::greaterThan(m.kd, pv::vec3(1.0f))) || glm::any(glm::lessThan(m.ke, pv::vec3(0.0f))))
        std::abort();
    const auto prepared = pv::prepare_scene(std::move(scene));
    pv::RenderSettings s;
    s.width = s.height = 4;
    s.threads = 1;
    const pv::CameraSpec cam = pv::frame_bounds(prepared->scene.bounds, 40.0f, 1.0f);
    if (!pv::validate(cam)) {
      pv::Renderer r(prepared, s, cam);
      r.render_pass();
      if (r.stats().nonfinite != 0) std::abort();
    }
  } catch (const pv::SceneError&) {
  }
  return 0;
}
