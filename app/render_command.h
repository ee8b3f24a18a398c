// `pathview render`: scene file -> progressive passes -> image files + summary.
#pragma once

#include "cli_options.h"

namespace pv {

struct RenderCommand {
  SceneOptions scene;
  std::vector<std::string> outputs;
  bool json = false;
};

void add_render_command(CLI::App& app, RenderCommand& cmd);
int run_render(const RenderCommand& cmd);

}  // namespace pv
