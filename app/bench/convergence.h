// Run time against error: every configuration renders progressively, in turn
// (whichever has spent the least time goes next, so machine noise hits all
// alike), and its error against the reference is recorded at log-spaced spp.
#pragma once

#include "configs.h"
#include "film/error_estimate.h"
#include "film/image_io.h"
#include "render/renderer.h"

#include <memory>
#include <string>
#include <vector>

namespace pv::bench {

// Errors of an image against a reference: RMSE and MAE over all pixels and
// channels, relMSE the project's one measure (relmse_against, on luminance).
struct ImageErrors {
  double rmse = 0.0;
  double relmse = 0.0;
  double mae = 0.0;
};
ImageErrors image_errors(const std::vector<vec3>& image, const std::vector<vec3>& reference);

// Efficiency: 1 / (relMSE x time); 0 when the error is exactly 0.
inline double efficiency(double relmse, double seconds) { return relmse > 0.0 ? 1.0 / (relmse * seconds) : 0.0; }

struct Checkpoint {
  uint64_t spp = 0;
  double seconds = 0.0;  // render time of this configuration so far (passes only)
  uint64_t paths = 0, extension_rays = 0, shadow_rays = 0;
  ImageErrors errors;
};

struct ConvergenceRun {
  BenchConfig config;
  std::vector<Checkpoint> checkpoints;  // increasing spp; the last at the time budget
};

struct ConvergenceRequest {
  std::vector<BenchConfig> configs;
  CameraSpec camera;
  double seconds_per_config = 8.0;
  const Image* reference = nullptr;
};

std::vector<ConvergenceRun> run_convergence(const ConvergenceRequest& req, std::shared_ptr<const PreparedScene> scene);

// Log-log interpolation of a run's relMSE at a time; extrapolated along the
// last segment, clamped to the first checkpoint. <0 if the run has none.
double relmse_at(const ConvergenceRun& run, double seconds);
// First time the run's relMSE falls to `target` (log-log interpolation), <0 if never.
double time_to_relmse(const ConvergenceRun& run, double target);

}  // namespace pv::bench
