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
};

void add_render_command(CLI::App& app, RenderCommand& cmd);
int run_render(const RenderCommand& cmd);

// Why `path` cannot be written as an output image, or nothing: a known
// extension, an existing folder, and a probe file created there.
std::optional<std::string> output_problem(const std::string& path);

}  // namespace pv
