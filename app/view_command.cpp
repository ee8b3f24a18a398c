#include "view_command.h"

#ifdef PATHVIEW_HAS_VIEWER
#include "viewer.h"
#endif

#include <cstdio>
#include <filesystem>

namespace pv {

std::string default_scene_path() {
  // Installed (EXE/../share/pathview/assets) first, so an installed pathview
  // does not depend on the source tree it was built from.
  namespace fs = std::filesystem;
  const std::string box = "cornell-box/cornell-box.obj";
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path() / ".." / "share" / "pathview" / "assets" / box;
    if (fs::is_regular_file(installed, ec)) return installed.lexically_normal().string();
  }
  return std::string(PATHVIEW_ASSETS_DIR) + "/" + box;
}

void add_view_command(CLI::App& app, ViewCommand& cmd) {
  CLI::App* sub = app.add_subcommand(
      "view",
      "Open the interactive viewer (default; the Cornell box if no scene). --width/--height size the image area");
  add_scene_options(*sub, cmd.scene, /*scene_required=*/false);
  sub->get_option("--spp")->each([&cmd](const std::string&) { cmd.stop_at_spp = true; });
  sub->add_option("--script", cmd.script,
                  "Run a command script against the live window (wait-frames N, orbit DX DY, set light-sampling bsdf, key N, "
                  "screenshot PATH, quit, ...; see docs/viewer.md)")
      ->type_name("FILE");
}

int run_view(const ViewCommand& cmd) {
#ifdef PATHVIEW_HAS_VIEWER
  return run_viewer(cmd);
#else
  std::fprintf(stderr, "pathview view: this build has no viewer (PATHVIEW_BUILD_VIEWER=OFF); use `pathview render`\n");
  return 2;
#endif
}

}  // namespace pv
