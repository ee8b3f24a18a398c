#include "reference.h"

#include "progress.h"
#include "report.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

namespace pv::bench {
namespace {

namespace fs = std::filesystem;

// What the cached reference must match to be reused (its spp may be higher).
nlohmann::json reference_key(const ReferenceRequest& req) {
  nlohmann::json settings = to_json(req.settings);
  settings.erase("threads");
  settings.erase("spp");
  return {{"scene", fs::weakly_canonical(req.scene_path).string()},
          {"settings", settings},
          {"camera", to_json(req.camera)}};
}

}  // namespace

uint64_t reference_seed(uint64_t seed) { return seed ^ 0x5eed5eed5eed5eedULL; }

RenderSettings reference_settings(const RenderSettings& base) {
  RenderSettings s = base;
  s.light_sampling = LightSampling::mis;
  s.max_bounces = -1;
  if (s.rr_alpha < kMinUnlimitedRR) s.rr_alpha = 0.25f;
  s.seed = reference_seed(base.seed);
  return s;
}

Reference get_reference(const ReferenceRequest& req, std::shared_ptr<const PreparedScene> scene) {
  const int w = req.settings.width, h = req.settings.height;
  if (!req.path.empty()) {
    Reference ref{read_image(req.path), req.path, 0, false, req.settings};
    if (ref.image.width != w || ref.image.height != h)
      throw ImageError(req.path + ": reference is " + std::to_string(ref.image.width) + "x" +
                       std::to_string(ref.image.height) + " but the bench renders " + std::to_string(w) + "x" +
                       std::to_string(h) + " (set --width/--height to match)");
    return ref;
  }

  const std::string image_path = (fs::path(req.out_dir) / "reference.exr").string();
  const std::string meta_path = (fs::path(req.out_dir) / "reference.json").string();
  const nlohmann::json key = reference_key(req);
  if (std::ifstream meta(meta_path); meta && fs::exists(image_path)) {
    const nlohmann::json cached = nlohmann::json::parse(meta, nullptr, /*allow_exceptions=*/false);
    if (cached.is_object() && cached.value("key", nlohmann::json()) == key && cached.value("spp", 0) >= req.spp) {
      Image image = read_image(image_path);
      if (image.width == w && image.height == h)
        return {std::move(image), image_path, cached.value("spp", 0), true, req.settings};
    }
  }

  const RenderSettings& s = req.settings;
  Renderer renderer(std::move(scene), s, req.camera);
  ProgressBar progress("reference", req.spp);
  for (int i = 0; i < req.spp; ++i) {
    renderer.render_pass();
    progress.update(i + 1);
  }
  progress.finish();
  Reference ref{Image{w, h, renderer.film().mean_image()}, image_path, req.spp, false, s};
  write_image(image_path, ref.image);
  const nlohmann::json meta = {{"key", key},
                               {"spp", req.spp},
                               {"seed", s.seed},
                               {"seconds", renderer.stats().seconds}};
  const std::string text = meta.dump(2) + "\n";
  write_file_atomic(meta_path, text.data(), text.size());
  return ref;
}

}  // namespace pv::bench
