// This build against another (--baseline EXE, e.g. the build before a change),
// side by side in one run: in interleaved rounds both run as child processes
// with the same arguments, alternating which goes first, so that both pay the
// same start-up and the same machine noise. Throughput: `EXE bench --parts
// throughput --rounds 1`; efficiency: `EXE render --json` of the same image
// (same spp, same seed) against the bench's reference.
#pragma once

#include "scene/embree_scene.h"
#include "film/image_io.h"
#include "render/renderer.h"

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace pv::bench {

// A build could not be run or did not answer as expected; what() is one line
// (the build's own error quoted). status: the bench's exit status for it
// (2: the baseline, the user's input; 1: this build).
class BuildRunError : public std::runtime_error {
 public:
  BuildRunError(const std::string& what, int status) : std::runtime_error(what), status(status) {}
  int status;
};

struct BaselineRequest {
  std::string baseline_exe;
  std::string scene_path;
  RenderSettings settings;  // the bench's: the render (convergence) size, seed, estimator, threads
  CameraSpec camera;
  EmbreeOptions embree;     // only what was forced on the command line
  int throughput_width = 512;
  int rounds = 5;
  double seconds_per_render = 8.0;  // spp is chosen so that one render takes about this long
  const Image* reference = nullptr;  // at settings.width x settings.height
};

// What one build measured in one round.
struct BuildMeasures {
  double paths_per_second = 0.0, rays_per_second = 0.0, ratio_to_embree = 0.0, one_thread_paths_per_second = 0.0;
  double seconds = 0.0;  // the render's own time (`seconds` of render --json)
  double relmse = 0.0;   // of the render against the reference
  double efficiency = 0.0;  // 1 / (relmse x seconds); 0 if relmse is 0
};

struct BaselineRound {
  uint64_t seed = 0;  // of the renders (both builds)
  bool baseline_first = false;
  BuildMeasures self, baseline;
};

struct BaselineResult {
  std::string baseline_exe, this_exe;
  int throughput_width = 0, throughput_height = 0;
  int width = 0, height = 0, spp = 0;  // of the renders
  std::vector<BaselineRound> rounds;
};

// Why `exe` cannot serve as a baseline (missing, not executable, `EXE bench
// --help` fails), or nothing. Quick: no scene is loaded.
std::optional<std::string> baseline_problem(const std::string& exe);

// Renders one tiny image with the baseline and these options, so that an
// option it does not know stops the bench before any long work. Throws
// BuildRunError.
void probe_baseline(const BaselineRequest& req);

// Throws BuildRunError (a build failed, its output could not be read).
BaselineResult compare_with_baseline(const BaselineRequest& req);

}  // namespace pv::bench
