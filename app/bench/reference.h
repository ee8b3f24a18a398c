// The reference image the convergence runs are measured against: the user's
// EXR, or one rendered at high spp with a different seed and cached in the
// output folder together with what it was rendered with.
#pragma once

#include "image_io.h"
#include "renderer.h"

#include <memory>
#include <string>

namespace pv::bench {

struct ReferenceRequest {
  std::string path;    // --reference; empty: render (or reuse the cached one)
  std::string out_dir;
  std::string scene_path;
  RenderSettings settings;  // the reference estimator (unbiased), at the bench resolution
  CameraSpec camera;
  int spp = 4096;
};

struct Reference {
  Image image;
  std::string source;  // the file it came from
  int spp = 0;         // 0 if unknown (a user-given EXR)
  bool cached = false;  // reused from an earlier run
};

// The seed the rendered reference uses: far from the configurations' seed.
uint64_t reference_seed(uint64_t seed);

// Throws ImageError (bad or mismatched file) with a one-line message.
Reference get_reference(const ReferenceRequest& req, std::shared_ptr<const PreparedScene> scene);

}  // namespace pv::bench
