// `pathview render`: scene file -> progressive passes -> image files + summary.
#pragma once

#include "cli_options.h"
#include "render/shard.h"

#include <optional>
#include <string>

namespace pv {

struct RenderCommand {
  SceneOptions scene;
  std::vector<std::string> outputs;
  bool json = false;
  ShardSpec shard;  // --shard K/M; .exr outputs then hold the partial film
  // Stop rules besides --spp (0 = none), checked after every pass; --spp
  // stays the upper bound, unbounded (kUnboundedSpp) when not given.
  double target_error = 0.0;  // --target-error: relative error to reach
  double seconds = 0.0;       // --time: render time to reach
  bool spp_given = false;     // whether --spp was on the command line
};

// The bound on the samples of a render that stops by error or time when
// --spp is not given.
inline constexpr int kUnboundedSpp = 1 << 30;

void add_render_command(CLI::App& app, RenderCommand& cmd);
int run_render(const RenderCommand& cmd);

// Why `path` cannot be written as an output image, or nothing: a known
// extension, an existing folder, and a probe file created there.
std::optional<std::string> output_problem(const std::string& path);

}  // namespace pv
