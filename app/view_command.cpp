#include "view_command.h"

#ifdef PATHVIEW_HAS_VIEWER
#include "viewer.h"
#endif

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <numeric>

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

namespace {

// Levenshtein distance: the edits between a mistyped word and a subcommand.
size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  std::iota(row.begin(), row.end(), size_t(0));
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

CommandWords with_default_subcommand(const CLI::App& app, std::vector<std::string> args) {
  CommandWords out{std::move(args), ""};
  if (out.args.empty()) return out;  // no subcommand: main opens the viewer
  const std::string& first = out.args.front();
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->check_name(first)) return out;
    names.push_back(sub->get_name());
  }
  if (!first.empty() && first[0] == '-') {
    for (const CLI::Option* opt : app.get_options())
      if (opt->check_name(first)) return out;
  } else {
    namespace fs = std::filesystem;
    std::error_code ec;
    const bool scene_like =
        fs::path(first).has_extension() || first.find('/') != std::string::npos || fs::exists(first, ec);
    if (!scene_like) {
      std::string closest, list;
      size_t best = 3;  // a suggestion only within two edits
      for (const std::string& name : names) {
        list += (list.empty() ? "" : ", ") + name;
        const size_t d = edit_distance(first, name);
        if (d < best) {
          best = d;
          closest = name;
        }
      }
      out.error = "unknown subcommand '" + first + "'" + (closest.empty() ? "" : "; did you mean '" + closest + "'?") +
                  " (subcommands: " + list + "; or a scene file, e.g. scene.obj, to view)";
      return out;
    }
  }
  out.args.insert(out.args.begin(), "view");
  return out;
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
