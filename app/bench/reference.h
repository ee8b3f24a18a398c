// The reference image the convergence runs are measured against: the user's
// EXR, or one rendered at high spp with a different seed and cached in the
// output folder together with what it was rendered with.
#pragma once

#include "film/image_io.h"
#include "render/renderer.h"

#include <memory>
#include <string>

namespace pv::bench {

struct ReferenceRequest {
  std::string path;    // --reference; empty: render (or reuse the cached one)
  std::string out_dir;
  std::string scene_path;
  RenderSettings settings;  // the reference estimator (reference_settings()), at the bench resolution
  CameraSpec camera;
  int spp = 4096;
};

struct Reference {
  Image image;
  std::string source;  // the file it came from
  int spp = 0;         // 0 if unknown (a user-given EXR)
  bool cached = false;  // reused from an earlier run
  RenderSettings settings;  // what it was rendered with, seed included (meaningless when spp == 0)
};

// The estimator the reference is rendered with: the most robust unbiased one
// near the base settings, whatever mode the configurations test: MIS,
// unlimited bounces, the base's roulette (0.25 if it has too little for
// unlimited bounces). The seed is reference_seed(base.seed).
RenderSettings reference_settings(const RenderSettings& base);

// The seed the rendered reference uses: far from the configurations' seed.
uint64_t reference_seed(uint64_t seed);

// Throws ImageError (bad or mismatched file) with a one-line message.
Reference get_reference(const ReferenceRequest& req, std::shared_ptr<const PreparedScene> scene);

}  // namespace pv::bench
