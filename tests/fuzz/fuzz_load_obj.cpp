// libFuzzer entry: any bytes as OBJ text must either load into a valid scene
// (which Embree then builds and a few rays query) or throw SceneError.
#include "load_obj.h"
#include "renderer.h"

#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    // MTL files are looked up in the corpus folder, so seeds that name one work.
    pv::Scene scene = pv::load_obj_text(text, "fuzz.obj", PATHVIEW_CORPUS_DIR "/");
    if (scene.triangles.empty()) std::abort();  // make_scene promises at least one
    for (const pv::vec3& p : scene.positions)
      if (!pv::is_finite(p)) std::abort();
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
