#include "view_command.h"

#include <cstdio>
#include <filesystem>

namespace pv {

std::string default_scene_path() { return std::string(PATHVIEW_ASSETS_DIR) + "/cornell-box/cornell-box.obj"; }

void add_view_command(CLI::App& app, ViewCommand& cmd) {
  CLI::App* sub = app.add_subcommand("view", "Open the interactive viewer (default; the Cornell box if no scene)");
  add_scene_options(*sub, cmd.scene, /*scene_required=*/false);
  sub->add_option("--script", cmd.script, "Run a command script against the live window")->type_name("FILE");
}

int run_view(const ViewCommand& cmd) {
  std::fprintf(stderr, "pathview view: the interactive viewer is not built yet; use `pathview render`\n");
  return 2;
}

}  // namespace pv
