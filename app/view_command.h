// `pathview view`: the interactive viewer (the default subcommand).
#pragma once

#include "cli_options.h"

namespace pv {

struct ViewCommand {
  SceneOptions scene;
  std::string script;  // optional automation script
  bool stop_at_spp = false;  // --spp given: stop accumulating there (else accumulate forever)
};

void add_view_command(CLI::App& app, ViewCommand& cmd);
int run_view(const ViewCommand& cmd);

// The bundled Cornell box, opened when no scene is given.
std::string default_scene_path();

}  // namespace pv
