// `pathview view`: the interactive viewer (the default subcommand).
#pragma once

#include "cli_options.h"

#include <string>
#include <vector>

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

// `pathview SCENE [options]` and `pathview [options]` are `pathview view
// ...`: `args` (the words after the program's name) with "view" put first
// when the first word is neither a subcommand of `app` nor one of its own
// options (--help, --help-all). A first word that is no subcommand and
// cannot be a scene (no extension, no folder in it, no such file) is a
// mistyped subcommand: then `error` says so ("unknown subcommand 'rendr';
// did you mean 'render'?").
struct CommandWords {
  std::vector<std::string> args;
  std::string error;  // empty: parse args
};
CommandWords with_default_subcommand(const CLI::App& app, std::vector<std::string> args);

}  // namespace pv
